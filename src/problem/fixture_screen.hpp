#pragma once
// Screening: the hard fixtures the tool cannot reach in one cycle are left out of it (private to
// the problem layer).
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "block_plan.hpp"
#include "row_generator.hpp"
#include "vfix/kinematics/robot_model.hpp"

namespace vfix::detail {

/// The farthest the tool tip can move in one cycle within the increments `step` (|Δq_k| ≤
/// step_k): Σ_k ‖J_v,k‖·step_k ≥ ‖J_vΔq‖ [m]. Infinite or NaN when some step is.
double tip_reach(const ToolState& s, const VecX& step) noexcept;

/// Leaves out of a cycle every hard fixture whose clearance (Fixture::clearance) exceeds
/// twice the tip's reach in the cycle: none of its rows can be violated by any step the
/// cycle may take (the increment limits bound every solve, correction and halving), so the
/// result is the same without its blocks, and they are neither linearized, planned nor
/// separated. Its residual is still verified after the step. Active only with lazy rows in
/// the linear and exact modes (SLSQP and the full polyhedral QP see every block), and never
/// for a fixture with a row remembered for the warm start.
///
/// A clearance falls by at most the tip's travel, so a fixture left out is asked again only
/// once the tip's path since its last answer has used up its margin over the reach.
class FixtureScreen {
 public:
  FixtureScreen(const RobotModel& model, const std::vector<std::unique_ptr<Fixture>>& fixtures,
                const CycleConfig& config);

  /// Screens the fixtures at state `s`; true when the set left out changed since the last call.
  bool run(const ToolState& s, const RowGenerator& rows) noexcept;
  /// Never leaves fixture f out (setup: a fixture on a moving frame, whose clearance can fall
  /// faster than the tip travels).
  void keep_in(int f);
  /// One flag per fixture: left out of this cycle.
  std::span<const std::uint8_t> left_out() const noexcept { return left_out_; }

 private:
  void travel_to(const Vec3& tip) noexcept;

  const std::vector<std::unique_ptr<Fixture>>* fixtures_;
  std::vector<int> candidates_;  // hard fixtures (none when screening is off)
  std::vector<std::uint8_t> left_out_;
  std::vector<double> expiry_;  // per fixture: its last clearance + the path length then [m]
  VecX step_;                   // per joint: the increment limit q̇_max·s·dt [rad or m]
  double path_ = 0.0;           // length of the tip's path over the cycles screened [m]
  Vec3 last_tip_ = Vec3::Zero();
  bool has_tip_ = false;
};

}  // namespace vfix::detail
