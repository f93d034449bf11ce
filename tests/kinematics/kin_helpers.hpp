#pragma once
// Shared helpers of the kinematics tests: paths to the shipped robots, independent rotation
// formulas, finite-difference Jacobians (the oracle of the analytic ones), random configurations.
#include <cmath>
#include <random>
#include <string>

#include "vfix/kinematics/kinematics.hpp"
#include "vfix/kinematics/robot_model.hpp"

namespace vfix::kin_test {

inline std::string shipped(const std::string& name) { return std::string(VFIX_SOURCE_DIR) + "/data/urdf/" + name; }

/// URDF rpy: fixed axes X (roll), then Y (pitch), then Z (yaw): R = Rz(y)·Ry(p)·Rx(r), written out
/// element by element (deliberately not through Eigen's AngleAxis).
inline Eigen::Matrix3d rpy_matrix(double r, double p, double y) {
  const double cr = std::cos(r), sr = std::sin(r), cp = std::cos(p), sp = std::sin(p);
  const double cy = std::cos(y), sy = std::sin(y);
  Eigen::Matrix3d m;
  m << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr, sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
      -sp, cp * sr, cp * cr;
  return m;
}

/// Rotation by angle about a unit axis, by Rodrigues' formula R = I + sin·K + (1 − cos)·K².
inline Eigen::Matrix3d rodrigues(const Eigen::Vector3d& unit_axis, double angle) {
  Eigen::Matrix3d k;
  k << 0, -unit_axis.z(), unit_axis.y(), unit_axis.z(), 0, -unit_axis.x(), -unit_axis.y(), unit_axis.x(), 0;
  return Eigen::Matrix3d::Identity() + std::sin(angle) * k + (1.0 - std::cos(angle)) * k * k;
}

inline Eigen::Matrix4d homogeneous(const Eigen::Matrix3d& r, const Eigen::Vector3d& t) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = r;
  m.topRightCorner<3, 1>() = t;
  return m;
}

/// Central-difference 6×n Jacobian of a point fixed in link `link`: linear rows from the point's
/// positions, angular rows from the link's rotations (log of R(q+h)·R(q−h)ᵀ over 2h).
inline Matrix6X fd_jacobian(const RobotModel& model, int link, const Vec3& point, const VecX& q, double h = 1e-5) {
  KinematicsWorkspace ws(model);
  Matrix6X jac(6, model.dof());
  for (int k = 0; k < model.dof(); ++k) {
    VecX qp = q, qm = q;
    qp[k] += h;
    qm[k] -= h;
    forward_kinematics(model, ws, qp);
    const Vec3 pp = point_position(ws, link, point);
    const Mat3 rp = ws.link_pose(link).linear();
    forward_kinematics(model, ws, qm);
    const Vec3 pm = point_position(ws, link, point);
    const Mat3 rm = ws.link_pose(link).linear();
    jac.col(k).head<3>() = (pp - pm) / (2 * h);
    const Eigen::AngleAxisd d(Mat3(rp * rm.transpose()));
    jac.col(k).tail<3>() = d.axis() * d.angle() / (2 * h);
  }
  return jac;
}

/// A uniformly random configuration within the limits (continuous joints: within ±π).
inline VecX random_q(const RobotModel& model, std::mt19937_64& rng) {
  VecX q(model.dof());
  for (int k = 0; k < model.dof(); ++k) {
    double lo = model.lower_limits()[k], hi = model.upper_limits()[k];
    if (!std::isfinite(lo)) lo = -M_PI;
    if (!std::isfinite(hi)) hi = M_PI;
    q[k] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

inline Vec3 random_point(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return Vec3(u(rng), u(rng), u(rng));
}

}  // namespace vfix::kin_test
