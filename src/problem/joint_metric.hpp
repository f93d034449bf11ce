#pragma once
// The joint-space metric of the cycle's secondary objective: each joint's step measured in
// units of the farthest it may move in one cycle, so that metres and radians compare, and the
// posture target the null space is pulled toward (private to the problem layer).
#include "vfix/kinematics/robot_model.hpp"
#include "vfix/problem/cycle_solver.hpp"

namespace vfix::detail {

/// Per-joint weights W_k = w_k / d_k² of ‖Δq‖²_W, d_k = q̇_max,k · velocity_scale · dt, and the
/// nominal posture. Setup validates CycleConfig::joint_weights and posture_nominal.
class JointMetric {
 public:
  /// @throws std::invalid_argument naming the field and the joint when a size or value is wrong
  JointMetric(const RobotModel& model, const CycleConfig& config);

  int dof() const noexcept { return static_cast<int>(weight_.size()); }
  /// W_k [1/m² or 1/rad²].
  double weight(int k) const noexcept { return weight_[k]; }
  /// 1/W_k, set up once so the cycle multiplies instead of dividing [m² or rad²].
  double inverse_weight(int k) const noexcept { return inverse_weight_[k]; }
  /// W_k / max_j W_j: the proportions the fixed damping λ₀² is applied in when the metric is on [-].
  double relative_weight(int k) const noexcept { return relative_weight_[k]; }
  /// Tip-speed scale of joint k: the speed of a unit W-step, d_k/√w_k per second [m/s or rad/s].
  double unit_speed(int k) const noexcept { return unit_speed_[k]; }
  /// The step toward the nominal posture this cycle, −k_p·dt·(q − q_nom), capped at d_k
  /// (zero without a posture term).
  double posture_step(int k, double q) const noexcept;

 private:
  VecX weight_, inverse_weight_, relative_weight_, unit_speed_, nominal_, max_step_;
  double pull_ = 0.0;  // k_p · dt [-]
};

/// The nominal posture CycleConfig leaves to the default: the middle of each joint's limits
/// (0 for a joint without finite limits).
VecX middle_of_limits(const RobotModel& model);

}  // namespace vfix::detail
