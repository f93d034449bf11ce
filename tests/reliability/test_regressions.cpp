// Regressions found by the property runner and by fuzzing, in other layers. Each
// names how it was found and how to replay it.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "reliability_helpers.hpp"
#include "vfix/solvers/active_set_qp.hpp"
#include "vfix/solvers/qp_json.hpp"

using namespace vfix;

namespace {

// KKT of a box QP, checked independently: the gradient is ≥ 0 at a lower bound, ≤ 0 at an
// upper one, 0 inside (relative to 1 + max|g|).
void check_box_kkt(const QpProblem& pb, const QpResult& r) {
  const int n = pb.n;
  const VecX grad = pb.H.topLeftCorner(n, n) * r.x.head(n) + pb.g.head(n);
  const double scale = 1.0 + pb.g.head(n).cwiseAbs().maxCoeff();
  for (int k = 0; k < n; ++k) {
    INFO("k " << k << ": x " << r.x[k] << " in [" << pb.lb[k] << ", " << pb.ub[k] << "], gradient " << grad[k]);
    CHECK(r.x[k] >= pb.lb[k] - 1e-12);
    CHECK(r.x[k] <= pb.ub[k] + 1e-12);
    const bool at_lb = r.x[k] <= pb.lb[k] + 1e-12, at_ub = r.x[k] >= pb.ub[k] - 1e-12;
    if (!at_lb) CHECK(grad[k] <= 1e-6 * scale);
    if (!at_ub) CHECK(grad[k] >= -1e-6 * scale);
  }
}

}  // namespace

TEST_CASE("regression: a box-constrained QP with a nearly singular Hessian is solved", "[regression]") {
  // Found by vfix_property_runner --seed 20181206 --case 123 --dump-qp DIR: the retinal robot
  // at q = 0 (j3 and j6 both move the tip along z, so H is singular up to the damping 1e-8 next
  // to entries of 1e5), position weight 7e4, no fixture: only the increment bounds. The zero
  // step is feasible, NLopt solves it (`vfix qp FILE --solver nlopt`), ActiveSetQp answers
  // max_iterations after 1 iteration, and the cycle held (solver_failure) on every cycle:
  // 1.4 % of the feasible cycles with ordinary inputs in the long run ended like this. The
  // proximal refinement's ρ floor (1e-5 of max Hᵢᵢ) lay above H's small eigenvalues (1e-3,
  // 2e-2), so the passes contracted by 0.9996; QpSettings::regularization_min is now 1e-8.
  const QpProblem pb = read_qp_json(rel_test::source_path("fuzz/corpus/qp_json/box_nearly_singular_hessian.json"));
  const int n = pb.n;
  REQUIRE(n == 6);
  ActiveSetQp solver(n, 0, 0);
  const QpResult& r = solver.solve(pb);
  INFO("status " << to_string(r.status) << ", iterations " << r.iterations);
  REQUIRE(r.status == QpStatus::solved);
  check_box_kkt(pb, r);
}

TEST_CASE("regression: a box QP whose Hessian's small eigenvalues lie below the refinement floor is solved",
          "[regression]") {
  // Found by the long property run (vfix_property_runner --seed 20181206 --case 772
  // --dump-qp DIR): a random 6-joint chain, exact mode, no fixture, position weight 6e5 and
  // damping 1e-8, so H has eigenvalues 8e-7 … 1.3e6. The proximal passes contract by
  // ρ/(ρ + λ) ≈ 0.999 along the smallest and ran out with a stationarity error of 1e-9·‖g‖:
  // max_iterations, a hold on every such cycle (≈ 3200 of the 10⁶ cases' cycles with
  // ordinary inputs). Now the feasible last iterate is accepted (refinement_acceptance).
  const QpProblem pb = read_qp_json(rel_test::source_path("fuzz/corpus/qp_json/box_semidefinite_slow_refinement.json"));
  REQUIRE(pb.n == 6);
  ActiveSetQp solver(pb.n, 0, 0);
  const QpResult& r = solver.solve(pb);
  INFO("status " << to_string(r.status) << ", iterations " << r.iterations);
  REQUIRE(r.status == QpStatus::solved);
  check_box_kkt(pb, r);
  // With the refinement cut short and nothing accepted (1e-30), the passes run out; H is
  // definite, so the last solve, with H itself, answers instead of the hold.
  QpSettings strict;
  strict.max_refinements = 3;
  strict.refinement_acceptance = 1e-30;
  ActiveSetQp strict_solver(pb.n, 0, 0, strict);
  const QpResult& s = strict_solver.solve(pb);
  REQUIRE(s.status == QpStatus::solved);
  CHECK_FALSE(strict_solver.regularized());
  check_box_kkt(pb, s);
  CHECK(s.objective <= r.objective + 1e-12 * std::abs(r.objective));
}
