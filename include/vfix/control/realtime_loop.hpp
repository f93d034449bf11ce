#pragma once
/// @file
/// A controller on its own thread, paced by the wall clock: the loop a robot controller runs.
///
/// Every cycle k the control thread
///   1. sleeps (absolute time, MonotonicClock) until the controller's next cycle start t_k;
///   2. takes the newest operator input from the mailbox, with the time it was posted, so
///      that the controller's input watchdog holds when the operator stops posting;
///   3. runs the program's LoopHook, if any, around one controller cycle (controller.hpp) and pushes a LoopSample to the telemetry
///      ring for a logger thread; a full ring drops the sample and counts it.
/// Measured per cycle: the period (wake_k − wake_{k−1}), the wake-up latency (wake_k − t_k),
/// the cycle's own time, and deadline misses (a cycle whose work ended after t_k + period;
/// the controller then restarts its grid at the end of that cycle instead of bursting).
///
/// Lifecycle (ros2_control style; not real-time): start() spawns the thread, which applies the
/// real-time settings (mlockall, SCHED_FIFO; refused ones are reported, never fatal) and
/// starts the controller (driver configure + activate); stop() ends the thread after at most
/// one period and stops the controller (driver deactivate). In between, the controller
/// belongs to the control thread: do not call it from another thread.
/// The loop allocates nothing per cycle (with the controller and the cycle solver real-time).

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <limits>
#include <mutex>
#include <string>
#include <thread>

#include "vfix/control/controller.hpp"
#include "vfix/control/loop_timing.hpp"
#include "vfix/control/mailbox.hpp"
#include "vfix/control/monotonic_clock.hpp"
#include "vfix/control/spsc_ring.hpp"
#include "vfix/control/telemetry.hpp"

namespace vfix {

struct RealtimeSettings {
  int priority = 0;                       ///< SCHED_FIFO priority in [1, 99]; 0: normal scheduling
  bool lock_memory = false;               ///< mlockall(MCL_CURRENT | MCL_FUTURE) before the first cycle
  std::size_t sample_capacity = 100'000;  ///< cycles whose timings are kept for the statistics
  std::size_t telemetry_capacity = 4096;  ///< telemetry ring slots (rounded up to a power of two)
  std::int64_t max_cycles = 0;            ///< stop by itself after this many cycles; 0: until stop()
};

/// What the control thread obtained of RealtimeSettings (filled before the first cycle).
struct SchedulingReport {
  bool memory_locked = false;  ///< mlockall succeeded
  bool fifo = false;           ///< the thread runs SCHED_FIFO at `priority`
  int priority = 0;            ///< the SCHED_FIFO priority obtained (0: normal scheduling)
  std::string message;         ///< one line per setting: what was asked, what was obtained, why not
};

/// One cycle as the logger thread sees it (copied into the ring; no pointers into the loop).
struct LoopSample {
  std::int64_t cycle = -1;
  double time_s = 0.0;  ///< cycle start on the loop's clock [s]
  ControlStatus status = ControlStatus::not_run;
  bool wrote = false;
  bool stale_input = false;
  bool deadline_missed = false;
  double wakeup_latency_s = 0.0;  ///< wake-up − nominal start [s]
  double cycle_time_s = 0.0;      ///< the controller cycle's own time [s]
  double solve_time_s = 0.0;      ///< of which the solver [s]
  OperatorInput input;            ///< the input the cycle used
  double input_time_s = 0.0;      ///< when it was posted [s] (−∞ before the first post)
  VecX measured;                  ///< measured joint position [m or rad]
  VecX command;                   ///< set-point written (or the last one) [m or rad]
  int qp_iterations = 0;
  /// The conflict the cycle named (CycleResult::conflicting), its first conflicting_count
  /// entries (at most FailureDump::kMaxConflicting).
  std::array<int, FailureDump::kMaxConflicting> conflicting{};
  int conflicting_count = 0;
  TaskConditioning conditioning;  ///< CycleResult::conditioning of the cycle
};

/// A program's own steps of every cycle on the control thread, around the controller's cycle:
/// e.g. switching the cycle solver between the phases of a script, or completing the input
/// from the tool state. Real-time: called every cycle, must not allocate, block or throw.
class LoopHook {
 public:
  virtual ~LoopHook() = default;
  /// Before cycle k (from 0), whose nominal start is `target_s` [s]: `input` and
  /// `input_time_s` hold the mailbox's newest post `newest` (−∞: none yet); the hook may
  /// change them.
  virtual void before_cycle(std::int64_t k, double target_s, const Mail<OperatorInput>& newest, OperatorInput& input,
                            double& input_time_s) noexcept = 0;
  /// After the cycle, with its telemetry.
  virtual void after_cycle(const CycleTelemetry& tel) noexcept = 0;
};

/// Timing of a run (after stop()). Percentiles over the first sample_capacity cycles.
struct RealtimeStats {
  std::int64_t cycles = 0;
  std::int64_t deadline_misses = 0;     ///< cycles whose work ended after the next period began
  std::uint64_t telemetry_dropped = 0;  ///< samples the logger did not take in time
  std::size_t samples_dropped = 0;      ///< cycles beyond sample_capacity (counted, not in the percentiles)
  TimingStats period_s;                 ///< wake_k − wake_{k−1} [s]
  TimingStats wakeup_latency_s;         ///< wake_k − t_k [s]
  TimingStats cycle_time_s;             ///< the controller cycle's own time [s]
  double max_wakeup_latency_s = 0.0;    ///< over every cycle (also beyond sample_capacity) [s]
  double wall_s = 0.0;                  ///< first wake-up to the end of the last cycle [s]
};

/// Not real-time: applies `priority` and `lock_memory` to the calling thread (RealtimeLoop does
/// so on its control thread; a program that paces a loop itself may call it) and says what it
/// got. Never throws for a refusal: it is reported.
SchedulingReport apply_realtime_settings(const RealtimeSettings& settings);

namespace detail {
/// Not real-time: @throws std::invalid_argument naming the setting that is out of range.
void validate(const RealtimeSettings& settings);
}  // namespace detail

template <CycleLike Cycle>
class BasicRealtimeLoop {
 public:
  using ControllerType = BasicController<Cycle>;

  /// Setup (allocates). `controller` must have been built with `clock` (the loop sleeps on it
  /// and stamps the inputs with it). @throws std::invalid_argument for bad settings.
  BasicRealtimeLoop(ControllerType& controller, MonotonicClock& clock, RealtimeSettings settings = {});
  ~BasicRealtimeLoop() { stop(); }
  BasicRealtimeLoop(const BasicRealtimeLoop&) = delete;
  BasicRealtimeLoop& operator=(const BasicRealtimeLoop&) = delete;

  /// Not real-time: start the control thread and return once the controller runs.
  /// @throws std::runtime_error if running already, or the controller refused to start.
  void start();
  /// Not real-time: end the control thread (within one period) and stop the controller.
  void stop();
  /// Not real-time, before start(): run `hook` (not owned; null: none) around every cycle.
  void set_hook(LoopHook* hook);
  /// Not real-time: wait until a run with max_cycles ends by itself, then as stop().
  void wait();
  /// True from start() until the thread has ended (by stop() or after max_cycles).
  bool running() const noexcept { return running_.load(std::memory_order_acquire); }

  /// Operator input (single producer): post(input, clock.now()) from one thread.
  Mailbox<OperatorInput>& input() noexcept { return input_; }
  /// Telemetry (single consumer): try_pop() from one logger thread.
  SpscRing<LoopSample>& telemetry() noexcept { return telemetry_; }
  /// What the thread obtained of the real-time settings (valid after start()).
  const SchedulingReport& scheduling() const noexcept { return report_; }
  /// Not real-time (sorts); valid after stop() or wait().
  RealtimeStats stats() const;
  const RealtimeSettings& settings() const noexcept { return settings_; }

 private:
  void thread_main();
  void run_cycles() noexcept;
  void record(const CycleTelemetry& tel, double target, double woke) noexcept;
  void join();

  ControllerType& controller_;
  MonotonicClock& clock_;
  RealtimeSettings settings_;
  Mailbox<OperatorInput> input_;
  SpscRing<LoopSample> telemetry_;
  LoopSample sample_;
  LoopTiming timing_;
  SampleRecorder cycle_time_;
  SchedulingReport report_;
  LoopHook* hook_ = nullptr;

  std::thread thread_;
  std::atomic<bool> stop_requested_{false}, running_{false};
  std::mutex start_mutex_;
  std::condition_variable started_;
  bool start_done_ = false;
  std::exception_ptr start_error_;

  std::int64_t cycles_ = 0, deadline_misses_ = 0;
  double last_end_ = 0.0;
};

/// The production loop, running the cycle of Eq. (1).
using RealtimeLoop = BasicRealtimeLoop<CycleSolver>;

}  // namespace vfix

#include "vfix/control/impl/realtime_loop_impl.hpp"
