// The cut loop (docs/cycle.md, "Lazy rows and cutting planes").
#include "cut_loop.hpp"

namespace vfix::detail {

CutLoop::CutLoop(RowGenerator& rows, ActiveSetQp& solver, const CycleConfig& config, int max_rows, int dof)
    : rows_(&rows), solver_(&solver), config_(&config) {
  warm_.reserve(static_cast<std::size_t>(max_rows + 2 * dof));
}

LoopOutcome CutLoop::run(QpProblem& pb, bool use_memory, SolveLog& log, CycleResult& result) noexcept {
  rows_->begin(pb);
  warm_.clear();
  if (use_memory && config_->warm_start) rows_->add_remembered(pb, warm_);
  if (!config_->lazy_rows && !rows_->add_all(pb)) return LoopOutcome::rows_exhausted;
  auto t0 = Clock::now();
  const QpResult* r = warm_.empty() ? &solver_->solve(pb) : &solver_->solve(pb, warm_);
  log.record(*r, t0);
  for (int round = 0;; ++round) {
    if (r->status == QpStatus::infeasible) return LoopOutcome::infeasible;
    if (r->status != QpStatus::solved) return LoopOutcome::failure;
    const int added = rows_->separate(pb, r->x);
    if (added < 0) return LoopOutcome::rows_exhausted;
    if (added == 0) return LoopOutcome::solved;
    if (round >= config_->max_rounds) return LoopOutcome::rows_exhausted;
    t0 = Clock::now();
    r = &solver_->resume(pb);
    log.record(*r, t0);
    ++result.rounds;
  }
}

}  // namespace vfix::detail
