#pragma once
/// @file
/// What the controller reports every cycle (status word, timing, residuals), its running
/// counters, and cycle-time statistics (median, p99, p99.9, max) from recorded samples.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "vfix/core/types.hpp"
#include "vfix/hardware/driver.hpp"
#include "vfix/problem/cycle_solver.hpp"

namespace vfix {

/// Outcome of one controller cycle. Only `ok` moves the joints by the cycle's Δq; every other
/// status holds (sends the hold set-point, see controller.hpp) or sends nothing.
enum class ControlStatus {
  not_run,              ///< no cycle yet
  ok,                   ///< the cycle's Δq passed every check and was written
  dead_band,            ///< the cycle's Δq was below the dead band: hold
  hold,                 ///< a watchdog fired (stale operator input or no fresh driver data): hold
  infeasible,           ///< hard fixtures conflict: hold (QP kept for the failure dump)
  verification_failed,  ///< the cycle's own FK check refused the step: hold
  solver_failure,       ///< the solver did not converge: hold
  invalid_input,        ///< NaN/Inf in the measured state or in the operator input: hold
  rejected,             ///< the controller's check refused the command (non-finite, beyond a
                        ///< joint limit or an increment limit): hold
  fault,                ///< driver error: no command is written until reactivate()
  inactive              ///< the driver asked to be deactivated, or is not active: no command
};
/// One word: "not_run", "ok", "dead_band", "hold", "infeasible", "verification_failed",
/// "solver_failure", "invalid_input", "rejected", "fault", "inactive".
std::string_view to_string(ControlStatus s) noexcept;
/// The controller status for a cycle status (ok → ok, dead_band → dead_band, …).
ControlStatus to_control_status(CycleStatus s) noexcept;

/// One cycle, filled by the controller in place (storage sized at setup; valid until the next
/// cycle).
struct CycleTelemetry {
  std::int64_t cycle = -1;  ///< index from 0
  double time_s = 0.0;      ///< controller clock at the start of the cycle [s]
  ControlStatus status = ControlStatus::not_run;
  CycleStatus cycle_status = CycleStatus::not_run;  ///< what the cycle reported (not_run if not solved)
  bool wrote = false;                               ///< a command was written this cycle
  bool fresh_state = false;                         ///< read() returned a new sample
  bool stale_state = false;                         ///< driver watchdog fired
  bool stale_input = false;                         ///< operator-input watchdog fired
  bool deadline_missed = false;                     ///< the cycle ended after its start + period
  DriverReturn read_return = DriverReturn::ok;
  DriverReturn write_return = DriverReturn::ok;  ///< ok when nothing was written
  double solve_time_s = 0.0;                     ///< solver only (from the cycle) [s]
  double cycle_time_s = 0.0;                     ///< whole cycle: read, solve, checks, write (steady clock) [s]
  int qp_iterations = 0;
  VecX measured;  ///< latest valid measured position [m or rad], size dof
  VecX command;   ///< the set-point written, else the last one written (NaN if none)
  /// The cycle's result when the cycle solver ran this cycle, else null.
  const CycleResult* result = nullptr;

  /// Residuals per fixture after the step (empty when the solver did not run) [m or rad].
  std::span<const double> residuals() const noexcept {
    return result ? std::span<const double>(result->residuals) : std::span<const double>();
  }
};

/// Running totals since start(); nothing lost without being counted.
struct ControllerCounters {
  std::int64_t cycles = 0;           ///< cycles run
  std::int64_t writes = 0;           ///< commands written (motion and hold)
  std::int64_t motion = 0;           ///< cycles with status ok
  std::int64_t holds = 0;            ///< cycles that wrote a hold set-point
  std::int64_t silent = 0;           ///< cycles that wrote nothing (fault, inactive, no reference)
  std::int64_t stale_input = 0;      ///< cycles with the input watchdog fired
  std::int64_t stale_state = 0;      ///< cycles with the driver watchdog fired
  std::int64_t rejected = 0;         ///< commands refused by the controller's check
  std::int64_t failures = 0;         ///< infeasible / verification_failed / solver_failure cycles
  std::int64_t failures_dumped = 0;  ///< of those, QPs copied into a dump slot
  std::int64_t read_errors = 0;      ///< read() returned error or deactivate
  std::int64_t write_errors = 0;     ///< write() returned error or deactivate
  std::int64_t deadline_misses = 0;  ///< cycles that ended after start + period
  std::int64_t reactivations = 0;    ///< successful reactivate() calls
};

/// Cycle-time (or solve-time) statistics. Percentiles by the nearest-rank method: the p-th
/// percentile is the ⌈p·N⌉-th smallest sample.
struct TimingStats {
  std::size_t count = 0;
  double median = 0.0;
  double p99 = 0.0;
  double p999 = 0.0;  ///< p99.9
  double max = 0.0;
  double mean = 0.0;
};
/// Not real-time (copies and sorts). All zero for no samples.
TimingStats timing_stats(std::span<const double> samples);

/// A preallocated sample buffer for the real-time path: push() never allocates; samples
/// beyond the capacity are counted in dropped().
class SampleRecorder {
 public:
  SampleRecorder() = default;
  /// Setup: reserve room for `capacity` samples (allocates).
  explicit SampleRecorder(std::size_t capacity) { reserve(capacity); }
  void reserve(std::size_t capacity) { samples_.reserve(capacity); }
  /// Real-time.
  void push(double v) noexcept {
    if (samples_.size() < samples_.capacity())
      samples_.push_back(v);
    else
      ++dropped_;
  }
  void clear() noexcept {
    samples_.clear();
    dropped_ = 0;
  }
  std::span<const double> samples() const noexcept { return samples_; }
  std::size_t dropped() const noexcept { return dropped_; }
  TimingStats stats() const { return timing_stats(samples_); }

 private:
  std::vector<double> samples_;
  std::size_t dropped_ = 0;
};

}  // namespace vfix
