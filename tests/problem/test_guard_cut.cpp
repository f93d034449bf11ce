// Exact mode pivoting about a port: the step slides along the port's active cut, and cuts at
// v/‖v‖ beside it halve their angle to it each round. The guard cut (a tangent δ = 2√τ from
// the active one, CycleConfig::exact_boundary_cuts) closes that corner within the tolerance
// in one round, and the port holds to the same rule.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "problem_testing.hpp"
#include "support/seed.hpp"

using namespace vfix;
using namespace vfix::ptest;

namespace {

constexpr double kPortEpsilon = 2.5e-5;  // the port RCM's radius [m]

CycleSolver pivot_solver(const RobotModel& robot, const ToolState& s, bool guards) {
  CycleConfig cfg;
  cfg.mode = SolveMode::exact;
  cfg.exact_boundary_cuts = guards;  // no 3-D ball here: only the port's guard cuts differ
  std::vector<std::unique_ptr<Fixture>> f;
  f.push_back(std::make_unique<PortRcmFixture>(s.tip - 0.008 * s.axis, kPortEpsilon));
  return CycleSolver(robot, std::move(f), cfg);
}

struct PivotRun {
  double rounds_per_cycle = 0.0;
  double worst_residual = -1.0;  ///< the port's, after the step [m]
};

/// The tip drawn around a 1.5 mm circle across the shaft in 4 s, 8 mm past the port.
PivotRun pivot(bool guards, int cycles) {
  const RobotModel robot = retinal_robot();
  VecX q(6);
  q << 0.3, -0.6, 0.0, 0.1, 0.1, 0.0;
  const ToolState s = state_at(robot, q);
  CycleSolver solver = pivot_solver(robot, s, guards);
  const double dt = solver.config().dt;
  const Vec3 u = s.axis.unitOrthogonal(), w = s.axis.cross(u);
  const auto on_circle = [&](int k) {
    const double phase = 2.0 * std::numbers::pi * k * dt / 4.0;
    return s.tip + 1.5e-3 * (std::cos(phase) * u + std::sin(phase) * w - u);
  };
  PivotRun out;
  long rounds = 0;
  for (int k = 0; k < cycles; ++k) {
    OperatorInput in;
    in.linear = on_circle(k + 1) - state_at(robot, q).tip;
    const CycleResult& r = solver.step(q, in);
    INFO("guards " << guards << ", cycle " << k);
    REQUIRE(r.status == CycleStatus::ok);
    rounds += r.rounds;
    out.worst_residual = std::max(out.worst_residual, r.residuals[0]);
    q += r.dq;
  }
  out.rounds_per_cycle = static_cast<double>(rounds) / cycles;
  return out;
}

}  // namespace

TEST_CASE("exact mode: a disk's guard cut ends the rounds that cuts at v/|v| halve", "[problem][exact]") {
  const int cycles = vfix::test::count(4000);
  const PivotRun guarded = pivot(true, cycles), halving = pivot(false, cycles);
  INFO("rounds per cycle: guard cuts " << guarded.rounds_per_cycle << ", v/|v| only " << halving.rounds_per_cycle);
  // The hard fixture's rule after the step, with either: within ε(1 + τ) and the slacks.
  const CycleConfig cfg;
  const double allowed = kPortEpsilon * cfg.exact_tolerance + cfg.second_order_tolerance + cfg.verify_tolerance;
  CHECK(guarded.worst_residual <= allowed);
  CHECK(halving.worst_residual <= allowed);
  CHECK(guarded.rounds_per_cycle <= 0.5 * halving.rounds_per_cycle);
}
