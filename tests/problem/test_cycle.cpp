// The cycle of Eq. (1) as a whole: setup validation, bad input, the objective and the limits
// against closed forms, the dead band and the norm bound, soft fixtures, recovery from
// outside a fixture, conflicting stacks, lazy rows against the full polyhedral QP, and the
// exact mode against SLSQP.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <chrono>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>

#include "free_motion_oracle.hpp"
#include "problem_testing.hpp"
#include "support/seed.hpp"

using namespace vfix;
using namespace vfix::ptest;

namespace {

std::vector<std::unique_ptr<Fixture>> none() { return {}; }

bool contains(const std::vector<int>& v, int x) { return std::find(v.begin(), v.end(), x) != v.end(); }

}  // namespace

TEST_CASE("setup rejects a bad configuration with a message naming the field", "[problem]") {
  const RobotModel robot = cartesian_tool();
  auto expect = [&](CycleConfig c, const char* field) {
    try {
      CycleSolver s(robot, none(), c);
      FAIL("no exception for " << field);
    } catch (const std::invalid_argument& e) {
      INFO(e.what());
      CHECK(std::string(e.what()).find(field) != std::string::npos);
    }
  };
  CycleConfig c;
  c.dt = 0.0;
  expect(c, "dt");
  c = {};
  c.dt = std::numeric_limits<double>::quiet_NaN();
  expect(c, "dt");
  c = {};
  c.tip_link = 99;
  expect(c, "tip_link");
  c = {};
  c.tool_axis = Vec3::Zero();
  expect(c, "tool_axis");
  c = {};
  c.damping = -1.0;
  expect(c, "damping");
  c = {};
  c.exact_tolerance = 0.0;
  expect(c, "exact_tolerance");
  c = {};
  c.velocity_scale = 0.0;
  expect(c, "velocity_scale");
  std::vector<std::unique_ptr<Fixture>> with_null;
  with_null.push_back(nullptr);
  CHECK_THROWS_AS(CycleSolver(robot, std::move(with_null), CycleConfig{}), std::invalid_argument);
}

TEST_CASE("NaN or Inf in q or the input holds with invalid_input", "[problem]") {
  const RobotModel robot = retinal_robot();
  const Vec3 tip = state_at(robot, VecX::Zero(6)).tip;
  CycleSolver solver(robot, list(std::make_unique<DotFixture>(tip, 1e-3)), CycleConfig{});
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  VecX q = VecX::Zero(6);
  OperatorInput in;
  in.linear = Vec3(1e-5, 0, 0);
  for (int which = 0; which < 5; ++which) {
    VecX qq = q;
    OperatorInput ii = in;
    if (which == 0) qq[2] = nan;
    if (which == 1) qq[4] = inf;
    if (which == 2) ii.linear[1] = nan;
    if (which == 3) ii.angular[0] = -inf;
    if (which == 4) qq = VecX::Zero(5);  // wrong size
    const CycleResult& r = solver.step(qq, ii);
    INFO("case " << which);
    CHECK(r.status == CycleStatus::invalid_input);
    CHECK(is_hold(r.status));
    CHECK(r.dq.size() == 6);
    CHECK(r.dq.isZero(0.0));
  }
  // and the next good cycle works again
  CHECK(solver.step(q, in).status == CycleStatus::ok);
}

TEST_CASE("without fixtures the step is the damped least-squares solution of Eq. (1)", "[problem]") {
  std::mt19937_64 rng(vfix::test::seed() + 10);
  const RobotModel robot = retinal_robot();
  CycleConfig cfg;
  cfg.orientation_weight = 0.01;
  cfg.damping = 1e-6;
  cfg.limit_zone = 0.0;  // the bounds are the increment limits (the damper: test_redundancy.cpp)
  CycleSolver solver(robot, none(), cfg);
  int checked = 0;
  for (int c = 0; c < vfix::test::count(50); ++c) {
    const VecX q = random_q(rng, robot);
    const ToolState s = state_at(robot, q);
    OperatorInput in;
    in.linear = 1e-9 * random_unit(rng);  // small: no bound active
    in.angular = 1e-8 * random_unit(rng);
    const CycleResult& r = solver.step(q, in);
    REQUIRE(r.status == CycleStatus::ok);
    // Closed form of the tracking terms, the joint metric, the posture target and the damping
    const VecX expected = expected_free_step(robot, cfg, q, in);
    bool inside = true;
    for (int k = 0; k < 6; ++k) inside = inside && std::abs(expected[k]) < 0.9 * robot.velocity_limits()[k] * cfg.dt;
    if (!inside) continue;  // near a singularity the damped solution is large: bounds active
    ++checked;
    INFO("case " << c);
    REQUIRE((r.dq - expected).norm() <= 1e-9 * expected.norm() + 1e-15);
    REQUIRE((r.after.tip - s.tip).norm() > 0.0);
  }
  CHECK(checked > vfix::test::count(50) / 2);
}

TEST_CASE("the increment and position limits hold, a joint outside its limits is brought back", "[problem]") {
  const RobotModel robot = cartesian_tool(0.01, 0.5);
  CycleConfig cfg;
  CycleSolver solver(robot, none(), cfg);
  VecX q = VecX::Zero(6);
  OperatorInput in;
  in.linear = Vec3(1.0, -1.0, 0.5);  // far beyond 10 µm per cycle
  const CycleResult& r = solver.step(q, in);
  REQUIRE(r.status == CycleStatus::ok);
  CHECK(r.dq[0] == Approx(1e-5).epsilon(1e-9));
  CHECK(r.dq[1] == Approx(-1e-5).epsilon(1e-9));
  CHECK(r.dq[2] == Approx(1e-5).epsilon(1e-9));
  // at the upper limit of x: no further motion in +x
  q[0] = 0.5;
  const CycleResult& r2 = solver.step(q, in);
  REQUIRE(r2.status == CycleStatus::ok);
  CHECK(r2.dq[0] <= 1e-15);
  CHECK(r2.dq[1] == Approx(-1e-5).epsilon(1e-9));
  // beyond the upper limit (e.g. after a model change): back at the increment limit
  q[0] = 0.6;
  const CycleResult& r3 = solver.step(q, OperatorInput{});
  REQUIRE(r3.status == CycleStatus::ok);
  CHECK(r3.dq[0] == Approx(-1e-5).epsilon(1e-9));
  // velocity_scale shrinks the increment limits
  CycleConfig slow = cfg;
  slow.velocity_scale = 0.25;
  CycleSolver s2(robot, none(), slow);
  q.setZero();
  CHECK(s2.step(q, in).dq[0] == Approx(0.25e-5).epsilon(1e-9));
}

TEST_CASE("an absurd finite input moves at full rate in its direction instead of holding", "[problem]") {
  // 1e300 m per cycle or ±DBL_MAX would overflow the QP's gradient; beyond a thousand times
  // the tool's reach in one cycle only the input's direction matters (CycleSolver scales it).
  std::mt19937_64 rng(vfix::test::seed() + 11);
  const RobotModel robot = retinal_robot();
  CycleConfig cfg;
  CycleSolver solver(robot, none(), cfg);
  const double big = std::numeric_limits<double>::max();
  for (int c = 0; c < vfix::test::count(20); ++c) {
    const VecX q = random_q(rng, robot);
    const Vec3 u = random_unit(rng), w = random_unit(rng);
    INFO("case " << c << ", u " << u.transpose());
    VecX reference;
    for (double size : {1e3, 1e30, 1e300, big}) {
      OperatorInput in;
      in.linear = size * u;
      in.angular = (size == big ? 1e-3 * big : size) * w;  // same ratio up to 1e300
      const CycleResult& r = solver.step(q, in);
      INFO("size " << size);
      REQUIRE(r.status == CycleStatus::ok);
      REQUIRE(r.dq.allFinite());
      // Moves, and toward the input: the tip's displacement has a positive component along u.
      CHECK((r.after.tip - r.before.tip).dot(u) > 0.0);
      for (int k = 0; k < robot.dof(); ++k) CHECK(std::abs(r.dq[k]) <= robot.velocity_limits()[k] * cfg.dt);
      if (size == 1e3)
        reference = r.dq;  // already far beyond the reach (~10 µm per cycle)
      else if (size != big)
        CHECK((r.dq - reference).norm() <= 1e-9 * reference.norm());
    }
  }
}

TEST_CASE("solve_time_s times the solve stage: within the step's own time, zero when nothing was solved", "[problem]") {
  std::mt19937_64 rng(vfix::test::seed() + 12);
  const RobotModel robot = retinal_robot();
  for (SolveMode mode : {SolveMode::linear, SolveMode::exact, SolveMode::nonlinear}) {
    CycleConfig cfg;
    cfg.mode = mode;
    CycleSolver solver(robot, none(), cfg);
    for (int c = 0; c < vfix::test::count(20); ++c) {
      const VecX q = random_q(rng, robot);
      OperatorInput in;
      in.linear = 1e-5 * random_unit(rng);
      const auto t0 = std::chrono::steady_clock::now();
      const CycleResult& r = solver.step(q, in);
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      INFO("mode " << to_string(mode) << ", case " << c);
      REQUIRE(r.solves >= 1);
      CHECK(r.solve_time_s > 0.0);
      CHECK(r.solve_time_s <= wall);
    }
    VecX bad = VecX::Zero(robot.dof());
    bad[0] = std::numeric_limits<double>::quiet_NaN();
    const CycleResult& r = solver.step(bad, OperatorInput{});
    CHECK(r.status == CycleStatus::invalid_input);
    CHECK(r.solves == 0);
    CHECK(r.solve_time_s == 0.0);
  }
}

TEST_CASE("dead band and norm bound", "[problem]") {
  const RobotModel robot = cartesian_tool(0.01, 0.5);
  CycleConfig cfg;
  cfg.dead_band = 1e-7;
  CycleSolver solver(robot, none(), cfg);
  const VecX q = VecX::Zero(6);
  OperatorInput in;
  in.linear = Vec3(5e-8, 0, 0);
  const CycleResult& r = solver.step(q, in);
  CHECK(r.status == CycleStatus::dead_band);
  CHECK(r.dq.isZero(0.0));
  in.linear = Vec3(5e-7, 0, 0);
  CHECK(solver.step(q, in).status == CycleStatus::ok);

  for (SolveMode mode : {SolveMode::linear, SolveMode::exact, SolveMode::nonlinear}) {
    CycleConfig c2;
    c2.mode = mode;
    c2.step_norm_max = 4e-6;
    CycleSolver s2(robot, none(), c2);
    in.linear = Vec3(1, 2, 3);
    in.angular = Vec3(0.3, -0.1, 0.2);
    const CycleResult& r2 = s2.step(q, in);
    INFO(to_string(mode).data());
    REQUIRE(r2.status == CycleStatus::ok);
    CHECK(r2.dq.norm() <= 4e-6 * (1 + 1e-6));
    CHECK(r2.dq.norm() >= 4e-6 * (1 - 1e-3));  // the bound is active, not over-tight
  }
}

TEST_CASE("a step that fails verification is halved until it passes, instead of holding", "[problem]") {
  // From the property runner (case 91 of seed 20181206): the retinal robot at a 10 ms period,
  // an RCM cone with a 10 µm tip tolerance, exact mode. Full steps are large enough that
  // their second-order error breaks the tip tolerance (a fifth of them without corrections).
  std::mt19937_64 rng(vfix::test::seed() + 12);
  const RobotModel robot = retinal_robot();
  VecX q(6);
  q << 0.43238, 0.140292, -0.00630467, -0.251281, -0.142882, 0.0096676;
  CycleConfig cfg;
  cfg.mode = SolveMode::exact;
  cfg.dt = 0.01;
  cfg.position_weight = 0.137935;
  cfg.orientation_weight = 0.00040057;
  cfg.tip_link = 5;
  cfg.tool_axis = Vec3(0.16462, -0.955697, -0.244014);
  cfg.verify_corrections = 0;  // here the corrections would fix most steps: test halving alone
  CycleSolver probe(robot, none(), cfg);
  const Vec3 apex = probe.step(q, OperatorInput{}).before.tip;
  auto solver_with = [&](int halvings) {
    CycleConfig c = cfg;
    c.verify_halvings = halvings;
    const RcmConeSettings cone{.apex = apex,
                               .axis = Vec3(0.811254, 0.0478074, -0.582737),
                               .half_angle = 0.922184,
                               .epsilon = 1.06896e-05,
                               .angle_epsilon = 0.192378};
    return CycleSolver(robot, list(std::make_unique<RcmConeFixture>(cone)), c);
  };
  CycleSolver plain = solver_with(0), halving = solver_with(4);
  int held_plain = 0, held_halving = 0, halved = 0;
  for (int c = 0; c < vfix::test::count(200); ++c) {
    OperatorInput in;
    in.linear = std::pow(10.0, uniform(rng, -6.0, -2.0)) * random_unit(rng);
    in.angular = std::pow(10.0, uniform(rng, -6.0, -1.0)) * random_unit(rng);
    const CycleResult& a = plain.step(q, in);
    held_plain += a.status == CycleStatus::verification_failed;
    const CycleResult& b = halving.step(q, in);
    INFO("case " << c << ": " << to_string(a.status) << " / " << to_string(b.status) << ", halvings " << b.halvings);
    REQUIRE((b.status == CycleStatus::ok || b.status == CycleStatus::verification_failed));
    held_halving += b.status == CycleStatus::verification_failed;
    if (b.status != CycleStatus::ok) continue;
    if (b.halvings > 0) {
      ++halved;
      // the same direction, 2^-k as long, and within the fixture's tolerance (true FK)
      CHECK(b.residuals[0] <= cfg.verify_tolerance + cfg.second_order_tolerance + 1e-5 * cfg.exact_tolerance);
    }
  }
  INFO("verification holds: " << held_plain << " without halving, " << held_halving << " with; halved steps "
                              << halved);
  CHECK(held_plain > 0);  // the scenario does produce such steps
  CHECK(halved > 0);
  CHECK(held_halving < held_plain);
}

TEST_CASE("coarse facets do not trap the tool: pivoting with 4x4 and 8x8 facets never holds", "[problem]") {
  // Found by the cycle benchmark (bench/cycle.cpp, "facet count"): the retinal robot pivots
  // about a port (port RCM, ε 25 µm) inside an 11 mm eye sphere in linear mode. With 4×4 or
  // 8×8 facets the tip reached a point within the 4-gon's allowance but outside the next
  // cycle's rotated polygon, and every later cycle was infeasible (held for good: 4178 and
  // 1895 of 5000 cycles). Now such a block is held at its gauge, and a correction that turns
  // infeasible falls back to shortening the step.
  const RobotModel robot = retinal_robot();
  VecX q0 = VecX::Zero(6);
  q0[3] = -20.0 * std::numbers::pi / 180.0;
  const ToolState s0 = state_at(robot, q0);
  const Vec3 port = s0.tip - 0.008 * s0.axis;
  const Vec3 side = s0.axis.unitOrthogonal(), other = s0.axis.cross(side);
  const Vec3 eye = port + 0.012 * (std::cos(std::numbers::pi / 6) * s0.axis + std::sin(std::numbers::pi / 6) * side);
  for (int facets : {4, 8, 12}) {
    FixtureOptions o;
    o.facets_n = o.facets_m = facets;
    CycleSolver solver(robot,
                       list(std::make_unique<PortRcmFixture>(port, 2.5e-5, o),
                            std::make_unique<SphereFixture>(
                                SphereSettings{.center = eye, .radius = 0.012, .offset = 0.001, .epsilon = 1e-5}, o)),
                       CycleConfig{});
    VecX q = q0;
    Vec3 tip = s0.tip;
    int holds = 0;
    for (int k = 0; k < 5000; ++k) {  // a 1.5 mm circle in 4 s at 1 kHz
      const double phase = 2 * std::numbers::pi * (k + 1) * 1e-3 / 4.0;
      OperatorInput in;
      in.linear = s0.tip + 0.0015 * (std::cos(phase) - 1.0) * side + 0.0015 * std::sin(phase) * other - tip;
      const CycleResult& r = solver.step(q, in);
      if (is_hold(r.status)) {
        ++holds;
        continue;
      }
      q += r.dq;
      tip = r.after.tip;
      // within the polygon's allowance ε/cos(π/n) − ε (plus the verification slack)
      INFO("facets " << facets << ", cycle " << k);
      REQUIRE(r.residuals[0] <= 2.5e-5 / std::cos(std::numbers::pi / facets) - 2.5e-5 + 1.2e-8);
    }
    INFO("facets " << facets);
    CHECK(holds == 0);
  }
}

TEST_CASE("linear mode: a block just outside its polygon and pinned there is held at its gauge, not stopped",
          "[problem][facets]") {
  // A line's 12-gon rows n_jᵀv ≤ ε, the tip 1 % beyond facet j along its normal (inside the
  // ball of radius ε/cos 15° the polygon lies in: within the form's tolerance, not recovering)
  // and a plane behind it: the rows at ε cannot be met. The re-plan after that infeasible
  // solve puts the block's rows at its gauge, which only that solve asks for.
  const RobotModel robot = cartesian_tool();
  const double eps = 1e-5;
  FixtureOptions o;
  o.facets_n = 12;
  const LineFixture probe(Vec3::Zero(), Vec3::UnitZ(), eps, o);
  for (int j = 0; j < probe.facets().count(); j += 5) {
    const Vec3 normal = probe.plane_basis() * probe.facets().directions.col(j).head<2>();
    const Vec3 tip = 1.01 * eps * normal;
    VecX q = VecX::Zero(6);
    q.head<3>() = tip - state_at(robot, q).tip;
    REQUIRE((state_at(robot, q).tip - tip).norm() < 1e-15);
    CycleSolver solver(robot,
                       list(std::make_unique<LineFixture>(Vec3::Zero(), Vec3::UnitZ(), eps, o),
                            std::make_unique<PlaneFixture>(tip, -normal, PlaneSide::below, 1e-10)),
                       CycleConfig{});
    OperatorInput out;
    out.linear = 1e-6 * normal;  // pushing further out
    const CycleResult& r = solver.step(q, out);
    INFO("facet " << j << ": " << to_string(r.status));
    REQUIRE(r.status == CycleStatus::ok);
    CHECK(r.residuals[0] <= 0.01 * eps + 1e-12);  // no further out than its gauge
    CHECK(r.residuals[1] <= 1e-12);
  }
}

TEST_CASE("a soft fixture pulls, never holds", "[problem]") {
  const RobotModel robot = cartesian_tool(0.01, 0.5);
  FixtureOptions soft;
  soft.role = FixtureRole::soft;
  soft.weight = 1.0;
  CycleSolver solver(robot, list(std::make_unique<DotFixture>(Vec3(0.001, 0, 0), 1e-5, soft)), CycleConfig{});
  VecX q = VecX::Zero(6);
  double d0 = 0.001;
  for (int k = 0; k < 50; ++k) {
    const CycleResult& r = solver.step(q, OperatorInput{});
    REQUIRE(r.status == CycleStatus::ok);
    q += r.dq;
    const double d = (r.after.tip - Vec3(0.001, 0, 0)).norm();
    REQUIRE(d < d0);
    d0 = d;
  }
  // with the operator pulling the other way, the soft term only biases the motion
  OperatorInput away;
  away.linear = Vec3(-1e-6, 0, 0);
  const CycleResult& r = solver.step(q, away);
  CHECK(r.status == CycleStatus::ok);
}

TEST_CASE("a violated fixture is brought back as fast as the limits allow, never worse", "[problem]") {
  const RobotModel robot = cartesian_tool(0.01, 0.5);  // 10 µm per cycle per axis
  for (SolveMode mode : {SolveMode::linear, SolveMode::exact, SolveMode::nonlinear}) {
    for (double rec : {0.0, 2e-6}) {
      FixtureOptions fo;
      fo.recovery_step = rec;
      CycleConfig cfg;
      cfg.mode = mode;
      CycleSolver solver(robot, list(std::make_unique<DotFixture>(Vec3(0.001, 0, 0), 1e-6, fo)), cfg);
      VecX q = VecX::Zero(6);
      double prev = solver.fixture(0).residual(state_at(robot, q));
      int cycles = 0;
      OperatorInput in;
      in.linear = Vec3(-1e-5, 0, 0);  // the operator pulls away: must not win
      while (prev > 1e-10 && cycles < 2000) {
        const CycleResult& r = solver.step(q, in);
        INFO(to_string(mode).data() << " rec " << rec << " cycle " << cycles);
        REQUIRE(r.status == CycleStatus::ok);
        REQUIRE(r.recovering);
        REQUIRE(r.residuals[0] < prev);
        // the step: the full increment limit (rec = 0) or the requested rate
        const double progress = prev - r.residuals[0];
        if (r.residuals[0] > 1e-10) {
          if (rec > 0)
            REQUIRE(progress == Approx(rec).epsilon(1e-3));
          else
            REQUIRE(progress == Approx(1e-5).epsilon(1e-3));
        }
        q += r.dq;
        prev = r.residuals[0];
        ++cycles;
      }
      INFO(to_string(mode).data() << " rec " << rec);
      CHECK(std::abs(cycles - (rec > 0 ? 500 : 100)) <= 1);
    }
  }
}

TEST_CASE("conflicting stacks hold still and name both fixtures", "[problem]") {
  const RobotModel robot = cartesian_tool(0.01, 0.5);
  for (SolveMode mode : {SolveMode::linear, SolveMode::exact, SolveMode::nonlinear}) {
    for (int kind = 0; kind < 3; ++kind) {
      std::vector<std::unique_ptr<Fixture>> fx;
      FixtureOptions a, b;
      a.label = "held";
      b.label = "other";
      fx.push_back(std::make_unique<DotFixture>(Vec3::Zero(), 1e-6, a));
      if (kind == 0)
        fx.push_back(std::make_unique<PlaneFixture>(Vec3(0.003, 0, 0), Vec3::UnitX(), PlaneSide::on, 1e-6, b));
      if (kind == 1) fx.push_back(std::make_unique<DotFixture>(Vec3(0.003, 0.001, 0), 1e-6, b));
      if (kind == 2)
        fx.push_back(std::make_unique<SphereFixture>(
            SphereSettings{.center = Vec3(0.02, 0, 0), .radius = 0.005, .epsilon = 1e-6}, b));
      CycleConfig cfg;
      cfg.mode = mode;
      CycleSolver solver(robot, std::move(fx), cfg);
      VecX q = VecX::Zero(6);
      OperatorInput in;
      in.linear = Vec3(1e-6, 0, 0);
      INFO(to_string(mode).data() << " kind " << kind);
      int first = -1;
      for (int k = 0; k < 10; ++k) {
        const CycleResult& r = solver.step(q, in);
        if (r.status == CycleStatus::infeasible) {
          if (first < 0) first = k;
          REQUIRE(r.dq.isZero(0.0));
          REQUIRE(contains(r.conflicting, 0));
          REQUIRE(contains(r.conflicting, 1));
        } else {
          REQUIRE(first < 0);  // once in conflict, it stays so (nothing moves)
          REQUIRE(r.status == CycleStatus::ok);
          REQUIRE(r.residuals[0] <= 1e-6 * 0.07 + 2e-8);  // the held dot is never given up
        }
        q += r.dq;
      }
      REQUIRE(first >= 0);
      REQUIRE(first <= 2);
    }
  }
}

TEST_CASE("a fixture out of reach of the joint limits is a conflict with the joint limits", "[problem]") {
  const RobotModel robot = cartesian_tool(0.01, 0.5);
  CycleSolver solver(robot, list(std::make_unique<DotFixture>(Vec3(0.51, 0, 0), 1e-6)), CycleConfig{});
  VecX q = VecX::Zero(6);
  q[0] = 0.5;  // at the upper limit of x
  const CycleResult& r = solver.step(q, OperatorInput{});
  CHECK(r.status == CycleStatus::infeasible);
  CHECK(contains(r.conflicting, 0));
  CHECK(contains(r.conflicting, kJointLimits));
  CHECK(r.dq.isZero(0.0));
}

TEST_CASE("a consistent violated stack recovers without conflict", "[problem]") {
  const RobotModel robot = cartesian_tool(0.01, 0.5);
  for (SolveMode mode : {SolveMode::linear, SolveMode::exact, SolveMode::nonlinear}) {
    std::vector<std::unique_ptr<Fixture>> fx;
    fx.push_back(std::make_unique<DotFixture>(Vec3(0.002, 0.001, 0), 1e-6));
    fx.push_back(std::make_unique<PlaneFixture>(Vec3(0.002, 0, 0), Vec3::UnitX(), PlaneSide::on, 1e-6));
    CycleConfig cfg;
    cfg.mode = mode;
    CycleSolver solver(robot, std::move(fx), cfg);
    VecX q = VecX::Zero(6);
    int k = 0;
    for (; k < 1000; ++k) {
      const CycleResult& r = solver.step(q, OperatorInput{});
      INFO(to_string(mode).data() << " cycle " << k);
      REQUIRE(r.status == CycleStatus::ok);
      q += r.dq;
      if (r.residuals[0] <= 1e-12 && r.residuals[1] <= 1e-12) break;
    }
    CHECK(k < 400);
  }
}

TEST_CASE("lazy facet generation gives the same step as the full polyhedral QP", "[problem][property]") {
  std::mt19937_64 rng(vfix::test::seed() + 20);
  const RobotModel robot = retinal_robot();
  int active_cycles = 0, total = 0, strict_cycles = 0;
  for (int c = 0; c < vfix::test::count(30); ++c) {
    VecX q = random_q(rng, robot);
    const ToolState s0 = state_at(robot, q);
    auto stack = [&](std::mt19937_64 r2) {
      std::vector<std::unique_ptr<Fixture>> fx;
      // tolerances of 1–10 µm, 0.1–1 mrad: the motion reaches the facets within a few cycles
      fx.push_back(make_fixture(satisfied_geometry(r2, Prim::port_rcm, s0, 0.05)));
      fx.push_back(make_fixture(satisfied_geometry(r2, Prim::sphere_inside, s0, 0.05)));
      fx.push_back(make_fixture(satisfied_geometry(r2, Prim::dot, s0, 0.05)));
      fx.push_back(make_fixture(satisfied_geometry(r2, Prim::direction, s0, 0.05)));
      return fx;
    };
    const std::mt19937_64 geo(rng());
    CycleConfig lazy;
    CycleConfig full;
    full.lazy_rows = false;
    full.warm_start = false;
    CycleSolver a(robot, stack(geo), lazy), b(robot, stack(geo), full);
    for (int k = 0; k < 8; ++k) {
      OperatorInput in;
      in.linear = uniform(rng, 0, 3e-5) * random_unit(rng);
      in.angular = uniform(rng, 0, 1e-3) * random_unit(rng);
      const CycleResult& ra = a.step(q, in);
      const int rows_a = ra.rows;
      const CycleResult& rb = b.step(q, in);
      INFO("case " << c << " cycle " << k << " " << to_string(ra.status) << " / " << to_string(rb.status) << " |dq| "
                   << rb.dq.norm() << " rows " << rows_a << "/" << rb.rows);
      REQUIRE(ra.status == rb.status);
      // Same QP: the same step to round-off. A cycle in which some fixture is being brought
      // back (second-order overshoot of the last step) treats that block with cutting planes,
      // whose order differs between the two, and may be re-solved by a verification
      // correction: those cycles are equal only to tolerances (the battery checks them).
      const bool cuts = ra.recovering || rb.recovering || ra.corrections > 0 || rb.corrections > 0;
      REQUIRE(ra.status == CycleStatus::ok);
      if (!cuts) {
        REQUIRE((ra.dq - rb.dq).norm() <= 1e-9 * rb.dq.norm() + 1e-14);
        REQUIRE(rows_a <= rb.rows);
      }
      strict_cycles += !cuts;
      active_cycles += rows_a > 0;
      ++total;
      q += ra.dq;
    }
  }
  INFO(active_cycles << " of " << total << " cycles had rows, " << strict_cycles << " without cuts");
  CHECK(active_cycles > total / 4);  // the comparison exercised active facets
  CHECK(strict_cycles > total / 2);
}

TEST_CASE("exact mode agrees with the nonlinear (SLSQP) mode", "[problem][property]") {
  std::mt19937_64 rng(vfix::test::seed() + 30);
  const RobotModel robot = retinal_robot();
  const Prim convex[] = {Prim::dot,      Prim::direction,     Prim::line,     Prim::spin,    Prim::plane_below,
                         Prim::plane_on, Prim::sphere_inside, Prim::rcm_cone, Prim::port_rcm};
  double worst = 0.0;
  for (Prim prim : convex) {
    for (int c = 0; c < vfix::test::count(10); ++c) {
      VecX q = random_q(rng, robot);
      const Geometry g = satisfied_geometry(rng, prim, state_at(robot, q));
      CycleConfig ce, cn;
      ce.mode = SolveMode::exact;
      cn.mode = SolveMode::nonlinear;
      CycleSolver e(robot, list(make_fixture(g)), ce), nl(robot, list(make_fixture(g)), cn);
      for (int k = 0; k < 4; ++k) {
        OperatorInput in;
        in.linear = uniform(rng, 0, 2e-5) * random_unit(rng);
        in.angular = uniform(rng, 0, 5e-4) * random_unit(rng);
        const CycleResult& re = e.step(q, in);
        const VecX dqe = re.dq;
        const double rese = re.residuals[0];
        const Vec3 tip_e = re.after.tip, axis_e = re.after.axis, tip0 = re.before.tip;
        const CycleResult& rn = nl.step(q, in);
        INFO(name(prim) << " case " << c << " cycle " << k);
        REQUIRE(re.status == CycleStatus::ok);
        REQUIRE(rn.status == CycleStatus::ok);
        // Same optimal value (Eq. 1's objective at both steps), same tool motion and the same
        // residual, to the cutting planes' / SLSQP's tolerances. (Joint steps may differ more
        // along the weakly weighted directions of a redundant task.)
        const QpProblem& P = e.last_problem();
        const int n = P.n;
        auto obj = [&](const VecX& x) { return 0.5 * x.dot(P.H.topLeftCorner(n, n) * x) + P.g.head(n).dot(x); };
        const double rel = std::abs(obj(dqe) - obj(rn.dq)) / std::max(std::abs(obj(rn.dq)), 1e-30);
        worst = std::max(worst, rel);
        REQUIRE(rel <= 1e-5);
        REQUIRE((tip_e - rn.after.tip).norm() <= 1e-2 * (rn.after.tip - tip0).norm() + 1e-10);
        REQUIRE((axis_e - rn.after.axis).norm() <= 1e-2 * (rn.after.axis - re.before.axis).norm() + 1e-9);
        REQUIRE(std::abs(rese - rn.residuals[0]) <= 1e-5 * g.eps + 1e-9);
        q += dqe;
      }
    }
  }
  WARN("exact vs SLSQP: worst relative objective difference " << worst);
}

TEST_CASE("a joint outside its limits comes back as fast as the hard fixtures allow", "[problem]") {
  // Three-link arm (redundant for the planar tip position): j1 starts 0.05 rad beyond +π while
  // a dot holds the tip. The forced return (1 mrad per cycle) would move the tip; the cycle
  // brings j1 back while j2, j3 keep the tip on the dot.
  const RobotModel robot = three_link_arm();
  for (SolveMode mode : {SolveMode::linear, SolveMode::exact, SolveMode::nonlinear}) {
    VecX q(3);
    q << std::numbers::pi + 0.05, -1.2, 0.9;
    const Vec3 tip = state_at(robot, q).tip;
    CycleConfig cfg;
    cfg.mode = mode;
    CycleSolver solver(robot, list(std::make_unique<DotFixture>(tip, 1e-6)), cfg);
    INFO(to_string(mode).data());
    for (int k = 0; k < 200; ++k) {
      const CycleResult& r = solver.step(q, OperatorInput{});
      REQUIRE(r.status == CycleStatus::ok);
      REQUIRE(r.dq[0] <= 0.0);                          // never further out
      REQUIRE(r.residuals[0] <= 1e-6 * 0.04 + 1.1e-8);  // the dot is kept
      q += r.dq;
    }
    CHECK(q[0] <= std::numbers::pi + 1e-12);  // back inside (0.05 rad at ≤ 1 mrad per cycle)
  }
  // not redundant (Cartesian tool, x beyond its limit, a dot on the tip): it cannot come
  // back without leaving the dot, so it stays — not further out, not a hold
  const RobotModel cart = cartesian_tool();
  VecX q = VecX::Zero(6);
  q[0] = 0.501;
  CycleSolver solver(cart, list(std::make_unique<DotFixture>(state_at(cart, q).tip, 1e-6)), CycleConfig{});
  const CycleResult& r = solver.step(q, OperatorInput{});
  CHECK(r.status == CycleStatus::ok);
  CHECK(r.dq[0] <= 1e-6 * 0.04 + 1e-12);
  CHECK(r.dq[0] >= -1.1e-6);
}

TEST_CASE("to_string(SolveMode): the words of the scenario format, null-terminated") {
  using vfix::SolveMode;
  CHECK(vfix::to_string(SolveMode::linear) == "linear");
  CHECK(vfix::to_string(SolveMode::nonlinear) == "nonlinear");
  CHECK(vfix::to_string(SolveMode::exact) == "exact");
  for (SolveMode m : {SolveMode::linear, SolveMode::nonlinear, SolveMode::exact})
    CHECK(std::strlen(vfix::to_string(m).data()) == vfix::to_string(m).size());  // printf("%s") is safe
}
