// Property battery per primitive: over seeded random robots states, geometries and operator
// pushes, every step keeps the true (FK) residual of a satisfied hard fixture within its
// stated tolerance; the step is invariant under a change of base frame; the linear form's
// error converges to ε as the facets grow.
#include <catch2/catch.hpp>

#include <random>

#include "problem_testing.hpp"
#include "support/seed.hpp"

using namespace vfix;
using namespace vfix::ptest;

namespace {

OperatorInput random_push(std::mt19937_64& rng, double lin, double ang) {
  OperatorInput in;
  in.linear = uniform(rng, 0.0, 3.0) * lin * random_unit(rng);
  in.angular = uniform(rng, 0.0, 3.0) * ang * random_unit(rng);
  return in;
}

struct RobotCase {
  const char* name;
  RobotModel model;
  double lin, ang;  // typical per-cycle tip motion at 1 kHz [m], [rad]
};

std::vector<RobotCase> robots() {
  std::vector<RobotCase> r;
  r.push_back({"retinal", retinal_robot(), 5e-6, 1e-4});
  r.push_back({"panda", panda_robot(), 5e-4, 2e-3});
  r.push_back({"cartesian", cartesian_tool(0.01, 0.5), 1e-5, 5e-4});
  return r;
}

}  // namespace

TEST_CASE("primitive battery: a satisfied hard fixture stays within its tolerance", "[problem][property]") {
  std::mt19937_64 rng(vfix::test::seed());
  const int count = vfix::test::count(12);
  const auto cases = robots();
  const SolveMode modes[] = {SolveMode::linear, SolveMode::exact, SolveMode::nonlinear};
  long cycles = 0, corrections = 0;
  for (const RobotCase& rc : cases) {
    for (Prim prim : kAllPrims) {
      for (SolveMode mode : modes) {
        for (int c = 0; c < count; ++c) {
          VecX q = random_q(rng, rc.model);
          const ToolState s0 = state_at(rc.model, q);
          const Geometry g = satisfied_geometry(rng, prim, s0);
          CycleConfig cfg;
          cfg.mode = mode;
          CycleSolver solver(rc.model, list(make_fixture(g)), cfg);
          const double allow = allowance(g, solver.fixture(0), mode, cfg);
          INFO(rc.name << " " << name(prim) << " " << to_string(mode).data() << " case " << c);
          REQUIRE(solver.fixture(0).residual(s0) <= 1e-12);
          for (int k = 0; k < 6; ++k) {
            const OperatorInput in = random_push(rng, rc.lin, rc.ang);
            const CycleResult& r = solver.step(q, in);
            INFO("cycle " << k << " status " << to_string(r.status) << " qp " << to_string(r.qp_status) << " residual "
                          << r.residuals[0] << " allowed " << allow << " failed " << r.failed_fixture << " corrections "
                          << r.corrections);
            REQUIRE((r.status == CycleStatus::ok || r.status == CycleStatus::dead_band));
            REQUIRE(r.dq.allFinite());
            REQUIRE(r.residuals[0] <= allow);
            for (int j = 0; j < rc.model.dof(); ++j) {
              const double step = rc.model.velocity_limits()[j] * cfg.dt;
              REQUIRE(std::abs(r.dq[j]) <= step * (1 + 1e-9) + 1e-15);
              REQUIRE(q[j] + r.dq[j] <= rc.model.upper_limits()[j] + 1e-12);
              REQUIRE(q[j] + r.dq[j] >= rc.model.lower_limits()[j] - 1e-12);
            }
            q += r.dq;
            ++cycles;
            corrections += r.corrections;
          }
        }
      }
    }
  }
  WARN("battery: " << cycles << " cycles, " << corrections << " verification corrections");
}

TEST_CASE("primitive battery: the step is invariant under a change of base frame", "[problem][property]") {
  // Exact and nonlinear forms do not depend on the frame at all; the linear form's facets are
  // fixed in the base frame, so it is invariant under translations of the base.
  std::mt19937_64 rng(vfix::test::seed() + 1);
  const int count = vfix::test::count(6);
  const RobotModel robot = retinal_robot();
  for (Prim prim : kAllPrims) {
    for (SolveMode mode : {SolveMode::linear, SolveMode::exact, SolveMode::nonlinear}) {
      for (int c = 0; c < count; ++c) {
        Pose T = Pose::Identity();
        T.translation() = Vec3(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
        if (mode != SolveMode::linear)
          T.linear() = Eigen::AngleAxisd(uniform(rng, 0.1, 3.0), random_unit(rng)).toRotationMatrix();
        const RobotModel moved = with_base(robot, T);
        VecX q = random_q(rng, robot);
        const ToolState s0 = state_at(robot, q);
        const Geometry g = satisfied_geometry(rng, prim, s0);
        CycleConfig cfg;
        cfg.mode = mode;
        CycleSolver a(robot, list(make_fixture(g)), cfg);
        CycleSolver b(moved, list(make_fixture(g.moved(T))), cfg);
        INFO(name(prim) << " " << to_string(mode).data() << " case " << c);
        for (int k = 0; k < 4; ++k) {
          const OperatorInput in = random_push(rng, 5e-6, 1e-4);
          OperatorInput in_b;
          in_b.linear = T.linear() * in.linear;
          in_b.angular = T.linear() * in.angular;
          const CycleResult& ra = a.step(q, in);
          const CycleResult& rb = b.step(q, in_b);
          REQUIRE(ra.status == rb.status);
          // The solutions agree to the solvers' accuracy: exactly for the same rows (linear),
          // to the cutting-plane / SQP tolerance otherwise.
          const double tol = mode == SolveMode::linear ? 1e-9 : 1e-4;
          INFO("cycle " << k << " |dq| " << ra.dq.norm() << " diff " << (ra.dq - rb.dq).norm());
          REQUIRE((ra.dq - rb.dq).norm() <= tol * ra.dq.norm() + 1e-13);
          REQUIRE(std::abs(ra.residuals[0] - rb.residuals[0]) <= 1e-9);
          q += ra.dq;
        }
      }
    }
  }
}

TEST_CASE("the linear form's error converges to epsilon as the facets grow", "[problem][property]") {
  // Cartesian tool at the dot's centre, pushed hard in many directions: the tip rests on the
  // polyhedron, at most ε / cos θ from the target; the worst excess over ε shrinks with θ.
  std::mt19937_64 rng(vfix::test::seed() + 2);
  const int directions = vfix::test::count(60);
  const RobotModel robot = cartesian_tool(0.01, 0.5);
  const double eps = 1e-5;
  double previous_excess = 1e300;
  for (int nf : {4, 6, 12, 24, 48}) {
    FixtureOptions fo;
    fo.facets_n = nf;
    fo.facets_m = nf;
    const DotFixture probe(Vec3::Zero(), eps, fo);
    const double bound = eps / std::cos(probe.facets().coverage_angle);
    double worst = 0.0;
    for (int d = 0; d < directions; ++d) {
      const VecX q = VecX::Zero(6);
      CycleConfig cfg;
      cfg.mode = SolveMode::linear;
      CycleSolver solver(robot, list(std::make_unique<DotFixture>(Vec3::Zero(), eps, fo)), cfg);
      OperatorInput in;
      in.linear = 5.0 * eps * random_unit(rng);
      const CycleResult& r = solver.step(q, in);
      REQUIRE(r.status == CycleStatus::ok);
      const double err = r.after.tip.norm();
      REQUIRE(err <= bound * (1 + 1e-9));
      REQUIRE(err >= eps * (1 - 1e-9));  // pushed 5ε: it rests on the boundary, never inside
      worst = std::max(worst, err);
    }
    const double excess = worst - eps;
    INFO("facets " << nf << " worst error " << worst << " bound " << bound);
    REQUIRE(excess <= previous_excess * 1.05);
    previous_excess = excess;
  }
  REQUIRE(previous_excess <= 0.01 * eps);  // 48×48 facets: within 1 % of ε
}
