// Forward kinematics of the shipped robots against closed forms and hand-computed poses, and the
// modified-DH builder against an independent DH product.
#include <catch2/catch.hpp>

#include <random>

#include "kin_helpers.hpp"
#include "support/seed.hpp"
#include "vfix/kinematics/modified_dh.hpp"
#include "vfix/kinematics/urdf.hpp"

using namespace vfix;
using namespace vfix::kin_test;

namespace {

Mat3 rot_x(double a) { return rodrigues(Vec3::UnitX(), a); }
Mat3 rot_y(double a) { return rodrigues(Vec3::UnitY(), a); }
Mat3 rot_z(double a) { return rodrigues(Vec3::UnitZ(), a); }

struct Fk {
  Vec3 p;
  Mat3 r;
};

Fk tip_fk(const RobotModel& model, const VecX& q) {
  KinematicsWorkspace ws(model);
  forward_kinematics(model, ws, q);
  const int tip = model.link_index(model.tip_link());
  return {ws.link_pose(tip).translation(), ws.link_pose(tip).linear()};
}

}  // namespace

TEST_CASE("three-link arm: FK matches the planar closed form") {
  const RobotModel model = load_urdf_file(shipped("three_link.urdf"), "tip");
  REQUIRE(model.dof() == 3);
  REQUIRE(model.base_link() == "base_link");
  const double l1 = 0.30, l2 = 0.25, l3 = 0.15;  // the lengths documented in the URDF
  std::mt19937_64 rng(test::seed());
  const int n = test::count(1000);
  for (int i = 0; i < n; ++i) {
    const VecX q = random_q(model, rng);
    const double a1 = q[0], a12 = q[0] + q[1], a123 = q[0] + q[1] + q[2];
    const Vec3 expected(l1 * std::cos(a1) + l2 * std::cos(a12) + l3 * std::cos(a123),
                        l1 * std::sin(a1) + l2 * std::sin(a12) + l3 * std::sin(a123), 0.0);
    const Fk fk = tip_fk(model, q);
    INFO("q = " << q.transpose());
    REQUIRE((fk.p - expected).norm() < 1e-12);
    REQUIRE((fk.r - rot_z(a123)).norm() < 1e-12);
  }
  // A pose by hand: q = (π/2, −π/2, 0) puts link 1 along +y and links 2, 3 along +x.
  VecX q(3);
  q << M_PI / 2, -M_PI / 2, 0.0;
  CHECK((tip_fk(model, q).p - Vec3(0.40, 0.30, 0.0)).norm() < 1e-12);
}

TEST_CASE("retinal robot: hand-computed poses") {
  const RobotModel model = load_urdf_file(shipped("retinal_robot.urdf"), "tool_tip");
  REQUIRE(model.dof() == 6);
  REQUIRE(model.base_link() == "base_link");
  for (int k = 0; k < 6; ++k) CHECK(model.joint(k).name == "j" + std::to_string(k + 1));
  VecX q = VecX::Zero(6);

  SECTION("q = 0: the tip 15 mm below the RCM at (0, -0.699, 0), shaft pointing down") {
    const Fk fk = tip_fk(model, q);
    CHECK((fk.p - Vec3(0, -0.699, -0.015)).norm() < 1e-12);
    CHECK((fk.r * Vec3::UnitZ() - Vec3(0, 0, -1)).norm() < 1e-12);
    CHECK((fk.r - Vec3(1, -1, -1).asDiagonal().toDenseMatrix()).norm() < 1e-12);
  }
  SECTION("insertion moves the tip deeper along the shaft") {
    q[5] = 0.01;
    CHECK((tip_fk(model, q).p - Vec3(0, -0.699, -0.025)).norm() < 1e-12);
  }
  SECTION("shoulder at +90 degrees swings the arm from -y to +x") {
    q[0] = M_PI / 2;
    CHECK((tip_fk(model, q).p - Vec3(0.699, 0, -0.015)).norm() < 1e-12);
  }
  SECTION("elbow at -90 degrees: forearm along -x") {
    q[1] = -M_PI / 2;
    CHECK((tip_fk(model, q).p - Vec3(-0.499, -0.2, -0.015)).norm() < 1e-12);
  }
  SECTION("lift raises RCM and tip") {
    q[2] = 0.02;
    CHECK((tip_fk(model, q).p - Vec3(0, -0.699, 0.005)).norm() < 1e-12);
  }
  SECTION("pitch 0.3 rad about y tilts the shaft toward -x about the RCM") {
    q[3] = 0.3;
    const Fk fk = tip_fk(model, q);
    CHECK((fk.p - Vec3(-0.015 * std::sin(0.3), -0.699, -0.015 * std::cos(0.3))).norm() < 1e-12);
  }
  SECTION("roll 0.4 rad about x tilts the shaft toward +y about the RCM") {
    q[4] = 0.4;
    const Fk fk = tip_fk(model, q);
    CHECK((fk.p - Vec3(0, -0.699 + 0.015 * std::sin(0.4), -0.015 * std::cos(0.4))).norm() < 1e-12);
  }
  SECTION("random q: closed form, and the RCM stays on the shaft") {
    std::mt19937_64 rng(test::seed());
    const int n = test::count(1000);
    for (int i = 0; i < n; ++i) {
      q = random_q(model, rng);
      const Vec3 rcm = rot_z(q[0]) * Vec3(0, -0.2, 0) + rot_z(q[0] + q[1]) * Vec3(0, -0.499, 0) + Vec3(0, 0, q[2]);
      const Mat3 r = rot_z(q[0] + q[1]) * rot_y(q[3]) * rot_x(q[4]) * rot_x(M_PI);
      const Vec3 tip = rcm + r * Vec3(0, 0, 0.015 + q[5]);
      const Fk fk = tip_fk(model, q);
      INFO("q = " << q.transpose());
      REQUIRE((fk.p - tip).norm() < 1e-12);
      REQUIRE((fk.r - r).norm() < 1e-12);
      const Vec3 shaft = fk.r.col(2);
      const Vec3 to_rcm = rcm - fk.p;
      REQUIRE(to_rcm.cross(shaft).norm() < 1e-12);  // the RCM is on the shaft line
      REQUIRE(to_rcm.dot(shaft) < 0.0);             // ... behind the tip
    }
  }
}

namespace {

// The Panda's published modified DH table (eye-and-robot.md), flange, and the assumed tool.
const double kA[7] = {0, 0, 0, 0.0825, -0.0825, 0, 0.088};
const double kD[7] = {0.333, 0, 0.316, 0, 0.384, 0, 0};
const double kAlpha[7] = {0, -M_PI / 2, M_PI / 2, M_PI / 2, -M_PI / 2, M_PI / 2, M_PI / 2};

Eigen::Matrix4d dh_step(double a, double alpha, double d, double theta) {
  // Craig: RotX(alpha) TransX(a) RotZ(theta) TransZ(d), multiplied out by hand.
  const double ca = std::cos(alpha), sa = std::sin(alpha), ct = std::cos(theta), st = std::sin(theta);
  Eigen::Matrix4d m;
  m << ct, -st, 0, a, st * ca, ct * ca, -sa, -sa * d, st * sa, ct * sa, ca, ca * d, 0, 0, 0, 1;
  return m;
}

Eigen::Matrix4d panda_tool(const VecX& q) {
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 7; ++i) t = t * dh_step(kA[i], kAlpha[i], kD[i], q[i]);
  return t * dh_step(0, 0, 0.107, 0) * dh_step(0, 0, 0.1, 0);
}

}  // namespace

TEST_CASE("panda.urdf: FK matches the published modified DH product") {
  const RobotModel model = load_urdf_file(shipped("panda.urdf"), "tool_tip");
  REQUIRE(model.dof() == 7);
  REQUIRE(model.base_link() == "panda_link0");
  CHECK(model.find_link("panda_link8") >= 0);
  // q = 0 by hand: flange at (0.088, 0, 0.333 + 0.316 + 0.384 - 0.107), pointing down.
  const Fk zero = tip_fk(model, VecX::Zero(7));
  CHECK((zero.p - Vec3(0.088, 0, 0.926 - 0.1)).norm() < 1e-12);
  CHECK((zero.r.col(2) - Vec3(0, 0, -1)).norm() < 1e-12);

  std::mt19937_64 rng(test::seed());
  const int n = test::count(1000);
  for (int i = 0; i < n; ++i) {
    const VecX q = random_q(model, rng);
    const Eigen::Matrix4d expected = panda_tool(q);
    const Fk fk = tip_fk(model, q);
    INFO("q = " << q.transpose());
    REQUIRE((fk.p - expected.topRightCorner<3, 1>()).norm() < 1e-12);
    REQUIRE((fk.r - expected.topLeftCorner<3, 3>()).norm() < 1e-12);
  }
}

TEST_CASE("modified-DH builder reproduces panda.urdf") {
  const RobotModel urdf = load_urdf_file(shipped("panda.urdf"), "tool_tip");
  std::vector<ModifiedDhRow> rows;
  for (int i = 0; i < 7; ++i) {
    ModifiedDhRow r;
    r.joint = "panda_joint" + std::to_string(i + 1);
    r.link = "panda_link" + std::to_string(i + 1);
    r.a = kA[i];
    r.alpha = kAlpha[i];
    r.d = kD[i];
    r.lower = urdf.lower_limits()[i];
    r.upper = urdf.upper_limits()[i];
    r.velocity = urdf.velocity_limits()[i];
    rows.push_back(r);
  }
  Pose flange = Pose::Identity(), tool = Pose::Identity();
  flange.translation() = Vec3(0, 0, 0.107);
  tool.translation() = Vec3(0, 0, 0.1);
  const RobotModel dh = make_modified_dh_model(
      rows, "panda_link0", {{"panda_joint8", "panda_link8", flange}, {"tool_tip_joint", "tool_tip", tool}});
  REQUIRE(dh.dof() == 7);
  REQUIRE(dh.links() == urdf.links());
  CHECK(dh.source() == "<modified DH>");
  std::mt19937_64 rng(test::seed() + 1);
  const int n = test::count(300);
  for (int i = 0; i < n; ++i) {
    const VecX q = random_q(urdf, rng);
    const Fk a = tip_fk(urdf, q), b = tip_fk(dh, q);
    REQUIRE((a.p - b.p).norm() < 1e-12);
    REQUIRE((a.r - b.r).norm() < 1e-12);
  }
  SECTION("prismatic DH row moves along z_i") {
    ModifiedDhRow p;
    p.type = JointType::prismatic;
    p.alpha = M_PI / 2;
    p.a = 0.1;
    p.d = 0.2;
    p.lower = -1;
    p.upper = 1;
    p.velocity = 1;
    const RobotModel m = make_modified_dh_model({p});
    CHECK(m.joint(0).name == "joint1");
    CHECK(m.tip_link() == "link1");
    VecX q(1);
    q << 0.05;
    // z_1 = RotX(π/2)·z = (0, −1, 0); the origin of frame 1 at (a, −d·sinα, d·cosα) + q along z_1.
    CHECK((tip_fk(m, q).p - Vec3(0.1, -0.25, 0)).norm() < 1e-12);
  }
  SECTION("bad DH rows are rejected by the model's validation") {
    ModifiedDhRow bad;
    bad.joint = "shoulder";
    bad.lower = 1;
    bad.upper = -1;
    bad.velocity = 1;
    CHECK_THROWS_WITH(make_modified_dh_model({bad}), Catch::Contains("shoulder") && Catch::Contains("lower limit"));
  }
}
