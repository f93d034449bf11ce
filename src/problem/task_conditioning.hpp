#pragma once
// How well the tip can follow a translation at the current pose: the singular values of the
// translational Jacobian in the joint metric, and the damping they call for (damped least
// squares with a damping that grows near a singularity, Nakamura and Hanafusa 1986,
// Chiaverini 1997). Private to the problem layer.
#include "joint_metric.hpp"

namespace vfix::detail {

/// σ of the 3×3 J_v·S²·J_vᵀ (S = the metric's unit speeds) by a fixed-size symmetric
/// eigensolver (no allocation), and λ² = ρ²·(1 − (σ_min/σ_t)²) below σ_t = threshold·σ_max.
TaskConditioning analyze_conditioning(const Eigen::Ref<const Matrix3X>& Jv, const JointMetric& metric,
                                      const CycleConfig& config) noexcept;

}  // namespace vfix::detail
