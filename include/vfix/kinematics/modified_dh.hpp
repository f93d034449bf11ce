#pragma once
/// @file
/// Building a RobotModel from a modified (Craig) Denavit–Hartenberg table, for users whose robot
/// is documented that way (e.g. the Franka Panda) and for tests.
///
/// Row i describes joint i and the frame of link i in the frame of link i−1:
///   T(i−1, i) = RotX(α_{i−1}) · TransX(a_{i−1}) · RotZ(θ_i) · TransZ(d_i),
/// where θ_i = theta + q_i for a revolute/continuous joint and d_i = d + q_i for a prismatic one.
/// The joint axis is z of link i. Each row becomes a vfix::Joint with
/// origin = RotX(α)·TransX(a)·RotZ(theta)·TransZ(d) and axis +z (RotZ and TransZ commute, so the
/// motion can follow the constant part).

#include <string>
#include <vector>

#include "vfix/kinematics/robot_model.hpp"

namespace vfix {

/// One row of a modified-DH table (Craig's convention).
struct ModifiedDhRow {
  std::string joint;                     ///< joint name; empty: "joint<i+1>"
  std::string link;                      ///< name of the link after the joint; empty: "link<i+1>"
  JointType type = JointType::revolute;  ///< revolute, continuous, prismatic (or fixed)
  double a = 0.0;                        ///< a_{i−1} [m]: along x_{i−1}, from z_{i−1} to z_i
  double alpha = 0.0;                    ///< α_{i−1} [rad]: about x_{i−1}, from z_{i−1} to z_i
  double d = 0.0;                        ///< d_i [m]: along z_i (constant part if prismatic)
  double theta = 0.0;                    ///< θ_i [rad]: about z_i (constant part if revolute)
  double lower = 0.0;                    ///< position limit [rad or m] (ignored if continuous)
  double upper = 0.0;                    ///< position limit [rad or m] (ignored if continuous)
  double velocity = 0.0;                 ///< velocity limit [rad/s or m/s], > 0 if moving
};

/// A fixed frame appended after the last DH row (a flange, a tool tip).
struct FixedFrame {
  std::string joint;               ///< name of the fixed joint
  std::string link;                ///< name of the new link
  Pose offset = Pose::Identity();  ///< its pose in the previous link's frame [m]
};

/// Builds the chain base → rows → extra frames. Not real-time (allocates).
/// @param base name of the base link (frame 0).
/// @throws std::invalid_argument as RobotModel's constructor, naming `source` and the joint.
RobotModel make_modified_dh_model(const std::vector<ModifiedDhRow>& rows, std::string base = "base",
                                  const std::vector<FixedFrame>& extra = {}, std::string source = "<modified DH>");

/// The transform RotX(alpha)·TransX(a)·RotZ(theta)·TransZ(d) of one modified-DH row.
Pose modified_dh_transform(double a, double alpha, double d, double theta) noexcept;

}  // namespace vfix
