#pragma once
/// @file
/// Forward kinematics and geometric Jacobians of a RobotModel, in a workspace sized once.
/// Nothing here allocates after the workspace is constructed, and nothing throws
/// (sizes are checked with debug asserts; callers validate at setup).

#include <cassert>
#include <cmath>
#include <vector>

#include "vfix/kinematics/robot_model.hpp"

namespace vfix {

/// Mutable per-thread data for one RobotModel: the link poses of the last FK call.
class KinematicsWorkspace {
 public:
  explicit KinematicsWorkspace(const RobotModel& model)
      : link_poses_(model.links().size(), Pose::Identity()),
        joint_axes_(static_cast<std::size_t>(model.dof()), Vec3::Zero()),
        joint_origins_(static_cast<std::size_t>(model.dof()), Vec3::Zero()) {}

  /// Pose of link i (index into RobotModel::links()) in the base frame, after forward_kinematics.
  const Pose& link_pose(int link) const { return link_poses_[static_cast<std::size_t>(link)]; }
  /// Axis of moving joint k in the base frame (unit), after forward_kinematics.
  const Vec3& joint_axis(int k) const { return joint_axes_[static_cast<std::size_t>(k)]; }
  /// A point on the axis of moving joint k in the base frame, after forward_kinematics.
  const Vec3& joint_origin(int k) const { return joint_origins_[static_cast<std::size_t>(k)]; }

 private:
  friend void forward_kinematics(const RobotModel&, KinematicsWorkspace&, const Eigen::Ref<const VecX>&) noexcept;
  std::vector<Pose> link_poses_;
  std::vector<Vec3> joint_axes_;
  std::vector<Vec3> joint_origins_;
};

namespace kinematics_detail {

/// current · origin (Eigen's isometry product); an origin without rotation leaves the
/// rotation as it is, which is what the product by the identity gives.
inline void compose_origin(Pose& current, const Pose& origin, bool rotates) noexcept {
  if (rotates) {
    current = current * origin;
    return;
  }
  current.translation() = current.linear() * origin.translation() + current.translation();
}

/// R ← R · Rot(a, q), a unit axis with exact zeros off entry `index` (0, 1, 2): the terms of
/// Eigen's AngleAxis matrix (R(a, q) = cos q·I + sin q·[a]× + (1 − cos q)·aaᵀ) and of its 3×3
/// product, in their order, without the products by the matrix's zeros.
inline void turn_about_coordinate_axis(Mat3& R, int index, double along, double q) noexcept {
  const double s = std::sin(q) * along, c = std::cos(q);
  const double d = (1.0 - c) * along * along + c;      // the diagonal entry on the axis
  const int i = (index + 1) % 3, j = (index + 2) % 3;  // the plane turned, i → j
  const Vec3 ri = R.col(i), rj = R.col(j);
  R.col(index) *= d;
  if (i < j) {  // the terms in Eigen's order: by ascending column of R
    R.col(i) = ri * c + rj * s;
    R.col(j) = ri * -s + rj * c;
  } else {
    R.col(i) = rj * s + ri * c;
    R.col(j) = rj * c + ri * -s;
  }
}

/// current ← current · origin · Rot(a, q) for a general revolute joint, from the shape's
/// matrices: one 3×3 product where the isometry product and the AngleAxis matrix took two.
/// The frame before the turn gives the axis and its point in the base frame.
inline void turn_about_general_axis(Pose& current, const RobotModel::JointShape& shape, const Vec3& offset, double q,
                                    Vec3& axis_base, Vec3& axis_point) noexcept {
  const Mat3 before = current.linear();
  axis_point = before * offset + current.translation();
  axis_base = before * shape.origin_axis;
  const double s = std::sin(q), versine = 1.0 - std::cos(q);
  const Mat3 turn = shape.turn_fixed + s * shape.turn_sine + versine * shape.turn_versine;
  current.translation() = axis_point;
  current.linear() = before * turn;
}

}  // namespace kinematics_detail

/// Poses of every link of the chain for the joint positions q (size dof(), [rad or m], chain
/// order), in the base frame; also the joint axes for point_jacobian. Real-time: noexcept, no
/// allocation. @pre `ws` was built from `model`; q.size() == model.dof() (debug assert).
inline void forward_kinematics(const RobotModel& model, KinematicsWorkspace& ws,
                               const Eigen::Ref<const VecX>& q) noexcept {
  assert(q.size() == model.dof());
  Pose current = Pose::Identity();
  ws.link_poses_[0] = current;
  int k = 0;
  const auto& chain = model.chain();
  for (std::size_t i = 0; i < chain.size(); ++i) {
    const Joint& joint = chain[i];
    const RobotModel::JointShape& shape = model.shape(i);
    if (shape.general_turn) {
      const auto j = static_cast<std::size_t>(k);
      kinematics_detail::turn_about_general_axis(current, shape, joint.origin.translation(), q[k], ws.joint_axes_[j],
                                                 ws.joint_origins_[j]);
      ++k;
      ws.link_poses_[i + 1] = current;
      continue;
    }
    kinematics_detail::compose_origin(current, joint.origin, shape.origin_rotates);
    if (joint.moves()) {
      const Vec3 axis_base = current.linear() * joint.axis;
      ws.joint_axes_[static_cast<std::size_t>(k)] = axis_base;
      ws.joint_origins_[static_cast<std::size_t>(k)] = current.translation();
      const double qk = q[k];
      if (joint.type == JointType::prismatic) {
        current.translation() += axis_base * qk;
      } else {
        Mat3 R = current.linear();
        kinematics_detail::turn_about_coordinate_axis(R, shape.axis_index, joint.axis[shape.axis_index], qk);
        current.linear() = R;
      }
      ++k;
    }
    ws.link_poses_[i + 1] = current;
  }
}

/// Base-frame position [m] of a point given in the frame of link `link` (index into
/// RobotModel::links()), after forward_kinematics. Real-time.
inline Vec3 point_position(const KinematicsWorkspace& ws, int link, const Vec3& point_in_link) noexcept {
  return ws.link_pose(link) * point_in_link;
}

/// 6×dof geometric Jacobian of a point fixed to link `link` (given in that link's frame [m]), in
/// the base frame: linear velocity rows first [m/rad or m/m], then angular velocity [rad/rad or
/// 0], so that [ṗ; ω] = J q̇ — the J_i of the paper's Eq. (1) (Δx_i = J_i Δq). Revolute column
/// [z_k × (p − o_k); z_k], prismatic [z_k; 0]; columns of joints downstream of `link` are zero.
/// Analytic, from the joint axes of the last forward_kinematics call. Real-time: noexcept, no
/// allocation. @pre `jacobian` is 6×dof (debug assert).
inline void point_jacobian(const RobotModel& model, const KinematicsWorkspace& ws, int link, const Vec3& point_in_link,
                           Eigen::Ref<Matrix6X> jacobian) noexcept {
  assert(jacobian.cols() == model.dof());
  const Vec3 p = point_position(ws, link, point_in_link);
  const int upstream = model.moving_joints_before(link);
  for (int k = 0; k < model.dof(); ++k) {
    if (k >= upstream) {
      jacobian.col(k).setZero();
      continue;
    }
    const Vec3& z = ws.joint_axis(k);
    if (model.joint(k).type == JointType::prismatic) {
      jacobian.col(k).head<3>() = z;
      jacobian.col(k).tail<3>().setZero();
    } else {
      jacobian.col(k).head<3>() = z.cross(p - ws.joint_origin(k));
      jacobian.col(k).tail<3>() = z;
    }
  }
}

}  // namespace vfix
