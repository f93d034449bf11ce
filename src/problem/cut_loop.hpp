#pragma once
// The cut loop: solve, separate, resume until no row is violated (lazy facet rows and exact
// cutting planes alike), private to the problem layer.
#include <cstdint>
#include <vector>

#include "row_generator.hpp"
#include "solve_log.hpp"
#include "vfix/problem/ball_boundary.hpp"
#include "vfix/solvers/active_set_qp.hpp"

namespace vfix::detail {

enum class LoopOutcome { solved, infeasible, failure, rows_exhausted };

class CutLoop final : private CutDirection {
 public:
  /// Setup: room for the warm-start set of `max_rows` rows and `dof` bounds.
  CutLoop(RowGenerator& rows, ActiveSetQp& solver, const CycleConfig& config, int max_rows, int dof);

  /// Solves `pb` (objective and bounds loaded) with the rows its blocks need: from the
  /// previous cycle's active rows when use_memory (and CycleConfig::warm_start), then the
  /// most violated row of each block appended until none is violated. ++result.rounds per
  /// resume. The solver's result holds the last solve.
  LoopOutcome run(QpProblem& pb, bool use_memory, SolveLog& log, CycleResult& result) noexcept;

 private:
  /// Where a violated ball's cut goes (CycleConfig::exact_boundary_cuts): a 3-D ball's at the
  /// QP's minimum on it, the last solve's other active rows held; a disk's as guard_cut says.
  bool choose(int b, const Vec3& v, Vec3& dir) noexcept override;
  /// A disk's cut beside its active cut, turned toward v by the angle whose corner with it
  /// lies within the cut tolerance; once per block and run.
  bool guard_cut(int b, const Vec3& v, Vec3& dir) noexcept;
  /// Holds the last solve's active rows in ball_ but the cuts of `ball` (w: their Σ λⱼdⱼ)
  /// and, unless hold_bounds, the active bounds (released with their multipliers).
  void hold_active(int ball, Vec3& w, bool hold_bounds) noexcept;
  /// H factorized in ball_ (once per run); false when it is not positive definite.
  bool factorized() noexcept;

  enum class Hessian { unknown, factorized, failed };

  RowGenerator* rows_;
  ActiveSetQp* solver_;
  const CycleConfig* config_;
  std::vector<ActiveConstraint> warm_;
  BallBoundary ball_;
  const QpProblem* pb_ = nullptr;  // the problem of the current run
  Hessian hessian_ = Hessian::unknown;
  std::vector<double> excess_;             // per block: ‖v‖/r − 1 at its last boundary cut of this run
  std::vector<std::uint64_t> cut_bounds_;  // per block: the solve's active bounds at that cut (bounds_signature)
  std::vector<std::uint8_t> guarded_;      // per block: a guard cut was placed in this run
};

}  // namespace vfix::detail
