// The motion models of moving frames and the tracker that reports them (frame_motion.hpp).
#include "vfix/control/frame_motion.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace vfix {

namespace {

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(what);
}

Mat3 from_rpy(const Vec3& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()))
      .toRotationMatrix();
}

/// Small-step central difference of the pose for the twist of interpolated motions [s].
constexpr double kTwistStep = 1e-4;

}  // namespace

FrameMotion::FrameMotion(FrameMotionSettings settings, TrackerSettings tracker)
    : s_(std::move(settings)), tracker_(tracker), rng_(tracker.seed) {
  require(s_.translation.allFinite() && s_.rpy.allFinite() && s_.center.allFinite(),
          "frame motion: expected finite coordinates");
  require(s_.axis.allFinite() && s_.axis.norm() > 0.0, "frame motion: expected a finite non-zero axis or direction");
  s_.axis.normalize();
  require(std::isfinite(s_.amplitude) && std::isfinite(s_.phase),
          "frame motion: expected a finite amplitude and phase");
  require(std::isfinite(s_.frequency) && s_.frequency >= 0.0, "frame motion: expected a frequency >= 0 [Hz]");
  if (s_.kind == FrameMotionKind::file) {
    require(!s_.times.empty() && s_.times.size() == s_.poses.size(), "frame motion: expected one pose per time");
    for (std::size_t k = 1; k < s_.times.size(); ++k)
      require(s_.times[k] > s_.times[k - 1], "frame motion: expected strictly increasing times");
  }
  require(std::isfinite(tracker_.latency_s) && tracker_.latency_s >= 0.0, "tracker: expected a latency >= 0 [s]");
  require(std::isfinite(tracker_.position_noise) && tracker_.position_noise >= 0.0,
          "tracker: expected a position noise >= 0 [m]");
  require(std::isfinite(tracker_.angle_noise) && tracker_.angle_noise >= 0.0,
          "tracker: expected an angle noise >= 0 [rad]");
}

Pose FrameMotion::pose(double t) const noexcept {
  Pose p = Pose::Identity();
  const double theta = s_.amplitude * std::sin(2.0 * std::numbers::pi * s_.frequency * t + s_.phase);
  switch (s_.kind) {
    case FrameMotionKind::fixed:
      p.linear() = from_rpy(s_.rpy);
      p.translation() = s_.translation;
      break;
    case FrameMotionKind::rotate:  // x ↦ c + R(θ)(x − c)
      p.linear() = Eigen::AngleAxisd(theta, s_.axis).toRotationMatrix();
      p.translation() = s_.center - p.linear() * s_.center;
      break;
    case FrameMotionKind::translate:
      p.translation() = theta * s_.axis;
      break;
    case FrameMotionKind::file: {
      const auto hi = std::upper_bound(s_.times.begin(), s_.times.end(), t);
      if (hi == s_.times.begin()) return s_.poses.front();
      if (hi == s_.times.end()) return s_.poses.back();
      const auto k = static_cast<std::size_t>(hi - s_.times.begin());
      const double w = (t - s_.times[k - 1]) / (s_.times[k] - s_.times[k - 1]);
      const Eigen::Quaterniond a(s_.poses[k - 1].linear()), b(s_.poses[k].linear());
      p.linear() = a.slerp(w, b).toRotationMatrix();
      p.translation() = (1.0 - w) * s_.poses[k - 1].translation() + w * s_.poses[k].translation();
      break;
    }
  }
  return p;
}

FrameState FrameMotion::at(double t) const noexcept {
  FrameState f;
  f.pose = pose(t);
  const double w = 2.0 * std::numbers::pi * s_.frequency;
  const double rate = s_.amplitude * w * std::cos(w * t + s_.phase);
  switch (s_.kind) {
    case FrameMotionKind::fixed:
      break;
    case FrameMotionKind::rotate:
      f.angular = rate * s_.axis;
      f.linear = f.angular.cross(f.pose.translation() - s_.center);
      break;
    case FrameMotionKind::translate:
      f.linear = rate * s_.axis;
      break;
    case FrameMotionKind::file:
      twist_between(pose(t - kTwistStep), pose(t + kTwistStep), 2.0 * kTwistStep, f);
      break;
  }
  return f;
}

FrameState FrameMotion::tracked(double t) noexcept {
  FrameState f = at(t - tracker_.latency_s);
  if (tracker_.position_noise > 0.0)
    for (int i = 0; i < 3; ++i) f.pose.translation()[i] += tracker_.position_noise * rng_.normal();
  if (tracker_.angle_noise > 0.0) {
    const Vec3 turn(rng_.normal(), rng_.normal(), rng_.normal());
    const Vec3 v = tracker_.angle_noise * turn;
    if (v.norm() > 0.0) {  // about the motion's centre (near the anatomy), not the far base origin
      Pose noise = Pose::Identity();
      noise.linear() = Eigen::AngleAxisd(v.norm(), v.normalized()).toRotationMatrix();
      noise.translation() = s_.center - noise.linear() * s_.center;
      f.pose = noise * f.pose;
    }
  }
  return f;
}

}  // namespace vfix
