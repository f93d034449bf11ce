#include <catch2/catch.hpp>

#include "vfix/kinematics/kinematics.hpp"

TEST_CASE("a one-joint chain from code") {
  vfix::Joint j;
  j.name = "j1"; j.type = vfix::JointType::revolute; j.parent_link = "base"; j.child_link = "l1";
  j.lower = -1; j.upper = 1; j.velocity = 1;
  vfix::RobotModel model({j});
  vfix::KinematicsWorkspace ws(model);
  vfix::VecX q(1); q << 0.5;
  vfix::forward_kinematics(model, ws, q);
  vfix::Matrix6X J(6, 1);
  vfix::point_jacobian(model, ws, 1, vfix::Vec3(1, 0, 0), J);
  CHECK(J(0, 0) == Approx(-std::sin(0.5)));
  CHECK(J(1, 0) == Approx(std::cos(0.5)));
}
