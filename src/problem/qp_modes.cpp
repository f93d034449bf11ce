// Linear and exact modes: the cut loop with the recovery policy around it (docs/cycle.md,
// "Recovery" and "Conflicts"); the choice of the mode's solver.
#include "conflicts.hpp"
#include "stages.hpp"

namespace vfix::detail {

namespace {

/// The solved QP's step into cycle.dq, its rows into the result and the warm-start memory.
CycleStatus take_solution(CycleWorkspace& cycle) noexcept {
  const QpResult& r = cycle.solver.result();
  if (r.status != QpStatus::solved) return CycleStatus::solver_failure;
  cycle.dq = r.x;
  cycle.result.rows = cycle.qp.m;
  cycle.rows.remember(r, cycle.qp);
  return CycleStatus::ok;
}

class QpModeSolver final : public ModeSolver {
 public:
  CycleStatus solve(CycleWorkspace& cycle, const PlanVerdict& plan) noexcept override {
    return solve_qp_with_recovery(cycle, plan);
  }
  CycleStatus solve_shifted(CycleWorkspace& cycle, double mu) noexcept override { return solve_qp_shifted(cycle, mu); }
  CycleStatus resolve(CycleWorkspace& cycle) noexcept override { return solve_qp_shifted(cycle, 0.0); }
  bool inner_side_is_norm() const noexcept override { return false; }
};

}  // namespace

std::unique_ptr<ModeSolver> make_qp_mode_solver() { return std::make_unique<QpModeSolver>(); }

std::unique_ptr<ModeSolver> make_mode_solver(const CycleWorkspace& cycle) {
  switch (cycle.config.mode) {
    case SolveMode::linear:
    case SolveMode::exact:
      return make_qp_mode_solver();
    case SolveMode::nonlinear:
      return make_nonlinear_mode_solver(cycle);
  }
  return make_qp_mode_solver();
}

CycleStatus solve_qp_with_recovery(CycleWorkspace& cycle, PlanVerdict plan) noexcept {
  load_problem(cycle.objective, cycle.bounds, 0.0, cycle.qp);
  cycle.result.recovering = plan.any_recovering;
  bool stage_a_done = false;
  if (plan.any_recovering && cycle.stage_a_first) {
    // The last cycle needed the bounds-only recovery; skip the attempt that would fail again.
    const ReachVerdict reach = reach_with_bounds_only(cycle);
    if (reach == ReachVerdict::failed) return CycleStatus::solver_failure;
    if (reach == ReachVerdict::stalled) return CycleStatus::infeasible;
    stage_a_done = true;
  }
  LoopOutcome out = cycle.loop.run(cycle.qp, true, cycle.log, cycle.result);
  if (out == LoopOutcome::infeasible && !plan.any_recovering && cycle.blocks.near_outside(cycle.config, plan)) {
    // A block slightly outside could not simply be moved back in: plan it as recovering, or
    // (a facet block within its form's allowance) as not getting further out.
    plan = cycle.blocks.plan(cycle.config, 0.0, true);
    cycle.result.recovering = plan.any_recovering;
    if (plan.any_recovering || plan.gauge_held) out = cycle.loop.run(cycle.qp, true, cycle.log, cycle.result);
  }
  if (out == LoopOutcome::infeasible && plan.any_recovering && !stage_a_done) {
    const ReachVerdict reach = reach_with_bounds_only(cycle);
    if (reach == ReachVerdict::failed) return CycleStatus::solver_failure;
    cycle.stage_a_first = true;
    if (reach == ReachVerdict::stalled) return CycleStatus::infeasible;
    stage_a_done = true;
    out = cycle.loop.run(cycle.qp, true, cycle.log, cycle.result);
  }
  cycle.stage_a_first = stage_a_done;
  if (out == LoopOutcome::infeasible) {
    add_certificate(cycle.solver.result(), cycle.qp, cycle.rows, cycle.result.conflicting);
    if (!plan.any_recovering) return CycleStatus::infeasible;
    // Stage B: can the violated fixtures make progress with the others kept?
    if (!progress_with_stack(cycle)) return CycleStatus::infeasible;
    cycle.result.conflicting.clear();
    out = cycle.loop.run(cycle.qp, false, cycle.log, cycle.result);
    if (out == LoopOutcome::infeasible) {
      add_certificate(cycle.solver.result(), cycle.qp, cycle.rows, cycle.result.conflicting);
      return CycleStatus::infeasible;
    }
  }
  if (out == LoopOutcome::failure) return CycleStatus::solver_failure;
  // rows_exhausted: a cut budget ran out; the step goes to verification as it is.
  return take_solution(cycle);
}

CycleStatus solve_qp_shifted(CycleWorkspace& cycle, double mu) noexcept {
  load_problem(cycle.objective, cycle.bounds, mu, cycle.qp);
  const LoopOutcome out = cycle.loop.run(cycle.qp, true, cycle.log, cycle.result);
  if (out == LoopOutcome::infeasible) {
    add_certificate(cycle.solver.result(), cycle.qp, cycle.rows, cycle.result.conflicting);
    return CycleStatus::infeasible;
  }
  if (out == LoopOutcome::failure) return CycleStatus::solver_failure;
  return take_solution(cycle);
}

}  // namespace vfix::detail
