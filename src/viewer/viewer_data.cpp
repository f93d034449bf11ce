#include <algorithm>

#include "vfix/problem/allowance.hpp"
#include "vfix/problem/tool_probe.hpp"
#include "vfix/viewer/viewer.hpp"

namespace vfix {
namespace {

/// The joint positions of the first row at or after `cycle` (the robot as the phase starts).
VecX joints_at(const RobotModel& robot, const TrajectoryTable& t, std::int64_t cycle) {
  const auto& cycles = t.column("cycle");
  const auto it = std::lower_bound(cycles.begin(), cycles.end(), static_cast<double>(cycle));
  const auto row = static_cast<std::size_t>(std::min<std::ptrdiff_t>(it - cycles.begin(), std::ssize(cycles) - 1));
  VecX q(robot.dof());
  for (int k = 0; k < robot.dof(); ++k) q[k] = t.column("q_" + robot.joint(k).name)[row];
  return q;
}

}  // namespace

ViewerData viewer_data(const Scenario& scenario, const RobotModel& robot, const TrajectoryTable& trajectory,
                       const RunReport* report) {
  const CycleConfig cfg = make_cycle_config(scenario);
  ViewerData d;
  d.title = scenario.file;
  d.robot = &robot;
  d.trajectory = &trajectory;
  d.rate_hz = scenario.control.rate_hz;
  d.slack = acceptance_threshold(0.0, cfg);
  ToolProbe probe(robot, cfg);
  std::int64_t first = 0;
  for (std::size_t p = 0; p < scenario.phases.size(); ++p) {
    const PhaseSpec& phase = scenario.phases[p];
    ViewerPhase v{phase.name, first, phase.cycles, {}};
    const bool reported = report && p < report->phases.size();
    const ToolState* state = nullptr;
    if (!reported && trajectory.rows() > 0) state = &probe.at(joints_at(robot, trajectory, first));
    for (std::size_t i = 0; i < phase.fixtures.size(); ++i) {
      double allowance = 0.0;
      if (reported)
        allowance = report->phases[p].fixtures[i].allowance;
      else if (state)
        allowance = fixture_allowance(*make_fixture(scenario, phase.fixtures[i]), *state, cfg);
      v.fixtures.push_back({phase.fixtures[i], allowance});
    }
    d.phases.push_back(std::move(v));
    first += phase.cycles;
  }
  return d;
}

}  // namespace vfix
