// Liveness regressions found by the long property run (scripts/property-long.sh): cycles on
// which the zero step was feasible for every hard fixture, yet the cycle held. Each case is
// replayed alone (vfix_property_runner --seed 20181206 --case I) and must now move on every
// such cycle, with no violation of the safety promise.
#include <catch2/catch.hpp>

#include <sstream>
#include <string>

#include "property.hpp"
#include "reliability_helpers.hpp"

using namespace vfix;
using namespace vfix::reliability;

namespace {

constexpr std::uint64_t kLongRunSeed = 20181206;

RunSummary replay(std::int64_t case_index) {
  RunnerOptions opt;
  opt.data_dir = rel_test::source_path("data");
  opt.seed = kLongRunSeed;
  opt.first = case_index;
  opt.count = 1;
  std::ostringstream log;
  return run_cases(opt, log);
}

void check_no_feasible_hold(std::int64_t case_index, int at_least_feasible) {
  const RunSummary s = replay(case_index);
  std::ostringstream why;
  s.feasible_hold_what.print(why);
  INFO("replay: vfix_property_runner --seed " << kLongRunSeed << " --case " << case_index << "\n" << why.str());
  REQUIRE(s.feasible_cycles >= at_least_feasible);  // the case still draws the cycles it was found on
  CHECK(s.violation_count == 0);
  CHECK(s.feasible_holds[static_cast<std::size_t>(CycleStatus::verification_failed)] == 0);
  CHECK(s.feasible_holds[static_cast<std::size_t>(CycleStatus::solver_failure)] == 0);
  CHECK(s.feasible_holds[static_cast<std::size_t>(CycleStatus::infeasible)] == 0);
}

}  // namespace

TEST_CASE("liveness: a step just outside the box the QP was given is projected onto it", "[liveness][regression]") {
  // Case 161: a 1-joint chain in exact mode whose soft fixture pulls the joint onto its
  // increment bound; the QP met the bound to 1.6e-13 beyond it (more than
  // qp_feasibility_tolerance = 1e-13, within the QP's own degenerate tolerance), and the
  // limit check failed on every cycle (failed_fixture = joint limits, no halving applies).
  check_no_feasible_hold(161, 10);
  // Case 14474: a 7-joint chain at dt = 1.9e-5, an increment of 4.5e-8 overshot by 2.3e-13.
  check_no_feasible_hold(14474, 3);
}

TEST_CASE("liveness: a step whose cut budget ran out is shortened to where the model holds", "[liveness][regression]") {
  // Case 348: linear mode, a port RCM of nonlinear form (cutting planes) with
  // exact_max_rounds = 1: the unconverged step broke the cut model to first order (a true
  // residual of 2e-4 m against ε = 1.7e-5 m); no block could be tightened and four halvings
  // did not reach the 1.1e-8 m threshold.
  check_no_feasible_hold(348, 3);
  // Case 5245: exact mode on the panda, exact_max_rounds = 1, a line 4.8e-6 m wide.
  check_no_feasible_hold(5245, 1);
}

TEST_CASE("liveness: nonlinear mode falls back to the exact form when SLSQP fails under the step-norm bound",
          "[liveness][regression]") {
  // Case 7413: nonlinear mode, step_norm_max 4.4e-6 against a position weight of 3.2e4: SLSQP
  // ended numerical_error / infeasible on the shifted problem of the ‖Δq‖ bound, and the
  // cycle held with solver_failure; the unshifted solve and the re-solves already fell back.
  check_no_feasible_hold(7413, 10);
  // Case 17847: the same with step_norm_max 1.5e-7 and a dot 3e-6 m wide (5 cycles with the zero
  // step feasible since λ₀² is applied in the joint metric's proportions; 6 before).
  check_no_feasible_hold(17847, 5);
}

TEST_CASE("liveness: a step with a large second-order error is shortened by its measured growth",
          "[liveness][regression]") {
  // Case 86200: the panda at dt = 0.01, a line 1.8e-5 m wide placed on its boundary: the
  // second-order error of the 0.026 rad step (5e-5 m) exceeds the radius, so no block can be
  // tightened by it, and four halvings leave 2.6e-7 m against a threshold of 1.1e-8 m.
  check_no_feasible_hold(86200, 3);
  // Case 54318: the panda at dt = 0.01, a port RCM 2.7e-6 m wide.
  check_no_feasible_hold(54318, 4);
}

TEST_CASE("liveness: degenerate Hessians no longer make the QP fail", "[liveness][regression]") {
  // Case 19087: exact mode, the retinal robot at q = 0, entries of H of 1e-310…1e-316: a Givens
  // rotation's a² + b² underflowed to 0, and the QP answered numerical_error (NaN).
  check_no_feasible_hold(19087, 7);
  // Case 26647: the same in linear mode.
  check_no_feasible_hold(26647, 8);
  // Case 7523: exact mode, a box QP whose H is semidefinite to round-off (damping 0, position
  // weights 1e4): the proximal refinement crept along the flat direction until its passes ran
  // out (max_iterations).
  check_no_feasible_hold(7523, 3);
  // Case 8736: the same in linear mode.
  check_no_feasible_hold(8736, 5);
}
