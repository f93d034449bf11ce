// Redundancy and singularities: the joint metric, the posture pull in the null space, the
// singularity-robust damping with the lost direction reported, the joint-limit damper, and
// free motion on the retinal robot and on random 6- and 7-DOF chains.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <random>

#include "free_motion_oracle.hpp"
#include "problem_testing.hpp"
#include "support/seed.hpp"

using namespace vfix;
using namespace vfix::ptest;

namespace {

/// The retinal robot bent at the elbow, shaft vertical: lift (j3) and insertion (j6) both
/// move the tip along the shaft, the null space the regularization must keep still.
VecX bent_retinal() {
  VecX q = VecX::Zero(6);
  q << 0.3, -0.8, 0.0, 0.0, 0.0, 0.0;
  return q;
}

/// A random serial chain of revolute joints (random axes, links of 0.1 to 0.3 m).
RobotModel random_chain(std::mt19937_64& rng, int dof) {
  std::vector<Joint> chain;
  std::string parent = "base";
  for (int i = 0; i < dof; ++i) {
    Joint j;
    j.name = std::string("r") + std::to_string(i);
    j.type = JointType::revolute;
    j.parent_link = parent;
    j.child_link = std::string("l") + std::to_string(i);
    j.origin = Pose::Identity();
    if (i > 0) j.origin.translation() = uniform(rng, 0.1, 0.3) * random_unit(rng);
    j.axis = i == 0 ? Vec3::UnitZ() : random_unit(rng);
    j.lower = -2.5;
    j.upper = 2.5;
    j.velocity = uniform(rng, 0.5, 2.0);
    chain.push_back(j);
    parent = j.child_link;
  }
  Joint tip;
  tip.name = "tip_joint";
  tip.parent_link = parent;
  tip.child_link = "tip";
  tip.origin.translation() = Vec3(0, 0, 0.1);
  chain.push_back(tip);
  return RobotModel(std::move(chain), "<random chain>");
}

/// A pose whose translational Jacobian (at full joint speeds) has σ_min/σ_max ≥ 0.2.
VecX well_conditioned_q(std::mt19937_64& rng, const RobotModel& m) {
  for (;;) {
    const VecX q = random_q(rng, m, 0.25);
    const Eigen::JacobiSVD<MatX> svd(speed_jacobian(m, CycleConfig{}, state_at(m, q)));
    if (svd.singularValues()[2] >= 0.2 * svd.singularValues()[0]) return q;
  }
}

/// The acceptance of free motion; the path figures hold with the orientation weight at 0 (a
/// held orientation trades some of the path for the rotation the SCARA joints bring).
void check_free_motion(const FreeMotion& f, bool path) {
  CHECK(f.held == 0);
  CHECK(f.off_plane < 0.3e-3);
  CHECK(f.limit_distance > 0.0);
  if (!path) return;
  CHECK(f.along >= 0.98 * f.asked);
  CHECK(f.deviation <= 0.02 * f.asked);
}

}  // namespace

TEST_CASE("the step is the closed form of the joint terms, damped near a singularity", "[problem][redundancy]") {
  const RobotModel robot = retinal_robot();
  CycleConfig cfg = CycleConfig{};
  cfg.limit_zone = 0.0;
  CycleSolver solver(robot, {}, cfg);
  OperatorInput in;
  in.linear = Vec3(1e-9, 1e-9, 0.0);
  for (const VecX& q : {bent_retinal(), VecX(VecX::Zero(6))}) {
    const CycleResult& r = solver.step(q, in);
    REQUIRE(r.status == CycleStatus::ok);
    const VecX expected = expected_free_step(robot, cfg, q, in);
    CHECK((r.dq - expected).norm() <= 1e-8 * expected.norm());
    CHECK(r.conditioning.damping == Approx(expected_damping(robot, cfg, state_at(robot, q))).margin(1e-15));
  }
  // Only the stretched pose is damped.
  CHECK(solver.step(bent_retinal(), in).conditioning.damping == 0.0);
  CHECK(solver.step(VecX::Zero(6), in).conditioning.damping > 0.5 * cfg.singular_damping);
}

TEST_CASE("free diagonal motion on the retinal robot: shaft joints still, tip on the asked line",
          "[problem][redundancy]") {
  for (const double orientation_weight : {0.0, 0.01}) {
    INFO("orientation weight " << orientation_weight);
    CycleConfig cfg = CycleConfig{};
    cfg.orientation_weight = orientation_weight;
    const VecX q0 = bent_retinal();
    const FreeMotion f = run_free_motion(retinal_robot(), cfg, q0, Vec3(1e-3, 1e-3, 0.0), 4.0);
    CHECK(std::abs(f.q_end[2] - q0[2]) < 0.3e-3);  // lift
    CHECK(std::abs(f.q_end[5] - q0[5]) < 0.3e-3);  // insertion
    CHECK(f.lost == 0);
    check_free_motion(f, orientation_weight == 0.0);
    WARN("retinal, orientation weight " << orientation_weight << ": along " << f.along / f.asked << ", deviation "
                                        << f.deviation / f.asked << ", off plane " << f.off_plane << " m, lift "
                                        << f.q_end[2] - q0[2] << " m, insertion " << f.q_end[5] - q0[5]
                                        << " m, closest limit " << f.limit_distance);
  }
}

TEST_CASE("free diagonal motion on random 6- and 7-DOF chains", "[problem][redundancy][property]") {
  std::mt19937_64 rng(vfix::test::seed() + 41);
  for (int c = 0; c < vfix::test::count(6); ++c) {
    const int dof = c % 2 == 0 ? 6 : 7;
    const RobotModel m = random_chain(rng, dof);
    const VecX q0 = well_conditioned_q(rng, m);
    CycleConfig cfg = CycleConfig{};
    cfg.orientation_weight = 0.0;
    INFO("chain " << c << ", " << dof << " DOF, q0 " << q0.transpose());
    const FreeMotion f = run_free_motion(m, cfg, q0, Vec3(1e-3, 1e-3, 0.0), 4.0);
    check_free_motion(f, true);
    WARN("random chain " << dof << " DOF: along " << f.along / f.asked << ", deviation " << f.deviation / f.asked
                         << ", off plane " << f.off_plane << " m, closest limit " << f.limit_distance);
  }
}

TEST_CASE("from the stretched pose the singular direction is reported and the others tracked",
          "[problem][redundancy]") {
  // q = 0: the SCARA arm is straight along −y, so the radial direction y is singular.
  const RobotModel robot = retinal_robot();
  CycleConfig cfg = CycleConfig{};
  CycleSolver probe(robot, {}, cfg);
  const TaskConditioning c = probe.step(VecX::Zero(6), OperatorInput{}).conditioning;
  CHECK(c.lost_directions == 1);
  CHECK(std::abs(c.weak_direction.y()) > 0.99);
  CHECK(c.sigma_min < cfg.singular_threshold * c.sigma_max);
  const FreeMotion f = run_free_motion(robot, cfg, VecX::Zero(6), Vec3(1e-3, 0.0, 0.0), 1.0);
  CHECK(f.lost > 0);
  CHECK(f.along >= 0.95 * f.asked);  // x, the non-singular direction
  CHECK(f.held == 0);
  WARN("stretched: sigma_min " << c.sigma_min << " m/s, sigma_max " << c.sigma_max << " m/s, damping " << c.damping
                               << ", x tracked " << f.along / f.asked << ", cycles reporting a lost direction "
                               << f.lost);
}

TEST_CASE("the posture pull acts in the null space only", "[problem][redundancy]") {
  // Lift up and insertion out by the same amount leave the tip where it was; with no input,
  // both decay toward the nominal posture at posture_weight and the tip does not move.
  const RobotModel robot = retinal_robot();
  CycleConfig cfg = CycleConfig{};
  cfg.posture_nominal = bent_retinal();
  VecX q = bent_retinal();
  q[2] = q[5] = 5e-3;
  const Vec3 tip = state_at(robot, q).tip;
  CycleSolver solver(robot, {}, cfg);
  const int cycles = 2000;
  for (int i = 0; i < cycles; ++i) {
    const CycleResult& r = solver.step(q, OperatorInput{});
    REQUIRE(r.status == CycleStatus::ok);
    q += r.dq;
  }
  const double expected = 5e-3 * std::pow(1.0 - cfg.posture_weight * cfg.dt, cycles);
  CHECK(q[2] == Approx(expected).epsilon(1e-3));
  CHECK(q[5] == Approx(expected).epsilon(1e-3));
  CHECK((state_at(robot, q).tip - tip).norm() < 1e-9);
}

TEST_CASE("joint weights shift the null-space motion between joints", "[problem][redundancy]") {
  // z is asked on the retinal robot: lift and insertion share it in the metric W = w/d².
  const RobotModel robot = retinal_robot();
  OperatorInput in;
  in.linear = Vec3(0, 0, 1e-7);
  for (const double w6 : {1.0, 100.0}) {
    CycleConfig cfg = CycleConfig{};
    cfg.posture_weight = 0.0;
    cfg.joint_weights = VecX::Ones(6);
    cfg.joint_weights[5] = w6;
    CycleSolver solver(robot, {}, cfg);
    const CycleResult& r = solver.step(bent_retinal(), in);
    REQUIRE(r.status == CycleStatus::ok);
    // Minimizing W3·a² + W6·b² with a − b = dz (j6 points down): a/b = −W6/W3.
    const double d3 = robot.velocity_limits()[2] * cfg.dt, d6 = robot.velocity_limits()[5] * cfg.dt;
    CHECK(r.dq[2] / r.dq[5] == Approx(-(w6 / (d6 * d6)) / (1.0 / (d3 * d3))).epsilon(1e-4));
  }
}

TEST_CASE("the limit damper slows a joint approaching its limit, leaving is at full speed", "[problem][redundancy]") {
  const RobotModel robot = cartesian_tool(0.01, 0.5);  // x in [−0.5, 0.5], 10 µm per cycle
  CycleConfig cfg = CycleConfig{};
  CycleSolver solver(robot, {}, cfg);
  const double step = 1e-5, zone = cfg.limit_zone * 1.0;
  VecX q = VecX::Zero(6);
  q[0] = 0.5 - 0.01;
  OperatorInput push;
  push.linear = Vec3(1.0, 0.0, 0.0);
  CHECK(solver.step(q, push).dq[0] == Approx(step * 0.01 / zone).epsilon(1e-9));
  for (int i = 0; i < 20000; ++i) q += solver.step(q, push).dq;
  CHECK(q[0] < 0.5);
  CHECK(q[0] > 0.5 - 1e-3);
  push.linear = -push.linear;
  CHECK(solver.step(q, push).dq[0] == Approx(-step).epsilon(1e-9));
}

TEST_CASE("the nonlinear mode has the same objective", "[problem][redundancy]") {
  const RobotModel robot = retinal_robot();
  CycleConfig lin = CycleConfig{}, nl = lin;
  nl.mode = SolveMode::nonlinear;
  CycleSolver a(robot, {}, lin), b(robot, {}, nl);
  OperatorInput in;
  in.linear = Vec3(2e-7, -1e-7, 0.0);
  for (const VecX& q : {bent_retinal(), VecX(VecX::Zero(6))}) {
    const VecX dq = a.step(q, in).dq;
    const CycleResult& r = b.step(q, in);
    REQUIRE(r.status == CycleStatus::ok);
    CHECK((r.dq - dq).norm() <= 1e-6 * dq.norm());
  }
}

TEST_CASE("setup rejects bad joint settings naming the field and the joint", "[problem][redundancy]") {
  const RobotModel robot = retinal_robot();
  auto expect = [&](const CycleConfig& c, const char* what) {
    try {
      CycleSolver s(robot, {}, c);
      FAIL("no exception for " << what);
    } catch (const std::invalid_argument& e) {
      INFO(e.what());
      CHECK(std::string(e.what()).find(what) != std::string::npos);
    }
  };
  CycleConfig c = CycleConfig{};
  c.joint_weights = VecX::Ones(5);
  expect(c, "joint_weights");
  c.joint_weights = VecX::Ones(6);
  c.joint_weights[3] = 0.0;
  expect(c, "'j4'");
  c = {};
  c.posture_nominal = VecX::Zero(7);
  expect(c, "posture_nominal");
  c = {};
  c.posture_weight = -1.0;
  expect(c, "posture_weight");
  c = {};
  c.regularization = -1.0;
  expect(c, "regularization");
  c = {};
  c.limit_zone = 0.7;
  expect(c, "limit_zone");
  c = {};
  c.singular_threshold = 1.0;
  expect(c, "singular_threshold");
}
