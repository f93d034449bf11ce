// The objective and the bounds of Eq. (1) for one cycle.
#include "qp_assembly.hpp"

#include <algorithm>

#include "limit_damper.hpp"
#include "task_conditioning.hpp"

namespace vfix::detail {

namespace {

/// Weight of a joint's forced return, relative to the objective's largest curvature, when the
/// bounds are relaxed: large enough to dominate the operator's terms, small enough to keep
/// the Hessian well conditioned.
constexpr double kForcedReturnWeight = 1e3;

/// Beyond this many times the farthest the tool can move in one cycle, only the direction
/// of the operator's input matters.
constexpr double kInputReach = 1e3;

double largest_curvature(const MatX& H, int n) noexcept {
  double h = 1.0;
  for (int i = 0; i < n; ++i) h = std::max(h, H(i, i));
  return h;
}

double input_scale(const Eigen::Ref<const Matrix3X>& Jv, const Eigen::Ref<const Matrix3X>& Jw, const OperatorInput& in,
                   const Bounds& bounds) noexcept {
  // A finite but absurd wanted motion (1e300 m per cycle, ±DBL_MAX) would overflow g and the
  // QP's iterates, and the cycle would hold. Beyond kInputReach times the farthest the tool
  // can move in one cycle (Σ‖J_k‖·max|Δq_k| over the increment bounds), it is scaled down to
  // that; one factor for both parts keeps the ratio of translation to rotation. Ordinary
  // inputs are left exactly as they are.
  // Largest entries, not norms: ‖(DBL_MAX, DBL_MAX, 0)‖ overflows.
  const double lin = in.linear.cwiseAbs().maxCoeff(), ang = in.angular.cwiseAbs().maxCoeff();
  // The reach by the columns' largest entries is at most the reach by their norms, in floating
  // point as well (rounding is monotone, and √(x²) is |x|): an input within it is ordinary,
  // and the norms' square roots are not needed.
  double low_v = 0.0, low_w = 0.0;
  for (int k = 0; k < static_cast<int>(Jv.cols()); ++k) {
    const double step = std::max(std::abs(bounds.lb[k]), std::abs(bounds.ub[k]));
    low_v += Jv.col(k).cwiseAbs().maxCoeff() * step;
    low_w += Jw.col(k).cwiseAbs().maxCoeff() * step;
  }
  if (lin <= kInputReach * low_v && ang <= kInputReach * low_w) return 1.0;
  double reach_v = 0.0, reach_w = 0.0;
  for (int k = 0; k < static_cast<int>(Jv.cols()); ++k) {
    const double step = std::max(std::abs(bounds.lb[k]), std::abs(bounds.ub[k]));
    reach_v += Jv.col(k).norm() * step;
    reach_w += Jw.col(k).norm() * step;
  }
  double scale = 1.0;
  if (reach_v > 0.0 && lin > kInputReach * reach_v) scale = std::min(scale, kInputReach * reach_v / lin);
  if (reach_w > 0.0 && ang > kInputReach * reach_w) scale = std::min(scale, kInputReach * reach_w / ang);
  return scale;
}

void add_soft_block(const ConstraintBlock& blk, double w2, Objective& objective) noexcept {
  // Each soft block contributes w·Σ_rows (cᵣᵀB Δq + eᵣ)² with rows chosen by shape.
  const int k = blk.dim;
  switch (blk.shape) {
    case BlockShape::ball:
    case BlockShape::slab:
      for (int r = 0; r < k; ++r) add_weighted_term(blk, Vec3::Unit(r), blk.a[r], w2, objective.H, objective.g);
      break;
    case BlockShape::halfspace:  // w(v − r)² when violated
      if (blk.a[0] > blk.radius)
        add_weighted_term(blk, Vec3::UnitX(), blk.a[0] - blk.radius, w2, objective.H, objective.g);
      break;
    case BlockShape::shell: {
      const double na = norm_k(blk.a, k);
      if (na > 0.0) {
        Vec3 u = Vec3::Zero();
        for (int i = 0; i < k; ++i) u[i] = blk.a[i] / na;
        add_weighted_term(blk, u, na - 0.5 * (blk.inner + blk.radius), w2, objective.H, objective.g);  // w(ûᵀv − mid)²
      }
      break;
    }
  }
}

/// The operator terms' largest curvature in the joint metric, max_k H_kk/W_k (1 without one).
double largest_metric_curvature(const JointMetric& metric, const Objective& objective) noexcept {
  double s = 0.0;
  for (int k = 0; k < metric.dof(); ++k) s = std::max(s, objective.H(k, k) * metric.inverse_weight(k));
  return s > 0.0 ? s : 1.0;  // no operator term: the metric alone picks the step
}

/// The curvature the regularization is scaled by: the task's along its weakest translational
/// direction, 2·c_p·(σ·dt)² in the metric with σ = max(σ_min, σ_t) (σ_t the damping's
/// threshold, below which the damping decides), so that ε costs that direction about the
/// fraction ε of its motion. Scaled to the largest curvature instead, it cost
/// ε·(σ_max/σ_min)²: 0.18 % of the plane-VF test's in-plane motion at ε = 10⁻⁷.
double regularization_scale(const JointMetric& metric, const CycleConfig& config, const Objective& objective) noexcept {
  const TaskConditioning& c = objective.conditioning;
  const double sigma = std::max(c.sigma_min, config.singular_threshold * c.sigma_max) * config.dt;
  if (config.position_weight > 0.0 && sigma > 0.0) return 2.0 * config.position_weight * sigma * sigma;
  return largest_metric_curvature(metric, objective);
}

/// The damped-least-squares term of the weak direction u alone: λ²·s·α², α the step's
/// component along u's right singular vector in the metric, α = uᵀJ_vΔq/(σ_min·dt). Damping
/// every direction instead (λ²·s·Σ W_k Δq_k²) cut the other weak directions as well: from the
/// stretched retinal robot a 1 mm/s z motion reached the tip at 9.7 %.
void add_singular_damping(const Eigen::Ref<const Matrix3X>& Jv, const CycleConfig& config, double s,
                          Objective& objective) noexcept {
  const TaskConditioning& c = objective.conditioning;
  const double sigma = c.sigma_min * config.dt;
  if (c.damping == 0.0 || !(sigma > 0.0)) return;
  const double w = 2.0 * c.damping * s / (sigma * sigma);
  const int n = static_cast<int>(Jv.cols());
  for (int i = 0; i < n; ++i) {
    const double ri = c.weak_direction.dot(Jv.col(i));
    for (int j = 0; j < n; ++j) objective.H(i, j) += w * ri * c.weak_direction.dot(Jv.col(j));
  }
}

/// λ₀² (`damping`), which keeps a singular or redundant Hessian positive definite. With the
/// joint metric on it is applied in the metric's proportions, λ₀²·W_k/max W, so it adds to the
/// metric term instead of competing with it: as λ₀²·I it moved the lift/insertion split of a
/// z step off the metric's ratio W₆/W₃ by 1.4·10⁻⁴.
void add_fixed_damping(const JointMetric& metric, const CycleConfig& config, MatX& H) noexcept {
  const bool in_metric = config.regularization > 0.0;
  for (int k = 0; k < metric.dof(); ++k) H(k, k) += config.damping * (in_metric ? metric.relative_weight(k) : 1.0);
}

/// The secondary objective: ε·s_ε·Σ W_k(Δq_k − Δq°_k)² (least joint motion in the metric,
/// toward the posture target) plus the damping of the weak direction, scaled by the operator
/// terms' largest curvature in the metric.
void add_joint_regularization(const Eigen::Ref<const Matrix3X>& Jv, const JointMetric& metric,
                              const CycleConfig& config, const Eigen::Ref<const VecX>& q,
                              Objective& objective) noexcept {
  if (config.regularization == 0.0 && objective.conditioning.damping == 0.0) return;  // off: Eq. (1) as it was
  const double eps = config.regularization * regularization_scale(metric, config, objective);
  add_singular_damping(Jv, config, largest_metric_curvature(metric, objective), objective);
  for (int k = 0; k < metric.dof(); ++k) {
    const double w = 2.0 * metric.weight(k) * eps;
    objective.H(k, k) += w;
    objective.g[k] -= w * metric.posture_step(k, q[k]);
  }
}

}  // namespace

bool build_bounds(const RobotModel& model, const CycleConfig& config, const Eigen::Ref<const VecX>& q, bool relax,
                  Bounds& bounds, Objective& objective) noexcept {
  // The bound is clamped into [−step, step], so the box is never empty.
  bool outside = false;
  VecX& lb = bounds.lb;
  VecX& ub = bounds.ub;
  const int n = model.dof();
  for (int k = 0; k < n; ++k) {
    const double step = model.velocity_limits()[k] * config.velocity_scale * config.dt;
    const double lo = model.lower_limits()[k] - q[k];
    const double hi = model.upper_limits()[k] - q[k];
    const double zone = limit_zone_width(model.lower_limits()[k], model.upper_limits()[k], config.limit_zone);
    lb[k] = std::clamp(std::max(-damped_approach(step, -lo, zone), lo), -step, step);
    ub[k] = std::clamp(std::min(damped_approach(step, hi, zone), hi), -step, step);
    // relax: the return becomes a heavily weighted objective term w(Δq_k − forced_k)², so
    // the joint comes back as fast as the hard fixtures let it.
    double forced = 0.0;
    if (lo > 0.0) {
      outside = true;
      forced = lb[k];
      if (relax) lb[k] = 0.0;
    }
    if (hi < 0.0) {
      outside = true;
      forced = ub[k];
      if (relax) ub[k] = 0.0;
    }
    if (relax && forced != 0.0) {
      const double w = kForcedReturnWeight * largest_curvature(objective.H, n);
      objective.H(k, k) += w;
      objective.g[k] -= w * forced;
    }
    if (lb[k] > ub[k]) lb[k] = ub[k];  // limits narrower than nothing: pin (rounding)
  }
  return outside;
}

void add_weighted_term(const ConstraintBlock& block, const Vec3& c, double e, double w, MatX& H, VecX& g) noexcept {
  const int k = block.dim;
  const int n = static_cast<int>(block.B.cols());
  for (int i = 0; i < n; ++i) {
    double ri = 0.0;
    for (int r = 0; r < k; ++r) ri += c[r] * block.B(r, i);
    g[i] += w * ri * e;
    for (int j = 0; j < n; ++j) {
      double rj = 0.0;
      for (int r = 0; r < k; ++r) rj += c[r] * block.B(r, j);
      H(i, j) += w * ri * rj;
    }
  }
}

void build_objective(const ToolState& s, const OperatorInput& input, const CycleConfig& config,
                     const std::vector<std::unique_ptr<Fixture>>& fixtures, const CycleBlocks& blocks,
                     const Bounds& bounds, const JointMetric& metric, const Eigen::Ref<const VecX>& q,
                     Objective& objective) noexcept {
  // Σ c‖JΔq − Δx^d‖² + joint terms + soft terms: H = 2Σ cJᵀJ + 2ε·s_εW + 2λ²s·ppᵀ + λ₀²W/max W + 2Σ w BᵀB
  // (p = J_vᵀu/(σ_min·dt), u the weak direction; λ₀²I without the metric),
  // g = −2Σ cJᵀΔx^d − 2ε·s_εWΔq° + 2Σ w Bᵀa.
  MatX& H = objective.H;
  VecX& g = objective.g;
  const int n = static_cast<int>(s.jacobian.cols());
  const auto Jv = s.jacobian.topRows<3>();
  const auto Jw = s.jacobian.bottomRows<3>();
  const double cp = 2.0 * config.position_weight, cr = 2.0 * config.orientation_weight;
  const double input_factor = input_scale(Jv, Jw, input, bounds);
  const Vec3 dx = input_factor * input.linear, dw = input_factor * input.angular;
  for (int i = 0; i < n; ++i) {
    for (int j = i; j < n; ++j) {
      const double h = cp * Jv.col(i).dot(Jv.col(j)) + cr * Jw.col(i).dot(Jw.col(j));
      H(i, j) = h;
      H(j, i) = h;
    }
    g[i] = -cp * Jv.col(i).dot(dx) - cr * Jw.col(i).dot(dw);
  }
  objective.conditioning = analyze_conditioning(Jv, metric, config);
  add_joint_regularization(Jv, metric, config, q, objective);
  add_fixed_damping(metric, config, H);
  for (std::size_t f = 0; f < fixtures.size(); ++f) {
    if (fixtures[f]->options().role != FixtureRole::soft) continue;
    const double w2 = 2.0 * fixtures[f]->options().weight;
    for (int b = blocks.first_block(static_cast<int>(f)); b < blocks.first_block(static_cast<int>(f) + 1); ++b)
      add_soft_block(blocks.block(b), w2, objective);
  }
}

void load_problem(const Objective& objective, const Bounds& bounds, double shift, QpProblem& pb) noexcept {
  const int n = static_cast<int>(objective.g.size());
  pb.n = n;
  pb.p = 0;
  pb.H.topLeftCorner(n, n) = objective.H;
  if (shift != 0.0)
    for (int i = 0; i < n; ++i) pb.H(i, i) += shift;
  pb.g.head(n) = objective.g;
  pb.lb.head(n) = bounds.lb;
  pb.ub.head(n) = bounds.ub;
}

}  // namespace vfix::detail
