#pragma once
/// @file
/// The tool as the fixtures see it: forward kinematics at q into a ToolState (tip, rotation,
/// shaft axis, tip Jacobian). The one probe used by the cycle (before and after the step), the
/// `vfix` tool and the examples, so that they all read the same tool.
///
/// The probe remembers the last two joint vectors it was asked about and their states: a
/// control loop asks about q + Δq after the step (the verification) and about the same q at
/// the start of the next cycle, or about the same q again after a held cycle. A q equal bit
/// for bit to a remembered one is answered by a copy, which is what FK would compute.

#include <array>

#include "vfix/fixtures/tool_state.hpp"
#include "vfix/kinematics/kinematics.hpp"
#include "vfix/problem/cycle_solver.hpp"

namespace vfix {

class ToolProbe {
 public:
  /// Setup: the tip link, the tip point and the tool axis of `config` (CycleConfig::tip_link,
  /// tip_point, tool_axis). Keeps a reference to `model`, which must outlive the probe.
  /// @throws std::invalid_argument when tip_link is not a link of `model` (or −1), or the
  ///         tool axis is not a finite non-zero direction.
  ToolProbe(const RobotModel& model, const CycleConfig& config);

  /// FK at q (size model().dof()) into `out` (whose Jacobian is 6×dof), or the remembered
  /// state of the same q. Real-time: no allocation, no throw.
  void probe(const Eigen::Ref<const VecX>& q, ToolState& out) noexcept;

  /// FK at q into the probe's own state; valid until the next call.
  const ToolState& at(const Eigen::Ref<const VecX>& q) noexcept;

  const RobotModel& model() const noexcept { return *model_; }
  /// Link index of the tool tip (CycleConfig::tip_link resolved: −1 is the chain's tip).
  int tip_link() const noexcept { return tip_link_; }
  /// The tool axis in the tip link's frame, unit.
  const Vec3& tool_axis() const noexcept { return tool_axis_; }

 private:
  void compute(const Eigen::Ref<const VecX>& q, ToolState& out) noexcept;

  const RobotModel* model_;
  KinematicsWorkspace ws_;
  int tip_link_ = 0;
  Vec3 tip_point_ = Vec3::Zero();
  Vec3 tool_axis_ = Vec3::UnitZ();
  ToolState state_;

  /// A joint vector probed before and the state FK gave there.
  struct Remembered {
    VecX q;
    ToolState state;
    bool valid = false;
  };
  std::array<Remembered, 2> remembered_;
  std::size_t newest_ = 0;
};

}  // namespace vfix
