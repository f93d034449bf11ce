#pragma once
// The cut loop: solve, separate, resume until no row is violated (lazy facet rows and exact
// cutting planes alike), private to the problem layer.
#include <array>
#include <span>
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
  /// A ball's cut at the QP's minimum on it, the last solve's other active rows held
  /// (CycleConfig::exact_boundary_cuts): jointly with the other balls on their boundary; a
  /// disk or a 1-D ball only jointly with a 3-D one.
  bool choose(int b, const Vec3& v, Vec3& dir) noexcept override;
  /// Holds the last solve's active rows in ball_ but the cuts of `balls` (w: their Σ λⱼdⱼ)
  /// and, unless hold_bounds, the active bounds (released with their multipliers).
  void hold_active(std::span<const int> balls, std::span<Vec3> w, bool hold_bounds) noexcept;
  /// The cut blocks outside their ball or on an active cut at the last solve, into `balls`;
  /// their count, −1 when more than balls.size().
  int balls_on_boundary(std::span<int> balls) const noexcept;
  /// The joint boundary point of two or more balls on their boundary, one of them of at
  /// least three dimensions: the chosen_ directions.
  void solve_joint() noexcept;
  /// A cut of a ball of kBoundaryCutMinDim or more dimensions is active at the last solve.
  bool cut_3d_ball_active() const noexcept;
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
  bool release_first_ = false;             // the boundary solve of this cut tries the bounds released first
  int chosen_ = -1;                        // directions found by solve_joint for the last solve (−1: not yet)
  std::array<int, BallBoundary::kMaxBalls> chosen_block_{};
  std::array<Vec3, BallBoundary::kMaxBalls> chosen_dir_{};
};

}  // namespace vfix::detail
