#pragma once
// Joint-limit avoidance before the hard bound: a velocity damper (Faverjon and Tournassoud
// 1987) that lets a joint approach a limit only as fast as its distance to it allows, so free
// motion slows a joint down instead of driving it into the limit. Private to the problem layer.
#include <algorithm>
#include <cmath>

namespace vfix::detail {

/// The width of joint k's damping zone: CycleConfig::limit_zone times its range [m or rad];
/// 0 (no damping) for a joint without finite limits.
inline double limit_zone_width(double lower, double upper, double zone_fraction) noexcept {
  if (!std::isfinite(lower) || !std::isfinite(upper)) return 0.0;
  return zone_fraction * (upper - lower);
}

/// The largest step toward a limit `distance` away (≥ 0 inside the limits): the full `step`
/// outside the zone, tapering linearly to zero at the limit, so the distance decays at most
/// geometrically, by the factor 1 − step/zone per cycle [m or rad].
inline double damped_approach(double step, double distance, double zone) noexcept {
  if (!(zone > 0.0) || distance >= zone) return step;
  return step * std::max(distance, 0.0) / zone;
}

}  // namespace vfix::detail
