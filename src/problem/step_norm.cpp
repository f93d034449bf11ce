// The ‖Δq‖ bound (CycleConfig::step_norm_max) by the shifted-Hessian root.
#include <algorithm>

#include "conflicts.hpp"
#include "stages.hpp"

namespace vfix::detail {

namespace {

/// A step this much shorter than the bound is close enough to it (relative) [-].
constexpr double kNormBandBelow = 1e-4;
/// Regula falsi steps at most; each one is a warm solve.
constexpr int kMaxShifts = 60;
/// Floor of the curvature that scales the first shift (an all-zero Hessian).
constexpr double kMinCurvature = 1e-12;
/// The bracket on μ is closed at this relative width.
constexpr double kBracketTolerance = 1e-14;
/// Before the root is bracketed, μ grows by this factor per solve.
constexpr double kShiftGrowth = 4.0;
/// Shifts beyond this many times the curvature make the step vanish: stop growing.
constexpr double kMaxShiftRatio = 1e18;

}  // namespace

CycleStatus StepNormBound::enforce(CycleWorkspace& cycle) noexcept {
  // ‖Δq‖ ≤ s exactly: the solution of the problem with the ball is the solution of the problem
  // without it and with H + μI, for the μ ≥ 0 at which ‖Δq(μ)‖ = s (KKT; ‖Δq(μ)‖ does not
  // increase with μ). 1/‖Δq(μ)‖ is nearly linear in μ (exactly so for H = hI and no active
  // rows), so regula falsi on it (Illinois variant) converges in a few warm solves.
  if (cycle.step_norm <= 0.0) return CycleStatus::ok;
  const double s = cycle.step_norm;
  const double upper = s * (1.0 + cycle.config.exact_tolerance), lower = s * (1.0 - kNormBandBelow);
  double nx = cycle.dq.norm();
  if (nx <= upper) return CycleStatus::ok;
  double h = 0.0;
  for (int i = 0; i < cycle.n; ++i) h = std::max(h, cycle.objective.H(i, i));
  h = std::max(h, kMinCurvature);
  double mu_lo = 0.0, f_lo = 1.0 / nx - 1.0 / s, mu_hi = 0.0, f_hi = 0.0;
  bool have_hi = false, have_best = false;
  int side = 0;  // Illinois: which end was kept last
  double mu = h * (nx / s - 1.0);
  for (int it = 0; it < kMaxShifts; ++it) {
    const CycleStatus st = cycle.modes->solve_shifted(cycle, mu);
    ++cycle.result.rounds;
    if (st != CycleStatus::ok) return st;
    nx = cycle.dq.norm();
    const double f = 1.0 / nx - 1.0 / s;
    if (nx <= upper) {
      best_ = cycle.dq;
      have_best = true;
      if (nx >= lower) break;
      mu_hi = mu;
      f_hi = f;
      have_hi = true;
      if (side == 1) f_lo *= 0.5;
      side = 1;
    } else {
      mu_lo = mu;
      f_lo = f;
      if (side == -1 && have_hi) f_hi *= 0.5;
      side = -1;
    }
    double next;
    if (have_hi) {
      next = mu_lo - f_lo * (mu_hi - mu_lo) / (f_hi - f_lo);
      if (!(next > mu_lo && next < mu_hi)) next = 0.5 * (mu_lo + mu_hi);
      if (mu_hi - mu_lo <= kBracketTolerance * mu_hi) break;
    } else {
      next = std::max(kShiftGrowth * mu, h);
    }
    if (!(next < kMaxShiftRatio * h)) break;
    mu = next;
  }
  if (!have_best) {
    add_conflict(cycle.result.conflicting, kStepNormBound);
    return CycleStatus::infeasible;
  }
  cycle.dq = best_;
  return CycleStatus::ok;
}

}  // namespace vfix::detail
