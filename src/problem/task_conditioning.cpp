// Singularity-robust damping from the translational Jacobian's singular values
// (task_conditioning.hpp).
#include "task_conditioning.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace vfix::detail {

namespace {

/// σ at or below this fraction of σ_max is round-off of an exact zero: the closed-form
/// eigenvalues are exact to about 10⁻¹⁵·σ_max², so an exact zero comes out as σ ≲ 10⁻⁷·σ_max [-].
constexpr double kUnreachable = 1e-6;

}  // namespace

TaskConditioning analyze_conditioning(const Eigen::Ref<const Matrix3X>& Jv, const JointMetric& metric,
                                      const CycleConfig& config) noexcept {
  Eigen::Matrix3d gram = Eigen::Matrix3d::Zero();
  for (int k = 0; k < static_cast<int>(Jv.cols()); ++k) {
    const Vec3 c = Jv.col(k) * metric.unit_speed(k);
    gram.noalias() += c * c.transpose();
  }
  // Closed form (Eigen's computeDirect), cheaper than the iterative solver: the eigenproblem is
  // the joint terms' largest fixed cost per cycle. Ascending eigenvalues.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(gram);
  TaskConditioning out;
  if (eig.info() != Eigen::Success) return out;
  const Vec3 sigma = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  out.sigma_max = sigma[2];
  // A direction no joint moves the tip in at all (a planar arm's normal) is out of reach at
  // every nearby pose: nothing races there, so it is neither damped nor reported. The weakest
  // of the others decides.
  int weak = 0;
  while (weak < 2 && sigma[weak] <= kUnreachable * out.sigma_max) ++weak;
  out.sigma_min = sigma[weak];
  out.weak_direction = eig.eigenvectors().col(weak);
  const double threshold = config.singular_threshold * out.sigma_max;
  for (int i = weak; i < 3; ++i)
    if (sigma[i] < threshold) ++out.lost_directions;
  if (threshold > 0.0 && out.sigma_min < threshold) {
    const double r = out.sigma_min / threshold;
    out.damping = config.singular_damping * (1.0 - r * r);
  }
  return out;
}

}  // namespace vfix::detail
