// The fraction of a step along which the hard blocks' linear models hold (docs/cycle.md,
// "Verification"): the step of a solve whose row or cut budget ran out is shortened to it.
#include <algorithm>
#include <cmath>

#include "stages.hpp"

namespace vfix::detail {

namespace {

/// A model is broken when the step's value exceeds its bound by more than this many QP
/// feasibility tolerances (plus the solver's own slack, allowance.hpp): what a converged
/// solve leaves is never touched.
constexpr double kBrokenTolerances = 10.0;

/// Largest α ∈ [0, 1] with c0 + α(c1 − c0) ≤ bound, for a row that holds at α = 0 and is
/// broken at α = 1 (else 1: nothing to shorten, or a row the zero step breaks too).
double row_fraction(double c0, double c1, double bound, double slack) noexcept {
  if (!(c1 > bound + slack) || !(c0 <= bound)) return 1.0;
  return std::clamp((bound - c0) / (c1 - c0), 0.0, 1.0);
}

/// Largest α ∈ [0, 1] with ‖v0 + α(v1 − v0)‖ ≤ r, for a ball that holds at α = 0 and is
/// broken at α = 1 (the larger root of a convex quadratic in α).
double ball_fraction(const Vec3& v0, const Vec3& v1, int k, double r, double broken_above) noexcept {
  const double n0 = norm_k(v0, k);
  if (!(norm_k(v1, k) > broken_above) || !(n0 <= r)) return 1.0;
  double dd = 0.0, vd = 0.0;
  for (int i = 0; i < k; ++i) {
    const double d = v1[i] - v0[i];
    dd += d * d;
    vd += v0[i] * d;
  }
  const double root = (-vd + std::sqrt(std::max(0.0, vd * vd + dd * (r - n0) * (r + n0)))) / dd;
  return std::clamp(root, 0.0, 1.0);
}

/// The facet rows N v ≤ r_rows; only read when ‖v1‖ > r_rows (inside that ball every row holds).
double facets_fraction(const ConstraintBlock& blk, const BlockPlan& p, const Vec3& v1, double slack) noexcept {
  if (!(norm_k(v1, blk.dim) > p.r_rows + slack)) return 1.0;
  const FacetSet& N = *blk.facets;
  double alpha = 1.0;
  N.scan(v1, [&](int j, double c1) {
    // The common case: only broken rows need their value at Δq = 0.
    if (c1 > p.r_rows + slack) alpha = std::min(alpha, row_fraction(N.value(j, blk.a), c1, p.r_rows, slack));
  });
  return alpha;
}

/// The outer side (or the scalar bound) of one block in the form it is planned in.
double outer_fraction(const CycleWorkspace& cycle, const ConstraintBlock& blk, const BlockPlan& p, const Vec3& v1,
                      double slack) noexcept {
  switch (p.form) {
    case BlockForm::facets:
      return facets_fraction(blk, p, v1, slack);
    case BlockForm::cuts:
      return ball_fraction(blk.a, v1, blk.dim, p.r_eff, p.r_eff * (1.0 + cycle.config.exact_tolerance) + slack);
    case BlockForm::band:
      return row_fraction(p.u.dot(blk.a), p.u.dot(v1), p.r_eff, slack);
    case BlockForm::scalar:
      if (blk.shape == BlockShape::slab)
        return std::min(row_fraction(blk.a[0], v1[0], p.r_eff, slack), row_fraction(-blk.a[0], -v1[0], p.r_eff, slack));
      return row_fraction(blk.a[0], v1[0], p.r_eff, slack);
    case BlockForm::none:
      return 1.0;
  }
  return 1.0;
}

}  // namespace

double model_fraction(const CycleWorkspace& cycle, const VecX& dq) noexcept {
  // Each block's model is convex along the ray (a ball, rows, a shell's inner tangent row)
  // and holds at α = 0 unless the block is recovering, whose side is left to the verification.
  const double slack = kBrokenTolerances * cycle.config.qp_feasibility_tolerance + solver_slack(cycle.config.mode);
  double alpha = 1.0;
  for (int b : cycle.blocks.hard()) {
    const BlockPlan& p = cycle.blocks.plan_of(b);
    const ConstraintBlock& blk = cycle.blocks.block(b);
    const Vec3 v1 = cycle.blocks.value(b, dq);
    if (!p.recovering) alpha = std::min(alpha, outer_fraction(cycle, blk, p, v1, slack));
    if (blk.shape == BlockShape::shell && !p.inner_recovering && p.inner_eff > 0.0 &&
        !cycle.modes->inner_side_is_norm())
      alpha = std::min(alpha, row_fraction(-p.u.dot(blk.a), -p.u.dot(v1), -p.inner_eff, slack));
  }
  return alpha;
}

}  // namespace vfix::detail
