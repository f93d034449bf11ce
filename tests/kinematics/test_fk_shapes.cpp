// Forward kinematics skips the products by zeros of origins without rotation and of axes along
// a coordinate axis, and turns about a general axis by Rodrigues' formula folded into the
// origin (RobotModel::JointShape). Oracles: the general formula (the isometry product, Eigen's
// AngleAxis matrix), which joints about coordinate axes must give to the bit and general
// axes within round-off; and each general joint's folded formula written out, to the bit. On
// the shipped robots and on chains of every shape: ±x, ±y, ±z, axes a hair off unit, general
// axes, rotated and plain origins.
#include <catch2/catch.hpp>

#include <random>
#include <string>
#include <utility>

#include "kin_helpers.hpp"
#include "support/seed.hpp"
#include "vfix/kinematics/urdf.hpp"

using namespace vfix;

namespace {

bool general_axis(const Joint& joint) {
  const Vec3& a = joint.axis;
  return joint.type != JointType::prismatic && (a.array() != 0.0).count() > 1;
}

/// O·Rot(a, q) = O + sin q·O[a]× + (1 − cos q)·O[a]×², [a]× written out.
Mat3 folded_turn(const Joint& joint, double q) {
  const Vec3& a = joint.axis;
  Mat3 K;
  K << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  const Mat3 O = joint.origin.linear(), OK = O * K, OK2 = OK * K;
  return O + std::sin(q) * OK + (1.0 - std::cos(q)) * OK2;
}

/// The link poses by the general formula for every joint; with `folded`, a general axis by
/// folded_turn (the frame before the turn takes the origin's offset).
std::vector<Pose> general_fk(const RobotModel& model, const VecX& q, bool folded) {
  std::vector<Pose> poses{Pose::Identity()};
  Pose current = Pose::Identity();
  int k = 0;
  for (const Joint& joint : model.chain()) {
    if (folded && joint.moves() && general_axis(joint)) {
      const Mat3 before = current.linear();
      current.translation() = before * joint.origin.translation() + current.translation();
      current.linear() = before * folded_turn(joint, q[k++]);
      poses.push_back(current);
      continue;
    }
    current = current * joint.origin;
    if (joint.moves()) {
      const Vec3 axis_base = current.linear() * joint.axis;
      if (joint.type == JointType::prismatic)
        current.translation() += axis_base * q[k];
      else
        current.linear() = current.linear() * Eigen::AngleAxisd(q[k], joint.axis).toRotationMatrix();
      ++k;
    }
    poses.push_back(current);
  }
  return poses;
}

/// Equal to the bit, a zero of either sign equal to the other.
bool same_bits(const Pose& a, const Pose& b) { return (a.matrix().array() == b.matrix().array()).all(); }

/// Within round-off of poses whose links are ~1 m from the base at most.
bool within_roundoff(const Pose& a, const Pose& b) { return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff() < 1e-13; }

bool all_coordinate_axes(const RobotModel& model) {
  for (const Joint& joint : model.chain())
    if (joint.moves() && general_axis(joint)) return false;
  return true;
}

void require_general_poses(const RobotModel& model, std::mt19937_64& rng, int configurations) {
  std::uniform_real_distribution<double> U(-3.0, 3.0);
  KinematicsWorkspace ws(model);
  const bool exact = all_coordinate_axes(model);
  for (int c = 0; c < configurations; ++c) {
    VecX q(model.dof());
    for (int k = 0; k < model.dof(); ++k) q[k] = c == 0 ? 0.0 : U(rng);
    forward_kinematics(model, ws, q);
    const std::vector<Pose> general = general_fk(model, q, false), folded = general_fk(model, q, true);
    for (std::size_t i = 0; i < general.size(); ++i) {
      INFO(model.source() << ", configuration " << c << ", link " << i);
      const Pose& pose = ws.link_pose(static_cast<int>(i));
      CHECK(same_bits(pose, folded[i]));
      if (exact) CHECK(same_bits(pose, general[i]));
      CHECK(within_roundoff(pose, general[i]));
    }
  }
}

Vec3 axis_of_shape(std::mt19937_64& rng, int shape) {
  std::normal_distribution<double> N(0.0, 1.0);
  const double sign = shape % 2 == 0 ? 1.0 : -1.0;
  Vec3 a = Vec3::Zero();
  if (shape < 6) {
    a[shape / 2] = sign;  // ±x, ±y, ±z
  } else if (shape < 8) {
    a[2] = sign * (1.0 - 4e-10);  // along z, a hair off unit (RobotModel accepts 1e-9)
  } else {
    a = Vec3(N(rng), N(rng), N(rng)).normalized();
  }
  return a;
}

std::string numbered(char prefix, int i) {
  std::string name(1, prefix);
  name += std::to_string(i);  // not prefix + to_string(): GCC 12 warns falsely there (-Wrestrict)
  return name;
}

RobotModel chain_of_shapes(std::mt19937_64& rng, int joints) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::uniform_int_distribution<int> shape(0, 8);
  std::vector<Joint> chain;
  for (int i = 0; i < joints; ++i) {
    Joint j;
    j.name = numbered('j', i);
    j.parent_link = numbered('l', i);
    j.child_link = numbered('l', i + 1);
    j.type = i % 5 == 4 ? JointType::prismatic : (i % 7 == 6 ? JointType::fixed : JointType::revolute);
    j.lower = -4.0;
    j.upper = 4.0;
    j.velocity = 1.0;
    j.axis = axis_of_shape(rng, shape(rng));
    j.origin = Pose::Identity();
    j.origin.translation() = Vec3(U(rng), U(rng), U(rng)) * 0.2;
    if (U(rng) > 0.0) j.origin.linear() = kin_test::rodrigues(Vec3(U(rng), U(rng), U(rng)).normalized(), 3.0 * U(rng));
    chain.push_back(j);
  }
  return RobotModel(chain, "<chain of shapes>");
}

}  // namespace

TEST_CASE("FK: the shipped robots' poses are the general formula's to the bit", "[kinematics]") {
  std::mt19937_64 rng(test::seed() + 21);
  for (const auto& [urdf, tip] : {std::pair{"retinal_robot.urdf", "tool_tip"}, std::pair{"three_link.urdf", "tip"},
                                  std::pair{"panda.urdf", "tool_tip"}}) {
    const RobotModel model = load_urdf_file(kin_test::shipped(urdf), tip);
    require_general_poses(model, rng, test::count(200));
  }
}

TEST_CASE("FK: chains of every joint shape give the general formula's poses", "[kinematics]") {
  std::mt19937_64 rng(test::seed() + 22);
  for (int c = 0; c < test::count(200); ++c) {
    const RobotModel model = chain_of_shapes(rng, 3 + c % 12);
    require_general_poses(model, rng, 10);
  }
}

TEST_CASE("FK: the joint shapes are read from the origin and the axis", "[kinematics]") {
  const RobotModel retinal = load_urdf_file(kin_test::shipped("retinal_robot.urdf"), "tool_tip");
  // j1, j2: z; j3 prismatic (no turn); j4: y; j5: x; j6 origin rpy (π, 0, 0).
  CHECK(retinal.shape(0).axis_index == 2);
  CHECK(retinal.shape(3).axis_index == 1);
  CHECK(retinal.shape(4).axis_index == 0);
  CHECK_FALSE(retinal.shape(0).origin_rotates);
  CHECK(retinal.shape(5).origin_rotates);
  CHECK(retinal.shape(6).axis_index == -1);  // the fixed tool-tip joint turns nothing
  for (int i = 0; i < 7; ++i) CHECK_FALSE(retinal.shape(static_cast<std::size_t>(i)).general_turn);
  std::vector<Joint> tilted(1);
  tilted[0] = retinal.chain()[0];
  tilted[0].axis = Vec3(0.6, 0.0, 0.8);
  CHECK(RobotModel(tilted).shape(0).general_turn);
}
