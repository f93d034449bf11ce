// The recovery of hard blocks violated at q (docs/cycle.md, "Recovery"): stage A finds how far
// the bounds let each one come back, stage B whether it can with the other hard blocks kept.
#include <algorithm>
#include <cmath>

#include "conflicts.hpp"
#include "stages.hpp"

namespace vfix::detail {

namespace {

/// Floor of a squared scale or violation that divides: keeps a zero violation finite.
constexpr double kTinyScale = 1e-300;
/// Damping of stage A's normalized Hessian (its largest curvature is 1).
constexpr double kReachDamping = 1e-9;
/// A block whose reach improves on its value by less than this fraction of it is stalled.
constexpr double kStallFraction = 1e-9;
/// QP feasibility tolerances a reached radius keeps from the reach (room for the next QP).
constexpr double kReachMarginTolerances = 10.0;

bool violated(const BlockPlan& p) noexcept { return p.recovering || p.inner_recovering; }

/// Stage A's objective Σ (violation_b / violation_b(0))² for the violated blocks.
void add_reach_terms(const CycleBlocks& blocks, QpProblem& reach) noexcept {
  for (int b : blocks.hard()) {
    const BlockPlan& p = blocks.plan_of(b);
    if (!violated(p)) continue;
    const ConstraintBlock& blk = blocks.block(b);
    auto add_term = [&](const Vec3& c, double e, double scale) {
      add_weighted_term(blk, c, e, 2.0 / std::max(scale * scale, kTinyScale), reach.H, reach.g);
    };
    if (p.recovering) {
      const double viol = std::max(p.metric0 - p.r_target, kTinyScale);
      switch (blk.shape) {
        case BlockShape::ball:
        case BlockShape::shell:
          for (int r = 0; r < blk.dim; ++r) add_term(Vec3::Unit(r), blk.a[r], p.metric0);
          break;
        case BlockShape::halfspace:
          add_term(Vec3::UnitX(), blk.a[0] - p.r_target, viol);
          break;
        case BlockShape::slab:
          add_term(Vec3::UnitX(), blk.a[0] - std::copysign(p.r_target, blk.a[0]), viol);
          break;
      }
    }
    if (p.inner_recovering) {
      const double inner = std::max(blk.inner, 0.0);
      add_term(p.u, p.metric0 - inner, std::max(inner - p.metric0, kTinyScale));
    }
  }
}

/// Stage A's box: the cycle's bounds, shrunk to the cube inscribed in the ‖Δq‖ ball if any
/// (cheap, conservative: the reach is then a lower bound of what the norm allows).
void load_reach_bounds(const Bounds& bounds, double step_norm, QpProblem& reach) noexcept {
  const int n = reach.n;
  reach.lb.head(n) = bounds.lb;
  reach.ub.head(n) = bounds.ub;
  if (step_norm <= 0.0) return;
  const double c = step_norm / std::sqrt(static_cast<double>(n));
  for (int i = 0; i < n; ++i) {
    reach.lb[i] = std::clamp(reach.lb[i], -c, c);
    reach.ub[i] = std::clamp(reach.ub[i], -c, c);
  }
}

/// Sets r_eff (inner_eff) of each violated block to what stage A reached; true if some block
/// stalled (conflicting fixtures added).
bool take_reach(CycleWorkspace& cycle, const VecX& x) noexcept {
  const CycleConfig& cfg = cycle.config;
  const double tiny = kReachMarginTolerances * cfg.qp_feasibility_tolerance;
  bool stalled = false;
  for (int b : cycle.blocks.hard()) {
    BlockPlan& p = cycle.blocks.plan_of(b);
    if (!violated(p)) continue;
    const Vec3 v = cycle.blocks.value(b, x);
    const double stall = kStallFraction * p.metric0 + tiny;
    if (p.recovering) {
      const double reach = cycle.blocks.metric(b, v);
      if (p.metric0 - reach <= stall) {
        stalled = true;
        add_conflict(cycle.result.conflicting, cycle.blocks.fixture_of(b));
      }
      const double margin = std::max(reach, p.r_target) * cfg.exact_tolerance + tiny;
      p.r_eff = std::min(std::max(p.r_eff, reach + margin), p.metric0);
      p.r_rows = p.r_eff;
    }
    if (p.inner_recovering) {
      const double reach = cycle.blocks.inner_metric(b, v);
      if (reach - p.metric0 <= stall) {
        stalled = true;
        add_conflict(cycle.result.conflicting, cycle.blocks.fixture_of(b));
      }
      p.inner_eff = std::max(std::min(p.inner_eff, reach - tiny), p.metric0);
    }
  }
  return stalled;
}

}  // namespace

ReachVerdict reach_with_bounds_only(CycleWorkspace& cycle) noexcept {
  // Minimize Σ (violation_b / violation_b(0))² subject to the bounds (and the ‖Δq‖ bound).
  QpProblem& reach = cycle.reach;
  const int n = cycle.n;
  reach.n = n;
  reach.m = 0;
  reach.H.setZero();
  reach.g.setZero();
  add_reach_terms(cycle.blocks, reach);
  // Normalize (the minimizer does not depend on the objective's scale) and damp relative to
  // it, so the Hessian is well conditioned whatever the violations' magnitudes.
  double scale = 0.0;
  for (int i = 0; i < n; ++i) scale = std::max(scale, reach.H(i, i));
  if (scale > 0.0) {
    reach.H.topLeftCorner(n, n) /= scale;
    reach.g.head(n) /= scale;
  }
  for (int i = 0; i < n; ++i) reach.H(i, i) += kReachDamping;
  load_reach_bounds(cycle.bounds, cycle.step_norm, reach);
  const QpResult& r = cycle.log.record(cycle.solver.solve(reach));
  if (r.status != QpStatus::solved) return ReachVerdict::failed;
  if (!take_reach(cycle, r.x)) return ReachVerdict::reached;
  add_conflict(cycle.result.conflicting, kJointLimits);  // the limits stop it: nothing brings it back
  return ReachVerdict::stalled;
}

namespace {

/// Stage B's check of one side of a violated block: the progress made is at least
/// recovery_min_progress of the `required` one (else its fixture joins the conflict).
bool enough_progress(CycleWorkspace& cycle, int fixture, double required, double progress) noexcept {
  const double tiny = kReachMarginTolerances * cycle.config.qp_feasibility_tolerance;
  if (required > tiny && !(progress < cycle.config.recovery_min_progress * required)) return true;
  add_conflict(cycle.result.conflicting, fixture);
  if (!(required > tiny)) add_conflict(cycle.result.conflicting, kJointLimits);
  return false;
}

}  // namespace

bool progress_with_stack(CycleWorkspace& cycle) noexcept {
  // Stage A's objective, subject to the bounds AND every hard block, the violated ones kept
  // "not worse" (r_eff = their value at q); r_eff is then set to what this solve reached.
  const CycleConfig& cfg = cycle.config;
  const int n = cycle.n;
  for (int b : cycle.blocks.hard()) {
    BlockPlan& p = cycle.blocks.plan_of(b);
    if (p.recovering) {
      p.r_required = p.r_eff;
      p.r_eff = p.metric0;
      p.r_rows = p.r_eff;
    }
    if (p.inner_recovering) {
      p.inner_required = p.inner_eff;
      p.inner_eff = p.metric0;
    }
  }
  cycle.qp.H.topLeftCorner(n, n) = cycle.reach.H.topLeftCorner(n, n);
  cycle.qp.g.head(n) = cycle.reach.g.head(n);
  bool ok = cycle.loop.run(cycle.qp, false, cycle.log, cycle.result) == LoopOutcome::solved;
  const double tiny = kReachMarginTolerances * cfg.qp_feasibility_tolerance;
  // Once one block falls short, the later ones keep what stage A required of them.
  for (int b : cycle.blocks.hard()) {
    BlockPlan& p = cycle.blocks.plan_of(b);
    if (!violated(p)) continue;
    const int fixture = cycle.blocks.fixture_of(b);
    const Vec3 v = ok ? cycle.blocks.value(b, cycle.solver.result().x) : Vec3::Zero();
    if (p.recovering) {
      if (ok) {
        const double reach = cycle.blocks.metric(b, v);
        ok = enough_progress(cycle, fixture, p.metric0 - p.r_required, p.metric0 - reach);
        const double margin = std::max(reach, p.r_target) * cfg.exact_tolerance + tiny;
        p.r_eff = std::min(std::max(p.r_required, reach + margin), p.metric0);
      } else {
        p.r_eff = p.r_required;
      }
      p.r_rows = p.r_eff;
      p.allowance = cut_allowance(p.r_eff, cfg);
    }
    if (p.inner_recovering) {
      if (ok) {
        const double reach = cycle.blocks.inner_metric(b, v);
        ok = enough_progress(cycle, fixture, p.inner_required - p.metric0, reach - p.metric0);
        p.inner_eff = std::max(std::min(p.inner_required, reach - tiny), p.metric0);
      } else {
        p.inner_eff = p.inner_required;
      }
    }
  }
  load_problem(cycle.objective, cycle.bounds, 0.0, cycle.qp);
  return ok;
}

}  // namespace vfix::detail
