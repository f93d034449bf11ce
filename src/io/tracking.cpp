// Tracking figures of a phase (tracking.hpp).
#include "tracking.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace vfix {

double TrackingReport::ratio() const noexcept {
  return asked_path > 0.0 ? achieved_path / asked_path : std::numeric_limits<double>::quiet_NaN();
}

namespace detail {

namespace {

/// A joint within this fraction of its range from a limit sits at it (the damper's geometric
/// approach leaves it a little short) [-].
constexpr double kAtLimitFraction = 1e-6;

}  // namespace

TrackingRecorder::TrackingRecorder(const RobotModel& model, const ToolState& start) : model_(model), tip_(start.tip) {
  report_.sigma_min = std::numeric_limits<double>::infinity();
}

Vec3 TrackingRecorder::record(const OperatorInput& in, const CycleTelemetry& tel, const Eigen::Ref<const VecX>& q,
                              const ToolState& after) {
  const Vec3 moved = after.tip - tip_;
  tip_ = after.tip;
  const double asked = in.linear.norm();
  if (asked > 0.0) {
    report_.asked_path += asked;
    const double along = moved.dot(in.linear) / asked;
    report_.achieved_path += along;
    const double moved_norm = moved.norm();
    if (moved_norm > 0.0)
      report_.worst_angle = std::max(report_.worst_angle, std::acos(std::clamp(along / moved_norm, -1.0, 1.0)));
  }
  if (at_limit(q)) ++report_.cycles_at_limit;
  if (tel.result != nullptr) {
    const TaskConditioning& c = tel.result->conditioning;
    report_.sigma_min = std::min(report_.sigma_min, c.sigma_min);
    if (c.lost_directions > 0) ++report_.singular_cycles;
    if (first_ && c.lost_directions > 0) {
      report_.singular_at_start = true;
      report_.weak_direction = c.weak_direction;
      report_.sigma_at_start = c.sigma_min;
    }
    first_ = false;
  }
  return moved;
}

bool TrackingRecorder::at_limit(const Eigen::Ref<const VecX>& q) const noexcept {
  for (int k = 0; k < model_.dof(); ++k) {
    const double lo = model_.lower_limits()[k], hi = model_.upper_limits()[k];
    if (!std::isfinite(lo) || !std::isfinite(hi)) continue;
    const double tol = kAtLimitFraction * (hi - lo);
    if (q[k] <= lo + tol || q[k] >= hi - tol) return true;
  }
  return false;
}

std::string singular_start_warning(const std::string& phase, const TrackingReport& t) {
  if (!t.singular_at_start) return {};
  char text[256];
  std::snprintf(text, sizeof text,
                "phase '%s' starts near a singularity: the tip direction (%.3f, %.3f, %.3f) is reachable at only "
                "%.3g m/s and is followed only in part; start from a bent pose (robot.q0)",
                phase.c_str(), t.weak_direction[0], t.weak_direction[1], t.weak_direction[2], t.sigma_at_start);
  return text;
}

}  // namespace detail
}  // namespace vfix
