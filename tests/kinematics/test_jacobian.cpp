// The analytic point Jacobian against central finite differences, on every shipped robot, at
// seeded random configurations, for points off the frame origins and for every link of the chain.
#include <catch2/catch.hpp>

#include <random>

#include "kin_helpers.hpp"
#include "support/seed.hpp"
#include "vfix/kinematics/urdf.hpp"

using namespace vfix;
using namespace vfix::kin_test;

namespace {

/// Worst |J_analytic − J_fd| over `n` random (q, link, point) draws.
double worst_jacobian_error(const RobotModel& model, int n, std::uint64_t seed, double point_scale) {
  std::mt19937_64 rng(seed);
  KinematicsWorkspace ws(model);
  Matrix6X jac(6, model.dof());
  double worst = 0.0;
  const int links = static_cast<int>(model.links().size());
  for (int i = 0; i < n; ++i) {
    const VecX q = random_q(model, rng);
    // The tip with the origin, the tip with a point off it, and a random link of the chain.
    const int link = i % 3 == 2 ? std::uniform_int_distribution<int>(0, links - 1)(rng) : links - 1;
    const Vec3 point = i % 3 == 0 ? Vec3::Zero() : random_point(rng, point_scale);
    forward_kinematics(model, ws, q);
    point_jacobian(model, ws, link, point, jac);
    const Matrix6X fd = fd_jacobian(model, link, point, q);
    const double err = (jac - fd).cwiseAbs().maxCoeff();
    if (err > worst) worst = err;
    if (err > 1e-7) {
      INFO("q = " << q.transpose() << ", link " << model.links()[static_cast<std::size_t>(link)] << ", point "
                  << point.transpose() << "\nanalytic\n"
                  << jac << "\nfd\n"
                  << fd);
      REQUIRE(err <= 1e-7);
    }
  }
  return worst;
}

}  // namespace

TEST_CASE("Jacobian = central finite differences on the shipped robots") {
  const int n = test::count(1000);
  struct Robot {
    const char* file;
    const char* tip;
    double point_scale;
  };
  for (const Robot& r : {Robot{"retinal_robot.urdf", "tool_tip", 0.03}, Robot{"three_link.urdf", "tip", 0.2},
                         Robot{"panda.urdf", "tool_tip", 0.2}}) {
    const RobotModel model = load_urdf_file(shipped(r.file), r.tip);
    const double worst = worst_jacobian_error(model, n, test::seed(), r.point_scale);
    INFO(r.file);
    CHECK(worst < 1e-8);
    WARN(r.file << ": worst |J - J_fd| = " << worst << " over " << n << " configurations");
  }
}

TEST_CASE("Jacobian: columns of joints downstream of the link are zero, prismatic columns") {
  const RobotModel model = load_urdf_file(shipped("retinal_robot.urdf"), "tool_tip");
  KinematicsWorkspace ws(model);
  std::mt19937_64 rng(test::seed());
  const VecX q = random_q(model, rng);
  forward_kinematics(model, ws, q);
  Matrix6X jac(6, model.dof());
  jac.setConstant(42.0);  // stale values must be overwritten
  const int lift = model.link_index("lift_carriage");
  point_jacobian(model, ws, lift, Vec3(0.01, 0.02, 0.03), jac);
  CHECK(jac.rightCols(3).isZero(0.0));  // j4..j6 are downstream of the lift carriage
  // The lift is prismatic along base z whatever q: column (0 0 1 0 0 0).
  CHECK((jac.col(2) - (Vec6() << 0, 0, 1, 0, 0, 0).finished()).norm() < 1e-15);
  // Base link: all zero.
  point_jacobian(model, ws, 0, Vec3(1, 2, 3), jac);
  CHECK(jac.isZero(0.0));
}
