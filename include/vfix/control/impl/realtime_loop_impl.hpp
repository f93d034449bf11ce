#pragma once
// Implementation of BasicRealtimeLoop (realtime_loop.hpp). Not a public header on its own.

#include <algorithm>
#include <stdexcept>

namespace vfix {

namespace detail {
inline LoopSample loop_sample_like(int dof) {
  LoopSample s;
  s.measured = VecX::Zero(dof);
  s.command = VecX::Zero(dof);
  return s;
}
}  // namespace detail

template <CycleLike Cycle>
BasicRealtimeLoop<Cycle>::BasicRealtimeLoop(ControllerType& controller, MonotonicClock& clock,
                                            RealtimeSettings settings)
    : controller_(controller),
      clock_(clock),
      settings_((detail::validate(settings), settings)),
      telemetry_(settings_.telemetry_capacity,
                 detail::loop_sample_like(static_cast<int>(controller.limits().lower.size()))),
      sample_(detail::loop_sample_like(static_cast<int>(controller.limits().lower.size()))),
      timing_(settings_.sample_capacity),
      cycle_time_(settings_.sample_capacity) {}

template <CycleLike Cycle>
void BasicRealtimeLoop<Cycle>::start() {
  if (thread_.joinable()) throw std::runtime_error("realtime loop: already started; stop() first");
  stop_requested_.store(false, std::memory_order_relaxed);
  start_done_ = false;
  start_error_ = nullptr;
  cycles_ = deadline_misses_ = 0;
  timing_.clear();
  cycle_time_.clear();
  running_.store(true, std::memory_order_release);
  thread_ = std::thread([this] { thread_main(); });
  std::unique_lock lock(start_mutex_);
  started_.wait(lock, [this] { return start_done_; });
  if (start_error_) {
    lock.unlock();
    join();
    std::rethrow_exception(start_error_);
  }
}

template <CycleLike Cycle>
void BasicRealtimeLoop<Cycle>::thread_main() {
  bool ok = true;
  try {
    report_ = apply_realtime_settings(settings_);
    controller_.start();
  } catch (...) {
    ok = false;
    start_error_ = std::current_exception();
  }
  {
    std::lock_guard lock(start_mutex_);
    start_done_ = true;
  }
  started_.notify_one();
  if (ok) run_cycles();
  running_.store(false, std::memory_order_release);
}

template <CycleLike Cycle>
void BasicRealtimeLoop<Cycle>::run_cycles() noexcept {
  constexpr double kNever = -std::numeric_limits<double>::infinity();
  while (!stop_requested_.load(std::memory_order_relaxed) &&
         (settings_.max_cycles == 0 || cycles_ < settings_.max_cycles)) {
    const double target = controller_.next_cycle_time();
    clock_.sleep_until(target);
    const double woke = clock_.now();
    input_.fetch();
    const Mail<OperatorInput>& mail = input_.latest();
    sample_.input = mail.value;
    sample_.input_time_s = mail.sequence == 0 ? kNever : mail.time_s;
    if (hook_ != nullptr) hook_->before_cycle(cycles_, target, mail, sample_.input, sample_.input_time_s);
    // The controller's own sleep returns at once: its cycle start is now past.
    const CycleTelemetry& tel = controller_.cycle(sample_.input, sample_.input_time_s);
    if (hook_ != nullptr) hook_->after_cycle(tel);
    record(tel, target, woke);
  }
}

template <CycleLike Cycle>
void BasicRealtimeLoop<Cycle>::record(const CycleTelemetry& tel, double target, double woke) noexcept {
  const double latency = timing_.wake(target, woke);
  cycle_time_.push(tel.cycle_time_s);
  if (tel.deadline_missed) ++deadline_misses_;
  ++cycles_;
  last_end_ = clock_.now();

  sample_.cycle = tel.cycle;
  sample_.time_s = tel.time_s;
  sample_.status = tel.status;
  sample_.wrote = tel.wrote;
  sample_.stale_input = tel.stale_input;
  sample_.deadline_missed = tel.deadline_missed;
  sample_.wakeup_latency_s = latency;
  sample_.cycle_time_s = tel.cycle_time_s;
  sample_.solve_time_s = tel.solve_time_s;
  sample_.measured = tel.measured;
  sample_.command = tel.command;
  sample_.qp_iterations = tel.qp_iterations;
  sample_.conditioning = tel.result != nullptr ? tel.result->conditioning : TaskConditioning{};
  const std::size_t conflicts = tel.result != nullptr ? tel.result->conflicting.size() : 0;
  sample_.conflicting_count = static_cast<int>(std::min(conflicts, sample_.conflicting.size()));
  std::copy_n(tel.result != nullptr ? tel.result->conflicting.data() : nullptr, sample_.conflicting_count,
              sample_.conflicting.begin());
  telemetry_.try_push(sample_);
}

template <CycleLike Cycle>
void BasicRealtimeLoop<Cycle>::set_hook(LoopHook* hook) {
  if (thread_.joinable()) throw std::runtime_error("realtime loop: set the hook before start()");
  hook_ = hook;
}

template <CycleLike Cycle>
void BasicRealtimeLoop<Cycle>::join() {
  if (thread_.joinable()) thread_.join();
}

template <CycleLike Cycle>
void BasicRealtimeLoop<Cycle>::stop() {
  if (!thread_.joinable()) return;
  stop_requested_.store(true, std::memory_order_relaxed);
  wait();
}

template <CycleLike Cycle>
void BasicRealtimeLoop<Cycle>::wait() {
  if (!thread_.joinable()) return;  // never started, or start() failed and joined already
  join();
  controller_.stop();
}

template <CycleLike Cycle>
RealtimeStats BasicRealtimeLoop<Cycle>::stats() const {
  RealtimeStats s;
  s.cycles = cycles_;
  s.deadline_misses = deadline_misses_;
  s.telemetry_dropped = telemetry_.dropped();
  s.samples_dropped = timing_.latencies().dropped();
  s.period_s = timing_.periods().stats();
  s.wakeup_latency_s = timing_.latencies().stats();
  s.cycle_time_s = cycle_time_.stats();
  s.max_wakeup_latency_s = timing_.max_latency();
  s.wall_s = cycles_ > 0 ? last_end_ - timing_.first_wake() : 0.0;
  return s;
}

}  // namespace vfix
