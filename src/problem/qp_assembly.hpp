#pragma once
// The objective and the bounds of Eq. (1) for one cycle, and loading them into a QP
// (private to the problem layer).
#include <memory>
#include <vector>

#include "block_plan.hpp"
#include "joint_metric.hpp"
#include "vfix/kinematics/robot_model.hpp"
#include "vfix/solvers/qp_problem.hpp"

namespace vfix::detail {

/// ½ΔqᵀHΔq + gᵀΔq of Eq. (1): the operator's tracking terms, the joint terms (metric, posture,
/// damping) and the soft blocks.
struct Objective {
  MatX H;
  VecX g;
  TaskConditioning conditioning;  ///< of the pose the objective was built at
};

/// The cycle's box on Δq: position limits intersected with the increment limits.
struct Bounds {
  VecX lb, ub;
};

/// Increment limits ±q̇_max·scale·dt intersected with the position limits, the approach to a
/// limit slowed within CycleConfig::limit_zone of it (limit_damper.hpp). A joint outside its
/// limits is brought back as fast as its increment limit allows; relax: only "not further
/// out", the return becoming a heavily weighted term of `objective` instead.
/// @return whether some joint is outside its limits
bool build_bounds(const RobotModel& model, const CycleConfig& config, const Eigen::Ref<const VecX>& q, bool relax,
                  Bounds& bounds, Objective& objective) noexcept;

/// Σ c‖JΔq − Δx^d‖² + the joint terms at q (the metric toward the posture target, the
/// singularity damping) + λ₀²‖Δq‖² + the soft blocks' terms, the input scaled when absurd.
void build_objective(const ToolState& s, const OperatorInput& input, const CycleConfig& config,
                     const std::vector<std::unique_ptr<Fixture>>& fixtures, const CycleBlocks& blocks,
                     const Bounds& bounds, const JointMetric& metric, const Eigen::Ref<const VecX>& q,
                     Objective& objective) noexcept;

/// Adds the term (w/2)·(rᵀΔq + e)² of `block` to ½ΔqᵀHΔq + gᵀΔq, r = Bᵀc (the first dim
/// entries of c): H += w·rrᵀ, g += w·e·r. Soft blocks and recovery stage A use it.
void add_weighted_term(const ConstraintBlock& block, const Vec3& c, double e, double w, MatX& H, VecX& g) noexcept;

/// Loads the objective (Hessian shifted by shift·I) and the bounds into pb, no rows changed.
void load_problem(const Objective& objective, const Bounds& bounds, double shift, QpProblem& pb) noexcept;

}  // namespace vfix::detail
