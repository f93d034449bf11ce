// Scenario structs → the objects of a run: the robot model, the fixtures (through the table
// of fixture types), the cycle and controller settings.
#include <optional>

#include "fixture_types.hpp"
#include "scenario_sections.hpp"
#include "vfix/io/scenario.hpp"
#include "vfix/kinematics/urdf.hpp"
#include "yaml_reader.hpp"

namespace vfix {

using detail::fmt;
using detail::Reader;

std::string_view to_string(FixtureType t) noexcept {
  if (static_cast<std::size_t>(t) < detail::fixture_types().size()) return detail::fixture_type(t).name;
  return "unknown";
}

std::int64_t Scenario::total_cycles() const noexcept {
  std::int64_t n = 0;
  for (const auto& p : phases) n += p.cycles;
  return n;
}

double Scenario::total_duration() const noexcept { return static_cast<double>(total_cycles()) / control.rate_hz; }

int detail::moving_joint(const Reader& r, const RobotModel& model, const std::string& path, const std::string& name) {
  const int k = model.find_joint(name);
  if (k < 0) {
    std::string names;
    for (int j = 0; j < model.dof(); ++j) names += (j ? ", " : "") + model.joint(j).name;
    r.fail(path, "no moving joint of that name on the chain " + model.base_link() + " → " + model.tip_link() +
                     " (moving joints: " + names + ")");
  }
  return k;
}

RobotModel load_robot(const Scenario& s) {
  const Reader r(s.file);
  std::optional<RobotModel> model;
  try {
    model.emplace(load_urdf_file(s.robot.urdf, s.robot.tip, s.robot.base));
  } catch (const std::invalid_argument& e) {
    r.fail("robot", e.what());
  }
  for (const auto& [name, value] : s.robot.q0) {
    const std::string path = "robot.q0." + name;
    const int k = detail::moving_joint(r, *model, path, name);
    const double lo = model->lower_limits()[k], hi = model->upper_limits()[k];
    if (value < lo || value > hi)
      r.fail(path, "expected a value within the joint limits [" + fmt(lo) + ", " + fmt(hi) + "], got " + fmt(value));
  }
  return std::move(*model);
}

VecX initial_positions(const Scenario& s, const RobotModel& model) {
  VecX q = VecX::Zero(model.dof());
  for (const auto& [name, value] : s.robot.q0) {
    const int k = model.find_joint(name);
    if (k >= 0) q[k] = value;
  }
  return q;
}

std::unique_ptr<Fixture> make_fixture(const Scenario& s, const FixtureSpec& f) {
  if (static_cast<std::size_t>(f.type) >= detail::fixture_types().size())
    throw ScenarioError(s.file + ": " + f.key_path + ": unknown fixture type");
  try {
    return detail::fixture_type(f.type).make(f);
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(s.file + ": " + f.key_path + ": " + e.what());
  }
}

std::vector<std::unique_ptr<Fixture>> make_fixtures(const Scenario& s, const PhaseSpec& phase) {
  std::vector<std::unique_ptr<Fixture>> out;
  out.reserve(phase.fixtures.size());
  for (const auto& f : phase.fixtures) out.push_back(make_fixture(s, f));
  return out;
}

CycleConfig make_cycle_config(const Scenario& s) {
  CycleConfig c;
  c.dt = s.dt();
  c.mode = s.control.solver;
  c.position_weight = s.control.position_weight;
  c.orientation_weight = s.control.orientation_weight;
  c.damping = s.control.damping;
  c.velocity_scale = s.control.velocity_scale;
  c.step_norm_max = s.control.step_norm_max;
  c.dead_band = s.control.dead_band;
  c.posture_weight = s.control.posture_weight;
  c.tip_link = -1;
  c.tip_point = s.robot.tip_offset;
  c.tool_axis = s.robot.tool_axis;
  return c;
}

ControllerSettings make_controller_settings(const Scenario& s) {
  ControllerSettings c;
  c.period_s = s.dt();
  c.input_timeout_s = s.control.input_timeout_s;
  c.state_timeout_s = s.control.state_timeout_s;
  c.velocity_scale = s.control.velocity_scale;
  return c;
}

}  // namespace vfix
