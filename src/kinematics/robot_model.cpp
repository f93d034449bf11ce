#include "vfix/kinematics/robot_model.hpp"

#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_set>

#include "vfix/kinematics/names.hpp"

namespace vfix {

std::string_view to_string(JointType type) noexcept {
  switch (type) {
    case JointType::revolute:
      return "revolute";
    case JointType::continuous:
      return "continuous";
    case JointType::prismatic:
      return "prismatic";
    case JointType::fixed:
      return "fixed";
  }
  return "unknown";
}

namespace {

[[noreturn]] void fail(const std::string& source, const std::string& what) {
  throw std::invalid_argument(escape_for_message(source + ": " + what));
}

std::string joint_ref(const Joint& j) { return "joint '" + j.name + "'"; }

/// Shortest text that reads back as v, independent of the locale.
std::string number(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

void check_name(const std::string& source, std::string_view kind, const std::string& name) {
  const std::string_view problem = name_problem(name);
  if (!problem.empty()) fail(source, std::string(kind) + " '" + name + "': the name " + std::string(problem));
}

void check_joint(const std::string& source, const Joint& j) {
  if (j.name.empty()) fail(source, "a joint has an empty name");
  check_name(source, "joint", j.name);
  if (!j.origin.matrix().allFinite()) fail(source, joint_ref(j) + ": origin is not finite");
  const Mat3 r = j.origin.linear();
  if ((r.transpose() * r - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-9 || r.determinant() < 0.0)
    fail(source, joint_ref(j) + ": origin rotation is not a proper rotation");
  if (!j.moves()) return;
  if (!j.axis.allFinite()) fail(source, joint_ref(j) + ": axis is not finite");
  if (std::abs(j.axis.norm() - 1.0) > 1e-9)
    fail(source, joint_ref(j) + ": axis must be a unit vector (normalize it before building)");
  if (std::isnan(j.lower) || std::isnan(j.upper)) fail(source, joint_ref(j) + ": limit is NaN");
  if (j.type != JointType::continuous) {
    if (!std::isfinite(j.lower) || !std::isfinite(j.upper))
      fail(source, joint_ref(j) + ": limits must be finite for a " + std::string(to_string(j.type)) + " joint");
    if (j.lower > j.upper) {
      fail(source, joint_ref(j) + ": lower limit " + number(j.lower) + " is above upper limit " + number(j.upper));
    }
  }
  if (!std::isfinite(j.velocity) || j.velocity <= 0.0) {
    fail(source, joint_ref(j) + ": velocity limit must be a positive finite number, got " + number(j.velocity));
  }
}

RobotModel::JointShape shape_of(const Joint& j) {
  RobotModel::JointShape shape;
  shape.origin_rotates = !(j.origin.linear().array() == Mat3::Identity().array()).all();
  if (j.moves()) {
    const Vec3& a = j.axis;
    for (int k = 0; k < 3; ++k)
      if (a[(k + 1) % 3] == 0.0 && a[(k + 2) % 3] == 0.0) shape.axis_index = k;
  }
  if (j.moves() && j.type != JointType::prismatic && shape.axis_index < 0) {
    Mat3 K;
    K << 0.0, -j.axis.z(), j.axis.y(), j.axis.z(), 0.0, -j.axis.x(), -j.axis.y(), j.axis.x(), 0.0;
    shape.general_turn = true;
    shape.turn_fixed = j.origin.linear();
    shape.turn_sine = shape.turn_fixed * K;
    shape.turn_versine = shape.turn_sine * K;
    shape.origin_axis = shape.turn_fixed * j.axis;
  }
  return shape;
}

}  // namespace

RobotModel::RobotModel(std::vector<Joint> chain, std::string source)
    : chain_(std::move(chain)), source_(std::move(source)) {
  if (chain_.empty()) fail(source_, "the chain has no joints (base and tip are the same link?)");
  std::unordered_set<std::string> joint_names;
  check_name(source_, "link", chain_.front().parent_link);
  std::unordered_set<std::string> link_names{chain_.front().parent_link};
  links_.push_back(chain_.front().parent_link);
  moving_before_.push_back(0);
  for (std::size_t i = 0; i < chain_.size(); ++i) {
    Joint& j = chain_[i];
    check_joint(source_, j);
    if (!joint_names.insert(j.name).second) fail(source_, joint_ref(j) + ": duplicate joint name");
    if (j.parent_link != links_.back())
      fail(source_, joint_ref(j) + ": parent link '" + j.parent_link + "' is not the child of the previous joint ('" +
                        links_.back() + "')");
    if (j.child_link.empty() || j.parent_link.empty()) fail(source_, joint_ref(j) + ": empty link name");
    check_name(source_, "link", j.child_link);
    if (!link_names.insert(j.child_link).second)
      fail(source_, joint_ref(j) + ": link '" + j.child_link + "' appears twice in the chain");
    if (j.type == JointType::continuous) {
      j.lower = -std::numeric_limits<double>::infinity();
      j.upper = std::numeric_limits<double>::infinity();
    }
    if (j.moves()) moving_.push_back(static_cast<int>(i));
    shapes_.push_back(shape_of(j));
    links_.push_back(j.child_link);
    moving_before_.push_back(static_cast<int>(moving_.size()));
  }
  const auto n = static_cast<Eigen::Index>(moving_.size());
  lower_.resize(n);
  upper_.resize(n);
  velocity_.resize(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const Joint& j = chain_[static_cast<std::size_t>(moving_[static_cast<std::size_t>(k)])];
    lower_[k] = j.lower;
    upper_[k] = j.upper;
    velocity_[k] = j.velocity;
  }
}

int RobotModel::find_link(std::string_view name) const noexcept {
  for (std::size_t i = 0; i < links_.size(); ++i)
    if (links_[i] == name) return static_cast<int>(i);
  return -1;
}

int RobotModel::link_index(std::string_view name) const {
  const int i = find_link(name);
  if (i < 0) fail(source_, "link '" + std::string(name) + "' is not on the chain " + base_link() + " -> " + tip_link());
  return i;
}

int RobotModel::find_joint(std::string_view name) const noexcept {
  for (int k = 0; k < dof(); ++k)
    if (joint(k).name == name) return k;
  return -1;
}

}  // namespace vfix
