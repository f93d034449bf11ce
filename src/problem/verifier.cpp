// The independent verification of the step by forward kinematics, the second-order
// corrections and the halvings (docs/cycle.md, "Verification").
#include <algorithm>
#include <cmath>
#include <span>

#include "stages.hpp"

namespace vfix::detail {

namespace {

/// Increment-limit slack of the check, relative to the increment (rounding of the bounds).
constexpr double kIncrementSlack = 1e-9;
/// Absolute floor of the limit checks' slack.
constexpr double kAbsoluteSlack = 1e-15;
/// Position-limit slack relative to |q| (rounding of q + Δq).
constexpr double kPositionSlack = 1e-12;
/// Tightening passes: blocks beyond their radius, then any with an error near their bound,
/// then near-active blocks by the fixture's excess.
constexpr int kTightenPasses = 3;
/// A shortened step aims the failing residual's rise at this fraction of the room below its
/// limit (the rest covers the error of the growth model).
constexpr double kShortenTarget = 0.9;
/// Bounds of the measured growth exponent: linear (the bound of a convex rise) to quartic.
constexpr double kMinGrowth = 1.0, kMaxGrowth = 4.0;
/// The shortest fraction of the last try that one shortening takes.
constexpr double kMinShortening = 1e-3;

}  // namespace

Verifier::Verifier(int dof, int most_blocks_per_fixture, StepNormBound& step_norm)
    : step_norm_(&step_norm),
      after_(static_cast<std::size_t>(most_blocks_per_fixture), ConstraintBlock(dof)),
      q_next_(VecX::Zero(dof)),
      dq_full_(VecX::Zero(dof)) {}

bool Verifier::check_limits(CycleWorkspace& cycle, const Eigen::Ref<const VecX>& q) noexcept {
  // Increment limits, and position limits (or not worse when already outside).
  const CycleConfig& cfg = cycle.config;
  VecX& dq = cycle.dq;
  for (int k = 0; k < cycle.n; ++k) {
    const double step = cycle.model.velocity_limits()[k] * cfg.velocity_scale * cfg.dt;
    // The solvers meet the box only to their tolerances (some relative to the problem's
    // scale), which can exceed the slack below on the increment of a slow joint: the box is
    // a promise to the hardware, so the step is projected onto the box the problem was
    // solved in. Every check below (limits, ‖Δq‖, each hard fixture by FK) is made on the
    // projected step.
    dq[k] = std::clamp(dq[k], cycle.bounds.lb[k], cycle.bounds.ub[k]);
    const double slack = kIncrementSlack * step + kAbsoluteSlack;
    if (std::abs(dq[k]) > step + slack) return false;
    const double qn = q[k] + dq[k];
    const double lo = cycle.model.lower_limits()[k], hi = cycle.model.upper_limits()[k];
    const double pos_slack = kPositionSlack * std::max(1.0, std::abs(qn)) + slack;
    if ((qn < lo - pos_slack && qn < q[k] - pos_slack) || (qn > hi + pos_slack && qn > q[k] + pos_slack)) return false;
  }
  return true;
}

Verifier::Verdict Verifier::check(CycleWorkspace& cycle, const Eigen::Ref<const VecX>& q) noexcept {
  CycleResult& res = cycle.result;
  if (!cycle.dq.allFinite()) return {CycleStatus::solver_failure, 0.0};
  if (!check_limits(cycle, q)) {
    res.failed_fixture = kJointLimits;
    return {CycleStatus::verification_failed, 0.0};
  }
  const double norm_limit = cycle.step_norm * (1.0 + cycle.config.exact_tolerance) + kAbsoluteSlack;
  if (cycle.step_norm > 0.0 && cycle.dq.norm() > norm_limit) {
    res.failed_fixture = kStepNormBound;
    return {CycleStatus::verification_failed, 0.0};
  }
  q_next_ = q + cycle.dq;
  cycle.probe.probe(q_next_, res.after);
  cycle.frames.express_after(res.after);
  // Hard fixtures: within the acceptance threshold of the form in use, or — for a fixture
  // that was violated beyond it — not worse than before.
  for (std::size_t f = 0; f < cycle.fixtures.size(); ++f) {
    const double t =
        cycle.fixtures[f]->residual(cycle.frames.next(static_cast<int>(f), res.after, FrameView::Slot::after));
    res.residuals[f] = t;
    if (t <= 0.0) continue;  // satisfied: within every threshold (each is > 0)
    if (cycle.fixtures[f]->options().role != FixtureRole::hard) continue;
    const double threshold = acceptance_threshold(cycle.blocks.fixture_allowance(static_cast<int>(f)), cycle.config);
    const double limit = std::max(threshold, res.residuals_before[f]);
    if (!std::isfinite(t) || t > limit) {
      res.failed_fixture = static_cast<int>(f);
      return {CycleStatus::verification_failed, std::isfinite(t) ? t - limit : kInf};
    }
  }
  return {CycleStatus::ok, 0.0};
}

bool Verifier::tighten(CycleWorkspace& cycle, int f, double by) noexcept {
  // The step's linear prediction v = a + BΔq met the bounds, the true residual does not: the
  // second-order terms. Measure them per block — the fixture linearized again at the state
  // after the step gives the true task vector, whose norm (basis-independent) or value is
  // compared with the prediction's — and move each block's bound inside the prediction by
  // that error plus half the verification slack, so that the re-solve lands inside. If no
  // block shows such an error (the excess has another cause), every near-active block is
  // tightened by twice the fixture's excess instead.
  if (!(by < kInf)) return false;
  const int b0 = cycle.blocks.first_block(f), count = cycle.blocks.first_block(f + 1) - b0;
  if (count <= 0) return false;
  cycle.frames.express_after_jacobian(cycle.result.after);
  cycle.fixtures[static_cast<std::size_t>(f)]->linearize(
      cycle.frames.next(f, cycle.result.after, FrameView::Slot::after),
      std::span<ConstraintBlock>(after_.data(), static_cast<std::size_t>(count)));
  bool any = false;
  for (int pass = 0; pass < kTightenPasses && !any; ++pass)
    for (int i = 0; i < count; ++i)
      any = tighten_block(cycle, b0 + i, after_[static_cast<std::size_t>(i)], pass, by) || any;
  return any;
}

bool Verifier::tighten_block(CycleWorkspace& cycle, int b, const ConstraintBlock& after, int pass, double by) noexcept {
  BlockPlan& p = cycle.blocks.plan_of(b);
  if (!p.hard || p.form == BlockForm::none) return false;
  const ConstraintBlock& blk = cycle.blocks.block(b);
  const double margin = 0.5 * (cycle.config.verify_tolerance + cycle.config.second_order_tolerance);
  const int k = blk.dim;
  const Vec3 v = cycle.blocks.value(b, cycle.dq);
  const double t_norm = norm_k(after.a, k), p_norm = norm_k(v, k);
  bool any = false;
  // Inner side of a shell: true radius below the prediction.
  if (blk.shape == BlockShape::shell && p.inner_eff > 0.0) {
    const double pred_in = cycle.modes->inner_side_is_norm() ? p_norm : p.u.dot(v);
    const double e_in = pass < 2 ? pred_in - t_norm : 2.0 * by;
    if (e_in > 0.0 && (pass > 0 || t_norm < std::max(blk.inner, 0.0))) {
      const double in_new = std::max(p.inner_eff, pred_in) + e_in + margin;
      if (in_new < p.r_eff) {
        p.inner_eff = in_new;
        any = true;
      }
    }
  }
  // Outer side (ball, shell), or the scalar bound.
  double pred, truth;
  if (blk.shape == BlockShape::halfspace) {
    pred = v[0];
    truth = after.a[0];
  } else if (blk.shape == BlockShape::slab) {
    pred = std::abs(v[0]);
    truth = std::abs(after.a[0]);
  } else if (p.form == BlockForm::band) {
    // The band bounds ûᵀv, blind to the radial growth d²/2R of a tangential step d: if
    // that is what failed, this block falls back to its exact form (cutting planes).
    if (pass == 0 && t_norm <= blk.radius) return any;
    const double e2 = std::max(0.0, t_norm - p_norm);
    p.form = BlockForm::cuts;
    p.r_eff = std::max(p.r_eff - e2 - margin, p.inner_eff > 0.0 ? p.inner_eff : 0.0);
    p.r_rows = p.r_eff;
    return true;
  } else {
    pred = p_norm;
    truth = t_norm;
  }
  const double e = pass < 2 ? truth - pred : 2.0 * by;
  if (!(e > 0.0)) return any;
  double bound = p.r_eff, pred_rows = pred;
  if (p.form == BlockForm::facets) {
    bound = p.r_rows;
    pred_rows = -kInf;
    const auto& N = blk.facets->directions;
    for (int j = 0; j < N.cols(); ++j) {
      double d = 0.0;
      for (int r = 0; r < k; ++r) d += N(r, j) * v[r];
      pred_rows = std::max(pred_rows, d);
    }
  }
  // pass 0: only blocks whose true value is beyond their radius; pass 1: any with an
  // error that are near their bound; pass 2: near-active blocks by the excess.
  if (pass == 0 && truth <= blk.radius) return any;
  if (pass > 0 && pred_rows < bound - e - margin) return any;
  const double b_new = std::min(bound, pred_rows) - e - margin;
  if (blk.shape != BlockShape::halfspace && b_new <= 0.0) return any;
  if (p.form == BlockForm::facets)
    p.r_eff = p.r_rows > 0.0 ? p.r_eff * (b_new / p.r_rows) : b_new;
  else
    p.r_eff = b_new;
  p.r_rows = b_new;
  return true;
}

CycleStatus Verifier::correct(CycleWorkspace& cycle, const Eigen::Ref<const VecX>& q, Verdict& verdict) noexcept {
  CycleResult& res = cycle.result;
  for (int c = 0; verdict.status == CycleStatus::verification_failed && res.failed_fixture >= 0 &&
                  c < cycle.config.verify_corrections;
       ++c) {
    if (!tighten(cycle, res.failed_fixture, verdict.excess)) break;
    ++res.corrections;
    dq_full_ = cycle.dq;  // the step that failed: shortened below if the correction fails
    const int failed = res.failed_fixture;
    const auto solve_start = Clock::now();
    CycleStatus st = cycle.modes->resolve(cycle);
    if (st == CycleStatus::ok) st = step_norm_->enforce(cycle);
    cycle.log.time_since(solve_start);
    res.solve_time_s = cycle.log.seconds();
    if (st != CycleStatus::ok) {
      // The tightened problem has no solution (the excess ate the room left by the other
      // fixtures): not a conflict of the stack, so go back to the failed step and shorten it.
      cycle.dq = dq_full_;
      res.failed_fixture = failed;
      res.conflicting.clear();
      verdict.status = CycleStatus::verification_failed;
      break;
    }
    shorten_to_model(cycle);
    verdict = check(cycle, q);
  }
  return verdict.status;
}

Verifier::Try Verifier::failed_try(const CycleWorkspace& cycle, const Verdict& verdict, double alpha) noexcept {
  const int f = cycle.result.failed_fixture;
  Try t;
  t.fixture = f;
  t.alpha = alpha;
  if (f < 0 || !(verdict.excess < kInf)) return t;
  const double before = cycle.result.residuals_before[static_cast<std::size_t>(f)];
  const double limit = std::max(acceptance_threshold(cycle.blocks.fixture_allowance(f), cycle.config), before);
  t.room = limit - before;
  t.rise = verdict.excess + t.room;
  return t;
}

double Verifier::next_shortening(const Try& older, const Try& last) noexcept {
  // The rise of the failing residual above its value at q grows like α^p along the step
  // (p = 2 for the second-order terms the corrections could not remove), p measured from the
  // last two tries of the same fixture; the next try is the fraction at which that predicts
  // kShortenTarget of the room, and at most half the last.
  if (!(last.room > 0.0) || !(last.rise > last.room) || older.fixture != last.fixture || !(older.rise > last.rise))
    return 0.5;
  const double p =
      std::clamp(std::log(older.rise / last.rise) / std::log(older.alpha / last.alpha), kMinGrowth, kMaxGrowth);
  return std::clamp(std::pow(kShortenTarget * last.room / last.rise, 1.0 / p), kMinShortening, 0.5);
}

CycleStatus Verifier::shorten(CycleWorkspace& cycle, const Eigen::Ref<const VecX>& q, Verdict verdict) noexcept {
  // Shorter steps along the same direction (see CycleConfig::verify_halvings): the first
  // halves the step, the next ones follow next_shortening. Each one is verified in full, so a
  // pass is as safe as the full step's would have been.
  CycleResult& res = cycle.result;
  if (verdict.status != CycleStatus::verification_failed || res.failed_fixture < 0 || cycle.config.verify_halvings <= 0)
    return verdict.status;
  dq_full_ = cycle.dq;
  Try older, last = failed_try(cycle, verdict, 1.0);
  while (verdict.status == CycleStatus::verification_failed && res.failed_fixture >= 0 &&
         res.halvings < cycle.config.verify_halvings) {
    const double alpha = last.alpha * (res.halvings == 0 ? 0.5 : next_shortening(older, last));
    ++res.halvings;
    cycle.dq = alpha * dq_full_;
    verdict = check(cycle, q);
    older = last;
    last = failed_try(cycle, verdict, alpha);
  }
  return verdict.status;
}

void Verifier::shorten_to_model(CycleWorkspace& cycle) noexcept {
  // A solve cut short by its budget leaves a step that breaks the model to first order,
  // which neither the corrections (no second-order error to measure) nor a few halvings
  // repair; along the step the model holds up to some α > 0 (it holds at Δq = 0).
  const double alpha = model_fraction(cycle, cycle.dq);
  if (alpha < 1.0) cycle.dq *= alpha;
}

CycleStatus Verifier::run(CycleWorkspace& cycle, const Eigen::Ref<const VecX>& q) noexcept {
  shorten_to_model(cycle);
  Verdict verdict = check(cycle, q);
  correct(cycle, q, verdict);
  return shorten(cycle, q, verdict);
}

}  // namespace vfix::detail
