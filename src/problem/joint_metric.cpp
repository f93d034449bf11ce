// The joint-space metric and the posture target (joint_metric.hpp).
#include "joint_metric.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace vfix::detail {

namespace {

void check_size(const char* field, const VecX& v, int n) {
  if (v.size() != 0 && v.size() != n)
    throw std::invalid_argument(std::string("CycleConfig.") + field + ": expected " + std::to_string(n) +
                                " entries (one per moving joint) or none, got " + std::to_string(v.size()));
}

}  // namespace

VecX middle_of_limits(const RobotModel& model) {
  VecX mid = VecX::Zero(model.dof());
  for (int k = 0; k < model.dof(); ++k) {
    const double lo = model.lower_limits()[k], hi = model.upper_limits()[k];
    if (std::isfinite(lo) && std::isfinite(hi)) mid[k] = 0.5 * (lo + hi);
  }
  return mid;
}

JointMetric::JointMetric(const RobotModel& model, const CycleConfig& config) {
  const int n = model.dof();
  check_size("joint_weights", config.joint_weights, n);
  check_size("posture_nominal", config.posture_nominal, n);
  weight_.resize(n);
  inverse_weight_.resize(n);
  unit_speed_.resize(n);
  max_step_.resize(n);
  for (int k = 0; k < n; ++k) {
    const double w = config.joint_weights.size() == 0 ? 1.0 : config.joint_weights[k];
    if (!std::isfinite(w) || w <= 0.0)
      throw std::invalid_argument("CycleConfig.joint_weights: joint '" + model.joint(k).name +
                                  "': expected a finite weight > 0, got " + std::to_string(w));
    const double speed = model.velocity_limits()[k] * config.velocity_scale;
    max_step_[k] = speed * config.dt;
    weight_[k] = w / (max_step_[k] * max_step_[k]);
    inverse_weight_[k] = 1.0 / weight_[k];
    unit_speed_[k] = speed / std::sqrt(w);
  }
  relative_weight_ = n > 0 ? VecX(weight_ / weight_.maxCoeff()) : VecX(weight_);
  nominal_ = config.posture_nominal.size() == 0 ? middle_of_limits(model) : config.posture_nominal;
  for (int k = 0; k < n; ++k)
    if (!std::isfinite(nominal_[k]))
      throw std::invalid_argument("CycleConfig.posture_nominal: joint '" + model.joint(k).name +
                                  "': expected a finite position [m or rad]");
  pull_ = config.posture_weight * config.dt;
}

double JointMetric::posture_step(int k, double q) const noexcept {
  if (pull_ == 0.0) return 0.0;
  return std::clamp(-pull_ * (q - nominal_[k]), -max_step_[k], max_step_[k]);
}

}  // namespace vfix::detail
