#pragma once
/// @file
/// Eigen aliases used across vfix. SI units everywhere: metres, radians, seconds.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vfix {

using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat3 = Eigen::Matrix3d;
using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;
/// 6×n geometric Jacobian: rows 0–2 linear velocity, rows 3–5 angular velocity.
using Matrix6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;
/// Up to 3 rows × n columns; the rows used are given by a separate count.
using Matrix3X = Eigen::Matrix<double, 3, Eigen::Dynamic>;
using Pose = Eigen::Isometry3d;

/// Skew-symmetric matrix [v]× so that [v]× w = v × w.
inline Mat3 skew(const Vec3& v) {
  Mat3 s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

}  // namespace vfix
