#pragma once
/// @file
/// Hands a scripted operator's inputs from an input thread to the control thread of a
/// RealtimeLoop so that cycle k uses the input made for cycle k: a wall-clock run then sees the
/// inputs of the same script on a simulated clock, cycle for cycle.
///
/// The input thread posts, at its turn for cycle k, an InputWindow: the inputs of cycles
/// k … k + kWindow − 1, tagged with k, into a lock-free Mailbox (latest wins) with its post
/// time. Its turn for cycle k comes
///   (a) once the loop has begun cycle k − 1: a window never starts after the loop's cycle;
///   (b) and not before the scenario time of cycle k minus three quarters of a period (time 0:
///       the loop's first cycle start): the inputs come at the script's times.
/// Window 0 is posted before the loop starts.
///
/// Cycle k (a LoopHook's before_cycle → take()) uses entry k of the newest window. So an input
/// thread up to kWindow − 1 periods late, or a loop that restarts its grid after a deadline
/// miss, still gives every cycle its own input. Beyond that the cycle misses (counted): it gets
/// Δx^d = 0 — an increment made for another cycle is never applied — and every cycle is
/// stamped with the newest post's time, so the controller's input watchdog sees how long the
/// operator has been silent and holds after input_timeout_s. A post made before the loop
/// started counts as made at its start.

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

#include "vfix/control/mailbox.hpp"
#include "vfix/control/monotonic_clock.hpp"
#include "vfix/problem/cycle_solver.hpp"

namespace vfix {

/// The inputs of cycles first … first + kWindow − 1.
struct InputWindow {
  static constexpr std::int64_t kWindow = 16;
  std::int64_t first = 0;
  std::array<OperatorInput, kWindow> inputs{};
};

/// The input thread's windows, from a script `make(j)` that returns the input of cycle j and is
/// called once per cycle, in order; `total` cycles (zero input after them). Real-time.
class InputWindowBuilder {
 public:
  explicit InputWindowBuilder(std::int64_t total) : total_(total) {}
  /// The window of cycle k (k never decreasing from one call to the next).
  template <class Make>
  const InputWindow& window(std::int64_t k, Make&& make) {
    constexpr std::int64_t w = InputWindow::kWindow;
    for (; made_ < std::min(k + w, total_); ++made_) ring_[static_cast<std::size_t>(made_ % w)] = make(made_);
    window_.first = k;
    for (std::int64_t i = 0; i < w; ++i)
      window_.inputs[static_cast<std::size_t>(i)] =
          k + i < total_ ? ring_[static_cast<std::size_t>((k + i) % w)] : OperatorInput{};
    return window_;
  }

 private:
  std::int64_t total_, made_ = 0;
  std::array<OperatorInput, InputWindow::kWindow> ring_{};  // cycles made_ − kWindow … made_ − 1
  InputWindow window_;
};

class InputHandover {
 public:
  /// Setup. @param period_s the loop's period [s], > 0.
  /// @throws std::invalid_argument for a period that is not positive and finite.
  explicit InputHandover(double period_s) : period_(period_s) {
    if (!(std::isfinite(period_s) && period_s > 0.0))
      throw std::invalid_argument("input handover: expected a positive finite period [s]");
  }
  InputHandover(const InputHandover&) = delete;
  InputHandover& operator=(const InputHandover&) = delete;

  // ---- the input thread (window 0: any one thread before the loop starts) ----

  /// Sleeps on `clock` until the turn of cycle k ((a) and (b) above). Returns false, at the
  /// next poll, once stop() was called. Real-time (no allocation).
  bool wait_turn(std::int64_t k, MonotonicClock& clock) noexcept {
    if (k == 0) return !stopped();
    // (b) first: in a loop that keeps up, (a) then holds already.
    if (begun_.load(std::memory_order_acquire) >= 0) clock.sleep_until(due(k));
    while (begun_.load(std::memory_order_acquire) < k - 1) {
      if (stopped()) return false;
      clock.sleep_until(clock.now() + kPollPeriods * period_);
    }
    clock.sleep_until(due(k));
    return !stopped();
  }
  /// Post `window` (its `first` is the cycle of the turn), made at `time_s` [s, loop clock].
  /// Real-time.
  void post(const InputWindow& window, double time_s) noexcept { box_.post(window, time_s); }

  /// Any thread: wake the input thread out of wait_turn() for good (the loop has ended).
  void stop() noexcept { stop_.store(true, std::memory_order_release); }
  bool stopped() const noexcept { return stop_.load(std::memory_order_acquire); }

  // ---- the control thread ----

  /// Before cycle k, whose nominal start is `target_s` [s]: the input of cycle k and its stamp
  /// for the controller (see the file comment); lets the turn of k + 1 come. Real-time.
  void take(std::int64_t k, double target_s, OperatorInput& input, double& input_time_s) noexcept {
    if (k == 0) origin_ = target_s;
    box_.fetch();
    const Mail<InputWindow>& newest = box_.latest();
    const std::int64_t entry = k - newest.value.first;
    if (newest.sequence > 0 && entry >= 0 && entry < InputWindow::kWindow) {
      input = newest.value.inputs[static_cast<std::size_t>(entry)];
    } else {
      input = OperatorInput{};
      ++misses_;
    }
    input_time_s = newest.sequence == 0 ? -std::numeric_limits<double>::infinity() : std::max(newest.time_s, origin_);
    begun_.store(k, std::memory_order_release);  // publishes origin_ too
  }

  /// Cycles whose input was not in the newest window (control thread, or after the loop ended).
  std::int64_t misses() const noexcept { return misses_; }

 private:
  /// When the turn of cycle k comes at the earliest [s, loop clock]; valid once cycle 0 began.
  double due(std::int64_t k) const noexcept { return origin_ + (static_cast<double>(k) - kLeadPeriods) * period_; }

  /// How far ahead of its cycle a turn comes at the earliest [periods]: the loop has begun the
  /// cycle before (its wake-up latency is a fraction of a period), so the input thread is
  /// rarely made to poll.
  static constexpr double kLeadPeriods = 0.75;
  /// How often a waiting input thread looks whether the loop has begun the cycle it waits for.
  static constexpr double kPollPeriods = 0.125;

  double period_;
  Mailbox<InputWindow> box_;
  double origin_ = 0.0;  // written by the control thread before begun_ = 0 (release)
  std::int64_t misses_ = 0;
  alignas(64) std::atomic<std::int64_t> begun_{-1};
  std::atomic<bool> stop_{false};
};

}  // namespace vfix
