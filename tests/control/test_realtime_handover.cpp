// InputHandover between an input thread and the wall-clock loop: a cycle uses the input made
// for it or none (a counted miss, Δx^d = 0), never another cycle's; a stalled operator: its last
// window carries the loop for a few cycles, then the cycles miss, the input watchdog holds once
// the last post is older than input_timeout_s, and the cycles get their own inputs again when
// it catches up. Also built under ThreadSanitizer (scripts/ci-tsan.sh).
#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "helpers.hpp"
#include "vfix/control/input_handover.hpp"
#include "vfix/control/realtime_loop.hpp"
#include "vfix/hardware/loopback_driver.hpp"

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

}  // namespace

TEST_CASE("input handover: a cycle uses the input made for it or none, never another's") {
  const std::int64_t cycles = 400;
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
    CHECK_FALSE(s.stale_input);
  }
  CHECK(zero == misses);
  if (misses > 0) WARN(misses << " inputs missed their cycle (a preempted input thread on a shared machine)");
  CHECK(misses < cycles / 2);  // sanity: the input thread may be 15 periods late without a miss
}

TEST_CASE("input handover: a stalled operator is a miss per cycle, the watchdog holds, inputs resume") {
  const std::int64_t cycles = 400, stall_at = 100;
  std::int64_t misses = -1;
  const auto samples = run_with_operator(
      cycles,
      [](std::int64_t k) {
        if (k == stall_at) std::this_thread::sleep_for(std::chrono::milliseconds(120));
      },
      misses);
  REQUIRE(samples.size() == static_cast<std::size_t>(cycles));
  // During the stall every cycle carries the stamp of the last post, window 99's.
  const double last_post = samples[stall_at - 1].input_time_s;
  std::int64_t stale = 0, own_after = 0;
  double first_stale_time = -1.0;
  for (const LoopSample& s : samples) {
    INFO("cycle " << s.cycle);
    if (!s.input.linear.isZero(0.0)) CHECK(tag_of(s.input) == s.cycle);
    if (s.stale_input) {
      ++stale;
      if (first_stale_time < 0.0) first_stale_time = s.time_s;
      CHECK(s.input.linear.isZero(0.0));
      CHECK(s.input_time_s == last_post);
      CHECK(s.status == ControlStatus::hold);
    }
    if (s.cycle > stall_at && tag_of(s.input) == s.cycle) ++own_after;
  }
  CHECK(misses >= 1);
  for (std::int64_t k = stall_at; k < stall_at - 1 + InputWindow::kWindow; ++k)
    CHECK(tag_of(samples[static_cast<std::size_t>(k)].input) == k);  // window 99 carries them
  REQUIRE(stale > 0);                                                // 120 ms of silence > the 30 ms watchdog
  CHECK(first_stale_time - last_post > kTimeout);                    // not before the input is older than T
  CHECK(first_stale_time - last_post < kTimeout + 0.05);             // sanity: a cycle soon after (shared machine)
  CHECK(own_after > 0);                                              // the operator caught up
  CHECK_FALSE(samples.back().stale_input);
}
