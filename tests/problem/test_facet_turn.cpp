// The facet polygon of a planar ball whose basis turns with the state (the port RCM) is
// stated in a basis that does not: its world directions do not depend on the offset, and the
// linear cycle's lazily generated QP is the QP over every facet row of that polygon, built
// here from forward kinematics and the documented convention alone (the plane's basis
// orthonormal_complement(l̂_t)), then solved by brute force.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <random>

#include "problem_testing.hpp"
#include "support/seed.hpp"
#include "vfix/solvers/active_set_qp.hpp"

using namespace vfix;
using namespace vfix::ptest;

namespace {

/// The block's plane basis U = [û, l̂_t × û], û the shaft's offset from the port (the fixture's
/// documented convention), from the geometry.
PlaneBasis offset_basis(const Vec3& port, const ToolState& s) {
  Vec3 d = s.tip + (port - s.tip).dot(s.axis) * s.axis - port;
  d -= d.dot(s.axis) * s.axis;
  PlaneBasis u;
  u.col(0) = d.normalized();
  u.col(1) = s.axis.cross(u.col(0));
  return u;
}

/// The world direction of facet j of a block with basis u: the facet rows read
/// n_jᵀ R(α) v = (U R(α)ᵀ n_j)ᵀ d.
Vec3 world_facet(const PlaneBasis& u, const ConstraintBlock& b, const Vec3& n) {
  const double c = b.facet_turn[0], s = b.facet_turn[1];
  const Eigen::Vector2d turned(c * n[0] + s * n[1], -s * n[0] + c * n[1]);
  return u * turned;
}

}  // namespace

TEST_CASE("port RCM: the facet polygon does not turn with the shaft's offset", "[problem][facets]") {
  std::mt19937_64 rng(vfix::test::seed() + 41);
  const RobotModel robot = retinal_robot();
  for (int c = 0; c < vfix::test::count(200); ++c) {
    const ToolState s = state_at(robot, random_q(rng, robot));
    const Vec3 on_shaft = s.tip - uniform(rng, 0.004, 0.02) * s.axis;
    // Two ports at the same depth, offset in different directions: the same shaft, other U.
    const Vec3 p1 = on_shaft + uniform(rng, 1e-6, 1e-3) * random_perpendicular(rng, s.axis);
    const Vec3 p2 = on_shaft + uniform(rng, 1e-6, 1e-3) * random_perpendicular(rng, s.axis);
    FixtureOptions linear;
    linear.facets_n = 4 + static_cast<int>(rng() % 20);
    const PortRcmFixture f1(p1, 1e-5, linear), f2(p2, 1e-5, linear);
    std::vector<ConstraintBlock> b1(1, ConstraintBlock(robot.dof())), b2(1, ConstraintBlock(robot.dof()));
    f1.linearize(s, b1);
    f2.linearize(s, b2);
    INFO("case " << c);
    REQUIRE(b1[0].facet_turn.norm() == Approx(1.0).epsilon(1e-12));
    const PlaneBasis u1 = offset_basis(p1, s), u2 = offset_basis(p2, s);
    for (int j = 0; j < f1.facets().count(); ++j) {
      const Vec3 n = f1.facets().directions.col(j);
      CHECK((world_facet(u1, b1[0], n) - world_facet(u2, b2[0], n)).norm() <= 1e-12);
    }
    // The nonlinear form has no polygon: no turn.
    FixtureOptions nonlinear;
    nonlinear.form = FixtureForm::nonlinear;
    PortRcmFixture(p1, 1e-5, nonlinear).linearize(s, b1);
    CHECK(b1[0].facet_turn == Eigen::Vector2d::UnitX());
  }
}

TEST_CASE("linear cycle: the lazy rows give the QP over every facet row built from the geometry",
          "[problem][facets][property]") {
  std::mt19937_64 rng(vfix::test::seed() + 42);
  const RobotModel robot = retinal_robot();
  const int n = robot.dof();
  constexpr int kFacets = 12;
  constexpr double kEps = 1e-5;
  const FacetSet polygon = make_circle_facets(kFacets);
  ActiveSetQp brute(n, kFacets);
  QpProblem full(n, kFacets);
  int compared = 0, with_rows = 0, total = 0;
  for (int c = 0; c < vfix::test::count(12); ++c) {
    VecX q = random_q(rng, robot, 0.2);
    const ToolState s0 = state_at(robot, q);
    const Vec3 port = s0.tip - uniform(rng, 0.006, 0.012) * s0.axis;
    std::vector<std::unique_ptr<Fixture>> fx;
    FixtureOptions o;
    o.facets_n = kFacets;
    fx.push_back(std::make_unique<PortRcmFixture>(port, kEps, o));
    CycleConfig cfg;
    cfg.mode = SolveMode::linear;
    CycleSolver solver(robot, std::move(fx), cfg);
    // The tip swept sideways in a random plane ⊥ the shaft: the shaft pivots against the port.
    const Vec3 e1 = random_perpendicular(rng, s0.axis), e2 = s0.axis.cross(e1);
    const double speed = uniform(rng, 5e-6, 2e-5), turn = uniform(rng, 0.02, 0.2);
    for (int k = 0; k < 150; ++k) {
      OperatorInput in;
      in.linear = speed * (std::cos(turn * k) * e1 + std::sin(turn * k) * e2);
      const CycleResult& r = solver.step(q, in);
      INFO("case " << c << " cycle " << k << " " << to_string(r.status));
      REQUIRE(r.status == CycleStatus::ok);
      ++total;
      if (!r.recovering && r.corrections == 0 && r.halvings == 0) {
        // Every facet row, from FK at q: w_jᵀ J_v(p_s) Δq ≤ ε − w_jᵀ d, w_j = W n_j.
        const ToolState s = state_at(robot, q);
        const Vec3 ps = s.tip + (port - s.tip).dot(s.axis) * s.axis;
        const PlaneBasis w = orthonormal_complement(s.axis);
        Matrix3X jp(3, n);
        s.point_linear_jacobian(ps, jp);
        const QpProblem& lazy = solver.last_problem();
        full.n = n;
        full.H.topLeftCorner(n, n) = lazy.H.topLeftCorner(n, n);
        full.g.head(n) = lazy.g.head(n);
        full.lb.head(n) = lazy.lb.head(n);
        full.ub.head(n) = lazy.ub.head(n);
        full.m = 0;
        for (int j = 0; j < kFacets; ++j) {
          const Vec3 wj = w * polygon.directions.col(j).head<2>();
          full.add_row((wj.transpose() * jp).eval(), kEps - wj.dot(ps - port));
        }
        // Each lazy row is one of them (the polygon's orientation), and the solutions agree.
        for (int i = 0; i < lazy.m; ++i) {
          int match = 0;
          for (int j = 1; j < kFacets; ++j)
            if ((lazy.A.row(i).head(n) - full.A.row(j).head(n)).norm() <
                (lazy.A.row(i).head(n) - full.A.row(match).head(n)).norm())
              match = j;
          CHECK((lazy.A.row(i).head(n) - full.A.row(match).head(n)).norm() <= 1e-9 * full.A.row(match).head(n).norm());
          CHECK(std::abs(lazy.b[i] - full.b[match]) <= 1e-9 * kEps);
        }
        const QpResult& best = brute.solve(full);
        REQUIRE(best.status == QpStatus::solved);
        CHECK((best.x.head(n) - r.dq).norm() <= 1e-9 * r.dq.norm() + 1e-14);
        ++compared;
        with_rows += lazy.m > 0;
      }
      q += r.dq;
    }
  }
  INFO(compared << " of " << total << " cycles compared, " << with_rows << " with facet rows");
  CHECK(compared > total * 3 / 4);
  CHECK(with_rows > compared / 2);  // the shaft was against the port: the polygon mattered
}
