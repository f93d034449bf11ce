#pragma once
/// @file
/// A Clock (clock.hpp) on CLOCK_MONOTONIC that sleeps with absolute-time clock_nanosleep, as
/// a real-time loop must: a relative sleep drifts by the time spent computing its duration,
/// an absolute one wakes at the grid point however late the previous cycle ended.
/// Safe to call from any thread (the origin is fixed at construction), so that an input
/// thread can stamp its posts on the same time base as the control thread.

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <ctime>

#include "vfix/control/clock.hpp"

namespace vfix {

class MonotonicClock final : public Clock {
 public:
  /// Origin (time 0) at construction.
  MonotonicClock() noexcept { clock_gettime(CLOCK_MONOTONIC, &origin_); }

  /// Real-time, thread-safe: seconds since the origin.
  double now() noexcept override {
    timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return static_cast<double>(t.tv_sec - origin_.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec - origin_.tv_nsec);
  }

  /// Real-time, thread-safe: absolute sleep until now() ≥ t [s] (resumed after a signal).
  void sleep_until(double t) noexcept override {
    const timespec target = to_timespec(t);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &target, nullptr) == EINTR) {
    }
  }

  /// CLOCK_MONOTONIC time of `t` seconds after the origin.
  timespec to_timespec(double t) const noexcept {
    constexpr std::int64_t kNano = 1'000'000'000;
    const std::int64_t ns = static_cast<std::int64_t>(origin_.tv_nsec) + std::llround(t * 1e9);
    timespec out;
    out.tv_sec = origin_.tv_sec + static_cast<time_t>(ns / kNano);
    out.tv_nsec = static_cast<long>(ns % kNano);
    if (out.tv_nsec < 0) {
      out.tv_nsec += kNano;
      --out.tv_sec;
    }
    return out;
  }

 private:
  timespec origin_{};
};

}  // namespace vfix
