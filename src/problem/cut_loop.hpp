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
  /// resume. The solver's result holds the last solve; pb's bounds are as they came.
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
  /// The solves and separations of run(), from the first solve on.
  LoopOutcome rounds(QpProblem& pb, SolveLog& log, CycleResult& result) noexcept;
  /// The solver resumed with the rows appended (++result.rounds).
  const QpResult& resume(QpProblem& pb, SolveLog& log, CycleResult& result) noexcept;
  /// A 3-D ball's cut (not a facet, scalar or inner row).
  bool is_ball_cut(const RowTag& t) const noexcept;
  /// Whether this run may leave bounds out of its first rounds: CycleConfig::lazy_bounds, a
  /// round to add them in, a 3-D ball's cut remembered, and no recovering block.
  bool lifts_bounds() const noexcept;
  /// stale_ from the run's last solve: whether each 3-D ball's remembered cut, kept or left
  /// out, lies too far from where its value ended (none when the run did not end solved).
  void judge_remembered_cuts(bool solved) noexcept;
  /// Lifts the bounds that are not in the warm-start set (kept in lower_, upper_).
  void relax_bounds(QpProblem& pb) noexcept;
  enum class BoundsAt { x_within, x_beyond };
  /// Puts them back; where the last solve's x lies with respect to them.
  BoundsAt restore_bounds(QpProblem& pb) noexcept;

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
  std::vector<std::uint8_t> stale_;        // per block: its remembered cut was stale in the last run
  VecX lower_, upper_;                     // the bounds lifted by relax_bounds
  bool relaxed_ = false;                   // they are lifted
};

}  // namespace vfix::detail
