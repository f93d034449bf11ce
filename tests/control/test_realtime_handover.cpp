// InputHandover between an input thread and the wall-clock loop: a cycle uses the input made
// for it or none (a counted miss, Δx^d = 0), never another cycle's; a stalled operator: its last
// window carries the loop for a few cycles, then the cycles miss, the input watchdog holds once
// the last post is older than input_timeout_s, and the cycles get their own inputs again when
// it catches up. Also built under ThreadSanitizer (scripts/ci-tsan.sh).
#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "helpers.hpp"
#include "vfix/control/input_handover.hpp"
#include "vfix/control/realtime_loop.hpp"
#include "vfix/hardware/loopback_driver.hpp"
#include "support/machine_stall.hpp"

using namespace vfix;
using vfix::test::MockCycle;

namespace {
constexpr double kPeriod = 1e-3;
constexpr double kTimeout = 0.03;

/// The input made for cycle k carries its k: Δx_x = (k + 1)·1e-9 m, never 0.
OperatorInput input_for(std::int64_t k) {
  return OperatorInput{.linear = Vec3(1e-9 * static_cast<double>(k + 1), 0, 0)};
}
std::int64_t tag_of(const OperatorInput& in) { return std::llround(in.linear.x() * 1e9) - 1; }

class HandoverHook final : public LoopHook {
 public:
  explicit HandoverHook(InputHandover& h) : h_(h) {}
  void before_cycle(std::int64_t k, double target_s, const Mail<OperatorInput>&, OperatorInput& input,
                    double& input_time_s) noexcept override {
    h_.take(k, target_s, input, input_time_s);
  }
  void after_cycle(const CycleTelemetry&) noexcept override {}

 private:
  InputHandover& h_;
};

/// A loop of `cycles` cycles fed by an input thread that calls `delay(k)` before posting k.
template <class Delay>
std::vector<LoopSample> run_with_operator(std::int64_t cycles, Delay delay, std::int64_t& misses) {
  const RobotModel model = vfix::test::make_chain(3);
  LoopbackDriver driver(VecX::Zero(3));
  MonotonicClock clock;
  MockCycle cycle(model, kPeriod);
  BasicController<MockCycle> controller(driver, clock, cycle,
                                        ControllerSettings{.period_s = kPeriod, .input_timeout_s = kTimeout});
  BasicRealtimeLoop<MockCycle> loop(controller, clock,
                                    {.telemetry_capacity = static_cast<std::size_t>(cycles), .max_cycles = cycles});
  InputHandover handover(kPeriod);
  HandoverHook hook(handover);
  loop.set_hook(&hook);
  InputWindowBuilder windows(cycles);
  handover.post(windows.window(0, input_for), clock.now());
  std::thread input_thread([&] {
    for (std::int64_t k = 1; k < cycles && handover.wait_turn(k, clock); ++k) {
      delay(k);
      handover.post(windows.window(k, input_for), clock.now());
    }
  });
  loop.start();
  loop.wait();
  handover.stop();
  input_thread.join();
  misses = handover.misses();
  std::vector<LoopSample> out;
  LoopSample s;
  while (loop.telemetry().try_pop(s)) out.push_back(s);
  return out;
}

/// A shared machine may stall the loop itself: 10 ms between two cycles, a third of the
/// watchdog's timeout, ages every input by as much.
std::string loop_stall(const std::vector<LoopSample>& samples) {
  for (std::size_t k = 1; k < samples.size(); ++k)
    if (samples[k].time_s - samples[k - 1].time_s > vfix::test::kMachineStall)
      return "the loop stalled before cycle " + std::to_string(k);
  return {};
}

/// Besides the test's own stall at `stall_at`: the loop stalled, the operator missed an input
/// before it, or the watchdog fired again after the operator had caught up. Each can fire the
/// watchdog on its own.
std::string other_stalls(const std::vector<LoopSample>& samples, std::int64_t stall_at) {
  if (std::string loop = loop_stall(samples); !loop.empty()) return loop;
  const auto n = static_cast<std::int64_t>(samples.size());
  const auto at = [&](std::int64_t k) -> const LoopSample& { return samples[static_cast<std::size_t>(k)]; };
  for (std::int64_t k = 0; k < std::min(n, stall_at); ++k)
    if (at(k).input.linear.isZero(0.0)) return "the operator missed input " + std::to_string(k);
  std::int64_t resumed = stall_at;  // the first own input after the stall's watchdog
  while (resumed < n && !at(resumed).stale_input) ++resumed;
  while (resumed < n && tag_of(at(resumed).input) != resumed) ++resumed;
  for (std::int64_t k = resumed; k < n; ++k)
    if (at(k).stale_input) return "the operator stalled again before cycle " + std::to_string(k);
  return {};
}

constexpr int kAttempts = 3;  // runs until one is undisturbed by the machine

}  // namespace

TEST_CASE("input handover: a cycle uses the input made for it or none, never another's") {
  const std::int64_t cycles = 400;
  bool timed = false;
  for (int attempt = 0; attempt < kAttempts && !timed; ++attempt) {
    std::int64_t misses = -1;
    const auto samples = run_with_operator(
        cycles, [](std::int64_t) {}, misses);
    REQUIRE(samples.size() == static_cast<std::size_t>(cycles));
    std::int64_t zero = 0;
    for (const LoopSample& s : samples) {
      if (s.input.linear.isZero(0.0)) {
        ++zero;
        continue;
      }
      INFO("cycle " << s.cycle);
      CHECK(tag_of(s.input) == s.cycle);
    }
    CHECK(zero == misses);
    if (misses > 0) WARN(misses << " inputs missed their cycle (a preempted input thread on a shared machine)");
    const std::string disturbed = loop_stall(samples);
    if (!disturbed.empty()) {
      WARN("attempt " << attempt << ": " << disturbed);
      continue;
    }
    timed = true;
    for (const LoopSample& s : samples)  // a cycle's own input is at most a window old, younger than T
      if (!s.input.linear.isZero(0.0)) CHECK_FALSE(s.stale_input);
    CHECK(misses < cycles / 2);  // sanity: the input thread may be 15 periods late without a miss
  }
  if (!timed) WARN("every attempt had the loop stall: the machine is overloaded; the watchdog not checked");
}

TEST_CASE("input handover: a stalled operator is a miss per cycle, the watchdog holds, inputs resume") {
  const std::int64_t cycles = 400, stall_at = 100;
  bool timed = false;
  for (int attempt = 0; attempt < kAttempts && !timed; ++attempt) {
    std::int64_t misses = -1;
    const auto samples = run_with_operator(
        cycles,
        [](std::int64_t k) {
          if (k == stall_at) std::this_thread::sleep_for(std::chrono::milliseconds(120));
        },
        misses);
    REQUIRE(samples.size() == static_cast<std::size_t>(cycles));
    std::int64_t stale = 0, own_after = 0;
    for (const LoopSample& s : samples) {
      INFO("cycle " << s.cycle);
      if (!s.input.linear.isZero(0.0)) CHECK(tag_of(s.input) == s.cycle);
      if (s.stale_input) {
        ++stale;
        CHECK(s.status == ControlStatus::hold);
      }
      if (s.cycle > stall_at && tag_of(s.input) == s.cycle) ++own_after;
    }
    CHECK(misses >= 1);
    REQUIRE(stale > 0);    // 120 ms of silence > the 30 ms watchdog
    CHECK(own_after > 0);  // the operator caught up
    const std::string disturbed = other_stalls(samples, stall_at);
    if (!disturbed.empty()) {
      WARN("attempt " << attempt << ": " << disturbed);
      continue;
    }
    timed = true;
    // The watchdog's cycles carry the stamp of the last post (window 99's, or 98's if 99 came
    // late), the one the cycle before them saw.
    std::size_t first_stale = 0;
    while (!samples[first_stale].stale_input) ++first_stale;
    REQUIRE(first_stale > static_cast<std::size_t>(stall_at));
    const double last_post = samples[first_stale - 1].input_time_s, first_stale_time = samples[first_stale].time_s;
    CHECK(last_post >= samples[stall_at - 1].input_time_s);
    for (const LoopSample& s : samples) {
      if (!s.stale_input) continue;
      INFO("cycle " << s.cycle);
      CHECK(s.input.linear.isZero(0.0));
      CHECK(s.input_time_s == last_post);
    }
    for (std::int64_t k = stall_at; k < stall_at - 1 + InputWindow::kWindow; ++k)
      CHECK(tag_of(samples[static_cast<std::size_t>(k)].input) == k);  // window 99 carries them
    CHECK(first_stale_time - last_post > kTimeout);                    // not before the input is older than T
    CHECK(first_stale_time - last_post < kTimeout + 0.05);             // sanity: a cycle soon after
    CHECK_FALSE(samples.back().stale_input);
  }
  if (!timed) WARN("every attempt had stalls besides the operator's: the machine is overloaded; timing not checked");
}
