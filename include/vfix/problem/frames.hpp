#pragma once
/// @file
/// Moving frames: fixtures attached to a frame that moves in the base (the eye the surgeon
/// turns, a breathing patient, a tracker's re-registration). Each cycle the frame's pose at the
/// time the step is reached (t + dt) and its twist are inputs to the cycle
/// (CycleSolver::step(q, input, frames)). A fixture on a frame has its geometry in the frame's
/// coordinates; the cycle expresses the tool in the frame at t + dt, so the fixture's blocks
/// constrain the state after the step against where the frame will then be (feed-forward: a
/// frame moving at a steady rate is followed with no one-cycle lag). docs/cycle.md, "Moving
/// frames".

#include <vector>

#include "vfix/core/types.hpp"
#include "vfix/fixtures/tool_state.hpp"

namespace vfix {

/// CycleSetup::fixture_frames / OperatorInput::frame entry of the base frame (not moving).
inline constexpr int kBaseFrame = -1;

/// One frame's motion over a cycle, in the base frame.
struct FrameState {
  Pose pose = Pose::Identity();  ///< the frame's pose in the base at t + dt (when the step is reached)
  Vec3 linear = Vec3::Zero();    ///< velocity of the frame's origin [m/s]
  Vec3 angular = Vec3::Zero();   ///< angular velocity [rad/s]
};

/// Which fixtures ride on which frame, and when a frame's new pose is a jump (setup).
struct FrameSetup {
  int frames = 0;                   ///< number of moving frames; CycleSolver::step takes as many FrameStates
  std::vector<int> fixture_frames;  ///< per fixture: its frame in [0, frames) or kBaseFrame; empty: all in the base
  /// A frame whose pose at t (this cycle's pose at t + dt moved back by its twist) differs from
  /// last cycle's pose at t + dt by more than this, at the tool tip, has jumped (a
  /// re-registration): its fixtures are judged against the new pose and recover from there.
  /// Within it the difference is motion, which the fixtures must follow [m].
  double jump_distance = 1e-4;
  double jump_angle = 1e-2;  ///< the same for the frame's rotation [rad]
};

/// The pose of `pose` moved back over dt by the twist (linear, angular): the frame at t.
Pose pose_before(const FrameState& frame, double dt) noexcept;

/// The twist of a frame from its poses at two times dt apart (the rotation vector of
/// R_b R_aᵀ over dt, the origin's displacement over dt), for motion sources that know poses only.
void twist_between(const Pose& a, const Pose& b, double dt, FrameState& out) noexcept;

/// `s` (base) in the coordinates of the frame with pose `frame`: tip Rᵀ(p − o), rotation,
/// axis and the Jacobian's rows turned by Rᵀ (with_jacobian false: tip, rotation, axis
/// only). `out` must have s's Jacobian size. Real-time.
void express_in(const Pose& frame, const ToolState& s, bool with_jacobian, ToolState& out) noexcept;

}  // namespace vfix
