#pragma once
/// @file
/// The immutable kinematic model of a serial chain from a base link to a tip link.

#include <string>
#include <string_view>
#include <vector>

#include "vfix/core/types.hpp"

namespace vfix {

enum class JointType { revolute, continuous, prismatic, fixed };

/// "revolute", "continuous", "prismatic" or "fixed".
std::string_view to_string(JointType type) noexcept;

/// One joint of the chain, as in URDF: the child frame is origin · motion(q) in the parent frame.
struct Joint {
  std::string name;
  JointType type = JointType::fixed;
  std::string parent_link;
  std::string child_link;
  Pose origin = Pose::Identity();  ///< child frame at q = 0, in the parent link's frame
  Vec3 axis = Vec3::UnitZ();       ///< unit axis in the joint (child) frame
  double lower = 0.0;              ///< [m or rad]; -inf for continuous joints
  double upper = 0.0;              ///< [m or rad]; +inf for continuous joints
  double velocity = 0.0;           ///< velocity limit [m/s or rad/s]; > 0 for moving joints

  bool moves() const noexcept { return type != JointType::fixed; }
};

/// A serial chain base → tip. Built once (from URDF, see urdf.hpp, or from code) and validated
/// in the constructor; immutable afterwards, so it can be shared by any number of workspaces.
class RobotModel {
 public:
  /// @param chain joints in order from the base link to the tip link; chain[0].parent_link is
  ///        the base, chain.back().child_link the tip, each joint's child the next one's parent.
  /// @param source names the origin of the model in error messages (a file path, "<string>").
  /// @throws std::invalid_argument naming the source and the joint or link that is wrong:
  ///         broken chain, zero or non-finite axis, lower > upper, non-positive or non-finite
  ///         velocity limit on a moving joint, non-finite or non-rigid origin, duplicate names,
  ///         a joint or link name that name_problem() refuses (empty, control characters, not
  ///         UTF-8). The message shows names through escape_for_message() (names.hpp).
  RobotModel(std::vector<Joint> chain, std::string source = "<code>");

  /// Degrees of freedom: the number of moving joints.
  int dof() const noexcept { return static_cast<int>(moving_.size()); }
  const std::string& base_link() const noexcept { return links_.front(); }
  const std::string& tip_link() const noexcept { return links_.back(); }
  const std::string& source() const noexcept { return source_; }

  /// All joints of the chain, fixed ones included, base to tip.
  const std::vector<Joint>& chain() const noexcept { return chain_; }
  /// Moving joint k (0 ≤ k < dof()), in chain order.
  const Joint& joint(int k) const { return chain_[static_cast<std::size_t>(moving_[static_cast<std::size_t>(k)])]; }
  /// Links of the chain, base first: link i+1 is the child of chain()[i].
  const std::vector<std::string>& links() const noexcept { return links_; }
  /// Index into links() of a link on the chain, or -1.
  int find_link(std::string_view name) const noexcept;
  /// Index into links(); @throws std::invalid_argument if the link is not on the chain.
  int link_index(std::string_view name) const;
  /// Index of a moving joint by name, or -1.
  int find_joint(std::string_view name) const noexcept;

  /// Position limits and velocity limits of the moving joints, size dof().
  const VecX& lower_limits() const noexcept { return lower_; }
  const VecX& upper_limits() const noexcept { return upper_; }
  const VecX& velocity_limits() const noexcept { return velocity_; }

  /// For each link, the number of moving joints between the base and it (its Jacobian's
  /// non-zero columns are 0 … count-1).
  int moving_joints_before(int link) const noexcept { return moving_before_[static_cast<std::size_t>(link)]; }
  /// Index into chain() of moving joint k.
  int chain_index_of_moving(int k) const noexcept { return moving_[static_cast<std::size_t>(k)]; }

  /// What forward kinematics may skip for chain()[i]: an origin without rotation, an axis
  /// along a coordinate axis (kinematics.hpp computes the same numbers with fewer products).
  struct JointShape {
    bool origin_rotates = true;  ///< the origin's rotation is not exactly the identity
    int axis_index = -1;         ///< 0, 1, 2: the axis has exact zeros off this entry; -1: general
    /// A revolute joint about a general axis a, with O its origin's rotation and K = [a]×:
    /// O·Rot(a, q) = O + sin q·OK + (1 − cos q)·OK² (Rodrigues), its three matrices kept,
    /// and O·a (the axis in the parent's frame).
    bool general_turn = false;
    Mat3 turn_fixed = Mat3::Zero(), turn_sine = Mat3::Zero(), turn_versine = Mat3::Zero();
    Vec3 origin_axis = Vec3::Zero();
  };
  const JointShape& shape(std::size_t i) const noexcept { return shapes_[i]; }

 private:
  std::vector<Joint> chain_;
  std::vector<JointShape> shapes_;
  std::vector<std::string> links_;
  std::vector<int> moving_;
  std::vector<int> moving_before_;
  VecX lower_, upper_, velocity_;
  std::string source_;
};

}  // namespace vfix
