#pragma once
// The cycle's blocks: every fixture linearized at the tool state, and per hard block its form,
// radii and allowance for this cycle (private to the problem layer).
#include <cmath>
#include <limits>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "frame_view.hpp"
#include "vfix/fixtures/fixture.hpp"
#include "vfix/problem/allowance.hpp"
#include "vfix/problem/cycle_solver.hpp"

namespace vfix::detail {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// ‖v.head(k)‖ for k ≤ 3, written out (avoids a dynamic-size head on a fixed vector).
inline double norm_k(const Vec3& v, int k) noexcept {
  double s = 0.0;
  for (int i = 0; i < k; ++i) s += v[i] * v[i];
  return std::sqrt(s);
}

/// Whether no facet value n_jᵀv (unit n_j) can exceed `bound`: ‖v‖ is below it by more than the
/// round-off of a k-term dot product, so a scan of the facets would find none above it.
/// Compared squared: the margin is far above the squares' round-off, and no square root waits.
inline bool facets_cannot_exceed(const Vec3& v, int k, double bound) noexcept {
  constexpr double kRoundoff = 1e-12;
  double s = 0.0;
  for (int i = 0; i < k; ++i) s += v[i] * v[i];
  return bound >= 0.0 && s * (1.0 + 2.0 * kRoundoff) <= bound * bound;
}

/// The per-cycle plan of one block: its form and the radii it enters the problem with.
struct BlockPlan {
  bool hard = false;
  BlockForm form = BlockForm::none;
  bool recovering = false;  ///< violated at q (outside the form in use)
  bool inner_recovering = false;
  double r_target = 0.0;    ///< radius the form guarantees when satisfied (true-ball metric)
  double r_eff = 0.0;       ///< outer radius / bound used this cycle
  double r_rows = 0.0;      ///< right-hand side of facet rows (r_eff, or r_eff·cos θ)
  double inner_eff = 0.0;   ///< shell: inner radius used this cycle
  double metric0 = 0.0;     ///< ‖a‖ (ball, shell), a (halfspace), |a| (slab)
  double r_required = 0.0;  ///< recovery: the radius stage A found reachable (required rate)
  double inner_required = 0.0;
  double allowance = 0.0;  ///< what the form lets the residual exceed the radius by
  Vec3 u = Vec3::Zero();   ///< shell: unit radial direction a/‖a‖ (inner linearization)
  int facet_offset = 0;    ///< first facet of this block in the row generator's facet marks
  /// cos θ of the facet set cos_of (θ its coverage angle): the set is immutable, and a cosine
  /// per cycle and block cost more than the rest of the block's plan.
  const FacetSet* cos_of = nullptr;
  double cos_coverage = 1.0;
};

/// What planning found, for the solve stage to act on.
struct PlanVerdict {
  bool any_recovering = false;  ///< some hard block is violated at q beyond the planning slack
  /// Some block other than a facet block is outside its form by less than the slack
  /// (CycleBlocks::near_outside adds the facet blocks, which only an infeasible solve asks).
  bool near_outside = false;
  bool gauge_held = false;  ///< some facet block got its rows at its current gauge
};

/// The fixtures' blocks of this cycle and their plans.
class CycleBlocks {
 public:
  /// Setup: sizes the blocks from the fixtures and validates them, linearized at `s`.
  /// turn_facets (linear mode): planar blocks are turned into the coordinates of their facet
  /// set (ConstraintBlock::facet_turn) as they are linearized.
  /// @throws std::invalid_argument naming the fixture and the block on a bad block.
  CycleBlocks(const std::vector<std::unique_ptr<Fixture>>& fixtures, const ToolState& s, int dof,
              bool turn_facets = false);

  /// Linearizes every fixture at `s` (as its frame at t + dt sees it), but those left out;
  /// false when some block is not finite.
  bool linearize(const ToolState& s, const FrameView& frames) noexcept;
  /// Leaves the fixtures flagged in `out` (one flag per fixture, FixtureScreen) out of the
  /// cycles from now on: not linearized, and their blocks not in hard().
  void leave_out(std::span<const std::uint8_t> out) noexcept;
  /// How much of fixture f's violation at q its frame's motion over the cycle explains [m or
  /// rad]: the plan forgives it (with the slack) and brings a violated block back at its rate
  /// relative to the frame. 0 for a fixture on the base.
  void set_frame_motion(int f, double motion) noexcept { motion_[static_cast<std::size_t>(f)] = motion; }

  /// Plans every hard block (docs/cycle.md, "Forms and recovery"). A block outside its form
  /// by more than `slack` is recovering; hold_gauge: a facet block outside its polytope but
  /// within the form's tolerance gets its rows at its current gauge.
  PlanVerdict plan(const CycleConfig& config, double slack, bool hold_gauge) noexcept;
  /// Whether some block of `verdict`'s plan is outside its form by less than the slack: the
  /// verdict's answer, or a facet block whose gauge is above its rows' radius.
  bool near_outside(const CycleConfig& config, const PlanVerdict& verdict) const noexcept;

  /// v = a + BΔq of block b at x.
  Vec3 value(int b, const VecX& x) const noexcept;
  /// The block's metric of v: ‖v‖ (ball, shell), v (halfspace), |v| (slab).
  double metric(int b, const Vec3& v) const noexcept;
  /// A shell's inner metric ûᵀv.
  double inner_metric(int b, const Vec3& v) const noexcept { return plan_[static_cast<std::size_t>(b)].u.dot(v); }
  /// Some hard block is recovering (outer or inner side).
  bool any_recovering() const noexcept;
  /// Fixture f's allowance this cycle: the largest of its blocks'.
  double fixture_allowance(int f) const noexcept;

  const ConstraintBlock& block(int b) const noexcept { return blocks_[static_cast<std::size_t>(b)]; }
  BlockPlan& plan_of(int b) noexcept { return plan_[static_cast<std::size_t>(b)]; }
  const BlockPlan& plan_of(int b) const noexcept { return plan_[static_cast<std::size_t>(b)]; }
  /// Indices of the hard blocks in this cycle's problem (every one, but those left out).
  const std::vector<int>& hard() const noexcept { return live_; }
  int block_count() const noexcept { return static_cast<int>(blocks_.size()); }
  int first_block(int f) const noexcept { return first_block_[static_cast<std::size_t>(f)]; }
  int fixture_of(int b) const noexcept { return blocks_[static_cast<std::size_t>(b)].fixture; }
  int facet_total() const noexcept { return facet_total_; }
  int dof() const noexcept { return dof_; }

 private:
  void plan_round(const CycleConfig& config, int b, double slack, bool hold_gauge, PlanVerdict& verdict) noexcept;
  void plan_shell_inner(const CycleConfig& config, int b, double slack, PlanVerdict& verdict) noexcept;
  void plan_scalar(const CycleConfig& config, int b, double slack, PlanVerdict& verdict) noexcept;
  double motion_of(int b) const noexcept { return motion_[static_cast<std::size_t>(fixture_of(b))]; }

  const std::vector<std::unique_ptr<Fixture>>* fixtures_;
  int dof_ = 0;
  std::vector<ConstraintBlock> blocks_;
  std::vector<int> first_block_;  // per fixture, size fixtures + 1
  std::vector<double> motion_;    // per fixture, set_frame_motion
  std::vector<BlockPlan> plan_;
  std::vector<int> hard_;
  std::vector<int> live_;              // hard_ without the blocks left out
  std::span<const std::uint8_t> out_;  // per fixture: left out (empty: none)
  int facet_total_ = 0;
  bool turn_facets_ = false;
};

}  // namespace vfix::detail
