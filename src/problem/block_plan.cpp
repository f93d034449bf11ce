// The cycle's blocks and their per-cycle plan: form, radii, allowance (docs/cycle.md).
#include "block_plan.hpp"

#include <algorithm>
#include <span>
#include <stdexcept>
#include <string>

namespace vfix::detail {

namespace {

/// Largest facet value max_j N_jᵀa of a block with a facet set: its polytope gauge × r.
double facet_gauge(const ConstraintBlock& blk) noexcept {
  const FacetSet& N = *blk.facets;
  double gauge = -kInf;
  N.scan(blk.a, [&](int, double d) { gauge = std::max(gauge, d); });
  return gauge;
}

/// Turns a planar block into the coordinates its facet set is stated in, v_f = R(α) v: the
/// rows n_jᵀ v_f ≤ r are the polygon's, and ‖v_f‖ = ‖v‖ for every other use of the block.
void turn_to_facets(ConstraintBlock& blk) noexcept {
  const double c = blk.facet_turn[0], s = blk.facet_turn[1];
  if (blk.dim != 2 || (c == 1.0 && s == 0.0)) return;
  const double a0 = blk.a[0], a1 = blk.a[1];
  blk.a[0] = c * a0 - s * a1;
  blk.a[1] = s * a0 + c * a1;
  for (int j = 0; j < blk.B.cols(); ++j) {
    const double b0 = blk.B(0, j), b1 = blk.B(1, j);
    blk.B(0, j) = c * b0 - s * b1;
    blk.B(1, j) = s * b0 + c * b1;
  }
}

/// The planning slack of a block whose frame moved it by `moved` at q: the motion is forgiven
/// with the slack (the block must land inside after the step, feed-forward); a strict plan
/// (slack 0) forgives neither, so a frame too fast to follow is brought back as a violation.
double forgiven(double slack, double moved) noexcept { return slack > 0.0 ? slack + moved : slack; }

void check_block(const ConstraintBlock& blk, int dof, const std::string& who) {
  if (blk.dim < 1 || blk.dim > 3)
    throw std::invalid_argument(who + ": dim must be 1..3, got " + std::to_string(blk.dim));
  if (blk.B.cols() != dof) throw std::invalid_argument(who + ": B must have " + std::to_string(dof) + " columns");
  if ((blk.shape == BlockShape::halfspace || blk.shape == BlockShape::slab) && blk.dim != 1)
    throw std::invalid_argument(who + ": a halfspace or slab block must have dim 1");
  if (blk.facets && blk.facets->dim != blk.dim)
    throw std::invalid_argument(who + ": facet set of dim " + std::to_string(blk.facets->dim) + " for a block of dim " +
                                std::to_string(blk.dim));
}

}  // namespace

CycleBlocks::CycleBlocks(const std::vector<std::unique_ptr<Fixture>>& fixtures, const ToolState& s, int dof,
                         bool turn_facets)
    : fixtures_(&fixtures), dof_(dof), turn_facets_(turn_facets) {
  // Facet sets are immutable per fixture, so one linearization learns their sizes for good.
  first_block_.assign(fixtures.size() + 1, 0);
  motion_.assign(fixtures.size(), 0.0);
  for (std::size_t i = 0; i < fixtures.size(); ++i) {
    if (!fixtures[i]) throw std::invalid_argument("CycleSolver: fixture " + std::to_string(i) + " is null");
    const int count = fixtures[i]->block_count();
    if (count < 0 || count > 16)
      throw std::invalid_argument("CycleSolver: fixture " + std::to_string(i) + " ('" + fixtures[i]->label() +
                                  "') reports " + std::to_string(count) + " blocks; expected 0..16");
    first_block_[i + 1] = first_block_[i] + count;
  }
  const int nb = first_block_.back();
  blocks_.assign(static_cast<std::size_t>(nb), ConstraintBlock(dof));
  plan_.assign(static_cast<std::size_t>(nb), BlockPlan{});
  for (std::size_t i = 0; i < fixtures.size(); ++i) {
    const Fixture& fx = *fixtures[i];
    const int b0 = first_block_[i], count = first_block_[i + 1] - b0;
    if (count == 0) continue;
    fx.linearize(s, std::span<ConstraintBlock>(blocks_.data() + b0, static_cast<std::size_t>(count)));
    for (int b = b0; b < b0 + count; ++b) {
      const ConstraintBlock& blk = blocks_[static_cast<std::size_t>(b)];
      check_block(blk, dof,
                  "CycleSolver: fixture " + std::to_string(i) + " ('" + fx.label() + "', " +
                      std::string(fx.type_name()) + ") block " + std::to_string(b - b0));
      BlockPlan& p = plan_[static_cast<std::size_t>(b)];
      p.hard = fx.options().role == FixtureRole::hard;
      p.facet_offset = facet_total_;
      if (blk.facets) facet_total_ += blk.facets->count();
      if (p.hard) hard_.push_back(b);
    }
  }
  live_ = hard_;
}

void CycleBlocks::leave_out(std::span<const std::uint8_t> out) noexcept {
  out_ = out;
  live_.clear();  // capacity: hard_.size(); the order of hard_
  for (std::size_t f = 0; f + 1 < first_block_.size(); ++f)
    for (int b = first_block_[f]; b < first_block_[f + 1] && !out[f]; ++b)
      if (plan_[static_cast<std::size_t>(b)].hard) live_.push_back(b);
}

bool CycleBlocks::linearize(const ToolState& s, const FrameView& frames) noexcept {
  const auto& fixtures = *fixtures_;
  for (std::size_t i = 0; i < fixtures.size(); ++i) {
    const int b0 = first_block_[i], count = first_block_[i + 1] - b0;
    if (count == 0 || (!out_.empty() && out_[i])) continue;
    fixtures[i]->linearize(frames.next(static_cast<int>(i), s, FrameView::Slot::before),
                           std::span<ConstraintBlock>(blocks_.data() + b0, static_cast<std::size_t>(count)));
    for (int b = b0; b < b0 + count; ++b) {
      ConstraintBlock& blk = blocks_[static_cast<std::size_t>(b)];
      blk.fixture = static_cast<int>(i);
      if (turn_facets_ && blk.facets) turn_to_facets(blk);
      const int k = blk.dim;
      if (!blk.a.head(k).allFinite() || !blk.B.topRows(k).allFinite() || !std::isfinite(blk.radius) ||
          !std::isfinite(blk.inner))
        return false;
    }
  }
  return true;
}

PlanVerdict CycleBlocks::plan(const CycleConfig& config, double slack, bool hold_gauge) noexcept {
  // A block outside its form by more than `slack` is recovering (see docs/cycle.md); one
  // outside by less (the second-order overshoot of the last step, normally) keeps its form and
  // is simply moved back in by the rows, unless that turns out infeasible (near_outside).
  // hold_gauge (the re-plan after that): a facet block outside its polytope but inside the
  // ball the polytope is stated to lie in gets its rows at its current gauge instead — not
  // further out in any facet direction — so that its own overshoot alone does not make the
  // stack infeasible (the verification still bounds the true residual).
  PlanVerdict verdict;
  for (int b : live_) {
    BlockPlan& p = plan_[static_cast<std::size_t>(b)];
    p.recovering = false;
    p.inner_recovering = false;
    p.allowance = 0.0;
    switch (blocks_[static_cast<std::size_t>(b)].shape) {
      case BlockShape::ball:
        plan_round(config, b, slack, hold_gauge, verdict);
        break;
      case BlockShape::shell:
        plan_round(config, b, slack, hold_gauge, verdict);
        plan_shell_inner(config, b, slack, verdict);
        break;
      case BlockShape::halfspace:
      case BlockShape::slab:
        plan_scalar(config, b, slack, verdict);
        break;
    }
    verdict.any_recovering = verdict.any_recovering || p.recovering || p.inner_recovering;
  }
  return verdict;
}

void CycleBlocks::plan_round(const CycleConfig& config, int b, double slack, bool hold_gauge,
                             PlanVerdict& verdict) noexcept {
  const ConstraintBlock& blk = blocks_[static_cast<std::size_t>(b)];
  BlockPlan& p = plan_[static_cast<std::size_t>(b)];
  const double tol = config.qp_feasibility_tolerance;
  const double r = std::max(blk.radius, 0.0);
  const double rate = blk.recovery_step > 0.0 ? blk.recovery_step : kInf;
  const double na = norm_k(blk.a, blk.dim);
  const double moved = motion_of(b);
  slack = forgiven(slack, moved);
  p.metric0 = na;
  const bool facets = polyhedral(blk, config);
  if (facets && p.cos_of != blk.facets) {
    p.cos_of = blk.facets;
    p.cos_coverage = std::cos(blk.facets->coverage_angle);
  }
  const double cos_t = facets ? p.cos_coverage : 1.0;
  const double r_rows = (facets && blk.conservative) ? r * cos_t : r;
  p.r_target = r_rows;  // the polytope {Nv ≤ r_rows} contains the ball of radius r_rows
  bool outside;
  double gauge = -kInf;
  if (facets) {
    // Outside the polytope but inside the ball it is stated to lie in (r_rows / cos θ):
    // within the form's tolerance, so not recovering; its rows move it back in. (This
    // matters for fixtures whose block basis turns with the state, as the port RCM's:
    // last cycle's vertex at r/cos θ is this cycle's facet direction.)
    const bool beyond_ball = na > r_rows / cos_t + tol + slack;
    // Inside the ball of radius r_rows no facet is above it: the gauge only matters beyond,
    // and there only to plan a block outside that outer ball or to hold it at its gauge.
    const bool beyond_inscribed = !facets_cannot_exceed(blk.a, blk.dim, r_rows);
    if (beyond_inscribed && (beyond_ball || hold_gauge)) gauge = facet_gauge(blk);
    outside = gauge > r_rows + tol + slack && beyond_ball;
    // Whether it is near outside is left to near_outside(): only an infeasible solve asks.
  } else {
    outside = na > r * (1.0 + config.exact_tolerance) + tol + slack;
    verdict.near_outside = verdict.near_outside || na > r * (1.0 + config.exact_tolerance) + tol;
  }
  p.form = form_in_use(blk, config, outside);
  p.recovering = outside;
  p.r_eff = outside ? std::max(p.r_target, na - moved - rate) : r;
  p.r_rows = p.r_eff;
  if (p.form == BlockForm::facets) {
    p.r_rows = hold_gauge ? std::max(r_rows, gauge) : r_rows;
    verdict.gauge_held = verdict.gauge_held || p.r_rows > r_rows;
  }
  p.allowance = block_allowance(p.form, p.r_eff, blk, config, cos_t);
}

bool CycleBlocks::near_outside(const CycleConfig& config, const PlanVerdict& verdict) const noexcept {
  if (verdict.near_outside) return true;
  // A facet block is near outside when a facet is above r_rows (the blocks are as planned).
  for (int b : live_) {
    const ConstraintBlock& blk = blocks_[static_cast<std::size_t>(b)];
    const BlockPlan& p = plan_[static_cast<std::size_t>(b)];
    if ((blk.shape != BlockShape::ball && blk.shape != BlockShape::shell) || !polyhedral(blk, config)) continue;
    if (!facets_cannot_exceed(blk.a, blk.dim, p.r_target) &&
        facet_gauge(blk) > p.r_target + config.qp_feasibility_tolerance)
      return true;
  }
  return false;
}

void CycleBlocks::plan_shell_inner(const CycleConfig& config, int b, double slack, PlanVerdict& verdict) noexcept {
  const ConstraintBlock& blk = blocks_[static_cast<std::size_t>(b)];
  BlockPlan& p = plan_[static_cast<std::size_t>(b)];
  const double tol = config.qp_feasibility_tolerance;
  const double rate = blk.recovery_step > 0.0 ? blk.recovery_step : kInf;
  const double inner = std::max(blk.inner, 0.0);
  const double na = p.metric0;
  const double moved = motion_of(b);
  slack = forgiven(slack, moved);
  p.u.setZero();
  if (na > 0.0)
    for (int i = 0; i < blk.dim; ++i) p.u[i] = blk.a[i] / na;
  verdict.near_outside = verdict.near_outside || (inner > 0.0 && na < inner - tol);
  if (inner > 0.0 && na < inner - tol - slack) {
    p.inner_recovering = true;
    p.inner_eff = std::min(inner, na + moved + rate);
  } else {
    p.inner_eff = inner;
  }
}

void CycleBlocks::plan_scalar(const CycleConfig& config, int b, double slack, PlanVerdict& verdict) noexcept {
  const ConstraintBlock& blk = blocks_[static_cast<std::size_t>(b)];
  BlockPlan& p = plan_[static_cast<std::size_t>(b)];
  const double tol = config.qp_feasibility_tolerance;
  const double r = std::max(blk.radius, 0.0);
  const double rate = blk.recovery_step > 0.0 ? blk.recovery_step : kInf;
  const double m0 = blk.shape == BlockShape::slab ? std::abs(blk.a[0]) : blk.a[0];
  const double moved = motion_of(b);
  slack = forgiven(slack, moved);
  p.metric0 = m0;
  p.form = form_in_use(blk, config, false);
  p.r_target = r;
  verdict.near_outside = verdict.near_outside || m0 > r + tol;
  p.recovering = m0 > r + tol + slack;
  p.r_eff = p.recovering ? std::max(r, m0 - moved - rate) : r;
  p.r_rows = p.r_eff;
}

Vec3 CycleBlocks::value(int b, const VecX& x) const noexcept {
  const ConstraintBlock& blk = blocks_[static_cast<std::size_t>(b)];
  // Column by column, three rows at once: each row's sum in the order a_r + Σ_j B_rj x_j.
  Vec3 v = blk.a;
  for (int j = 0; j < dof_; ++j) v += x[j] * blk.B.col(j);
  for (int r = blk.dim; r < 3; ++r) v[r] = 0.0;
  return v;
}

double CycleBlocks::metric(int b, const Vec3& v) const noexcept {
  const ConstraintBlock& blk = blocks_[static_cast<std::size_t>(b)];
  switch (blk.shape) {
    case BlockShape::ball:
    case BlockShape::shell:
      return norm_k(v, blk.dim);
    case BlockShape::halfspace:
      return v[0];
    case BlockShape::slab:
      return std::abs(v[0]);
  }
  return 0.0;
}

double CycleBlocks::fixture_allowance(int f) const noexcept {
  double allow = 0.0;
  for (int b = first_block_[static_cast<std::size_t>(f)]; b < first_block_[static_cast<std::size_t>(f) + 1]; ++b)
    allow = std::max(allow, plan_[static_cast<std::size_t>(b)].allowance);
  return allow;
}

}  // namespace vfix::detail
