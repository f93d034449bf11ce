// Linear and exact modes: the cut loop with the recovery policy around it (docs/cycle.md,
// "Recovery" and "Conflicts"); the choice of the mode's solver.
#include "conflicts.hpp"
#include "stages.hpp"

namespace vfix::detail {

namespace {

/// The solved QP's step into w.dq, its rows into the result and the warm-start memory.
CycleStatus take_solution(CycleWorkspace& w) noexcept {
  const QpResult& r = w.solver.result();
  if (r.status != QpStatus::solved) return CycleStatus::solver_failure;
  w.dq = r.x;
  w.result.rows = w.qp.m;
  w.rows.remember(r, w.qp);
  return CycleStatus::ok;
}

class QpModeSolver final : public ModeSolver {
 public:
  CycleStatus solve(CycleWorkspace& w, const PlanVerdict& plan) noexcept override {
    return solve_qp_with_recovery(w, plan);
  }
  CycleStatus solve_shifted(CycleWorkspace& w, double mu) noexcept override { return solve_qp_shifted(w, mu); }
  CycleStatus resolve(CycleWorkspace& w) noexcept override { return solve_qp_shifted(w, 0.0); }
  bool inner_side_is_norm() const noexcept override { return false; }
};

}  // namespace

std::unique_ptr<ModeSolver> make_qp_mode_solver() { return std::make_unique<QpModeSolver>(); }

std::unique_ptr<ModeSolver> make_mode_solver(const CycleWorkspace& w) {
  switch (w.config.mode) {
    case SolveMode::linear:
    case SolveMode::exact: return make_qp_mode_solver();
    case SolveMode::nonlinear: return make_nonlinear_mode_solver(w);
  }
  return make_qp_mode_solver();
}

CycleStatus solve_qp_with_recovery(CycleWorkspace& w, PlanVerdict plan) noexcept {
  load_problem(w.objective, w.bounds, 0.0, w.qp);
  w.result.recovering = plan.any_recovering;
  bool stage_a_done = false;
  if (plan.any_recovering && w.stage_a_first) {
    // The last cycle needed the bounds-only recovery; skip the attempt that would fail again.
    const ReachVerdict reach = reach_with_bounds_only(w);
    if (reach == ReachVerdict::failed) return CycleStatus::solver_failure;
    if (reach == ReachVerdict::stalled) return CycleStatus::infeasible;
    stage_a_done = true;
  }
  LoopOutcome out = w.loop.run(w.qp, true, w.log, w.result);
  if (out == LoopOutcome::infeasible && !plan.any_recovering && plan.near_outside) {
    // A block slightly outside could not simply be moved back in: plan it as recovering, or
    // (a facet block within its form's allowance) as not getting further out.
    plan = w.blocks.plan(w.config, 0.0, true);
    w.result.recovering = plan.any_recovering;
    if (plan.any_recovering || plan.gauge_held) out = w.loop.run(w.qp, true, w.log, w.result);
  }
  if (out == LoopOutcome::infeasible && plan.any_recovering && !stage_a_done) {
    const ReachVerdict reach = reach_with_bounds_only(w);
    if (reach == ReachVerdict::failed) return CycleStatus::solver_failure;
    w.stage_a_first = true;
    if (reach == ReachVerdict::stalled) return CycleStatus::infeasible;
    stage_a_done = true;
    out = w.loop.run(w.qp, true, w.log, w.result);
  }
  w.stage_a_first = stage_a_done;
  if (out == LoopOutcome::infeasible) {
    add_certificate(w.solver.result(), w.qp, w.rows, w.result.conflicting);
    if (!plan.any_recovering) return CycleStatus::infeasible;
    // Stage B: can the violated fixtures make progress with the others kept?
    if (!progress_with_stack(w)) return CycleStatus::infeasible;
    w.result.conflicting.clear();
    out = w.loop.run(w.qp, false, w.log, w.result);
    if (out == LoopOutcome::infeasible) {
      add_certificate(w.solver.result(), w.qp, w.rows, w.result.conflicting);
      return CycleStatus::infeasible;
    }
  }
  if (out == LoopOutcome::failure) return CycleStatus::solver_failure;
  // rows_exhausted: a cut budget ran out; the step goes to verification as it is.
  return take_solution(w);
}

CycleStatus solve_qp_shifted(CycleWorkspace& w, double mu) noexcept {
  load_problem(w.objective, w.bounds, mu, w.qp);
  const LoopOutcome out = w.loop.run(w.qp, true, w.log, w.result);
  if (out == LoopOutcome::infeasible) {
    add_certificate(w.solver.result(), w.qp, w.rows, w.result.conflicting);
    return CycleStatus::infeasible;
  }
  if (out == LoopOutcome::failure) return CycleStatus::solver_failure;
  return take_solution(w);
}

}  // namespace vfix::detail
