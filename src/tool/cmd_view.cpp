// vfix view TRAJ.csv --scenario SCENARIO.yaml --html RUN.html
//
// Writes the viewer page (docs/viewer.md) of an existing run: the trajectory CSV of
// `vfix run --out` and the scenario it came from (robot, phases, fixtures). `vfix run --html`
// writes the same page straight from the run. Exit 0 when the page was written, 2 for bad input.
#include <fstream>

#include "cli.hpp"
#include "commands.hpp"
#include "vfix/io/scenario.hpp"
#include "vfix/viewer/trajectory_csv.hpp"
#include "vfix/viewer/viewer.hpp"

namespace vfix::tool {
namespace {

const CommandSpec kViewSpec{
    "view",
    "TRAJ.csv --scenario SCENARIO.yaml --html RUN.html",
    "Writes one self-contained HTML page showing a run in 3-D with its time plots (docs/viewer.md).",
    {{"scenario", "SCENARIO.yaml", "the scenario the trajectory was run from (robot, phases, fixtures)"},
     {"html", "RUN.html", "the page to write"}}};

}  // namespace

void write_html_page(const std::string& path, const Scenario& s, const TrajectoryTable& t, const RunReport* report) {
  const RobotModel model = load_robot(s);
  const ViewerData data = viewer_data(s, model, t, report);
  std::ofstream out(path, std::ios::binary);
  if (!out) throw UsageError("--html: cannot write '" + path + "'");
  write_viewer_html(out, data);
  out.close();
  if (!out) throw UsageError("--html: error writing '" + path + "'");
}

int cmd_view(const ArgList& args) {
  const Args a(args, kViewSpec);
  if (a.help()) {
    kViewSpec.print_help(stdout);
    return 0;
  }
  const auto scenario = a.value("scenario"), html = a.value("html");
  if (a.positional().size() != 1 || !scenario || !html) throw UsageError("expected: vfix view " + kViewSpec.synopsis);
  const Scenario s = load_scenario(*scenario);
  const TrajectoryTable table = load_trajectory_csv(a.positional()[0]);
  if (table.rows() == 0 || table.column("cycle").back() + 1 != static_cast<double>(s.total_cycles()))
    throw UsageError(a.positional()[0] + ": its last cycle is not the last of " + *scenario + " (" +
                     std::to_string(s.total_cycles()) + " cycles)");
  write_html_page(*html, s, table, nullptr);
  return 0;
}

}  // namespace vfix::tool
