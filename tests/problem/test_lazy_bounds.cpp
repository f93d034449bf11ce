// Exact mode holding a dot under a push in a new direction every cycle: last cycle's cut is
// stale, and a first solve with every bound slides along it into increment limits that the
// step onto the ball leaves. With CycleConfig::lazy_bounds the rounds leave out the bounds
// the warm start does not hold until no row is violated, and a cut found stale in the last
// cycle. The steps are those of the bounded problem either way (to the cut tolerance), and
// the QP does fewer iterations.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <numbers>
#include <random>

#include "problem_testing.hpp"
#include "support/seed.hpp"

using namespace vfix;
using namespace vfix::ptest;

namespace {

constexpr double kDot = 5e-6;   // the dot's radius [m]
constexpr double kPort = 1e-5;  // the port RCM's radius [m]

CycleSolver hold_solver(const RobotModel& robot, const ToolState& s, bool lazy_bounds) {
  CycleConfig cfg;
  cfg.mode = SolveMode::exact;
  cfg.lazy_bounds = lazy_bounds;
  return dot_and_port_solver(robot, s, cfg, kDot, kPort);
}

/// The hand's input in cycle k, given the tip before the step.
using Push = std::function<Vec3(int k, const Vec3& tip)>;

struct Comparison {
  double iterations_lazy = 0.0;     ///< QP iterations per cycle
  double iterations_bounded = 0.0;  ///< the same with every bound from the first solve
  double worst_tip_gap = 0.0;       ///< between the two steps' tips [m]
  double worst_dot = -1.0;          ///< the dot's residual after the lazy step [m]
};

/// Both solvers step from the same joints each cycle (the lazy run's).
Comparison compare(const Push& push, int cycles) {
  const RobotModel robot = retinal_robot();
  VecX q(6);
  q << 0.3, -0.6, 0.0, 0.1, 0.1, 0.0;
  const ToolState s = state_at(robot, q);
  CycleSolver lazy = hold_solver(robot, s, true), bounded = hold_solver(robot, s, false);
  Comparison out;
  long iterations_lazy = 0, iterations_bounded = 0;
  for (int k = 0; k < cycles; ++k) {
    OperatorInput in;
    in.linear = push(k, state_at(robot, q).tip);
    const CycleResult& rl = lazy.step(q, in);
    const CycleResult& rb = bounded.step(q, in);
    INFO("cycle " << k);
    REQUIRE(rl.status == CycleStatus::ok);
    REQUIRE(rb.status == CycleStatus::ok);
    iterations_lazy += rl.qp_iterations;
    iterations_bounded += rb.qp_iterations;
    out.worst_tip_gap = std::max(out.worst_tip_gap, (rl.after.tip - rb.after.tip).norm());
    out.worst_dot = std::max(out.worst_dot, rl.residuals[0]);
    q += rl.dq;
  }
  out.iterations_lazy = static_cast<double>(iterations_lazy) / cycles;
  out.iterations_bounded = static_cast<double>(iterations_bounded) / cycles;
  return out;
}

/// Either run's steps meet the dot to the cut tolerance, so they may differ by r√(2τ) per
/// ball, the port's reaching the tip through the lever of the shaft (tests/problem/test_exact_hold.cpp).
void check_same_steps(const Comparison& c) {
  const CycleConfig cfg;
  CHECK(c.worst_dot <= kDot * cfg.exact_tolerance + cfg.second_order_tolerance + cfg.verify_tolerance);
  CHECK(c.worst_tip_gap <= (kDot + kPort) * std::sqrt(2.0 * cfg.exact_tolerance) * 10.0);
}

}  // namespace

TEST_CASE("lazy bounds: a hand's tremor on a dot takes fewer QP iterations, same steps", "[problem][exact][hold]") {
  // The centre plus a 150 µm, 10 Hz tremor: the step slides into increment limits along the
  // stale cut; the final step seldom ends at one.
  const double dt = CycleConfig{}.dt;
  const RobotModel robot = retinal_robot();
  VecX q(6);
  q << 0.3, -0.6, 0.0, 0.1, 0.1, 0.0;
  const Vec3 centre = state_at(robot, q).tip;
  const Push tremor = [&](int k, const Vec3& tip) {
    const double phase = 2.0 * std::numbers::pi * 10.0 * dt * k;
    return Vec3(centre + 1.5e-4 * Vec3(std::sin(phase), std::sin(phase + 2.1), std::sin(phase + 4.2)) - tip);
  };
  const Comparison c = compare(tremor, vfix::test::count(400));
  INFO("QP iterations per cycle: lazy " << c.iterations_lazy << ", bounded " << c.iterations_bounded
                                        << "; worst tip gap " << c.worst_tip_gap);
  check_same_steps(c);
  CHECK(c.iterations_lazy <= 0.5 * c.iterations_bounded);  // 1.03 against 5.42
}

TEST_CASE("lazy bounds: a random push that ends at the limits keeps the bounded steps", "[problem][exact][hold]") {
  // 30 µm in a random direction each cycle: most steps end at an increment limit, which the
  // rounds add after the rows (one more round), and the step is still the bounded problem's.
  std::mt19937_64 rng(vfix::test::seed() + 23);
  std::normal_distribution<double> N(0.0, 1.0);
  const Push random_push = [&](int, const Vec3&) { return Vec3(3e-5 * Vec3(N(rng), N(rng), N(rng))); };
  const Comparison c = compare(random_push, vfix::test::count(400));
  INFO("QP iterations per cycle: lazy " << c.iterations_lazy << ", bounded " << c.iterations_bounded
                                        << "; worst tip gap " << c.worst_tip_gap);
  check_same_steps(c);
  CHECK(c.iterations_lazy <= c.iterations_bounded);
}
