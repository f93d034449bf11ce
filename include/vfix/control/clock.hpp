#pragma once
/// @file
/// The controller's notion of time: a real steady clock that sleeps until the next period, or
/// a simulated clock that jumps there at once (tests, `vfix run`: as fast as possible).

#include <chrono>
#include <thread>

namespace vfix {

/// Time source of the control loop. Times are seconds from an arbitrary origin.
class Clock {
 public:
  virtual ~Clock() = default;
  /// Real-time: the current time [s].
  virtual double now() noexcept = 0;
  /// Real-time: block until now() ≥ t [s]; returns at once if t is past.
  virtual void sleep_until(double t) noexcept = 0;
};

/// std::chrono::steady_clock, origin at construction; sleeps with std::this_thread.
class SteadyClock final : public Clock {
 public:
  SteadyClock() noexcept : origin_(std::chrono::steady_clock::now()) {}
  double now() noexcept override {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - origin_).count();
  }
  void sleep_until(double t) noexcept override {
    const auto target =
        origin_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(t));
    std::this_thread::sleep_until(target);
  }

 private:
  std::chrono::steady_clock::time_point origin_;
};

/// Simulated time: now() returns the simulated time, sleep_until() jumps to the target, and
/// advance() lets a test spend simulated time inside a cycle (e.g. to provoke a deadline miss).
class SimulatedClock final : public Clock {
 public:
  explicit SimulatedClock(double start = 0.0) noexcept : t_(start) {}
  double now() noexcept override { return t_; }
  void sleep_until(double t) noexcept override {
    if (t > t_) t_ = t;
  }
  /// Spend `dt` seconds (≥ 0; negative values are ignored).
  void advance(double dt) noexcept {
    if (dt > 0.0) t_ += dt;
  }

 private:
  double t_;
};

}  // namespace vfix
