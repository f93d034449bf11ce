#include "vfix/control/realtime_loop.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace vfix {

namespace {

// Touch this much stack once, so that its pages are mapped (and locked) before the first cycle.
constexpr std::size_t kStackPrefault = 64 * 1024;

void prefault_stack() {
  unsigned char stack[kStackPrefault];
  std::memset(stack, 0, sizeof stack);
  asm volatile("" : : "r"(stack) : "memory");  // keep the writes: the pages must be touched
}

std::string lock_memory(SchedulingReport& report) {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    report.memory_locked = true;
    prefault_stack();
    return "mlockall: memory locked";
  }
  return std::string("mlockall: not permitted (") + std::strerror(errno) + "); pages may fault in the loop";
}

std::string set_fifo(int priority, SchedulingReport& report) {
  sched_param param{};
  param.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  if (rc == 0) {
    report.fifo = true;
    report.priority = priority;
    return "SCHED_FIFO: priority " + std::to_string(priority);
  }
  return "SCHED_FIFO priority " + std::to_string(priority) + ": not permitted (" + std::strerror(rc) +
         "); normal scheduling";
}

}  // namespace

SchedulingReport apply_realtime_settings(const RealtimeSettings& settings) {
  SchedulingReport report;
  report.message = settings.lock_memory ? lock_memory(report) : "mlockall: not requested";
  report.message += "; ";
  report.message +=
      settings.priority > 0 ? set_fifo(settings.priority, report) : "SCHED_FIFO: not requested (normal scheduling)";
  return report;
}

namespace detail {

void validate(const RealtimeSettings& settings) {
  const int lo = sched_get_priority_min(SCHED_FIFO), hi = sched_get_priority_max(SCHED_FIFO);
  if (settings.priority != 0 && (settings.priority < lo || settings.priority > hi))
    throw std::invalid_argument(
        "realtime loop: priority: expected 0 (normal scheduling) or a SCHED_FIFO priority in [" + std::to_string(lo) +
        ", " + std::to_string(hi) + "], got " + std::to_string(settings.priority));
  if (settings.telemetry_capacity == 0)
    throw std::invalid_argument("realtime loop: telemetry_capacity: expected at least 1 slot, got 0");
  if (settings.max_cycles < 0)
    throw std::invalid_argument("realtime loop: max_cycles: expected >= 0 (0: until stop()), got " +
                                std::to_string(settings.max_cycles));
}

}  // namespace detail
}  // namespace vfix
