#pragma once
/// @file
/// The run viewer: one self-contained HTML page (script, styles and data inlined; nothing is
/// fetched) showing the robot, the tool, its trail and every fixture in 3-D, with time plots
/// of the residuals, the operator input and the timing. The page is the bundle of viewer/
/// (three.js, uPlot, built by esbuild into viewer/dist/template.html and compiled into the
/// library); this writer fills it with the run. See docs/viewer.md.
///
/// Names from files (joints, links, phases, labels) go into the page only as JSON data with
/// `<`, `>` and `&` escaped, and the page shows them only as text nodes.

#include <cstddef>
#include <iosfwd>
#include <string>
#include <vector>

#include "vfix/io/scenario.hpp"
#include "vfix/io/scenario_runner.hpp"
#include "vfix/io/trajectory.hpp"
#include "vfix/kinematics/robot_model.hpp"

namespace vfix {

/// A fixture of a phase as the viewer draws it.
struct ViewerFixture {
  FixtureSpec spec;        ///< type, parameters and ε as in the scenario (base frame, SI)
  double allowance = 0.0;  ///< how far past ε its form may go by design [m or rad] (docs/scenario-format.md)
};

struct ViewerPhase {
  std::string name;
  std::int64_t first_cycle = 0;  ///< index of its first cycle in the run
  std::int64_t cycles = 0;
  std::vector<ViewerFixture> fixtures;
};

/// Everything the page shows. `trajectory` holds the columns of the trajectory (cycle,
/// q_<joint>, tip_*, axis_*, solve_us, cycle_us, qp_iterations, in_*, res_<label>; the others
/// are optional) and the per-row phase and status words; rows may skip cycles (--every).
struct ViewerData {
  std::string title;  ///< shown as text, e.g. the scenario's file name
  const RobotModel* robot = nullptr;
  double rate_hz = 1000.0;     ///< control rate [Hz]
  double shaft_length = 0.03;  ///< drawn tool shaft behind the tip [m]
  double shaft_radius = 3e-4;  ///< its radius [m]
  double slack = 1.1e-8;       ///< verification slack added to the allowance [m or rad] (acceptance_threshold)
  std::vector<ViewerPhase> phases;
  const TrajectoryTable* trajectory = nullptr;
  /// At most about this many rows reach the page: every stride-th cycle (stride =
  /// ceil(cycles / max_rows)), plus the first cycle of each phase and of each run of one status.
  std::size_t max_rows = 20000;
};

/// The page of a run of `scenario` on `robot` (from load_robot): its phases and fixtures, each
/// fixture's allowance from `report` when given (run_scenario's), else computed at the tool
/// state of the phase's first row (fixture_allowance), the rate and the verification slack.
/// Keeps pointers to `robot` and `trajectory`. @throws ScenarioError if a fixture cannot be built.
ViewerData viewer_data(const Scenario& scenario, const RobotModel& robot, const TrajectoryTable& trajectory,
                       const RunReport* report = nullptr);

/// Writes the page. @throws std::invalid_argument if a required column is missing, a column
/// length differs from the status count, or robot/trajectory is null.
void write_viewer_html(std::ostream& out, const ViewerData& data);

/// The page's data element as JSON text, `<`, `>` and `&` escaped (what write_viewer_html embeds).
std::string viewer_json(const ViewerData& data);

}  // namespace vfix
