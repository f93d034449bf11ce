#pragma once
// QP rows from the planned blocks: the claim rule (which row a block may still get in this
// solve), writing a row, separation (the most violated row of each block), all rows up front,
// and the warm-start memory of the previous cycle's active rows (private to the problem layer).
#include <cstdint>
#include <span>
#include <vector>

#include "block_plan.hpp"
#include "vfix/solvers/qp_problem.hpp"
#include "vfix/solvers/qp_result.hpp"

namespace vfix::detail {

enum class RowKind : std::uint8_t { outer, inner };

/// What a QP row stands for (to rebuild it next cycle and to map conflicts to fixtures).
struct RowTag {
  RowKind kind = RowKind::outer;
  int block = -1;           ///< hard block (outer, inner rows)
  int facet = -1;           ///< ≥ 0: facet index; −1: a cut or scalar row
  Vec3 dir = Vec3::Zero();  ///< cut / scalar direction in R^k
};

/// The single rows a block can have at most once per solve (bits of a block's row marks).
enum SingleRow : std::uint8_t {
  kUpperRow = 1u << 0,  ///< scalar block's +v ≤ r row, or a shell's tangent-band row
  kLowerRow = 1u << 1,  ///< slab's −v ≤ r row
  kInnerRow = 1u << 2,  ///< shell's inner-side row −ûᵀv ≤ −inner
};

/// Where a violated ball block's tangent cut touches the ball (exact mode); without one, at v/‖v‖.
class CutDirection {
 public:
  /// dir (unit in R^k, zero beyond k): the cut's direction for block b, whose value v is outside
  /// its ball; false: none better than v/‖v‖ (dir untouched).
  virtual bool choose(int b, const Vec3& v, Vec3& dir) noexcept = 0;

 protected:
  ~CutDirection() = default;
};

class RowGenerator {
 public:
  /// Setup: room for `max_rows` rows and the blocks' facet marks.
  RowGenerator(const CycleBlocks& blocks, const CycleConfig& config, int max_rows);

  /// Rows needed at most by one solve of these blocks (every facet, the cut budget and the
  /// single rows of each block, the step-norm cuts).
  static int max_rows_needed(const CycleBlocks& blocks, const CycleConfig& config);

  /// Starts a solve: no rows in `pb`, no row of any block claimed.
  void begin(QpProblem& pb) noexcept;
  /// The previous cycle's active rows, rebuilt on this cycle's plan, into `pb`; `warm` gets
  /// them and the remembered active bounds. The cuts of the blocks flagged in `cuts_left_out`
  /// (one flag per block, or empty) are left to separation.
  void add_remembered(QpProblem& pb, std::vector<ActiveConstraint>& warm,
                      std::span<const std::uint8_t> cuts_left_out = {}) noexcept;
  /// Every row of every hard block (the full polyhedral QP); false when out of rows.
  bool add_all(QpProblem& pb) noexcept;
  /// For each hard block, the most violated of its rows not yet in `pb` at x is appended (a
  /// ball's cut where `cuts` chooses, if given).
  /// @return the rows added, or −1 when out of rows
  int separate(QpProblem& pb, const VecX& x, CutDirection* cuts = nullptr) noexcept;
  /// Keeps the active rows and bounds of r (rows of `pb`) for the next cycle.
  void remember(const QpResult& r, const QpProblem& pb) noexcept;
  /// The fixture row `row` of the last solve belongs to.
  int fixture_of_row(int row) const noexcept;
  /// Some remembered row (for the next cycle's warm start) belongs to fixture f.
  bool remembers_fixture(int f) const noexcept;
  /// The rows remembered for the warm start (the last remember()).
  std::span<const RowTag> remembered() const noexcept { return memory_; }
  /// What row `row` of the last solve stands for.
  const RowTag& tag(int row) const noexcept { return tags_[static_cast<std::size_t>(row)]; }
  const CycleBlocks& blocks() const noexcept { return *blocks_; }

 private:
  bool claim(const RowTag& tag) noexcept;
  bool append(QpProblem& pb, const RowTag& tag) noexcept;
  bool claim_and_append(QpProblem& pb, const RowTag& tag) noexcept { return claim(tag) && append(pb, tag); }
  int separate_facets(QpProblem& pb, int b, const Vec3& v) noexcept;

  const CycleBlocks* blocks_;
  const CycleConfig* config_;
  std::vector<RowTag> tags_;               // per row of the problem being solved
  std::vector<std::uint8_t> facet_used_;   // per facet of every block, at BlockPlan::facet_offset
  std::vector<int> cuts_;                  // per block: cuts appended in this solve
  std::vector<std::uint8_t> single_used_;  // per block: SingleRow bits claimed in this solve
  std::vector<RowTag> memory_;             // the previous cycle's active rows, in order
  std::vector<ActiveConstraint> memory_bounds_;
};

}  // namespace vfix::detail
