#pragma once
/// @file
/// Wake-up timing of a loop paced by the wall clock: per cycle the period
/// (wake_k − wake_{k−1}) and the wake-up latency (wake_k − t_k, t_k the cycle's nominal start),
/// into preallocated sample buffers; the largest latency over every cycle.

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "vfix/control/telemetry.hpp"

namespace vfix {

class LoopTiming {
 public:
  /// Setup (allocates): keep the samples of the first `capacity` cycles.
  explicit LoopTiming(std::size_t capacity) : period_(capacity), latency_(capacity) {}

  /// Real-time: the cycle due at `target` woke at `woke` [s]; returns its latency [s].
  double wake(double target, double woke) noexcept {
    const double latency = woke - target;
    if (wakeups_ == 0)
      first_wake_ = woke;
    else
      period_.push(woke - last_wake_);
    last_wake_ = woke;
    latency_.push(latency);
    max_latency_ = std::max(max_latency_, latency);
    ++wakeups_;
    return latency;
  }
  void clear() noexcept {
    period_.clear();
    latency_.clear();
    wakeups_ = 0;
    max_latency_ = first_wake_ = last_wake_ = 0.0;
  }

  std::int64_t wakeups() const noexcept { return wakeups_; }
  /// wake_k − wake_{k−1} [s] (one fewer than the wake-ups).
  const SampleRecorder& periods() const noexcept { return period_; }
  /// wake_k − t_k [s].
  const SampleRecorder& latencies() const noexcept { return latency_; }
  /// Over every wake-up, also those beyond the capacity [s].
  double max_latency() const noexcept { return max_latency_; }
  double first_wake() const noexcept { return first_wake_; }

 private:
  SampleRecorder period_, latency_;
  std::int64_t wakeups_ = 0;
  double max_latency_ = 0.0, first_wake_ = 0.0, last_wake_ = 0.0;
};

}  // namespace vfix
