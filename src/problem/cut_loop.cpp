// The cut loop (docs/cycle.md, "Lazy rows and cutting planes").
#include "cut_loop.hpp"

namespace vfix::detail {

CutLoop::CutLoop(RowGenerator& rows, ActiveSetQp& solver, const CycleConfig& config, int max_rows, int dof)
    : rows_(&rows), solver_(&solver), config_(&config), ball_(dof) {
  warm_.reserve(static_cast<std::size_t>(max_rows + 2 * dof));
}

LoopOutcome CutLoop::run(QpProblem& pb, bool use_memory, SolveLog& log, CycleResult& result) noexcept {
  rows_->begin(pb);
  pb_ = &pb;
  hessian_ = Hessian::unknown;  // H is the same in every round of this run: factorized once
  warm_.clear();
  if (use_memory && config_->warm_start) rows_->add_remembered(pb, warm_);
  if (!config_->lazy_rows && !rows_->add_all(pb)) return LoopOutcome::rows_exhausted;
  auto t0 = Clock::now();
  const QpResult* r = warm_.empty() ? &solver_->solve(pb) : &solver_->solve(pb, warm_);
  log.record(*r, t0);
  for (int round = 0;; ++round) {
    if (r->status == QpStatus::infeasible) return LoopOutcome::infeasible;
    if (r->status != QpStatus::solved) return LoopOutcome::failure;
    const int added = rows_->separate(pb, r->x, this);
    if (added < 0) return LoopOutcome::rows_exhausted;
    if (added == 0) return LoopOutcome::solved;
    if (round >= config_->max_rounds) return LoopOutcome::rows_exhausted;
    t0 = Clock::now();
    r = &solver_->resume(pb);
    log.record(*r, t0);
    ++result.rounds;
  }
}

bool CutLoop::choose(int b, const Vec3& v, Vec3& dir) noexcept {
  if (!config_->exact_boundary_cuts || !pb_) return false;
  if (hessian_ == Hessian::unknown)
    hessian_ = ball_.factorize(pb_->H, pb_->n) ? Hessian::factorized : Hessian::failed;
  if (hessian_ != Hessian::factorized) return false;
  // The last solve's KKT point: its active rows but b's own cuts are held, and b's cuts
  // (multipliers λⱼ, directions dⱼ) give the value without the ball, v + M Σ λⱼdⱼ.
  const QpResult& r = solver_->result();
  ball_.release();
  Vec3 w = Vec3::Zero();
  for (std::size_t i = 0; i < r.active.size(); ++i) {
    const ActiveConstraint& a = r.active[i];
    if (a.kind == ConstraintKind::inequality) {
      const RowTag& t = rows_->tag(a.index);
      if (t.block == b && t.kind == RowKind::outer && t.facet < 0)
        w += r.multipliers[static_cast<Eigen::Index>(i)] * t.dir;
      else
        ball_.hold(pb_->A.row(a.index));
    } else if (a.kind == ConstraintKind::equality) {
      ball_.hold(pb_->E.row(a.index));
    } else {
      ball_.hold_variable(a.index);
    }
  }
  const ConstraintBlock& blk = rows_->blocks().block(b);
  Vec3 point;
  if (!ball_.boundary_point(blk.B, blk.dim, v, w, rows_->blocks().plan_of(b).r_eff, point)) return false;
  dir = point / point.norm();
  return true;
}

}  // namespace vfix::detail
