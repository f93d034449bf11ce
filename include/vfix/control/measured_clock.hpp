#pragma once
/// @file
/// A MonotonicClock that measures its own wake-ups (LoopTiming): for a loop that is paced by
/// sleeping on its Clock, such as run_scenario() with RunOptions::paced. Each sleep to a NEW
/// target counts as one cycle's wake-up; a second sleep to the same target (the controller's
/// own, after the runner's) returns at once and is not counted again.

#include <cstddef>

#include "vfix/control/loop_timing.hpp"
#include "vfix/control/monotonic_clock.hpp"

namespace vfix {

class MeasuredClock final : public Clock {
 public:
  /// Setup (allocates): keep the timing samples of the first `capacity` cycles.
  explicit MeasuredClock(std::size_t capacity) : timing_(capacity) {}

  double now() noexcept override { return clock_.now(); }
  /// Real-time: absolute sleep until `t` [s]; a new target records the wake-up.
  void sleep_until(double t) noexcept override {
    clock_.sleep_until(t);
    if (timing_.wakeups() > 0 && t == last_target_) return;
    last_target_ = t;
    timing_.wake(t, clock_.now());
  }

  const LoopTiming& timing() const noexcept { return timing_; }

 private:
  MonotonicClock clock_;
  LoopTiming timing_;
  double last_target_ = 0.0;
};

}  // namespace vfix
