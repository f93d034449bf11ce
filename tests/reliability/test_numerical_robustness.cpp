// Numerical robustness: singular configurations (arm stretched, axes aligned),
// a redundant arm (panda), nearly parallel facet rows, tiny and huge tolerances, a singular
// Hessian. Every cycle of a seeded input stream (ordinary, large and huge inputs) is checked by
// the property checker (tests/reliability/property): finite dq within the increment and joint
// limits, hard fixtures within their bound, holds with dq = 0 and a reason.
#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "property.hpp"
#include "reliability_helpers.hpp"
#include "support/seed.hpp"
#include "vfix/fixtures/fixtures.hpp"

using namespace vfix;
using vfix::reliability::CycleChecker;
using vfix::reliability::Violation;

namespace {

struct StreamOutcome {
  std::vector<Violation> violations;
  int ok = 0, holds = 0;
  double max_step_ratio = 0.0;  ///< max over cycles and joints of |dq_k| / (q̇_max,k dt scale)
  /// max of |dq_k| − step_k (1 + 1e-9) − 1e-15: the increment limit with the cycle's slack [m or rad]
  double max_step_excess = -1.0;
  VecX q;  ///< final state
};

/// `cycles` cycles from q0: inputs mostly ordinary (up to `scale` m per cycle), some large,
/// some huge; q integrates every ok step.
StreamOutcome run_stream(CycleSolver& solver, VecX q, int cycles, std::uint64_t seed, double scale = 1e-4) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), pick(0.0, 1.0);
  CycleChecker checker(solver);
  CycleChecker::Stats stats;
  StreamOutcome out;
  const RobotModel& m = solver.model();
  const CycleConfig& cfg = solver.config();
  for (int c = 0; c < cycles; ++c) {
    OperatorInput in;
    const double r = pick(rng);
    const double mag = r < 0.8 ? scale : (r < 0.95 ? 1e3 * scale : 1e250);
    in.linear = Vec3(u(rng), u(rng), u(rng)) * mag;
    in.angular = Vec3(u(rng), u(rng), u(rng)) * (r < 0.5 ? 0.0 : mag);
    const CycleResult& res = solver.step(q, in);
    checker.check(q, true, res, 0, c, out.violations, stats);
    if (res.status == CycleStatus::ok) {
      ++out.ok;
      for (int k = 0; k < m.dof(); ++k) {
        const double step = m.velocity_limits()[k] * cfg.velocity_scale * cfg.dt;
        out.max_step_ratio = std::max(out.max_step_ratio, std::abs(res.dq[k]) / step);
        out.max_step_excess = std::max(out.max_step_excess, std::abs(res.dq[k]) - step * (1.0 + 1e-9) - 1e-15);
      }
      q += res.dq;
    } else {
      ++out.holds;
    }
  }
  out.q = q;
  return out;
}

void report(const StreamOutcome& o) {
  for (const Violation& v : o.violations)
    UNSCOPED_INFO("cycle " << v.cycle << ": " << to_string(v.kind) << ": " << v.detail);
  CHECK(o.violations.empty());
  CHECK(o.max_step_excess <= 0.0);
  CHECK(o.max_step_ratio <= 1.0 + 1e-6);
  CHECK(o.q.allFinite());
}

Vec3 tip_at(const RobotModel& m, const VecX& q, const CycleConfig& cfg = {}) {
  KinematicsWorkspace ws(m);
  forward_kinematics(m, ws, q);
  const int link = cfg.tip_link < 0 ? static_cast<int>(m.links().size()) - 1 : cfg.tip_link;
  return ws.link_pose(link) * cfg.tip_point;
}

Vec3 axis_at(const RobotModel& m, const VecX& q) {
  KinematicsWorkspace ws(m);
  forward_kinematics(m, ws, q);
  return ws.link_pose(static_cast<int>(m.links().size()) - 1).linear() * Vec3::UnitZ();
}

template <class... F>
std::vector<std::unique_ptr<Fixture>> fixtures(std::unique_ptr<F>... f) {
  std::vector<std::unique_ptr<Fixture>> v;
  (v.push_back(std::move(f)), ...);
  return v;
}

/// Three revolute joints about the same axis through the same point, then a lever: the
/// Jacobian has rank 1 in rotation, and a wrist with aligned axes.
Joint make_joint(std::string name, JointType type, std::string parent, std::string child) {
  Joint j;
  j.name = std::move(name);
  j.type = type;
  j.parent_link = std::move(parent);
  j.child_link = std::move(child);
  return j;
}

RobotModel aligned_axes_chain() {
  std::vector<Joint> chain;
  for (int k = 0; k < 4; ++k) {
    Joint j = make_joint(rel_test::numbered("a", k), JointType::revolute, rel_test::numbered("l", k),
                         rel_test::numbered("l", k + 1));
    j.axis = Vec3::UnitZ();
    j.lower = -3.0;
    j.upper = 3.0;
    j.velocity = 1.0;
    if (k == 3) j.origin.translation() = Vec3(0.2, 0.0, 0.0);
    chain.push_back(j);
  }
  Joint tool = make_joint("tool", JointType::fixed, "l4", "tip");
  tool.origin.translation() = Vec3(0.1, 0.0, 0.0);
  chain.push_back(tool);
  return RobotModel(chain, "<aligned axes>");
}

}  // namespace

TEST_CASE("numerics: stretched and aligned-axis singular configurations", "[numerics]") {
  const int cycles = vfix::test::count(300);
  const std::uint64_t seed = vfix::test::seed();
  SECTION("three_link stretched (q = 0), dot and line") {
    const RobotModel m = rel_test::three_link();
    const VecX q = VecX::Zero(m.dof());
    for (SolveMode mode : {SolveMode::linear, SolveMode::exact}) {
      CycleConfig cfg;
      cfg.mode = mode;
      const Vec3 tip = tip_at(m, q);
      CycleSolver s(m, fixtures(std::make_unique<LineFixture>(tip, Vec3::UnitX(), 1e-5)), cfg);
      report(run_stream(s, q, cycles, seed));
      CycleSolver d(m, fixtures(std::make_unique<DotFixture>(tip + Vec3(1e-3, 0, 0), 1e-5)), cfg);
      report(run_stream(d, q, cycles, seed + 1));  // the dot is beyond reach: a stretched arm
    }
  }
  SECTION("panda nearly stretched (elbow at its limit), redundant, damping 0 and 1e-8") {
    const RobotModel m = rel_test::panda();
    VecX q = VecX::Zero(m.dof());
    q[3] = m.upper_limits()[3];
    q[5] = 0.0;
    for (double damping : {0.0, 1e-8}) {
      CycleConfig cfg;
      cfg.damping = damping;
      const Vec3 tip = tip_at(m, q);
      CycleSolver s(
          m, fixtures(std::make_unique<DotFixture>(tip, 1e-4), std::make_unique<DirectionFixture>(axis_at(m, q), 1e-3)),
          cfg);
      const StreamOutcome o = run_stream(s, q, cycles, seed + 2);
      report(o);
      CHECK(o.ok > 0);
    }
  }
  SECTION("aligned joint axes") {
    const RobotModel m = aligned_axes_chain();
    const VecX q = VecX::Zero(m.dof());
    CycleConfig cfg;
    cfg.orientation_weight = 1.0;
    CycleSolver s(m, fixtures(std::make_unique<PlaneFixture>(tip_at(m, q), Vec3::UnitY(), PlaneSide::below, 1e-5)),
                  cfg);
    const StreamOutcome o = run_stream(s, q, cycles, seed + 3);
    report(o);
    CHECK(o.ok > 0);
  }
  SECTION("retinal robot at its limits with the shaft through the RCM") {
    const RobotModel m = rel_test::retinal();
    VecX q = m.upper_limits();
    CycleConfig cfg;
    cfg.mode = SolveMode::exact;
    const Vec3 rcm(0.0, -0.699, 0.0);  // (moves with j1-j3; a violated start is fine too)
    CycleSolver s(m,
                  fixtures(std::make_unique<PortRcmFixture>(rcm, 1e-4),
                           std::make_unique<SphereFixture>(
                               SphereSettings{.center = tip_at(m, q), .radius = 0.012, .epsilon = 1e-5})),
                  cfg);
    report(run_stream(s, q, cycles, seed + 4));
  }
}

TEST_CASE("numerics: redundant arm holding a dot does not drift or blow up", "[numerics]") {
  const RobotModel m = rel_test::panda();
  VecX q(m.dof());
  q << 0.1, -0.3, 0.2, -2.0, 0.1, 1.8, 0.5;
  const Vec3 tip = tip_at(m, q);
  CycleConfig cfg;
  CycleSolver s(m, fixtures(std::make_unique<DotFixture>(tip, 1e-6)), cfg);
  const StreamOutcome o = run_stream(s, q, vfix::test::count(1000), vfix::test::seed() + 5, 1e-3);
  report(o);
  // The tip never left its 1 µm ball (plus the linear form's allowance).
  const double cos_t = std::cos(DotFixture(tip, 1e-6).facets().coverage_angle);
  CHECK((tip_at(m, o.q) - tip).norm() <= 1e-6 / cos_t + 1e-8);
}

TEST_CASE("numerics: nearly parallel facet rows and planes", "[numerics]") {
  const RobotModel m = rel_test::retinal();
  VecX q = VecX::Zero(m.dof());
  q[2] = 0.005;
  q[3] = 0.1;
  const Vec3 tip = tip_at(m, q);
  const int cycles = vfix::test::count(300);
  for (double angle : {1e-4, 1e-8, 1e-12, 0.0}) {
    INFO("angle between the normals " << angle);
    const Vec3 n1 = Vec3::UnitX();
    const Vec3 n2 = Vec3(std::cos(angle), std::sin(angle), 0.0);
    for (SolveMode mode : {SolveMode::linear, SolveMode::exact}) {
      CycleConfig cfg;
      cfg.mode = mode;
      CycleSolver s(m,
                    fixtures(std::make_unique<PlaneFixture>(tip, n1, PlaneSide::below, 1e-5),
                             std::make_unique<PlaneFixture>(tip + n2 * 1e-9, n2, PlaneSide::below, 1e-5),
                             std::make_unique<PlaneFixture>(tip, -n2, PlaneSide::below, 1e-5),
                             std::make_unique<PlaneFixture>(tip, n1, PlaneSide::on, 2e-5)),
                    cfg);
      report(run_stream(s, q, cycles, vfix::test::seed() + 6));
    }
  }
  // Dense facet sets: many nearly parallel rows of one ball, tiny tolerance.
  FixtureOptions dense;
  dense.facets_n = 48;
  dense.facets_m = 48;
  CycleConfig cfg;
  cfg.lazy_rows = false;  // every row up front: the most degenerate QP
  CycleSolver s(
      m,
      fixtures(std::make_unique<DotFixture>(tip, 1e-9, dense),
               std::make_unique<SphereFixture>(
                   SphereSettings{
                       .center = tip + Vec3(0, 0, 0.01), .radius = 0.01, .mode = SphereMode::surface, .epsilon = 1e-9},
                   dense)),
      cfg);
  report(run_stream(s, q, cycles, vfix::test::seed() + 7));
}

TEST_CASE("numerics: tiny and huge tolerances", "[numerics]") {
  const RobotModel m = rel_test::retinal();
  VecX q = VecX::Zero(m.dof());
  q[2] = -0.01;
  q[4] = 0.2;
  const Vec3 tip = tip_at(m, q), axis = axis_at(m, q);
  const int cycles = vfix::test::count(200);
  const double tiny = 1e-13, huge = 1e6;
  for (SolveMode mode : {SolveMode::linear, SolveMode::exact}) {
    CycleConfig cfg;
    cfg.mode = mode;
    CycleSolver t(m,
                  fixtures(std::make_unique<DotFixture>(tip, tiny), std::make_unique<DirectionFixture>(axis, 1e-12),
                           std::make_unique<LineFixture>(tip, axis, tiny),
                           std::make_unique<PortRcmFixture>(tip - 0.01 * axis, tiny)),
                  cfg);
    report(run_stream(t, q, cycles, vfix::test::seed() + 8));
    CycleSolver h(m,
                  fixtures(std::make_unique<DotFixture>(tip, huge), std::make_unique<DirectionFixture>(axis, 3.0),
                           std::make_unique<SphereFixture>(SphereSettings{
                               .center = tip, .radius = 1e3, .mode = SphereMode::surface, .epsilon = huge}),
                           std::make_unique<SpinFixture>(axis, std::numbers::pi / 2)),
                  cfg);
    const StreamOutcome o = run_stream(h, q, cycles, vfix::test::seed() + 9);
    report(o);
    CHECK(o.ok > 0);  // nothing binds: the arm must move
  }
}
