#pragma once
/// @file
/// How a moving frame moves (the `frames:` of a scenario): fixed, a sinusoidal rotation about
/// a line, a sinusoidal translation, or recorded poses, plus an optional tracker that reports
/// the pose late and noisy. Gives the frame's FrameState (pose and twist) at any time t from
/// the scenario's start. Setup allocates; at() does not.

#include <cstdint>
#include <string>
#include <vector>

#include "vfix/control/tremor.hpp"
#include "vfix/problem/frames.hpp"

namespace vfix {

enum class FrameMotionKind { fixed, rotate, translate, file };

/// The motion of one frame. θ(t) = amplitude·sin(2π·frequency·t + phase).
struct FrameMotionSettings {
  FrameMotionKind kind = FrameMotionKind::fixed;
  Vec3 translation = Vec3::Zero();  ///< fixed: the frame's origin [m]
  Vec3 rpy = Vec3::Zero();          ///< fixed: roll, pitch, yaw (URDF convention, R = Rz·Ry·Rx) [rad]
  Vec3 center = Vec3::Zero();       ///< rotate: a point of the rotation axis; the tracker's noise turns about it [m]
  Vec3 axis = Vec3::UnitZ();        ///< rotate: the axis; translate: the direction (unit)
  double amplitude = 0.0;           ///< rotate [rad], translate [m]
  double frequency = 0.0;           ///< [Hz], ≥ 0
  double phase = 0.0;               ///< [rad]
  /// file: times [s] (strictly increasing) and poses in the base; interpolated linearly
  /// (rotations by slerp), held before the first and after the last.
  std::vector<double> times;
  std::vector<Pose> poses;
};

/// A tracker between the frame and the cycle: the pose it reports at t is the true one at
/// t − latency, with Gaussian noise on the position (per axis) and on the rotation (a random
/// rotation vector, per axis, about FrameMotionSettings::center).
struct TrackerSettings {
  double latency_s = 0.0;       ///< [s], ≥ 0
  double position_noise = 0.0;  ///< standard deviation per axis [m]
  double angle_noise = 0.0;     ///< standard deviation per axis [rad]
  std::uint64_t seed = 1;
};

class FrameMotion {
 public:
  /// @throws std::invalid_argument naming the field (non-finite values, a zero axis, a file
  ///         motion without poses or with times not increasing, a negative latency or noise).
  explicit FrameMotion(FrameMotionSettings settings, TrackerSettings tracker = {});

  /// The true pose and twist at t [s].
  FrameState at(double t) const noexcept;
  /// What the tracker reports at t: the pose at t − latency with noise (the twist of the
  /// true motion there), the noise drawn anew on every call. Without a tracker: at(t).
  FrameState tracked(double t) noexcept;

 private:
  Pose pose(double t) const noexcept;
  FrameMotionSettings s_;
  TrackerSettings tracker_;
  GaussianRng rng_;
};

}  // namespace vfix
