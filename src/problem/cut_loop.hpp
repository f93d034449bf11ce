#pragma once
// The cut loop: solve, separate, resume until no row is violated (lazy facet rows and exact
// cutting planes alike), private to the problem layer.
#include <vector>

#include "row_generator.hpp"
#include "solve_log.hpp"
#include "vfix/solvers/active_set_qp.hpp"

namespace vfix::detail {

enum class LoopOutcome { solved, infeasible, failure, rows_exhausted };

class CutLoop {
 public:
  /// Setup: room for the warm-start set of `max_rows` rows and `dof` bounds.
  CutLoop(RowGenerator& rows, ActiveSetQp& solver, const CycleConfig& config, int max_rows, int dof);

  /// Solves `pb` (objective and bounds loaded) with the rows its blocks need: from the
  /// previous cycle's active rows when use_memory (and CycleConfig::warm_start), then the
  /// most violated row of each block appended until none is violated. ++result.rounds per
  /// resume. The solver's result holds the last solve.
  LoopOutcome run(QpProblem& pb, bool use_memory, SolveLog& log, CycleResult& result) noexcept;

 private:
  RowGenerator* rows_;
  ActiveSetQp* solver_;
  const CycleConfig* config_;
  std::vector<ActiveConstraint> warm_;
};

}  // namespace vfix::detail
