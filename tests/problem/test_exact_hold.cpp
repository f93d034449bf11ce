// Exact mode holding a dot under tremor (the tip pushed against the ball in a new direction
// every cycle): the boundary cuts (CycleConfig::exact_boundary_cuts) end on the ball in about
// one round, where cuts at v/‖v‖ take many, and both meet the dot to the cut tolerance.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>

#include "problem_testing.hpp"
#include "support/seed.hpp"

using namespace vfix;
using namespace vfix::ptest;

namespace {

constexpr double kEpsilon = 5e-6;  // the dot's radius [m]

CycleSolver hold_solver(const RobotModel& robot, const ToolState& s, bool boundary_cuts) {
  CycleConfig cfg;
  cfg.mode = SolveMode::exact;
  cfg.exact_boundary_cuts = boundary_cuts;
  return dot_and_port_solver(robot, s, cfg, kEpsilon, 1e-5);
}

}  // namespace

TEST_CASE("exact mode holds a dot under tremor in few rounds with boundary cuts", "[problem][exact][hold]") {
  const RobotModel robot = retinal_robot();
  VecX q(6);
  q << 0.3, -0.6, 0.0, 0.1, 0.1, 0.0;
  const ToolState s = state_at(robot, q);
  CycleSolver boundary = hold_solver(robot, s, true), kelley = hold_solver(robot, s, false);
  std::mt19937_64 rng(vfix::test::seed() + 17);
  std::normal_distribution<double> N(0.0, 1.0);
  const int cycles = vfix::test::count(400);
  const CycleConfig& cfg = boundary.config();
  long rounds_boundary = 0, rounds_kelley = 0;
  double worst_tip_gap = 0.0;
  int ok = 0;
  for (int k = 0; k < cycles; ++k) {
    OperatorInput in;
    in.linear = 3e-5 * Vec3(N(rng), N(rng), N(rng));  // far beyond the dot: always pushing on it
    const CycleResult& rb = boundary.step(q, in);
    const CycleResult& rk = kelley.step(q, in);
    INFO("cycle " << k);
    REQUIRE(rb.status == CycleStatus::ok);
    REQUIRE(rk.status == CycleStatus::ok);
    ++ok;
    // The hard fixtures' rule after the step: within ε(1 + exact_tolerance) and the slacks.
    const double allowed = kEpsilon * cfg.exact_tolerance + cfg.second_order_tolerance + cfg.verify_tolerance;
    CHECK(rb.residuals[0] <= allowed);
    rounds_boundary += rb.rounds;
    rounds_kelley += rk.rounds;
    worst_tip_gap = std::max(worst_tip_gap, (rb.after.tip - rk.after.tip).norm());
    q += rb.dq;
  }
  const double mean_boundary = static_cast<double>(rounds_boundary) / ok;
  const double mean_kelley = static_cast<double>(rounds_kelley) / ok;
  INFO("rounds per cycle: boundary " << mean_boundary << ", v/|v| " << mean_kelley << "; worst tip gap "
                                     << worst_tip_gap);
  // The dot cut at its boundary point with the port's cut held, the port at v/‖v‖: about two
  // rounds, where the tangent cuts converge linearly. The rounds leave out the increment
  // limits not active last cycle, and here most cycles end at one: a third round adds it and
  // cuts again (2.83–2.92 over seeds 0–3; 1.89–1.93 with the limits in from the start, at
  // 1.8 times the QP iterations).
  CHECK(mean_boundary <= 3.2);
  CHECK(mean_kelley >= 4.0 * mean_boundary);
  // Cuts at v/‖v‖ stop at ‖v‖ ≤ r(1 + τ): a cut θ off the optimum lets v slide ≈ θr along it
  // with ‖v‖ = r/cos θ: the tips may differ by r·√(2τ) per ball, the port's reaching the tip
  // through the lever of the shaft (a factor of up to 10 here).
  const double tau = cfg.exact_tolerance;
  CHECK(worst_tip_gap <= (kEpsilon + 1e-5) * std::sqrt(2.0 * tau) * 10.0);
}

TEST_CASE("exact mode holds a dot under a hand's tremor in about one round", "[problem][exact][hold]") {
  // The hand asks for the dot's centre plus a 150 µm, 10 Hz tremor: each cycle's step runs
  // into increment limits before the dot's cut is in, and the short step onto the ball leaves
  // them. A boundary point that held them would miss (2.3 rounds per cycle when the bounds
  // are always held first; 1.0 when a ball more than its radius outside releases them).
  const RobotModel robot = retinal_robot();
  VecX q(6);
  q << 0.3, -0.6, 0.0, 0.1, 0.1, 0.0;
  const ToolState s = state_at(robot, q);
  CycleSolver solver = hold_solver(robot, s, true);
  const CycleConfig& cfg = solver.config();
  const int cycles = vfix::test::count(400);
  long rounds = 0;
  for (int k = 0; k < cycles; ++k) {
    const double phase = 2.0 * std::numbers::pi * 10.0 * cfg.dt * k;
    const Vec3 tremor = 1.5e-4 * Vec3(std::sin(phase), std::sin(phase + 2.1), std::sin(phase + 4.2));
    OperatorInput in;
    in.linear = s.tip + tremor - state_at(robot, q).tip;
    const CycleResult& r = solver.step(q, in);
    INFO("cycle " << k);
    REQUIRE(r.status == CycleStatus::ok);
    CHECK(r.residuals[0] <= kEpsilon * cfg.exact_tolerance + cfg.second_order_tolerance + cfg.verify_tolerance);
    rounds += r.rounds;
    q += r.dq;
  }
  CHECK(static_cast<double>(rounds) / cycles <= 1.5);
}
