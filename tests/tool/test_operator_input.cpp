// Operator-input generators and the tremor model, against closed forms and a DFT.
#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <vector>

#include "support/alloc_counter.hpp"
#include "support/seed.hpp"
#include "vfix/control/operator_input.hpp"

using vfix::Vec3;

namespace {

constexpr double kDt = 1e-3;

/// Welch-averaged power (sum over the three axes) of `x` at frequency f [Hz], segments of
/// `seg` samples with a Hann window: an independent check of the filter's spectrum.
double power_at(const std::vector<Vec3>& x, double f, int seg) {
  double total = 0.0;
  const int segments = static_cast<int>(x.size()) / seg;
  for (int s = 0; s < segments; ++s) {
    for (int axis = 0; axis < 3; ++axis) {
      std::complex<double> acc = 0.0;
      for (int k = 0; k < seg; ++k) {
        const double w = 0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * k / (seg - 1));
        const double ph = -2.0 * std::numbers::pi * f * k * kDt;
        acc += w * x[static_cast<std::size_t>(s * seg + k)][axis] * std::polar(1.0, ph);
      }
      total += std::norm(acc);
    }
  }
  return total / segments;
}

std::vector<Vec3> tremor_samples(const vfix::TremorSettings& t, int n) {
  vfix::TremorGenerator g(t, kDt);
  std::vector<Vec3> out;
  out.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) out.push_back(g.sample());
  return out;
}

double rms(const std::vector<Vec3>& x) {
  double s = 0.0;
  for (const auto& v : x) s += v.squaredNorm();
  return std::sqrt(s / static_cast<double>(x.size()));
}

}  // namespace

TEST_CASE("tremor: RMS equals the amplitude from the first sample on") {
  const auto seed = vfix::test::seed();
  const int runs = vfix::test::count(6);
  for (int r = 0; r < runs; ++r) {
    vfix::TremorSettings t;
    t.amplitude = 1.5e-4 * (1.0 + r % 3);
    t.frequency = 6.0 + 2.0 * r;  // 6 … 16 Hz
    t.seed = seed + static_cast<std::uint64_t>(r);
    const auto x = tremor_samples(t, 120'000);  // 120 s at 1 kHz
    INFO("run " << r << " f0 " << t.frequency << " seed " << t.seed);
    CHECK(rms(x) == Approx(t.amplitude).epsilon(0.05));
    // No start-up transient: the first second already has the stationary RMS (looser: 1 s is
    // only ~15 correlation times).
    const std::vector<Vec3> first(x.begin(), x.begin() + 1000);
    CHECK(rms(first) == Approx(t.amplitude).epsilon(0.35));
    // Each axis carries a third of the power.
    for (int axis = 0; axis < 3; ++axis) {
      double s = 0.0;
      for (const auto& v : x) s += v[axis] * v[axis];
      CHECK(std::sqrt(s / x.size()) == Approx(t.amplitude / std::sqrt(3.0)).epsilon(0.08));
    }
  }
}

TEST_CASE("tremor: the spectrum peaks at the given frequency and is band-limited") {
  const auto seed = vfix::test::seed();
  for (double f0 : {8.0, 10.0, 12.0}) {
    vfix::TremorSettings t;
    t.amplitude = 1.5e-4;
    t.frequency = f0;
    t.seed = seed;
    const auto x = tremor_samples(t, 60 * 2000);
    double best_f = 0.0, best_p = 0.0;
    for (double f = 1.0; f <= 40.0; f += 0.5) {
      const double p = power_at(x, f, 2000);
      if (p > best_p) best_p = p, best_f = f;
    }
    INFO("f0 " << f0 << " peak at " << best_f);
    CHECK(std::abs(best_f - f0) <= 1.0);
    // Q = 2 resonator: −14.7 dB at 3 f0 and at f0/3 (|H|² ≈ 0.034); allow estimation noise.
    CHECK(power_at(x, 3.0 * f0, 2000) < 0.1 * best_p);
    CHECK(power_at(x, f0 / 3.0, 2000) < 0.1 * best_p);
  }
}

TEST_CASE("tremor: reproducible by seed, zero amplitude is silent, bad settings throw") {
  vfix::TremorSettings t;
  t.amplitude = 1e-4;
  t.seed = 7;
  const auto a = tremor_samples(t, 500), b = tremor_samples(t, 500);
  t.seed = 8;
  const auto c = tremor_samples(t, 500);
  CHECK(a == b);
  CHECK(a != c);
  t.amplitude = 0.0;
  CHECK(rms(tremor_samples(t, 100)) == 0.0);

  vfix::TremorSettings bad;
  bad.amplitude = 1e-4;
  bad.frequency = 500.0;  // Nyquist at 1 kHz
  CHECK_THROWS_AS(vfix::TremorGenerator(bad, kDt), std::invalid_argument);
  bad.frequency = 10.0;
  bad.amplitude = std::nan("");
  CHECK_THROWS_AS(vfix::TremorGenerator(bad, kDt), std::invalid_argument);
  bad.amplitude = -1.0;
  CHECK_THROWS_AS(vfix::TremorGenerator(bad, kDt), std::invalid_argument);
}

namespace {
vfix::ToolState at(const Vec3& tip) {
  vfix::ToolState s(1);
  s.tip = tip;
  return s;
}
}  // namespace

TEST_CASE("inputs: velocity integrates to v·t, with tremor on top of it") {
  vfix::InputSettings s;
  s.kind = vfix::InputKind::velocity;
  s.linear = Vec3(1e-3, -2e-3, 0.5e-3);
  s.angular = Vec3(0.0, 0.0, 0.1);
  s.tremor = vfix::TremorSettings{1.5e-4, 10.0, 0.0, vfix::test::seed()};
  vfix::OperatorInputGenerator g(s, kDt);
  vfix::TremorGenerator reference(*s.tremor, kDt);  // same seed: the same tremor
  const Vec3 p0 = reference.position();
  vfix::ToolState st = at(Vec3::Zero());
  g.start(st);
  Vec3 sum = Vec3::Zero(), rot = Vec3::Zero();
  const int n = 1234;
  for (int k = 0; k < n; ++k) {
    const auto in = g.next(st);
    sum += in.linear;
    rot += in.angular;
    reference.sample();
  }
  CHECK((rot - s.angular * n * kDt).norm() < 1e-12);
  const Vec3 expected = s.linear * n * kDt + (reference.position() - p0);
  CHECK((sum - expected).norm() < 1e-12);
  CHECK((g.tremor_position() - reference.position()).norm() == 0.0);
}

TEST_CASE("inputs: toward reaches the target at the given speed without overshoot") {
  vfix::InputSettings s;
  s.kind = vfix::InputKind::toward;
  s.target = Vec3(0.01, 0.002, -0.003);
  s.speed = 2e-3;
  vfix::OperatorInputGenerator g(s, kDt);
  vfix::ToolState st = at(Vec3(0.0, 0.0, 0.0));
  g.start(st);
  const double dist = s.target.norm();
  const int expected_cycles = static_cast<int>(std::ceil(dist / (s.speed * kDt)));
  int cycles = 0;
  while ((st.tip - s.target).norm() > 0.0 && cycles < 100'000) {
    const auto in = g.next(st);
    REQUIRE(in.linear.norm() <= s.speed * kDt * (1 + 1e-12));
    st.tip += in.linear;
    ++cycles;
  }
  CHECK(cycles == expected_cycles);
  CHECK(g.next(st).linear.norm() == 0.0);  // at the target: stays
}

TEST_CASE("inputs: circle keeps the tip on the circle and turns once per period") {
  vfix::InputSettings s;
  s.kind = vfix::InputKind::circle;
  s.center = Vec3(0.01, 0.0, 0.02);
  s.normal = Vec3(0.0, 1.0, 1.0);  // normalized by the generator
  s.radius = 2e-3;
  s.period = 0.5;
  vfix::OperatorInputGenerator g(s, kDt);
  const Vec3 n = s.normal.normalized();
  // Start on the circle, at some angle.
  const Vec3 u = n.unitOrthogonal(), v = n.cross(u);
  vfix::ToolState st = at(s.center + s.radius * (std::cos(0.3) * u + std::sin(0.3) * v));
  const Vec3 start = st.tip;
  g.start(st);
  double path = 0.0;
  const int per_turn = static_cast<int>(std::lround(s.period / kDt));
  for (int k = 0; k < per_turn; ++k) {
    const auto in = g.next(st);
    st.tip += in.linear;
    path += in.linear.norm();
    REQUIRE(std::abs((st.tip - s.center).norm() - s.radius) < 1e-12);
    REQUIRE(std::abs((st.tip - s.center).dot(n)) < 1e-12);
  }
  CHECK((st.tip - start).norm() < 1e-9);
  // Chord sum of a 500-gon: 2πr·sinc(π/500).
  CHECK(path == Approx(2 * std::numbers::pi * s.radius).epsilon(1e-4));
}

TEST_CASE("inputs: file rows are replayed, then zero, next() does not allocate") {
  vfix::InputSettings s;
  s.kind = vfix::InputKind::file;
  s.increments.resize(6, 3);
  s.increments << 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18;
  vfix::OperatorInputGenerator g(s, kDt);
  vfix::ToolState st = at(Vec3::Zero());
  g.start(st);
  for (int k = 0; k < 3; ++k) {
    const auto in = g.next(st);
    CHECK(in.linear == s.increments.col(k).head<3>());
    CHECK(in.angular == s.increments.col(k).tail<3>());
  }
  CHECK(g.next(st).linear.norm() == 0.0);
  g.start(st);
  CHECK(g.next(st).linear == s.increments.col(0).head<3>());

  if (!vfix::test::allocation_counting_enabled()) return;
  for (auto kind : {vfix::InputKind::hold, vfix::InputKind::velocity, vfix::InputKind::toward, vfix::InputKind::circle,
                    vfix::InputKind::file}) {
    vfix::InputSettings k = s;
    k.kind = kind;
    k.speed = 1e-3;
    k.radius = 1e-3;
    k.period = 1.0;
    k.tremor = vfix::TremorSettings{1e-4, 10.0, 0.0, 3};
    vfix::OperatorInputGenerator gen(k, kDt);
    vfix::test::AllocationScope scope;
    gen.start(st);
    for (int i = 0; i < 1000; ++i) st.tip += gen.next(st).linear;
    CHECK(scope.count() == 0);
  }
}

TEST_CASE("inputs: bad settings throw naming the field") {
  vfix::InputSettings s;
  s.kind = vfix::InputKind::toward;
  s.speed = 0.0;
  CHECK_THROWS_WITH(vfix::OperatorInputGenerator(s, kDt), Catch::Contains("speed"));
  s.kind = vfix::InputKind::circle;
  s.radius = 1e-3;
  s.period = 1.0;
  s.normal = Vec3::Zero();
  CHECK_THROWS_WITH(vfix::OperatorInputGenerator(s, kDt), Catch::Contains("normal"));
  s.kind = vfix::InputKind::file;
  CHECK_THROWS_WITH(vfix::OperatorInputGenerator(s, kDt), Catch::Contains("file"));
}

TEST_CASE("inputs: open_loop() on one generator, steer() on a copy: next()'s inputs, bit for bit") {
  // The wall-clock run's split (docs/control.md): the input thread's copy makes the open-loop
  // part ahead, the control thread's copy steers by the tool state; next() is the oracle.
  std::mt19937_64 rng(vfix::test::seed());
  std::uniform_real_distribution<double> jitter(-2e-6, 2e-6);
  for (auto kind : {vfix::InputKind::hold, vfix::InputKind::velocity, vfix::InputKind::toward, vfix::InputKind::circle,
                    vfix::InputKind::file})
    for (bool tremor : {false, true}) {
      INFO(to_string(kind) << (tremor ? " with tremor" : ""));
      vfix::InputSettings k;
      k.kind = kind;
      k.linear = Vec3(1e-3, -2e-3, 0.5e-3);
      k.angular = Vec3(0.1, 0.0, -0.2);
      k.target = Vec3(0.004, 0.001, -0.002);
      k.speed = 1e-3;
      k.center = Vec3(0.001, 0.0, 0.0);
      k.radius = 1e-3;
      k.period = 0.2;
      k.increments = vfix::Matrix6X::NullaryExpr(6, 50, [&] { return jitter(rng); });
      if (tremor) k.tremor = vfix::TremorSettings{1e-4, 10.0, 0.0, 3};
      vfix::OperatorInputGenerator whole(k, kDt), open(k, kDt), steer(k, kDt);
      vfix::ToolState st = at(Vec3(0.0005, 0.0, 0.0));
      whole.start(st);
      steer.start(st);  // `open` needs no tool state
      for (int i = 0; i < 300; ++i) {
        const auto a = whole.next(st);
        const auto b = steer.steer(st, open.open_loop());
        REQUIRE(a.linear == b.linear);
        REQUIRE(a.angular == b.angular);
        st.tip += a.linear + Vec3(jitter(rng), jitter(rng), jitter(rng));  // a tool that does not quite follow
      }
    }
}
