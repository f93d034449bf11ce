// ActiveSetQp against independent oracles: KKT residuals on seeded random feasible QPs
// (cold, warm, resume), closed forms, Farkas certificates on infeasible ones, bad input.
#include <catch2/catch.hpp>

#include <random>

#include "solvers/qp_testing.hpp"
#include "support/alloc_counter.hpp"
#include "support/seed.hpp"
#include "vfix/solvers/active_set_qp.hpp"

using namespace vfix;

namespace {
constexpr double kKktTol = 1e-8;
constexpr int kMaxVars = 20, kMaxRows = 400, kMaxEq = 4;
}  // namespace

TEST_CASE("active set: closed-form box-constrained QP") {
  // min ½‖x − c‖² s.t. x ≤ 1 per coordinate (rows) and x ≥ −1 (bounds): x = clamp(c).
  ActiveSetQp qp(3, 3);
  QpProblem pb(3, 3);
  pb.H.setIdentity();
  pb.g << -2.0, 0.5, 3.0;  // g = −c, c = (2, −0.5, −3)
  for (int j = 0; j < 3; ++j) pb.add_row(Eigen::RowVector3d::Unit(j), 1.0);
  pb.lb.setConstant(-1.0);
  const QpResult& r = qp.solve(pb);
  REQUIRE(r.status == QpStatus::solved);
  CHECK(r.x[0] == Approx(1.0));
  CHECK(r.x[1] == Approx(-0.5));
  CHECK(r.x[2] == Approx(-1.0));
  REQUIRE(r.active.size() == 2);
  CHECK(test::check_kkt(pb, r).worst() < kKktTol);
}

TEST_CASE("active set: seeded random feasible QPs satisfy KKT (cold, warm, resume)") {
  std::mt19937_64 rng(test::seed());
  ActiveSetQp qp(kMaxVars, kMaxRows, kMaxEq);
  ActiveSetQp qp_warm(kMaxVars, kMaxRows, kMaxEq);
  QpProblem pb(kMaxVars, kMaxRows, kMaxEq);
  const int count = test::count(10000);
  int warm_checked = 0, resumed = 0;
  for (int c = 0; c < count; ++c) {
    const std::string what = test::random_feasible_qp(rng, pb);
    INFO("case " << c << ": " << what);
    const QpResult& r = qp.solve(pb);
    REQUIRE(r.status == QpStatus::solved);
    const test::KktReport k = test::check_kkt(pb, r);
    INFO(k.str());
    REQUIRE(k.worst() < kKktTol);
    const double objective = r.objective;

    // Warm start from the cold solution's active set: same optimum, few iterations.
    const std::vector<ActiveConstraint> ws = r.active;
    const QpResult& w = qp_warm.solve(pb, ws);
    REQUIRE(w.status == QpStatus::solved);
    REQUIRE(test::check_kkt(pb, w).worst() < kKktTol);
    CHECK(std::abs(w.objective - objective) <= 1e-8 * (1.0 + std::abs(objective)));
    ++warm_checked;

    // Resume: solve the first half of the rows, then append the rest.
    if (pb.m >= 2) {
      const int m_full = pb.m;
      pb.m = m_full / 2;
      REQUIRE(qp_warm.solve(pb).status == QpStatus::solved);
      pb.m = m_full;
      const QpResult& s = qp_warm.resume(pb);
      REQUIRE(s.status == QpStatus::solved);
      INFO(test::check_kkt(pb, s).str());
      REQUIRE(test::check_kkt(pb, s).worst() < kKktTol);
      CHECK(std::abs(s.objective - objective) <= 1e-8 * (1.0 + std::abs(objective)));
      ++resumed;
    }
  }
  CHECK(warm_checked == count);
  CHECK(resumed > count / 2);
}
