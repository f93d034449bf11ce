// The loopback driver against closed forms: ideal loopback, latency, first-order lag,
// quantization, noise statistics; every fault kind; lifecycle; recording and replay.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "support/seed.hpp"
#include "vfix/hardware/loopback_driver.hpp"

using namespace vfix;

namespace {
constexpr double kDt = 1e-3;

JointCommand command(const VecX& q, double t) {
  JointCommand c(static_cast<int>(q.size()));
  c.position = q;
  c.timestamp = t;
  return c;
}
}  // namespace

// LoopbackDriver is not movable (HardwareDriver is not copyable); build in place instead.
#define ACTIVE_DRIVER(name, x0, settings)        \
  LoopbackDriver name(x0, settings);             \
  REQUIRE(name.configure() == DriverReturn::ok); \
  REQUIRE(name.activate() == DriverReturn::ok)

TEST_CASE("loopback: ideal driver, the command of cycle k is the state of cycle k+1") {
  std::mt19937_64 rng(vfix::test::seed());
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = 3;
  ACTIVE_DRIVER(d, VecX::Zero(n), LoopbackSettings{});
  JointState st(n);
  VecX prev = VecX::Zero(n);
  const int cycles = vfix::test::count(1000);
  for (int k = 0; k < cycles; ++k) {
    REQUIRE(d.read(k * kDt, st) == DriverReturn::ok);
    REQUIRE(st.timestamp == k * kDt);
    REQUIRE((st.position - prev).norm() == 0.0);
    VecX c(n);
    for (int i = 0; i < n; ++i) c[i] = u(rng);
    REQUIRE(d.write(command(c, k * kDt)) == DriverReturn::ok);
    prev = c;
  }
  CHECK(d.cycles() == cycles);
  CHECK(d.commands_applied() == cycles);
  CHECK(d.dropped_commands() == 0);
}

TEST_CASE("loopback: latency of L cycles delays every command by L cycles") {
  for (int L : {1, 2, 5}) {
    LoopbackSettings s;
    s.latency_cycles = L;
    ACTIVE_DRIVER(d, VecX::Zero(1), s);
    JointState st(1);
    for (int k = 0; k < 50; ++k) {
      REQUIRE(d.read(k * kDt, st) == DriverReturn::ok);
      // state at cycle j is the command of cycle j−1−L (command k is the value k + 1), 0 before
      const double expect = (k - 1 - L >= 0) ? static_cast<double>(k - 1 - L + 1) : 0.0;
      INFO("L = " << L << ", cycle " << k);
      REQUIRE(st.position[0] == expect);
      REQUIRE(d.write(command(VecX::Constant(1, k + 1.0), k * kDt)) == DriverReturn::ok);
    }
  }
}

TEST_CASE("loopback: first-order lag follows x_k = u + (x_0 - u) exp(-k dt / tau)") {
  const double tau = 0.02, u = 0.3, x0 = -0.1;
  for (int L : {0, 3}) {
    LoopbackSettings s;
    s.lag_s = tau;
    s.latency_cycles = L;
    ACTIVE_DRIVER(d, VecX::Constant(1, x0), s);
    JointState st(1);
    for (int k = 0; k < 200; ++k) {
      REQUIRE(d.read(k * kDt, st) == DriverReturn::ok);
      // the first command (cycle 0) arrives at the read of cycle 1 + L
      const int moving = std::max(0, k - L);
      const double expect = u + (x0 - u) * std::exp(-moving * kDt / tau);
      INFO("L = " << L << ", cycle " << k);
      REQUIRE(st.position[0] == Approx(expect).margin(1e-14));
      d.write(command(VecX::Constant(1, u), k * kDt));
    }
  }
}

TEST_CASE("loopback: quantization rounds to the encoder resolution") {
  LoopbackSettings s;
  s.quantization = 1e-4;
  ACTIVE_DRIVER(d, VecX::Zero(2), s);
  JointState st(2);
  std::mt19937_64 rng(vfix::test::seed());
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int k = 0; k < 500; ++k) {
    REQUIRE(d.read(k * kDt, st) == DriverReturn::ok);
    for (int i = 0; i < 2; ++i) {
      const double x = d.actual_position()[i];
      REQUIRE(std::abs(st.position[i] - x) <= 0.5e-4 + 1e-15);
      REQUIRE(std::abs(st.position[i] / 1e-4 - std::round(st.position[i] / 1e-4)) < 1e-6);
    }
    d.write(command(VecX::Constant(2, u(rng)), k * kDt));
  }
}

TEST_CASE("loopback: encoder noise has the configured standard deviation and is seeded") {
  const double sigma = 2e-5;
  LoopbackSettings s;
  s.noise = sigma;
  s.seed = vfix::test::seed();
  ACTIVE_DRIVER(a, VecX::Constant(1, 0.1), s);
  ACTIVE_DRIVER(b, VecX::Constant(1, 0.1), s);
  s.seed += 1;
  ACTIVE_DRIVER(c, VecX::Constant(1, 0.1), s);
  JointState sa(1), sb(1), sc(1);
  const int n = vfix::test::count(20000);
  double sum = 0.0, sum2 = 0.0;
  int same_c = 0;
  for (int k = 0; k < n; ++k) {
    a.read(k * kDt, sa);
    b.read(k * kDt, sb);
    c.read(k * kDt, sc);
    REQUIRE(sa.position[0] == sb.position[0]);  // same seed, same sequence
    if (sa.position[0] == sc.position[0]) ++same_c;
    const double e = sa.position[0] - 0.1;
    sum += e;
    sum2 += e * e;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  // 5-sigma bounds of the estimators: mean ~ σ/√n, sd ~ σ/√(2n)
  CHECK(std::abs(mean) < 5.0 * sigma / std::sqrt(n));
  CHECK(std::abs(sd - sigma) < 5.0 * sigma / std::sqrt(2.0 * n));
  CHECK(same_c < n / 100);
}

TEST_CASE("loopback: read_error fires at its time, latches, and only activation clears it") {
  LoopbackSettings s;
  s.faults = {{0.0105, FaultKind::read_error, 0.0}};
  ACTIVE_DRIVER(d, VecX::Zero(1), s);
  JointState st(1);
  int k = 0;
  for (; k < 100; ++k) {
    const DriverReturn r = d.read(k * kDt, st);
    if (r != DriverReturn::ok) break;
    REQUIRE(d.write(command(VecX::Constant(1, 0.001 * k), k * kDt)) == DriverReturn::ok);
  }
  CHECK(k == 11);  // first read at t ≥ 10.5 ms
  CHECK(d.read_errors() == 1);
  CHECK(d.error_latched());
  // Latched: commands are refused, and counted as refused.
  CHECK(d.write(command(VecX::Constant(1, 0.5), k * kDt)) == DriverReturn::error);
  CHECK(d.refused_writes() == 1);
  CHECK(d.read((k + 1) * kDt, st) == DriverReturn::ok);  // reads work again (one-shot fault)
  CHECK(d.write(command(VecX::Constant(1, 0.5), k * kDt)) == DriverReturn::error);
  // Activation (deactivate + activate) clears the latch.
  REQUIRE(d.deactivate() == DriverReturn::ok);
  REQUIRE(d.activate() == DriverReturn::ok);
  CHECK(!d.error_latched());
  CHECK(d.write(command(VecX::Constant(1, 0.5), k * kDt)) == DriverReturn::ok);
}

TEST_CASE("loopback: write_error refuses the command, which never reaches the joints") {
  LoopbackSettings s;
  s.faults = {{0.0045, FaultKind::write_error, 0.0}};
  ACTIVE_DRIVER(d, VecX::Zero(1), s);
  JointState st(1);
  for (int k = 0; k < 5; ++k) {
    d.read(k * kDt, st);
    REQUIRE(d.write(command(VecX::Constant(1, 0.01), k * kDt)) == DriverReturn::ok);
  }
  d.read(5 * kDt, st);
  CHECK(d.write(command(VecX::Constant(1, 0.02), 5 * kDt)) == DriverReturn::error);
  d.read(6 * kDt, st);
  CHECK(st.position[0] == 0.01);  // the refused 0.02 was not applied
  CHECK(d.write_errors() == 1);
  CHECK(d.write(command(VecX::Constant(1, 0.03), 6 * kDt)) == DriverReturn::error);  // latched
}

TEST_CASE("loopback: a dropped command is lost and counted, the joints keep the old set-point") {
  LoopbackSettings s;
  s.faults = {{0.0025, FaultKind::drop, 0.0}, {0.0026, FaultKind::drop, 0.0}};
  s.record_capacity = 16;
  ACTIVE_DRIVER(d, VecX::Zero(1), s);
  JointState st(1);
  std::vector<double> seen;
  for (int k = 0; k < 8; ++k) {
    d.read(k * kDt, st);
    seen.push_back(st.position[0]);
    REQUIRE(d.write(command(VecX::Constant(1, k + 1.0), k * kDt)) == DriverReturn::ok);
  }
  // commands 4 (cycle 3) and 5 (cycle 4) dropped: states 0,1,2,3,3,3,6,7
  CHECK(seen == std::vector<double>{0, 1, 2, 3, 3, 3, 6, 7});
  CHECK(d.dropped_commands() == 2);
  CHECK(d.commands_received() == 8);
  CHECK(d.commands_applied() + d.dropped_commands() == d.commands_received());
  CHECK((d.recording().events[3] & LoopbackRecording::dropped) != 0);
  CHECK((d.recording().events[4] & LoopbackRecording::dropped) != 0);
  CHECK((d.recording().events[5] & LoopbackRecording::dropped) == 0);
}

TEST_CASE("loopback: a stall returns the old sample for its duration and loses commands") {
  LoopbackSettings s;
  s.faults = {{0.0095, FaultKind::stall, 0.005}};
  ACTIVE_DRIVER(d, VecX::Zero(1), s);
  JointState st(1);
  int stale = 0;
  for (int k = 0; k < 30; ++k) {
    const double t = k * kDt;
    REQUIRE(d.read(t, st) == DriverReturn::ok);
    const bool in_stall = t >= 0.0095 && t < 0.0145;
    INFO("cycle " << k);
    if (in_stall) {
      ++stale;
      CHECK(st.timestamp == Approx(0.009));
    } else {
      CHECK(st.timestamp == t);
    }
    d.write(command(VecX::Constant(1, k + 1.0), t));
    if (k == 15) CHECK(st.position[0] == 10.0);  // commands of cycles 10–14 lost
    if (k == 16) CHECK(st.position[0] == 16.0);  // the command of cycle 15 arrived
  }
  CHECK(stale == 5);
  CHECK(d.stall_cycles() == 5);
  CHECK(d.stalled_commands() == 5);
  CHECK(d.commands_applied() + d.stalled_commands() == d.commands_received());
}

TEST_CASE("loopback: random faults are seeded and every command is accounted for") {
  LoopbackSettings s;
  s.seed = vfix::test::seed();
  s.read_error_rate = 0.01;
  s.write_error_rate = 0.01;
  s.drop_rate = 0.05;
  s.stall_rate = 0.01;
  s.stall_duration_s = 0.004;
  s.record_capacity = 500;
  const int n = vfix::test::count(2000);
  auto run = [&](LoopbackDriver& d) {
    JointState st(2);
    for (int k = 0; k < n; ++k) {
      if (d.read(k * kDt, st) != DriverReturn::ok || d.error_latched()) {
        d.deactivate();
        d.activate();
        continue;
      }
      if (d.write(command(VecX::Constant(2, 1e-3 * k), k * kDt)) != DriverReturn::ok) {
        d.deactivate();
        d.activate();
      }
    }
  };
  ACTIVE_DRIVER(a, VecX::Zero(2), s);
  ACTIVE_DRIVER(b, VecX::Zero(2), s);
  run(a);
  run(b);
  CHECK(a.read_errors() > 0);
  CHECK(a.write_errors() > 0);
  CHECK(a.dropped_commands() > 0);
  CHECK(a.stall_cycles() > 0);
  CHECK(a.read_errors() == b.read_errors());
  CHECK(a.dropped_commands() == b.dropped_commands());
  CHECK(a.stall_cycles() == b.stall_cycles());
  CHECK(a.cycles() == n);
  CHECK(a.recording().size == 500);
  CHECK(a.unrecorded_cycles() == n - 500);
  CHECK(a.commands_applied() + a.dropped_commands() + a.stalled_commands() + a.write_errors() == a.commands_received());
}

TEST_CASE("loopback: replay feeds back the recorded cycles exactly") {
  LoopbackSettings s;
  s.seed = vfix::test::seed();
  s.noise = 1e-5;
  s.lag_s = 0.005;
  s.latency_cycles = 2;
  s.drop_rate = 0.05;
  s.faults = {{0.02, FaultKind::stall, 0.004}, {0.05, FaultKind::read_error, 0.0}};
  s.record_capacity = 100;
  ACTIVE_DRIVER(a, VecX::Zero(2), s);
  JointState st(2);
  std::vector<DriverReturn> rets;
  std::vector<VecX> pos;
  std::vector<double> stamps;
  for (int k = 0; k < 100; ++k) {
    rets.push_back(a.read(k * kDt, st));
    pos.push_back(st.position);
    stamps.push_back(st.timestamp);
    if (a.error_latched()) {
      a.deactivate();
      a.activate();
    }
    a.write(command(VecX::Constant(2, 0.01 * std::sin(k * 0.1)), k * kDt));
  }
  LoopbackSettings plain;
  plain.record_capacity = 100;
  ACTIVE_DRIVER(b, VecX::Zero(2), plain);
  b.replay(a.recording());
  CHECK(b.replaying());
  for (int k = 0; k < 100; ++k) {
    const DriverReturn r = b.read(k * kDt, st);
    INFO("cycle " << k);
    REQUIRE(r == rets[static_cast<std::size_t>(k)]);
    if (r == DriverReturn::ok) {
      REQUIRE(st.position == pos[static_cast<std::size_t>(k)]);
      REQUIRE(st.timestamp == stamps[static_cast<std::size_t>(k)]);
    } else {
      b.deactivate();
      b.activate();
    }
  }
  CHECK(b.read(0.1, st) == DriverReturn::deactivate);  // end of the recording
}

TEST_CASE("loopback: lifecycle") {
  LoopbackDriver d(VecX::Zero(2));
  JointState st(2);
  CHECK(d.state() == LifecycleState::unconfigured);
  CHECK(d.read(0.0, st) == DriverReturn::error);
  CHECK(d.activate() == DriverReturn::error);
  REQUIRE(d.configure() == DriverReturn::ok);
  CHECK(d.state() == LifecycleState::inactive);
  CHECK(d.read(0.0, st) == DriverReturn::ok);                          // inactive: reads work ...
  CHECK(d.write(command(VecX::Zero(2), 0.0)) == DriverReturn::error);  // ... writes do not
  REQUIRE(d.activate() == DriverReturn::ok);
  CHECK(d.write(command(VecX::Zero(2), 0.0)) == DriverReturn::ok);
  CHECK(d.write(command(VecX::Zero(3), 0.0)) == DriverReturn::error);  // wrong size
  JointState wrong(3);
  CHECK(d.read(0.001, wrong) == DriverReturn::error);
  CHECK(d.shutdown() == DriverReturn::ok);
  CHECK(d.state() == LifecycleState::finalized);
  CHECK(d.read(0.0, st) == DriverReturn::error);
  CHECK(d.configure() == DriverReturn::error);
  CHECK(to_string(LifecycleState::finalized) == "finalized");
  CHECK(to_string(DriverReturn::deactivate) == "deactivate");
  CHECK(to_string(FaultKind::stall) == "stall");
}

TEST_CASE("loopback: non-finite commands are refused by the driver itself") {
  ACTIVE_DRIVER(d, VecX::Zero(2), LoopbackSettings{});
  JointState st(2);
  d.read(0.0, st);
  VecX c(2);
  c << 0.1, std::numeric_limits<double>::quiet_NaN();
  CHECK(d.write(command(c, 0.0)) == DriverReturn::error);
  d.read(kDt, st);
  CHECK(st.position.isZero());
}

TEST_CASE("loopback: settings are validated with the name of the culprit") {
  auto throws_with = [](LoopbackSettings s, const std::string& what) {
    INFO(what);
    CHECK_THROWS_WITH(LoopbackDriver(VecX::Zero(1), s), Catch::Contains(what));
  };
  LoopbackSettings s;
  s.lag_s = -1.0;
  throws_with(s, "lag_s");
  s = {};
  s.noise = std::numeric_limits<double>::quiet_NaN();
  throws_with(s, "noise");
  s = {};
  s.latency_cycles = -1;
  throws_with(s, "latency_cycles");
  s = {};
  s.drop_rate = 1.5;
  throws_with(s, "drop_rate");
  s = {};
  s.stall_rate = 0.1;
  s.stall_duration_s = 0.0;
  throws_with(s, "stall_duration_s");
  s = {};
  s.faults = {{0.1, FaultKind::stall, 0.0}};
  throws_with(s, "faults[0].duration");
  s = {};
  s.quantization = -1e-3;
  throws_with(s, "quantization");
  CHECK_THROWS_AS(LoopbackDriver(VecX::Zero(0)), std::invalid_argument);
  CHECK_THROWS_WITH(LoopbackDriver(VecX::Constant(1, std::nan(""))), Catch::Contains("initial"));
}
