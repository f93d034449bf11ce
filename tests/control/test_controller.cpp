// The controller and its safety layer, on the loopback driver with a mock cycle (helpers.hpp):
// faults stop motion at once, watchdogs hold within T + one cycle, re-activation has no jump,
// every command is finite and within the limits whatever the input, nothing is lost uncounted,
// no allocation per cycle, deadline misses counted, failing QPs captured.
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <random>

#include "helpers.hpp"
#include "support/alloc_counter.hpp"
#include "support/seed.hpp"
#include "vfix/hardware/loopback_driver.hpp"

using namespace vfix;
using vfix::test::MockCycle;

namespace {
constexpr double kDt = 1e-3;
constexpr double kTol = 1e-9;

/// Model, loopback driver, simulated clock, mock cycle and controller, built in place.
struct Rig {
  RobotModel model;
  LoopbackDriver driver;
  SimulatedClock clock;
  MockCycle cycle;
  BasicController<MockCycle> ctl;

  explicit Rig(LoopbackSettings ls = {}, ControllerSettings cs = {}, MockCycle::Mode mode = MockCycle::Mode::track,
               int dof = 3)
      : model(vfix::test::make_chain(dof)),
        driver(VecX::Zero(dof), std::move(ls)),
        cycle(model, cs.period_s, mode),
        ctl(driver, clock, cycle, cs) {
    ctl.start();
  }
  /// One cycle with a fresh (or the given) input timestamp.
  const CycleTelemetry& step(const OperatorInput& in = {}) { return ctl.cycle(in, ctl.next_cycle_time()); }
  VecX box() const { return model.velocity_limits() * kDt; }
  bool within_step(const VecX& cmd, const VecX& measured) const {
    return ((cmd - measured).cwiseAbs() - box()).maxCoeff() <= kTol;
  }
};

LoopbackSettings recorded(int capacity) {
  LoopbackSettings s;
  s.record_capacity = capacity;
  return s;
}
}  // namespace

TEST_CASE("controller: tracks with the cycle's step, command = measured + dq") {
  Rig rig(recorded(3000));
  rig.cycle.target = VecX::Constant(3, 0.2);
  for (int k = 0; k < 3000; ++k) {
    const CycleTelemetry& t = rig.step();
    REQUIRE(t.status == ControlStatus::ok);
    REQUIRE(t.wrote);
    REQUIRE(t.result != nullptr);
    REQUIRE(t.command == t.measured + t.result->dq);
    REQUIRE(t.time_s == Approx(k * kDt).margin(1e-12));
  }
  CHECK((rig.driver.actual_position() - VecX::Constant(3, 0.2)).norm() < 1e-6);
  CHECK(rig.ctl.counters().motion == 3000);
  CHECK(to_string(rig.ctl.telemetry().status) == "ok");
  CHECK(rig.ctl.telemetry().residuals().empty());
}

TEST_CASE("controller: after a driver error no motion command until reactivate()") {
  for (FaultKind kind : {FaultKind::read_error, FaultKind::write_error}) {
    DYNAMIC_SECTION(to_string(kind)) {
      LoopbackSettings ls;
      ls.faults = {{0.0505, kind, 0.0}};
      Rig rig(ls);
      rig.cycle.target = VecX::Constant(3, 0.4);  // keeps moving the whole time
      int fault_cycle = -1;
      std::int64_t received_at_fault = -1;
      VecX actual_after;
      for (int k = 0; k < 300; ++k) {
        const CycleTelemetry& t = rig.step();
        if (fault_cycle < 0 && t.status == ControlStatus::fault) {
          fault_cycle = k;
          received_at_fault = rig.driver.commands_received();
          CHECK(!t.wrote);
        }
        if (fault_cycle >= 0) {
          INFO("cycle " << k);
          REQUIRE(t.status == ControlStatus::fault);
          REQUIRE(!t.wrote);
          REQUIRE(rig.driver.commands_received() == received_at_fault);  // not even tried
          if (k == fault_cycle + 1) actual_after = rig.driver.actual_position();
          if (k > fault_cycle + 1) REQUIRE(rig.driver.actual_position() == actual_after);
        } else {
          REQUIRE(t.status == ControlStatus::ok);
        }
      }
      CHECK(fault_cycle == 51);
      CHECK(rig.ctl.faulted());
      CHECK(rig.driver.refused_writes() == 0);
      // The cycle of a write error tried to write; every later one is silent.
      CHECK(rig.ctl.counters().silent == 300 - fault_cycle - (kind == FaultKind::write_error));
      // Explicit re-activation: motion resumes at once from the measured state.
      REQUIRE(rig.ctl.reactivate());
      const CycleTelemetry& t = rig.step();
      CHECK(t.status == ControlStatus::ok);
      CHECK(t.wrote);
      CHECK(rig.within_step(t.command, t.measured));
      CHECK(rig.ctl.counters().reactivations == 1);
    }
  }
}

TEST_CASE("controller: driver watchdog holds within T + one cycle of the last fresh sample") {
  ControllerSettings cs;
  cs.state_timeout_s = 0.010;
  LoopbackSettings ls;
  ls.faults = {{0.0995, FaultKind::stall, 0.050}};  // cycles 100 … 149 stale
  Rig rig(ls, cs);
  rig.cycle.target = VecX::Constant(3, 0.4);
  double last_fresh = -1.0, first_hold = -1.0;
  VecX command_before_hold;
  for (int k = 0; k < 250; ++k) {
    const VecX before = rig.ctl.last_command();
    const CycleTelemetry& t = rig.step();
    if (t.fresh_state) last_fresh = t.time_s;
    if (t.status == ControlStatus::hold && first_hold < 0.0) {
      first_hold = t.time_s;
      command_before_hold = before;
    }
    if (t.status == ControlStatus::hold) {
      REQUIRE(t.stale_state);
      REQUIRE(t.wrote);
      REQUIRE(t.command == command_before_hold);  // holds the last set-point
    }
    if (k >= 160) REQUIRE(t.status == ControlStatus::ok);  // fresh again: motion resumes
  }
  REQUIRE(first_hold > 0.0);
  // The last fresh sample before the stall is from cycle 99.
  CHECK(first_hold - 0.099 > cs.state_timeout_s);
  CHECK(first_hold - 0.099 <= cs.state_timeout_s + cs.period_s + 1e-12);
  CHECK(rig.ctl.counters().stale_state == rig.ctl.counters().holds);
  CHECK(last_fresh > 0.15);
}

TEST_CASE("controller: operator watchdog holds within T + one cycle of the last input") {
  ControllerSettings cs;
  cs.input_timeout_s = 0.030;
  Rig rig({}, cs);
  rig.cycle.target = VecX::Constant(3, 0.4);
  const double frozen = 0.050;
  double first_hold = -1.0;
  for (int k = 0; k < 150; ++k) {
    const double t_now = rig.ctl.next_cycle_time();
    const double stamp = t_now <= frozen ? t_now : frozen;  // the master device stops at 50 ms
    const CycleTelemetry& t = rig.ctl.cycle(OperatorInput{}, stamp);
    if (t.status == ControlStatus::hold && first_hold < 0.0) first_hold = t.time_s;
    if (first_hold >= 0.0) {
      REQUIRE(t.status == ControlStatus::hold);
      REQUIRE(t.stale_input);
    }
  }
  REQUIRE(first_hold > 0.0);
  CHECK(first_hold - frozen > cs.input_timeout_s);
  CHECK(first_hold - frozen <= cs.input_timeout_s + cs.period_s + 1e-12);

  SECTION("a NaN or infinite timestamp is stale") {
    for (double stamp :
         {std::nan(""), std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()}) {
      const CycleTelemetry& t = rig.ctl.cycle(OperatorInput{}, stamp);
      CHECK(t.status == ControlStatus::hold);
      CHECK(t.stale_input);
    }
  }
}

TEST_CASE("controller: a hold commands the last set-point, not the lagging measured position") {
  LoopbackSettings ls;
  ls.lag_s = 0.05;  // measured lags well behind the commands
  ControllerSettings cs;
  Rig rig(ls, cs);
  rig.cycle.target = VecX::Constant(3, 0.4);
  for (int k = 0; k < 100; ++k) REQUIRE(rig.step().status == ControlStatus::ok);
  const VecX last = rig.ctl.last_command();
  double max_gap = 0.0;
  for (int k = 0; k < 50; ++k) {
    const CycleTelemetry& t = rig.ctl.cycle(OperatorInput{}, -1.0);  // stale input
    REQUIRE(t.status == ControlStatus::hold);
    REQUIRE(t.command == last);
    REQUIRE(rig.within_step(t.command, t.measured));
    max_gap = std::max(max_gap, (t.command - t.measured).cwiseAbs().maxCoeff());
  }
  CHECK(max_gap > 1e-5);  // the measured state really differed from the set-point
  // The joints keep converging to the held set-point instead of sagging back.
  CHECK((rig.driver.actual_position() - last).cwiseAbs().maxCoeff() < max_gap);
}

TEST_CASE("controller: re-activation starts from the measured state, no jump") {
  LoopbackSettings ls;
  ls.faults = {{0.0495, FaultKind::write_error, 0.0}};
  Rig rig(ls);
  rig.cycle.target = VecX::Constant(3, 0.4);
  for (int k = 0; k < 100; ++k) rig.step();
  REQUIRE(rig.ctl.faulted());
  const VecX stale = rig.ctl.last_command();
  // While faulted, the arm is moved by hand far from the last set-point (40 steps and more).
  const VecX pushed = rig.driver.actual_position() - VecX::Constant(3, 0.05);
  rig.driver.set_actual_position(pushed);
  for (int k = 0; k < 5; ++k) REQUIRE(!rig.step().wrote);

  SECTION("motion resumes as measured + dq") {
    REQUIRE(rig.ctl.reactivate());
    const CycleTelemetry& t = rig.step();
    REQUIRE(t.wrote);
    CHECK(t.measured == pushed);
    CHECK(rig.within_step(t.command, pushed));
    CHECK((t.command - stale).cwiseAbs().minCoeff() > 0.04);  // nowhere near the stale one
  }
  SECTION("a hold right after re-activation holds the measured position") {
    REQUIRE(rig.ctl.reactivate());
    const CycleTelemetry& t = rig.ctl.cycle(OperatorInput{}, -1.0);
    REQUIRE(t.status == ControlStatus::hold);
    REQUIRE(t.wrote);
    CHECK(t.command == pushed);
  }
}

TEST_CASE("controller: after re-activation nothing is written before a fresh sample") {
  LoopbackSettings ls;
  ls.faults = {{0.0495, FaultKind::read_error, 0.0}, {0.0595, FaultKind::stall, 0.020}};
  Rig rig(ls);
  rig.cycle.target = VecX::Constant(3, 0.4);
  for (int k = 0; k < 65; ++k) rig.step();  // fault at 50, stall from 60
  REQUIRE(rig.ctl.faulted());
  REQUIRE(rig.ctl.reactivate());
  int written = 0, first_write = -1;
  for (int k = 65; k < 100; ++k) {
    const CycleTelemetry& t = rig.step();
    if (t.wrote && first_write < 0) first_write = k;
    if (t.wrote) ++written;
    if (k < 80) {
      INFO("cycle " << k);
      REQUIRE(!t.wrote);  // stale samples only: no reference to command against
      REQUIRE(t.status == ControlStatus::hold);
    }
  }
  CHECK(first_write == 80);
  CHECK(written == 20);
}

TEST_CASE("controller: every command finite and within the limits, random faults and inputs") {
  const std::uint64_t seed = vfix::test::seed();
  const int n = vfix::test::count(20000);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  LoopbackSettings ls;
  ls.seed = seed;
  ls.lag_s = 0.003;
  ls.latency_cycles = 1;
  ls.noise = 1e-5;
  ls.quantization = 1e-6;
  ls.read_error_rate = 0.002;
  ls.write_error_rate = 0.002;
  ls.drop_rate = 0.02;
  ls.stall_rate = 0.002;
  ls.stall_duration_s = 0.05;
  ls.record_capacity = n;
  ControllerSettings cs;
  cs.state_timeout_s = 0.01;
  Rig rig(ls, cs, MockCycle::Mode::track, 4);
  MockCycle garbage(rig.model, kDt, MockCycle::Mode::garbage, seed + 7);
  MockCycle reckless(rig.model, kDt, MockCycle::Mode::track);
  reckless.scale = 3.0;             // steps three times too large ...
  reckless.respect_limits = false;  // ... and through the joint limits
  reckless.target = VecX::Constant(4, 2.0);
  MockCycle* cycles[] = {&rig.cycle, &garbage, &reckless};

  bool latched = false;
  std::int64_t checked = 0;
  for (int k = 0; k < n; ++k) {
    if (u(rng) < 0.01) rig.ctl.set_cycle_solver(cycles[static_cast<int>(u(rng) * 3.0) % 3]);
    if (u(rng) < 0.01)
      for (int i = 0; i < 4; ++i) rig.cycle.target[i] = 0.5 * (2.0 * u(rng) - 1.0);
    if (latched && u(rng) < 0.05) {
      REQUIRE(rig.ctl.reactivate());
      latched = false;
    }
    const OperatorInput in = u(rng) < 0.3 ? vfix::test::random_input(rng) : OperatorInput{};
    const double stamp = u(rng) < 0.02 ? rig.ctl.next_cycle_time() - 1.0 : rig.ctl.next_cycle_time();
    const CycleTelemetry& t = rig.ctl.cycle(in, stamp);
    const LoopbackRecording& rec = rig.driver.recording();
    REQUIRE(rec.size == k + 1);
    const std::uint8_t ev = rec.events[static_cast<std::size_t>(k)];
    const bool wrote = (ev & LoopbackRecording::wrote) != 0;
    INFO("cycle " << k << ", status " << to_string(t.status));
    REQUIRE(wrote == (t.wrote || t.write_return != DriverReturn::ok));
    if (latched) REQUIRE(!wrote);  // no motion command after a fault
    if (wrote) {
      const VecX cmd = rec.command.col(k);
      const VecX meas = rec.measured.col(k);  // what this cycle's read returned
      REQUIRE(cmd.allFinite());
      REQUIRE((cmd - rig.model.upper_limits()).maxCoeff() <= kTol);
      REQUIRE((rig.model.lower_limits() - cmd).maxCoeff() <= kTol);
      REQUIRE(rig.within_step(cmd, meas));
      ++checked;
    }
    if (t.status == ControlStatus::fault) latched = true;
    REQUIRE(latched == rig.ctl.faulted());
  }
  const ControllerCounters& c = rig.ctl.counters();
  CHECK(checked > n / 2);
  CHECK(c.read_errors > 0);
  CHECK(c.write_errors > 0);
  CHECK(c.rejected > 0);
  CHECK(c.stale_state > 0);
  CHECK(c.stale_input > 0);
  // Nothing lost without being counted.
  CHECK(c.cycles == n);
  CHECK(rig.driver.cycles() == n);
  CHECK(rig.driver.recording().size == n);
  CHECK(c.writes + c.write_errors == rig.driver.commands_received());
  CHECK(c.motion + c.holds == c.writes);
  CHECK(c.writes + c.write_errors + c.silent == c.cycles);
  int dropped_events = 0;
  for (int k = 0; k < n; ++k)
    if (rig.driver.recording().events[static_cast<std::size_t>(k)] & LoopbackRecording::dropped) ++dropped_events;
  CHECK(rig.driver.dropped_commands() == dropped_events);
  CHECK(rig.driver.dropped_commands() > 0);
}

TEST_CASE("controller: the controller's check refuses steps beyond the increment or joint limits") {
  Rig rig;
  rig.cycle.scale = 1.5;
  rig.cycle.target = VecX::Constant(3, 0.4);
  const CycleTelemetry& t = rig.step();
  CHECK(t.status == ControlStatus::rejected);
  CHECK(t.cycle_status == CycleStatus::ok);
  CHECK(t.wrote);
  CHECK(t.command == VecX::Zero(3));  // hold at the measured start position
  CHECK(rig.ctl.counters().rejected == 1);

  rig.cycle.scale = 1.0;
  rig.cycle.respect_limits = false;
  rig.cycle.target = VecX::Constant(3, 1.0);
  int ok = 0, rejected = 0;
  for (int k = 0; k < 20000; ++k) {
    const CycleTelemetry& s = rig.step();
    ok += s.status == ControlStatus::ok;
    rejected += s.status == ControlStatus::rejected;
  }
  CHECK(rejected > 0);
  CHECK((rig.driver.actual_position() - rig.model.upper_limits()).maxCoeff() <= kTol);
  CHECK(ok + rejected == 20000);

  VecX bad = VecX::Zero(3);
  bad[1] = std::nan("");
  CHECK(!rig.ctl.command_is_safe(bad, VecX::Zero(3)));
  CHECK(!rig.ctl.command_is_safe(VecX::Zero(2), VecX::Zero(3)));
}

TEST_CASE("controller: every non-ok cycle status holds, the failing QP is captured") {
  ControllerSettings cs;
  cs.dump_capacity = 2;
  Rig rig({}, cs, MockCycle::Mode::fixed);
  for (CycleStatus s : {CycleStatus::dead_band, CycleStatus::invalid_input}) {
    rig.cycle.status = s;
    const CycleTelemetry& t = rig.step();
    CHECK(t.status == to_control_status(s));
    CHECK(t.wrote);
    CHECK(t.command == VecX::Zero(3));
  }
  CHECK(rig.ctl.counters().failures == 0);
  rig.cycle.status = CycleStatus::infeasible;
  vfix::test::AllocationScope scope;
  for (int k = 0; k < 5; ++k) rig.step();
  rig.cycle.status = CycleStatus::solver_failure;
  for (int k = 0; k < 5; ++k) rig.step();
  if (vfix::test::allocation_counting_enabled()) CHECK(scope.count() == 0);
  CHECK(rig.ctl.counters().failures == 10);
  CHECK(rig.ctl.counters().failures_dumped == 2);
  const auto dumps = rig.ctl.failure_dumps();
  REQUIRE(dumps.size() == 2);
  const QpProblem& want = rig.cycle.last_problem();
  CHECK(dumps[0].cycle == 2);
  CHECK(dumps[1].cycle == 3);
  CHECK(dumps[0].status == CycleStatus::infeasible);
  CHECK(dumps[0].complete);
  CHECK(dumps[0].problem.n == want.n);
  CHECK(dumps[0].problem.m == want.m);
  CHECK(dumps[0].problem.H.topLeftCorner(3, 3) == want.H.topLeftCorner(3, 3));
  CHECK(dumps[0].problem.A.topLeftCorner(2, 3) == want.A.topLeftCorner(2, 3));
  CHECK(dumps[0].problem.b.head(2) == want.b.head(2));
  CHECK(dumps[0].q == VecX::Zero(3));
  CHECK(to_string(ControlStatus::infeasible) == "infeasible");
  CHECK(to_string(ControlStatus::hold) == "hold");
  CHECK(to_string(ControlStatus::fault) == "fault");
}

TEST_CASE("controller: switching the cycle solver continues without a jump") {
  Rig rig;
  MockCycle other(rig.model, kDt);
  rig.cycle.target = VecX::Constant(3, 0.3);
  other.target = VecX::Constant(3, -0.3);
  VecX prev = VecX::Zero(3);
  for (int k = 0; k < 1000; ++k) {
    if (k == 500) rig.ctl.set_cycle_solver(&other);
    const CycleTelemetry& t = rig.step();
    REQUIRE(t.status == ControlStatus::ok);
    REQUIRE(t.measured == prev);  // continues from where the robot is
    REQUIRE(rig.within_step(t.command, prev));
    if (k == 500) CHECK((t.command - prev).maxCoeff() < 0.0);  // now heading the other way
    prev = t.command;
  }
  CHECK(&rig.ctl.cycle_solver() == &other);
  const RobotModel wrong = vfix::test::make_chain(2);
  MockCycle mismatched(wrong, kDt);
  CHECK_THROWS_AS(rig.ctl.set_cycle_solver(&mismatched), std::invalid_argument);
  CHECK_THROWS_AS(rig.ctl.set_cycle_solver(nullptr), std::invalid_argument);
}

TEST_CASE("controller: deadline misses are counted") {
  Rig rig;
  rig.cycle.clock = &rig.clock;
  rig.cycle.advance_every = 10;
  rig.cycle.advance_by = 1.5 * kDt;  // every tenth cycle overruns its period
  for (int k = 0; k < 1000; ++k) {
    const CycleTelemetry& t = rig.step();
    REQUIRE(t.deadline_missed == (k % 10 == 9));
  }
  CHECK(rig.ctl.counters().deadline_misses == 100);
  rig.cycle.advance_by = 0.5 * kDt;  // within the period: no miss
  for (int k = 0; k < 1000; ++k) rig.step();
  CHECK(rig.ctl.counters().deadline_misses == 100);
}

TEST_CASE("controller: on the steady clock the cycles keep the period") {
  RobotModel model = vfix::test::make_chain(3);
  LoopbackDriver driver(VecX::Zero(3));
  SteadyClock clock;
  ControllerSettings cs;
  cs.period_s = 2e-3;
  cs.timing_capacity = 200;
  MockCycle cycle(model, cs.period_s);
  BasicController<MockCycle> ctl(driver, clock, cycle, cs);
  ctl.start();
  const double t0 = clock.now();
  ctl.run(
      100, [](double) { return OperatorInput{}; },
      [](const CycleTelemetry& t) { REQUIRE(t.status == ControlStatus::ok); });
  const double elapsed = clock.now() - t0;
  CHECK(elapsed >= 99 * cs.period_s);  // the 100th cycle starts at 99 periods
  CHECK(ctl.counters().cycles == 100);
  const TimingStats st = ctl.cycle_times().stats();
  CHECK(st.count == 100);
  CHECK(st.max < cs.period_s * 50);
  CHECK(ctl.counters().deadline_misses <= 100);
}

TEST_CASE("controller: no allocation per cycle after setup") {
  if (!vfix::test::allocation_counting_enabled()) return;  // sanitizer build
  const int n = vfix::test::count(100000);
  LoopbackSettings ls;
  ls.seed = vfix::test::seed();
  ls.lag_s = 0.002;
  ls.latency_cycles = 2;
  ls.noise = 1e-6;
  ls.drop_rate = 0.01;
  ls.stall_rate = 0.001;
  ls.read_error_rate = 1e-4;
  ls.record_capacity = 1000;  // fewer than the cycles: the rest is counted, not allocated
  ControllerSettings cs;
  cs.timing_capacity = n;
  Rig rig(ls, cs, MockCycle::Mode::track, 6);
  std::mt19937_64 rng(vfix::test::seed());
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  std::vector<VecX> targets;
  for (int i = 0; i < 8; ++i) targets.push_back(VecX::NullaryExpr(6, [&]() { return u(rng); }));
  OperatorInput in;
  vfix::test::AllocationScope scope;
  for (int k = 0; k < n; ++k) {
    if (k % 997 == 0) rig.cycle.target = targets[static_cast<std::size_t>(k / 997) % 8];
    if (rig.ctl.faulted()) rig.ctl.reactivate();
    in.linear.x() = (k % 3 == 0) ? std::nan("") : 0.0;
    rig.ctl.cycle(in, rig.ctl.next_cycle_time());
  }
  CHECK(scope.count() == 0);
  CHECK(rig.ctl.counters().cycles == n);
  CHECK(rig.driver.unrecorded_cycles() == n - 1000);
}

TEST_CASE("controller: a non-finite measurement gives invalid_input and a hold") {
  // A driver whose encoder returns NaN on every third cycle.
  class NanDriver final : public HardwareDriver {
   public:
    NanDriver() : HardwareDriver(3) {}
    int reads = 0;

   protected:
    DriverReturn do_read(double time_s, JointState& out) noexcept override {
      out.position.setConstant(0.01);
      if (++reads % 3 == 0) out.position[1] = std::nan("");
      out.timestamp = time_s;
      return DriverReturn::ok;
    }
    DriverReturn do_write(const JointCommand&) noexcept override { return DriverReturn::ok; }
  };
  RobotModel model = vfix::test::make_chain(3);
  NanDriver driver;
  SimulatedClock clock;
  MockCycle cycle(model, kDt);
  BasicController<MockCycle> ctl(driver, clock, cycle);
  ctl.start();
  for (int k = 0; k < 30; ++k) {
    const CycleTelemetry& t = ctl.cycle(OperatorInput{}, ctl.next_cycle_time());
    if (k % 3 == 2) {
      REQUIRE(t.status == ControlStatus::invalid_input);
      REQUIRE(t.command.allFinite());
    } else {
      REQUIRE(t.status == ControlStatus::ok);
    }
    REQUIRE(t.measured.allFinite());
  }
}

TEST_CASE("controller: setup validates settings and limits, naming the culprit") {
  RobotModel model = vfix::test::make_chain(3);
  LoopbackDriver driver(VecX::Zero(3));
  SimulatedClock clock;
  MockCycle cycle(model, kDt);
  auto throws_with = [&](ControllerSettings cs, const std::string& what) {
    INFO(what);
    CHECK_THROWS_WITH(BasicController<MockCycle>(driver, clock, cycle, cs), Catch::Contains(what));
  };
  ControllerSettings cs;
  cs.period_s = 0.0;
  throws_with(cs, "period_s");
  cs = {};
  cs.input_timeout_s = -1.0;
  throws_with(cs, "input_timeout_s");
  cs = {};
  cs.state_timeout_s = std::nan("");
  throws_with(cs, "state_timeout_s");
  cs = {};
  cs.velocity_scale = 1.5;
  throws_with(cs, "velocity_scale");
  cs = {};
  cs.dump_capacity = -1;
  throws_with(cs, "dump_capacity");
  JointLimits lim = JointLimits::from(model);
  lim.lower[1] = 1.0;
  CHECK_THROWS_WITH(BasicController<MockCycle>(driver, clock, cycle, lim),
                    Catch::Contains("joint 1") && Catch::Contains("lower limit"));
  lim = JointLimits::from(model);
  lim.velocity[2] = 0.0;
  CHECK_THROWS_WITH(BasicController<MockCycle>(driver, clock, cycle, lim),
                    Catch::Contains("joint 2") && Catch::Contains("velocity"));
  lim = JointLimits::from(model);
  lim.upper = VecX::Zero(2);
  CHECK_THROWS_WITH(BasicController<MockCycle>(driver, clock, cycle, lim), Catch::Contains("expected 3 entries"));
}

TEST_CASE("telemetry: timing statistics by nearest rank") {
  std::vector<double> v(1000);
  std::iota(v.begin(), v.end(), 1.0);
  std::mt19937_64 rng(vfix::test::seed());
  std::shuffle(v.begin(), v.end(), rng);
  const TimingStats st = timing_stats(v);
  CHECK(st.count == 1000);
  CHECK(st.median == 500.0);
  CHECK(st.p99 == 990.0);
  CHECK(st.p999 == 999.0);
  CHECK(st.max == 1000.0);
  CHECK(st.mean == Approx(500.5));
  const std::vector<double> ten{10, 9, 8, 7, 6, 5, 4, 3, 2, 1};
  const TimingStats s10 = timing_stats(ten);
  CHECK(s10.median == 5.0);
  CHECK(s10.p99 == 10.0);
  CHECK(timing_stats({}).count == 0);
  SampleRecorder rec(3);
  for (int i = 0; i < 5; ++i) rec.push(i);
  CHECK(rec.samples().size() == 3);
  CHECK(rec.dropped() == 2);
}
