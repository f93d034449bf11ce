#pragma once
// Test doubles and fixtures for the control-layer tests: a small serial robot model and a mock
// cycle that satisfies vfix::CycleLike (honest tracking, or garbage that the controller must
// refuse), so that the controller is tested independently of the real CycleSolver.
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "vfix/control/clock.hpp"
#include "vfix/control/controller.hpp"
#include "vfix/kinematics/robot_model.hpp"

namespace vfix::test {

/// A chain of `dof` joints alternating revolute z and prismatic x, limits ±0.5, velocity
/// limits 0.1, 0.2, 0.3, … [rad/s or m/s].
inline RobotModel make_chain(int dof) {
  std::vector<Joint> chain;
  for (int k = 0; k < dof; ++k) {
    Joint j;
    // (built with += : GCC 12 warns falsely (-Wrestrict) on "literal" + std::string here)
    j.name = "j";
    j.name += std::to_string(k + 1);
    j.type = (k % 2 == 0) ? JointType::revolute : JointType::prismatic;
    j.parent_link = "l";
    j.parent_link += std::to_string(k);
    j.child_link = "l";
    j.child_link += std::to_string(k + 1);
    j.origin = Pose::Identity();
    j.origin.translation() = Vec3(0.1, 0.0, 0.0);
    j.axis = (k % 2 == 0) ? Vec3::UnitZ() : Vec3::UnitX();
    j.lower = -0.5;
    j.upper = 0.5;
    j.velocity = 0.1 * (k + 1);
    chain.push_back(j);
  }
  return RobotModel(chain, "<test chain>");
}

/// A CycleLike test double.
///  - track: Δq = clamp(gain · (target − q)) to the increment box and the joint limits, status
///    ok (invalid_input for a non-finite input, as CycleSolver does); an honest cycle.
///  - garbage: Δq random with NaN, ±Inf, huge and plausible entries, random status; the
///    controller must never let any of it through unchecked.
///  - fixed: always `status` with Δq = 0, and a QP filled with recognizable numbers.
class MockCycle {
 public:
  enum class Mode { track, garbage, fixed };

  MockCycle(const RobotModel& model, double dt, Mode mode = Mode::track, std::uint64_t seed = 1)
      : model_(model), dt_(dt), mode_(mode), rng_(seed), problem_(model.dof(), 4, 1) {
    result_.dq = VecX::Zero(model.dof());
    target = VecX::Zero(model.dof());
    problem_.n = model.dof();
    problem_.m = 2;
    problem_.p = 1;
    for (int i = 0; i < model.dof(); ++i) {
      problem_.H(i, i) = 1.0 + i;
      problem_.g[i] = -0.5 * i;
    }
    problem_.A(0, 0) = 1.0;
    problem_.b[0] = 0.25;
    problem_.A(1, 0) = -1.0;
    problem_.b[1] = 0.75;
  }

  const CycleResult& step(const Eigen::Ref<const VecX>& q, const OperatorInput& in) noexcept {
    ++steps;
    if (clock != nullptr && advance_every > 0 && steps % advance_every == 0) clock->advance(advance_by);
    result_.dq.setZero();
    result_.solve_time_s = 1e-6;
    result_.qp_iterations = 1;
    switch (mode_) {
      case Mode::track: {
        if (!in.linear.allFinite() || !in.angular.allFinite() || !q.allFinite()) {
          result_.status = CycleStatus::invalid_input;
          break;
        }
        for (int k = 0; k < model_.dof(); ++k) {
          const double s = model_.velocity_limits()[k] * dt_ * scale;
          double d = gain * (target[k] - q[k]) + in.linear[k % 3];
          d = std::clamp(d, -s, s);
          if (respect_limits) d = std::clamp(q[k] + d, model_.lower_limits()[k], model_.upper_limits()[k]) - q[k];
          result_.dq[k] = d;
        }
        result_.status = CycleStatus::ok;
        break;
      }
      case Mode::garbage: {
        for (int k = 0; k < model_.dof(); ++k) result_.dq[k] = garbage_value();
        const int pick = static_cast<int>(uniform_(rng_) * 10.0);
        result_.status = pick < 4 ? CycleStatus::ok : static_cast<CycleStatus>(pick - 3);  // ok … invalid_input
        break;
      }
      case Mode::fixed:
        result_.status = status;
        break;
    }
    return result_;
  }
  const QpProblem& last_problem() const noexcept { return problem_; }
  const RobotModel& model() const noexcept { return model_; }

  VecX target;                                   ///< track: where the joints are pulled
  double gain = 0.5;                             ///< track: fraction of the error per cycle (before clamping)
  double scale = 1.0;                            ///< track: fraction of the increment box used (> 1: too big)
  bool respect_limits = true;                    ///< track: clamp q + Δq to the joint limits
  CycleStatus status = CycleStatus::infeasible;  ///< fixed mode
  SimulatedClock* clock = nullptr;               ///< if set: advance it by advance_by every advance_every steps
  int advance_every = 0;
  double advance_by = 0.0;
  long steps = 0;

 private:
  double garbage_value() noexcept {
    const double inf = std::numeric_limits<double>::infinity();
    switch (static_cast<int>(uniform_(rng_) * 8.0)) {
      case 0:
        return std::numeric_limits<double>::quiet_NaN();
      case 1:
        return inf;
      case 2:
        return -inf;
      case 3:
        return 1e300 * (uniform_(rng_) - 0.5);
      case 4:
        return 1.0 * (uniform_(rng_) - 0.5);
      case 5:
        return 1e-3 * (uniform_(rng_) - 0.5);
      default:
        return 1e-4 * (uniform_(rng_) - 0.5);
    }
  }

  const RobotModel& model_;
  double dt_;
  Mode mode_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  CycleResult result_;
  QpProblem problem_;
};

/// A random operator input: mostly plausible, sometimes NaN, ±Inf or huge.
template <class Rng>
OperatorInput random_input(Rng& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double inf = std::numeric_limits<double>::infinity();
  auto value = [&]() {
    switch (static_cast<int>(u(rng) * 10.0)) {
      case 0:
        return std::numeric_limits<double>::quiet_NaN();
      case 1:
        return (u(rng) < 0.5 ? -inf : inf);
      case 2:
        return 1e12 * (u(rng) - 0.5);
      default:
        return 1e-3 * (u(rng) - 0.5);
    }
  };
  OperatorInput in;
  for (int i = 0; i < 3; ++i) {
    in.linear[i] = value();
    in.angular[i] = value();
  }
  return in;
}

}  // namespace vfix::test
