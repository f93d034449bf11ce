// The cycle allocates nothing after setup, in linear and exact mode, on every path: normal
// cycles with lazy rows and warm starts, fixtures left out of reach, recovery from outside a
// fixture (both recovery stages), conflicts, the norm bound's multiplier search, verification
// corrections, the dead band and invalid input. (Nonlinear mode calls NLopt, which allocates: not real-time.)
#include <catch2/catch.hpp>

#include <numbers>
#include <random>

#include "problem_testing.hpp"
#include "support/alloc_counter.hpp"
#include "support/seed.hpp"

using namespace vfix;
using namespace vfix::ptest;

namespace {

struct Scenario {
  const char* name;
  RobotModel robot;
  std::vector<std::unique_ptr<Fixture>> fixtures;
  CycleConfig cfg;
  VecX q0;
  double push_lin, push_ang;
};

std::vector<Scenario> scenarios(SolveMode mode, std::mt19937_64& rng) {
  std::vector<Scenario> out;
  const RobotModel retinal = retinal_robot();
  VecX q_nom(6);
  q_nom << 0.3, -0.6, 0.0, 0.1, 0.1, 0.0;
  const ToolState s = state_at(retinal, q_nom);
  CycleConfig cfg;
  cfg.mode = mode;
  {  // the benchmark stack: port RCM + eye sphere + a stand-off plane, soft direction
    Scenario sc{"port+sphere+plane", retinal, {}, cfg, q_nom, 2e-5, 2e-4};
    sc.fixtures.push_back(std::make_unique<PortRcmFixture>(s.tip - 0.01 * s.axis, 1e-5));
    sc.fixtures.push_back(std::make_unique<SphereFixture>(
        SphereSettings{.center = s.tip + 0.004 * s.axis, .radius = 0.012, .offset = 0.001, .epsilon = 1e-5}));
    sc.fixtures.push_back(std::make_unique<PlaneFixture>(s.tip + 0.002 * s.axis, s.axis, PlaneSide::below, 1e-5));
    FixtureOptions soft;
    soft.role = FixtureRole::soft;
    soft.weight = 1e-3;
    sc.fixtures.push_back(std::make_unique<DirectionFixture>(s.axis, 0.01, soft));
    out.push_back(std::move(sc));
  }
  {  // screening: no-go planes 0.1–2 mm away, left out of the problem while out of reach
    Scenario sc{"no-go planes", retinal, {}, cfg, q_nom, 2e-5, 2e-4};
    sc.fixtures.push_back(std::make_unique<PortRcmFixture>(s.tip - 0.01 * s.axis, 1e-5));
    for (int i = 0; i < 16; ++i) {
      const Vec3 n = random_unit(rng);
      sc.fixtures.push_back(std::make_unique<PlaneFixture>(s.tip + (1e-4 + 1.2e-4 * i) * n, n, PlaneSide::below, 1e-6));
    }
    out.push_back(std::move(sc));
  }
  {  // the hold: a 5 µm dot at the tip pushed in a new direction every cycle (boundary cuts)
    Scenario sc{"dot hold", retinal, {}, cfg, q_nom, 3e-5, 0.0};
    sc.fixtures.push_back(std::make_unique<DotFixture>(s.tip, 5e-6));
    sc.fixtures.push_back(std::make_unique<PortRcmFixture>(s.tip - 0.01 * s.axis, 1e-5));
    out.push_back(std::move(sc));
  }
  {  // recovery: the tip starts 2 mm outside a dot (bounds-only recovery stage every cycle)
    Scenario sc{"recovery", retinal, {}, cfg, q_nom, 1e-6, 0.0};
    sc.fixtures.push_back(std::make_unique<DotFixture>(s.tip + Vec3(0.002, 0.0, 0.001), 1e-6));
    out.push_back(std::move(sc));
  }
  {  // conflict: two dots 3 mm apart (stage B, conflict sets)
    Scenario sc{"conflict", retinal, {}, cfg, q_nom, 1e-6, 0.0};
    sc.fixtures.push_back(std::make_unique<DotFixture>(s.tip, 1e-6));
    sc.fixtures.push_back(std::make_unique<DotFixture>(s.tip + Vec3(0.003, 0.0, 0.0), 1e-6));
    out.push_back(std::move(sc));
  }
  {  // norm bound and dead band on a redundant arm with fast motion (corrections)
    const RobotModel panda = panda_robot();
    VecX q = random_q(rng, panda, 0.3);
    const ToolState sp = state_at(panda, q);
    CycleConfig c2 = cfg;
    c2.step_norm_max = 1e-3;
    c2.dead_band = 1e-9;
    Scenario sc{"panda", panda, {}, c2, q, 5e-4, 2e-3};
    sc.fixtures.push_back(std::make_unique<LineFixture>(sp.tip, sp.axis, 1e-5));
    sc.fixtures.push_back(std::make_unique<SpinFixture>((sp.rotation.col(0)), 0.01));
    out.push_back(std::move(sc));
  }
  return out;
}

}  // namespace

TEST_CASE("the cycle does not allocate after setup (linear and exact mode)", "[problem][alloc]") {
  if (!vfix::test::allocation_counting_enabled()) {
    WARN("allocation counting disabled in this build (sanitizers): skipped");
    return;
  }
  const int cycles = vfix::test::count(12500);  // 6 scenarios × 2 modes: 1.5·10⁵ cycles
  for (SolveMode mode : {SolveMode::linear, SolveMode::exact}) {
    std::mt19937_64 rng(vfix::test::seed() + 40);
    auto list = scenarios(mode, rng);
    for (Scenario& sc : list) {
      CycleSolver solver(sc.robot, std::move(sc.fixtures), sc.cfg);
      VecX q = sc.q0;
      VecX bad = q;
      bad[0] = std::numeric_limits<double>::quiet_NaN();
      std::normal_distribution<double> N(0.0, 1.0);
      int status_count[7] = {0, 0, 0, 0, 0, 0, 0};
      long corrections = 0, rounds = 0;
      std::size_t allocations = 0;
      {
        const vfix::test::AllocationScope scope;
        for (int k = 0; k < cycles; ++k) {
          OperatorInput in;
          in.linear = sc.push_lin * Vec3(N(rng), N(rng), N(rng));
          in.angular = sc.push_ang * Vec3(N(rng), N(rng), N(rng));
          if (k % 97 == 13) in.linear.setZero(), in.angular.setZero();  // dead band
          const CycleResult& r = solver.step(k % 211 == 7 ? bad : q, in);
          ++status_count[static_cast<int>(r.status)];
          corrections += r.corrections;
          rounds += r.rounds;
          q += r.dq;
        }
        allocations = scope.count();
      }
      INFO(to_string(mode).data() << " " << sc.name << ": ok " << status_count[1] << ", dead band " << status_count[2]
                                  << ", infeasible " << status_count[3] << ", verification failed " << status_count[4]
                                  << ", solver failure " << status_count[5] << ", invalid " << status_count[6]
                                  << "; corrections " << corrections << ", rounds " << rounds);
      CHECK(allocations == 0);
      CHECK(status_count[static_cast<int>(CycleStatus::invalid_input)] > 0);
      CHECK(status_count[static_cast<int>(CycleStatus::solver_failure)] == 0);
      if (std::string(sc.name) == "conflict")
        CHECK(status_count[static_cast<int>(CycleStatus::infeasible)] > 0);
      else
        CHECK(status_count[static_cast<int>(CycleStatus::ok)] > cycles / 2);
      if (std::string(sc.name) == "panda") CHECK(corrections > 0);
    }
  }
}

TEST_CASE("the cycle with fixtures on a moving frame does not allocate", "[problem][alloc][frames]") {
  if (!vfix::test::allocation_counting_enabled()) {
    WARN("allocation counting disabled in this build (sanitizers): skipped");
    return;
  }
  const int cycles = vfix::test::count(12500);
  const RobotModel retinal = retinal_robot();
  VecX q0(6);
  q0 << 0.3, -0.6, 0.0, 0.1, 0.1, 0.0;
  const ToolState s = state_at(retinal, q0);
  const Vec3 centre = s.tip + 0.004 * s.axis, turn_axis = s.axis.unitOrthogonal();
  for (SolveMode mode : {SolveMode::linear, SolveMode::exact}) {
    CycleConfig cfg;
    cfg.mode = mode;
    std::vector<std::unique_ptr<Fixture>> fx;
    fx.push_back(std::make_unique<PortRcmFixture>(s.tip - 0.01 * s.axis, 1e-5));
    fx.push_back(std::make_unique<SphereFixture>(
        SphereSettings{.center = centre, .radius = 0.012, .offset = 0.001, .epsilon = 1e-5}));
    CycleSolver solver(retinal, std::move(fx), cfg, FrameSetup{.frames = 1, .fixture_frames = {0, kBaseFrame}});
    std::mt19937_64 rng(vfix::test::seed() + 41);
    std::normal_distribution<double> N(0.0, 1.0);
    VecX q = q0;
    FrameState f;
    int ok = 0, recovering = 0;
    std::size_t allocations = 0;
    {
      const vfix::test::AllocationScope scope;
      for (int k = 0; k < cycles; ++k) {
        // ±5° at 0.25 Hz about the sphere's centre, and a 0.2 mm re-registration every 2000 cycles
        const double w = 2 * std::numbers::pi * 0.25, t = (k + 1) * 1e-3, a = 0.087;
        const Mat3 r = Eigen::AngleAxisd(a * std::sin(w * t), turn_axis).toRotationMatrix();
        f.pose.linear() = r;
        f.pose.translation() = centre - r * centre + Vec3((k / 2000 % 2 == 1 ? 2e-4 : 0.0) * turn_axis);
        f.angular = a * w * std::cos(w * t) * turn_axis;
        f.linear = f.angular.cross(f.pose.translation() - centre);
        OperatorInput in;
        in.linear = 2e-5 * Vec3(N(rng), N(rng), N(rng));
        in.frame = k % 3 == 0 ? 0 : kBaseFrame;
        const CycleResult& res = k % 301 == 5
                                     ? (solver.set_frames(std::span<const FrameState>(&f, 1)), solver.step(q, in))
                                     : solver.step(q, in, std::span<const FrameState>(&f, 1));
        ok += res.status == CycleStatus::ok;
        recovering += res.recovering;
        q += res.dq;
      }
      allocations = scope.count();
    }
    INFO(to_string(mode).data() << ": ok " << ok << ", recovering " << recovering);
    CHECK(allocations == 0);
    CHECK(ok > cycles / 2);
    CHECK(recovering > 0);  // the re-registrations were recovered from
  }
}
