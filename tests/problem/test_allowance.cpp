// The public tool probe and allowance rule: the probe against an independent FK and finite
// differences (and the cycle reads the same tool), and fixture_allowance against the
// geometric oracle of problem_testing.hpp for every primitive, form, mode and option.
#include <catch2/catch.hpp>

#include <cstring>
#include <random>
#include <vector>

#include "problem_testing.hpp"
#include "support/seed.hpp"
#include "vfix/problem/allowance.hpp"
#include "vfix/problem/tool_probe.hpp"

using namespace vfix;
using namespace vfix::ptest;

TEST_CASE("the tool probe is FK at q: tip, unit axis, tip Jacobian, the cycle reads the same tool", "[problem]") {
  std::mt19937_64 rng(vfix::test::seed());
  const RobotModel robot = retinal_robot();
  CycleConfig cfg;
  cfg.tip_point = Vec3(0.001, -0.002, 0.003);
  cfg.tool_axis = Vec3(0.3, 0.2, 2.0);  // not unit: the probe normalizes it
  ToolProbe probe(robot, cfg);
  CycleSolver solver(robot, {}, cfg);
  KinematicsWorkspace ws(robot);
  const int tip = static_cast<int>(robot.links().size()) - 1;
  REQUIRE(probe.tip_link() == tip);
  for (int c = 0; c < vfix::test::count(40); ++c) {
    const VecX q = random_q(rng, robot);
    const ToolState s = probe.at(q);
    forward_kinematics(robot, ws, q);
    const Pose& pose = ws.link_pose(tip);
    REQUIRE((s.tip - pose * cfg.tip_point).norm() <= 1e-15);
    REQUIRE((s.axis - pose.linear() * cfg.tool_axis.normalized()).norm() <= 1e-15);
    REQUIRE(std::abs(s.axis.norm() - 1.0) <= 1e-15);
    constexpr double h = 1e-7;
    for (int k = 0; k < robot.dof(); ++k) {
      VecX qp = q, qm = q;
      qp[k] += h;
      qm[k] -= h;
      const Vec3 tip_plus = probe.at(qp).tip;  // at() returns the probe's own state: copy it first
      const Vec3 dtip = (tip_plus - probe.at(qm).tip) / (2 * h);
      REQUIRE((dtip - s.jacobian.col(k).head<3>()).norm() <= 1e-6 * (1.0 + dtip.norm()));
    }
    const CycleResult& r = solver.step(q, OperatorInput{});
    REQUIRE(r.before.tip == s.tip);
    REQUIRE(r.before.axis == s.axis);
    REQUIRE(r.before.rotation == s.rotation);
    REQUIRE(r.before.jacobian == s.jacobian);
  }
}

namespace {

bool same_bits(const ToolState& a, const ToolState& b) {
  const auto same = [](const auto& x, const auto& y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), sizeof(double) * std::size_t(x.size())) == 0;
  };
  return same(a.tip, b.tip) && same(a.rotation, b.rotation) && same(a.axis, b.axis) && same(a.jacobian, b.jacobian);
}

}  // namespace

TEST_CASE("the probe answers a q it remembers with FK's state there, to the bit, and no other q", "[problem]") {
  // Joint vectors asked about again (a step's q + Δq, a held q), others near them, and new
  // ones, in a seeded order; each answer against a fresh probe, which remembers nothing.
  std::mt19937_64 rng(vfix::test::seed() + 3);
  const RobotModel robot = retinal_robot();
  const CycleConfig cfg;
  ToolProbe probe(robot, cfg);
  std::vector<VecX> asked{random_q(rng, robot)};
  ToolState s(robot.dof());
  for (int c = 0; c < vfix::test::count(400); ++c) {
    VecX q = asked[std::uniform_int_distribution<std::size_t>(0, asked.size() - 1)(rng)];
    const int kind = c % 4;
    if (kind == 1) q[c % robot.dof()] += 1e-12;  // near a remembered one: not the same q
    if (kind == 2) q = random_q(rng, robot);
    asked.push_back(q);
    probe.probe(q, s);
    ToolProbe fresh(robot, cfg);
    ToolState expected(robot.dof());
    fresh.probe(q, expected);
    INFO("call " << c << ", kind " << kind);
    REQUIRE(same_bits(s, expected));
  }
  // A q one step away in one joint is not answered with the remembered state's tip.
  VecX q = random_q(rng, robot);
  probe.probe(q, s);
  const Vec3 tip = s.tip;
  q[0] += 1e-9;
  probe.probe(q, s);
  REQUIRE(s.tip != tip);
}

TEST_CASE("the tool probe rejects a tip link outside the chain and a zero axis, naming the field", "[problem]") {
  const RobotModel robot = retinal_robot();
  CycleConfig cfg;
  cfg.tip_link = static_cast<int>(robot.links().size());
  REQUIRE_THROWS_WITH(ToolProbe(robot, cfg), Catch::Contains("CycleConfig.tip_link"));
  cfg.tip_link = -2;
  REQUIRE_THROWS_WITH(ToolProbe(robot, cfg), Catch::Contains("CycleConfig.tip_link"));
  cfg.tip_link = -1;
  cfg.tool_axis = Vec3::Zero();
  REQUIRE_THROWS_WITH(ToolProbe(robot, cfg), Catch::Contains("CycleConfig.tool_axis"));
}

TEST_CASE("fixture_allowance is the form's stated error for every primitive, form, mode and option", "[problem]") {
  std::mt19937_64 rng(vfix::test::seed() + 2);
  const RobotModel robot = retinal_robot();
  const SolveMode modes[] = {SolveMode::linear, SolveMode::exact, SolveMode::nonlinear};
  for (Prim prim : kAllPrims) {
    for (SolveMode mode : modes) {
      for (int variant = 0; variant < 8; ++variant) {
        FixtureOptions o;
        o.form = variant & 1 ? FixtureForm::nonlinear : FixtureForm::linear;
        o.conservative = (variant & 2) != 0;
        CycleConfig cfg;
        cfg.mode = mode;
        cfg.shell_band = (variant & 4) == 0;
        const ToolState s = state_at(robot, random_q(rng, robot));
        const Geometry g = satisfied_geometry(rng, prim, s);
        const auto f = make_fixture(g, o);
        INFO(name(prim) << " " << to_string(mode).data() << " variant " << variant);
        const double got = acceptance_threshold(fixture_allowance(*f, s, cfg), cfg);
        const double expected = allowance(g, *f, mode, cfg);
        REQUIRE(got == Approx(expected).epsilon(1e-12).margin(1e-18));
      }
    }
  }
}

TEST_CASE("the allowance of the two forms vfix run used to get wrong", "[problem]") {
  // A sphere surface in linear mode with the tangent band: second-order exact, no allowance;
  // a nonlinear-form ball in linear mode: cutting planes, r·exact_tolerance.
  std::mt19937_64 rng(vfix::test::seed() + 3);
  const RobotModel robot = retinal_robot();
  const ToolState s = state_at(robot, random_q(rng, robot));
  CycleConfig cfg;
  cfg.mode = SolveMode::linear;
  const Geometry shell = satisfied_geometry(rng, Prim::sphere_surface, s);
  REQUIRE(fixture_allowance(*make_fixture(shell), s, cfg) == 0.0);
  FixtureOptions o;
  o.form = FixtureForm::nonlinear;
  const Geometry dot = satisfied_geometry(rng, Prim::dot, s);
  REQUIRE(fixture_allowance(*make_fixture(dot, o), s, cfg) == Approx(dot.eps * cfg.exact_tolerance).epsilon(1e-12));
}
