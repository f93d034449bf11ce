// NloptSqp: closed forms for norm constraints, agreement with ActiveSetQp (a second solver)
// on seeded random QPs, status mapping.
#include <catch2/catch.hpp>

#include <random>

#include "solvers/qp_testing.hpp"
#include "support/seed.hpp"
#include "vfix/solvers/active_set_qp.hpp"
#include "vfix/solvers/nlopt_sqp.hpp"

using namespace vfix;

TEST_CASE("nlopt: projection onto a ball, inside, outside and on the sphere (closed form)") {
  // min ½‖x − c‖²  s.t. ‖a + x‖ {≤, ≥, =} r: the solution is −a + (c + a)·s with
  // s = min(1, r/‖c+a‖), max(1, r/‖c+a‖), r/‖c+a‖.
  std::mt19937_64 rng(test::seed() + 10);
  std::normal_distribution<double> N(0.0, 1.0);
  NloptSqp sqp(3, 0, 1);
  QpProblem pb(3, 0);
  pb.H.setIdentity();
  const int count = test::count(10000) / 50;
  for (int c = 0; c < count; ++c) {
    const Vec3 target(N(rng), N(rng), N(rng));
    NormConstraint nc;
    nc.dim = 3;
    nc.a = Vec3(N(rng), N(rng), N(rng)) * 0.3;
    nc.B = Matrix3X::Identity(3, 3);
    nc.radius = 0.2 + std::abs(N(rng));
    pb.g = -target;
    const double dist = (target + nc.a).norm();
    for (NormSense sense : {NormSense::less_equal, NormSense::greater_equal, NormSense::equal}) {
      nc.sense = sense;
      const double sc = sense == NormSense::less_equal      ? std::min(1.0, nc.radius / dist)
                        : sense == NormSense::greater_equal ? std::max(1.0, nc.radius / dist)
                                                            : nc.radius / dist;
      const Vec3 expected = -nc.a + (target + nc.a) * sc;
      // Start on the right side for the non-convex senses (SLSQP is local).
      const VecX x0 = (-nc.a + (target + nc.a) * (sc * 1.01)).eval();
      const NormConstraint list[] = {nc};
      const QpResult& r = sqp.solve(pb, list, &x0);
      INFO("case " << c << " sense " << static_cast<int>(sense) << " code " << sqp.last_return_code());
      REQUIRE(r.status == QpStatus::solved);
      CHECK((r.x - expected).norm() < 1e-7);
    }
  }
}

TEST_CASE("nlopt: a 1-D norm (slab) and the tool-axis style 2-D norm") {
  NloptSqp sqp(2, 0, 2);
  QpProblem pb(2, 0);
  pb.H.setIdentity();
  pb.g << -3.25, -(std::sqrt(1.75) + 0.661437827766);  // in the normal cone of the corner
  NormConstraint slab;                                 // |x₀ − 1| ≤ 0.5
  slab.dim = 1;
  slab.a = Vec3(-1.0, 0, 0);
  slab.B = Matrix3X::Zero(3, 2);
  slab.B(0, 0) = 1.0;
  slab.radius = 0.5;
  NormConstraint disc;  // ‖x‖ ≤ 2 (2-D)
  disc.dim = 2;
  disc.B = Matrix3X::Zero(3, 2);
  disc.B.topRows(2).setIdentity();
  disc.radius = 2.0;
  const NormConstraint list[] = {slab, disc};
  const QpResult& r = sqp.solve(pb, list);
  REQUIRE(r.status == QpStatus::solved);
  // x₀ = 1.5 (slab), then x₁ = √(4 − 2.25) on the disc.
  CHECK(r.x[0] == Approx(1.5).margin(1e-8));
  CHECK(r.x[1] == Approx(std::sqrt(4.0 - 2.25)).margin(1e-8));
  // Both are active; norm j is reported as inequality m + j.
  CHECK(r.active.size() == 2);
}

TEST_CASE("nlopt: objective agrees with the active-set QP on seeded random QPs") {
  std::mt19937_64 rng(test::seed() + 11);
  test::RandomQpOptions opt;
  opt.max_rows = 120;  // SLSQP is O((m + n) n²) per iteration: keep the subset quick
  opt.semidefinite = false;
  ActiveSetQp qp(20, 120, 4);
  NloptSettings ns;
  ns.max_evaluations = 5000;
  NloptSqp sqp(20, 120, 0, ns);
  QpProblem pb(20, 120, 4);
  const int count = test::count(10000) / 20;
  int agreed = 0, compared = 0, sqp_solved = 0;
  for (int c = 0; c < count; ++c) {
    const std::string what = test::random_feasible_qp(rng, pb, opt);
    INFO("case " << c << ": " << what);
    const QpResult& a = qp.solve(pb);
    if (a.status != QpStatus::solved) continue;  // rare degenerate case, covered elsewhere
    const double fa = a.objective;
    const QpResult& s = sqp.solve(pb);
    INFO("nlopt code " << sqp.last_return_code() << " status " << to_string(s.status));
    ++compared;
    // SLSQP's own trouble (dependent equalities, degenerate vertices) is allowed, but never
    // as "solved" with a wrong answer: it is only solved with verified KKT conditions.
    if (s.status != QpStatus::solved) continue;
    ++sqp_solved;
    const double tol = 1e-6 * (1.0 + std::abs(fa));
    CHECK(std::abs(s.objective - fa) <= tol);
    if (std::abs(s.objective - fa) <= tol) ++agreed;
  }
  INFO("SLSQP solved " << sqp_solved << " of " << compared << ", agreed " << agreed);
  CHECK(compared >= count * 99 / 100);
  CHECK(sqp_solved >= compared * 3 / 4);
  CHECK(agreed == sqp_solved);
}

TEST_CASE("nlopt: infeasible and invalid input statuses") {
  NloptSqp sqp(2, 2, 1);
  QpProblem pb(2, 2);
  pb.H.setIdentity();
  pb.add_row(Eigen::RowVector2d(1, 0), 1.0);
  pb.add_row(Eigen::RowVector2d(-1, 0), -2.0);  // x ≥ 2 and x ≤ 1
  const QpResult& r = sqp.solve(pb);
  CHECK(r.status == QpStatus::infeasible);
  CHECK(!r.conflict.empty());
  // A ball that cannot meet a bound: ‖x‖ ≤ 1 with x₀ ≥ 3.
  QpProblem bb(2, 0);
  bb.H.setIdentity();
  bb.lb[0] = 3.0;
  NormConstraint ball;
  ball.dim = 2;
  ball.B = Matrix3X::Zero(3, 2);
  ball.B.topRows(2).setIdentity();
  ball.radius = 1.0;
  const NormConstraint list[] = {ball};
  CHECK(sqp.solve(bb, list).status == QpStatus::infeasible);
  // Invalid: NaN, a negative radius, a B with too few columns, too many norms.
  QpProblem bad = bb;
  bad.g[0] = std::numeric_limits<double>::quiet_NaN();
  CHECK(sqp.solve(bad, list).status == QpStatus::invalid_input);
  NormConstraint neg = ball;
  neg.radius = -1.0;
  const NormConstraint negl[] = {neg};
  CHECK(sqp.solve(bb, negl).status == QpStatus::invalid_input);
  NormConstraint thin = ball;
  thin.B = Matrix3X::Zero(3, 1);
  const NormConstraint thinl[] = {thin};
  CHECK(sqp.solve(bb, thinl).status == QpStatus::invalid_input);
  const NormConstraint two[] = {ball, ball};
  CHECK(sqp.solve(bb, two).status == QpStatus::invalid_input);
  // An evaluation cap maps to max_iterations.
  NloptSettings tiny;
  tiny.max_evaluations = 1;
  NloptSqp capped(2, 0, 1, tiny);
  QpProblem far(2, 0);
  far.H.setIdentity();
  far.g << -5.0, 1.0;
  CHECK(capped.solve(far, list).status == QpStatus::max_iterations);
  CHECK_THROWS_AS(NloptSqp(0, 1, 1), std::invalid_argument);
}
