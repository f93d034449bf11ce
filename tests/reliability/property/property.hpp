#pragma once
// The randomized safety-property runner (docs/reliability.md).
//
// The promise under test: whatever the input, every
// command CycleSolver::step emits is finite, within the joint and increment limits, and
// satisfies every hard fixture within its tolerance (plus the documented allowance of the form
// in use); or it is a hold (dq = 0) with a reason.
//
// A case is drawn from (seed, case index) alone, so any case replays on its own
// (`vfix_property_runner --seed S --case I`). One case: a robot (a shipped URDF or a random
// chain built in code), a tool (tip link, tip point, shaft axis), a CycleConfig (mode,
// weights, damping, limits scale, step-norm bound, dead band, tolerances), a stack of 0–5
// fixtures of every type, role and form (placed satisfied, on the boundary, violated or far
// at the start; some stacks built to conflict), a start state (inside the limits, on them,
// outside them, singular), and 1–6 cycles with random operator inputs (ordinary, zero, tiny,
// huge, NaN, ±Inf) and occasionally a corrupted q (NaN, Inf, wrong size). After every cycle
// the CycleChecker recomputes the tool state by forward kinematics and checks the promise.
#include <array>
#include <cstdint>
#include <iosfwd>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "hold_causes.hpp"
#include "vfix/fixtures/constraint_block.hpp"
#include "vfix/fixtures/tool_state.hpp"
#include "vfix/kinematics/kinematics.hpp"
#include "vfix/problem/cycle_solver.hpp"

namespace vfix::reliability {

/// What went wrong in one cycle.
enum class ViolationKind {
  non_finite_command,   ///< dq has a NaN or Inf entry
  wrong_size,           ///< dq does not have dof entries
  increment_limit,      ///< ok but |dq_k| > velocity_scale · q̇_max,k · dt
  position_limit,       ///< ok but q + dq leaves [q_min, q_max] (or moves further out)
  step_norm,            ///< ok but ‖dq‖ > step_norm_max (1 + exact_tolerance)
  hard_fixture,         ///< ok but a hard fixture's true residual is beyond its bound
  dead_band,            ///< ok but ‖dq‖ is below the dead band (and nothing was recovering)
  hold_moves,           ///< a hold whose dq is not exactly zero
  hold_without_reason,  ///< not_run, or infeasible without conflicting fixtures, or a bad index
  accepted_bad_input,   ///< NaN/Inf/wrong-size input, yet the status is not invalid_input
  residual_report,      ///< CycleResult::residuals disagree with the recomputed residuals
  setup_error           ///< a valid generated case was rejected at setup (exception)
};
const char* to_string(ViolationKind k) noexcept;

struct Violation {
  std::int64_t case_index = -1;
  int cycle = -1;
  ViolationKind kind = ViolationKind::hard_fixture;
  std::string detail;
};

/// Checks one cycle's result against the promise, independently of the solver's internals:
/// the tool state after the step is recomputed by forward kinematics; the allowance of each
/// hard fixture is derived from its own blocks at the start state (the acceptance rule of
/// docs/cycle.md):
///     residual_after ≤ max(allowance, residual_before) + verify_tolerance + second_order_tolerance
///     allowance = r (1/cos θ − 1)   linear mode, faceted ball/shell, not conservative
///               = 0                 conservative facets, halfspace, slab
///               = max(r, ‖a‖) · exact_tolerance   cutting planes (exact mode, nonlinear form,
///                                                 nonlinear mode)
///               = |a| · exact_tolerance   a half-space or slab violated at the start (recovery)
///     + 1e-10 for every block in nonlinear mode (SLSQP's feasibility test on the norms)
/// (θ the facet set's coverage angle, r the block radius, a the block value at Δq = 0).
class CycleChecker {
 public:
  /// Setup (allocates); `solver` must outlive the checker.
  explicit CycleChecker(const CycleSolver& solver);

  /// Statistics over every check made (all cycles, all cases).
  struct Stats {
    std::int64_t hard_checks = 0;  ///< hard-fixture residuals checked (ok cycles)
    double worst_margin = -1e300;  ///< max over checks of residual − bound (≤ 0 is safe)
    std::int64_t worst_margin_case = -1;
    int worst_margin_cycle = -1;
    std::string worst_margin_what;  ///< which fixture
    /// Over hard fixtures satisfied at the start of an ok cycle: the largest true residual
    /// after it [m or rad] and the allowance there.
    double worst_satisfied_residual = -1e300;
    double worst_satisfied_allowance = 0.0;
    std::string worst_satisfied_what;
  };

  /// Checks `r`, the result of step(q, in). `input_valid`: q had dof finite entries and the
  /// input was finite (else the status must be invalid_input). Appends to `out`, updates
  /// `stats`. Returns the number of violations found.
  int check(const Eigen::Ref<const VecX>& q, bool input_valid, const CycleResult& r, std::int64_t case_index, int cycle,
            std::vector<Violation>& out, Stats& stats);

  /// The tool state at q, as the solver defines it (tip link, tip point, tool axis).
  void tool_state(const Eigen::Ref<const VecX>& q, ToolState& s);

 private:
  const CycleSolver& solver_;
  KinematicsWorkspace ws_;
  int tip_link_ = 0;
  Vec3 axis_ = Vec3::UnitZ();
  ToolState before_, after_;
  std::vector<ConstraintBlock> blocks_;
};

/// Options of a run (the runner's command line).
struct RunnerOptions {
  std::uint64_t seed = 20181206;
  std::int64_t count = 10000;  ///< cases
  std::int64_t first = 0;      ///< index of the first case
  bool verbose = false;        ///< describe every case and cycle
  bool nonlinear = true;       ///< also draw SolveMode::nonlinear cases
  int max_reports = 20;        ///< violations printed in full
  std::string data_dir;        ///< holds urdf/{retinal_robot,three_link,panda}.urdf
  /// If set: the last QP of every cycle that answered `infeasible` or `solver_failure`
  /// although the zero step was feasible is written there as case<I>_cycle<C>.json
  /// (solvers/qp_json.hpp; `vfix qp` reads it).
  std::string dump_dir;
  /// If set: every cycle's outcome (status, counters, conflicts, dq, residuals, numbers with
  /// 17 significant digits) is written there, one line per cycle, to compare two builds of the
  /// library exactly (scripts/golden-compare.py).
  std::string golden_path;
};

/// Result of a run.
struct RunSummary {
  std::int64_t cases = 0;
  std::int64_t cycles = 0;
  std::array<std::int64_t, 7> statuses{};  ///< by CycleStatus
  std::array<std::int64_t, 4> robots{};    ///< retinal, three_link, panda, random chain
  std::array<std::int64_t, 3> modes{};     ///< linear, nonlinear, exact
  std::int64_t fixtures = 0;               ///< fixtures built
  std::int64_t conflict_cases = 0;         ///< stacks built to conflict
  std::int64_t bad_inputs = 0;             ///< cycles with NaN/Inf/wrong-size input
  /// Cycles with finite input whose hard fixtures were all satisfied at the start and that
  /// were not built to conflict, yet held, by status: how often the safe answer is a stop
  /// rather than motion (liveness, not safety).
  std::array<std::int64_t, 7> feasible_holds{};
  std::int64_t feasible_cycles = 0;
  /// Those holds by "status/qp status/mode/input kind", with the first case of each.
  std::map<std::string, std::pair<std::int64_t, std::int64_t>> feasible_hold_causes;
  /// The same holds by what failed (hold_cause): the fixture or limit, corrections, halvings.
  HoldCauses feasible_hold_what;
  CycleChecker::Stats stats;
  std::int64_t violation_count = 0;
  std::vector<Violation> violations;  ///< the first max_reports
  double time_s = 0.0;
  double step_median_us = 0.0, step_p99_us = 0.0, step_max_us = 0.0;
};

/// Runs options.count cases from options.first; logs (verbose) to `log`.
RunSummary run_cases(const RunnerOptions& options, std::ostream& log);
/// The summary in a few lines, and every reported violation with its replay command.
void print_summary(const RunnerOptions& options, const RunSummary& s, std::ostream& os);

}  // namespace vfix::reliability
