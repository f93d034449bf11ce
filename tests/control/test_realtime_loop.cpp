// The wall-clock loop against the clock itself and the controller's rules: it cannot run faster
// than real time, its periods sit at the set period, inputs reach the cycles through the
// mailbox with their post times (the watchdog holds when the posts stop), every cycle reaches
// the telemetry ring or is counted, start/stop follow the driver lifecycle, the real-time
// settings are reported (never fatal), and a cycle of the loop allocates nothing.
#include <catch2/catch.hpp>

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "helpers.hpp"
#include "support/alloc_counter.hpp"
#include "vfix/control/measured_clock.hpp"
#include "vfix/control/realtime_loop.hpp"
#include "vfix/hardware/loopback_driver.hpp"
#include "support/machine_stall.hpp"

using namespace vfix;
using vfix::test::MockCycle;

namespace {
constexpr double kPeriod = 1e-3;

// The mock cycle, noting on the control thread what a test asks about that thread.
class ProbeCycle {
 public:
  explicit ProbeCycle(const RobotModel& model, std::size_t capacity) : mock(model, kPeriod) {
    allocations.reserve(capacity);
  }
  const CycleResult& step(const Eigen::Ref<const VecX>& q, const OperatorInput& in) noexcept {
    if (allocations.size() < allocations.capacity()) allocations.push_back(vfix::test::allocation_count());
    policy.store(sched_getscheduler(0), std::memory_order_relaxed);
    return mock.step(q, in);
  }
  const QpProblem& last_problem() const noexcept { return mock.last_problem(); }
  const RobotModel& model() const noexcept { return mock.model(); }

  MockCycle mock;
  std::vector<std::size_t> allocations;  // the control thread's allocation count at each step
  std::atomic<int> policy{-1};
};

// A controller whose input watchdog fires after `input_timeout_s`.
struct Rig {
  explicit Rig(double input_timeout_s = 0.03)
      : controller(driver, clock, cycle, ControllerSettings{.period_s = kPeriod, .input_timeout_s = input_timeout_s}) {}
  RobotModel model = vfix::test::make_chain(3);
  LoopbackDriver driver{VecX::Zero(3)};
  MonotonicClock clock;
  ProbeCycle cycle{model, 4096};
  BasicController<ProbeCycle> controller;
};

std::vector<LoopSample> drain(SpscRing<LoopSample>& ring) {
  std::vector<LoopSample> out;
  LoopSample s;
  while (ring.try_pop(s)) out.push_back(s);
  return out;
}
}  // namespace

TEST_CASE("realtime loop: paced by the wall clock, every cycle in the telemetry ring") {
  Rig rig;
  const int cycles = 300;
  BasicRealtimeLoop<ProbeCycle> loop(rig.controller, rig.clock, {.max_cycles = cycles});
  std::vector<LoopSample> logged;
  std::atomic<bool> done{false};
  loop.start();
  std::thread logger([&] {  // the logger thread pops while the loop pushes
    LoopSample s;
    for (bool finished = false; !finished;) {
      finished = done.load();  // one more drain after the loop has ended
      while (loop.telemetry().try_pop(s)) logged.push_back(s);
    }
  });
  loop.wait();
  done = true;
  logger.join();
  CHECK_FALSE(loop.running());
  const RealtimeStats st = loop.stats();
  CHECK(st.cycles == cycles);
  CHECK(rig.controller.counters().cycles == cycles);
  CHECK(rig.driver.cycles() == cycles);
  CHECK(rig.driver.state() == LifecycleState::inactive);  // wait() stopped the controller
  // A grid of 300 periods takes at least 299 periods of wall time (the simulated clock: ~0),
  // less the first wake-up's lateness: the wall time starts at that wake-up, the grid before it.
  CHECK(st.wall_s >= (cycles - 1) * kPeriod - st.max_wakeup_latency_s);
  CHECK(st.period_s.count == static_cast<std::size_t>(cycles - 1));
  CHECK(st.period_s.median == Approx(kPeriod).epsilon(0.1));  // sanity only: the machine is shared
  CHECK(st.wakeup_latency_s.count == static_cast<std::size_t>(cycles));
  CHECK(st.max_wakeup_latency_s >= 0.0);  // an absolute sleep never wakes early
  CHECK(st.max_wakeup_latency_s == st.wakeup_latency_s.max);
  CHECK(st.deadline_misses == rig.controller.counters().deadline_misses);
  REQUIRE(logged.size() + st.telemetry_dropped == static_cast<std::size_t>(cycles));
  for (std::size_t k = 1; k < logged.size(); ++k) {
    CHECK(logged[k].cycle > logged[k - 1].cycle);
    CHECK(logged[k].time_s > logged[k - 1].time_s);
  }
}

TEST_CASE("realtime loop: inputs arrive with their post times, the watchdog holds when posts stop") {
  // The rules hold in every run; the counts need a machine that let both threads run at least
  // every 10 ms (up to three attempts on a shared one).
  bool counted = false;
  for (int attempt = 0; attempt < 3 && !counted; ++attempt) {
    Rig rig;
    const ControllerSettings& cs = rig.controller.settings();
    BasicRealtimeLoop<ProbeCycle> loop(rig.controller, rig.clock, {.max_cycles = 250});
    loop.start();
    double last_post = 0.0, longest_sleep = 0.0;
    std::thread operator_thread([&] {  // 100 ms of posts every 0.5 ms, each carrying its own time
      const double begin = rig.clock.now();
      last_post = begin;
      for (double t = begin; t < begin + 0.1; t = rig.clock.now()) {
        loop.input().post(OperatorInput{.linear = Vec3(1e-7, 0.0, t * 1e-9)}, t);
        longest_sleep = std::max(longest_sleep, t - last_post);
        last_post = t;
        std::this_thread::sleep_for(std::chrono::microseconds(500));
      }
    });
    operator_thread.join();
    loop.wait();
    const std::vector<LoopSample> logged = drain(loop.telemetry());
    REQUIRE(logged.size() == 250);
    int moved = 0, held_after = 0, after = 0;
    double longest_gap = 0.0;
    for (std::size_t k = 0; k < logged.size(); ++k) {
      const LoopSample& s = logged[k];
      const double age = s.time_s - s.input_time_s;
      CHECK(s.stale_input == !(age <= cs.input_timeout_s));  // the watchdog rule, controller.hpp
      if (std::isfinite(s.input_time_s)) CHECK(s.input.linear.z() == Approx(s.input_time_s * 1e-9));
      if (!s.stale_input) CHECK(s.status == ControlStatus::ok);
      if (s.status == ControlStatus::ok) ++moved;
      if (s.time_s > last_post + cs.input_timeout_s + kPeriod) {
        ++after;
        if (s.stale_input && s.status == ControlStatus::hold) ++held_after;
      }
      if (k > 0) longest_gap = std::max(longest_gap, s.time_s - logged[k - 1].time_s);
    }
    CHECK(held_after == after);
    if (longest_gap > vfix::test::kMachineStall || longest_sleep > vfix::test::kMachineStall) {
      WARN("attempt " << attempt << ": the loop stalled " << longest_gap << " s, the operator " << longest_sleep
                      << " s");
      continue;
    }
    counted = true;
    // 130 ms of fresh inputs (posts, then the watchdog's 30 ms), a cycle at least every
    // longest_gap: half of the cycles that leaves (65 at 1 kHz).
    CHECK(moved >= 0.5 * 0.13 / std::max(longest_gap, kPeriod));
    CHECK(after >= 50);  // 250 cycles, none before its nominal start
  }
  if (!counted) WARN("every attempt had a thread stall: the machine is overloaded; the counts not checked");
}

TEST_CASE("realtime loop: stop() ends an unbounded run and deactivates the driver, start() again") {
  Rig rig;
  BasicRealtimeLoop<ProbeCycle> loop(rig.controller, rig.clock);
  for (int round = 0; round < 2; ++round) {
    loop.start();
    CHECK(loop.running());
    CHECK(rig.driver.state() == LifecycleState::active);
    CHECK_THROWS_WITH(loop.start(), Catch::Contains("already started"));
    // Ten cycles, however long a loaded machine takes for them (5 s at most), then stop.
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    std::int64_t seen = 0;
    LoopSample sample;
    while (seen < 10 && std::chrono::steady_clock::now() < give_up)
      if (loop.telemetry().try_pop(sample))
        ++seen;
      else
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    loop.stop();
    drain(loop.telemetry());  // the cycles after the tenth: not the next round's
    CHECK_FALSE(loop.running());
    CHECK(rig.driver.state() == LifecycleState::inactive);
    const RealtimeStats st = loop.stats();
    CHECK(seen == 10);
    CHECK(st.cycles >= seen);
    CHECK(st.wall_s <= 6.0);
  }
}

TEST_CASE("realtime loop: settings are validated, real-time scheduling is reported, never fatal") {
  Rig rig(10.0);  // one post before start() keeps every cycle running the cycle
  using Loop = BasicRealtimeLoop<ProbeCycle>;
  CHECK_THROWS_WITH(Loop(rig.controller, rig.clock, {.priority = 200}), Catch::Contains("priority"));
  CHECK_THROWS_WITH(Loop(rig.controller, rig.clock, {.telemetry_capacity = 0}), Catch::Contains("telemetry_capacity"));
  CHECK_THROWS_WITH(Loop(rig.controller, rig.clock, {.max_cycles = -1}), Catch::Contains("max_cycles"));

  RealtimeSettings s{.priority = 10, .max_cycles = 20};
#ifndef VFIX_SANITIZED
  s.lock_memory = true;  // (a sanitizer's shadow memory cannot be locked)
#endif
  Loop loop(rig.controller, rig.clock, s);
  loop.input().post(OperatorInput{}, rig.clock.now());
  loop.start();
  loop.wait();
  const SchedulingReport& r = loop.scheduling();
  INFO(r.message);
  CHECK(loop.stats().cycles == 20);
  // What the report says is what the control thread ran with.
  CHECK(r.fifo == (rig.cycle.policy.load() == SCHED_FIFO));
  CHECK(r.message.find(r.fifo ? "SCHED_FIFO: priority 10" : "not permitted") != std::string::npos);
  if (s.lock_memory)
    CHECK(r.message.find(r.memory_locked ? "memory locked" : "mlockall: not permitted") != std::string::npos);
  if (r.memory_locked) munlockall();  // the rest of the test binary is not real-time
}

TEST_CASE("realtime loop: a cycle allocates nothing, with an operator and a logger thread running") {
  if (!vfix::test::allocation_counting_enabled()) {
    WARN("allocation counting is off in this build (sanitizers): skipped");
    return;
  }
  Rig rig(10.0);  // every cycle runs the cycle, however late the operator thread starts
  const int cycles = 200;
  BasicRealtimeLoop<ProbeCycle> loop(rig.controller, rig.clock, {.max_cycles = cycles});
  std::atomic<bool> done{false};
  loop.input().post(OperatorInput{}, rig.clock.now());  // so that the first cycle runs the cycle too
  loop.start();
  std::thread operator_thread([&] {
    while (!done.load()) {
      loop.input().post(OperatorInput{.linear = Vec3(1e-7, 0.0, 0.0)}, rig.clock.now());
      std::this_thread::sleep_for(std::chrono::microseconds(300));
    }
  });
  std::thread logger([&] {
    LoopSample s;
    while (!done.load()) loop.telemetry().try_pop(s);
  });
  loop.wait();
  done = true;
  operator_thread.join();
  logger.join();
  const std::vector<std::size_t>& a = rig.cycle.allocations;
  REQUIRE(a.size() == static_cast<std::size_t>(cycles));
  // From the second cycle on (the first follows the thread's own start-up): every loop
  // iteration, i.e. sleep, mailbox fetch, controller cycle, statistics and ring push.
  CHECK(a.back() - a[1] == 0);
}

TEST_CASE("measured clock: one wake-up per new target, never early, periods between wake-ups") {
  MeasuredClock clock(16);
  const double t0 = clock.now() + 1e-3;
  for (int k = 0; k < 5; ++k) {
    clock.sleep_until(t0 + k * kPeriod);
    CHECK(clock.now() >= t0 + k * kPeriod);
    clock.sleep_until(t0 + k * kPeriod);  // the controller's own sleep to the same start: not counted
  }
  const LoopTiming& t = clock.timing();
  CHECK(t.wakeups() == 5);
  CHECK(t.latencies().samples().size() == 5);
  CHECK(t.periods().samples().size() == 4);
  for (double l : t.latencies().samples()) CHECK(l >= 0.0);
  double sum = 0.0;
  for (double p : t.periods().samples()) sum += p;
  // The periods add up to the span between the first and the last wake-up.
  CHECK(sum == Approx(4 * kPeriod + t.latencies().samples().back() - t.latencies().samples().front()).margin(1e-9));
}
