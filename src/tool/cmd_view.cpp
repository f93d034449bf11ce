// vfix view TRAJ.csv --scenario SCENARIO.yaml --html RUN.html
//
// Writes the viewer page (docs/viewer.md) of an existing run: the trajectory CSV of
// `vfix run --out` and the scenario it came from (robot, phases, fixtures). Exit 0 when the
// page was written, 2 for bad input.
#include <fstream>
#include <iostream>

#include "cli.hpp"
#include "commands.hpp"
#include "vfix/io/scenario.hpp"
#include "vfix/viewer/viewer.hpp"

namespace vfix::tool {

int cmd_view(const ArgList& args) {
  const Args a(args, {"scenario", "html"}, {});
  const auto scenario_path = a.value("scenario"), html = a.value("html");
  if (a.positional().size() != 1 || !scenario_path || !html)
    throw UsageError("expected: vfix view TRAJ.csv --scenario SCENARIO.yaml --html RUN.html");
  const Scenario s = load_scenario(*scenario_path);
  const RobotModel model = load_robot(s);
  const TrajectoryTable table = load_trajectory_csv(a.positional()[0]);
  if (static_cast<std::int64_t>(table.cycles()) != s.total_cycles())
    throw UsageError(a.positional()[0] + ": " + std::to_string(table.cycles()) + " cycles, the scenario has " +
                     std::to_string(s.total_cycles()));
  const CycleConfig cfg = make_cycle_config(s);
  ViewerData data;
  data.title = s.file;
  data.robot = &model;
  data.rate_hz = s.control.rate_hz;
  data.slack = cfg.verify_tolerance + cfg.second_order_tolerance;
  data.phases = viewer_phases(s);
  data.trajectory = &table;
  std::ofstream out(*html, std::ios::binary);
  if (!out) throw UsageError("--html: cannot write '" + *html + "'");
  write_viewer_html(out, data);
  out.close();
  if (!out) throw UsageError("--html: error writing '" + *html + "'");
  return 0;
}

}  // namespace vfix::tool
