#pragma once
// Independent oracles for the cycle without fixtures: the objective of Eq. (1) with the joint
// terms written out from their definitions (docs/cycle.md, "Redundancy and singularities"),
// solved in closed form, and a closed-loop run of free motion with its tracking figures.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "problem_testing.hpp"

namespace vfix::ptest {

/// The translational Jacobian with each joint at its full speed, scaled by 1/√w_k [m/s].
inline MatX speed_jacobian(const RobotModel& m, const CycleConfig& c, const ToolState& s) {
  MatX Js = s.jacobian.topRows<3>();
  for (int k = 0; k < m.dof(); ++k) {
    const double w = c.joint_weights.size() ? c.joint_weights[k] : 1.0;
    Js.col(k) *= m.velocity_limits()[k] * c.velocity_scale / std::sqrt(w);
  }
  return Js;
}

/// σ_min (the smallest that is not an exact zero), σ_max and σ_min's tip direction u of the
/// speed Jacobian, from a full SVD.
struct SpeedSingular {
  double min = 0.0, max = 0.0;
  Vec3 u = Vec3::Zero();
};
inline SpeedSingular speed_singular(const RobotModel& m, const CycleConfig& c, const ToolState& s) {
  const Eigen::JacobiSVD<MatX> svd(speed_jacobian(m, c, s), Eigen::ComputeFullU);
  const auto& sv = svd.singularValues();
  SpeedSingular out{sv[0], sv[0], svd.matrixU().col(0)};
  for (int i = 0; i < std::min<int>(3, static_cast<int>(sv.size())); ++i)
    if (sv[i] > 1e-6 * sv[0]) {
      out.min = sv[i];
      out.u = svd.matrixU().col(i);
    }
  return out;
}

/// λ² of the damped least squares at s.
inline double expected_damping(const RobotModel& m, const CycleConfig& c, const ToolState& s) {
  const SpeedSingular sv = speed_singular(m, c, s);
  const double threshold = c.singular_threshold * sv.max;
  if (!(sv.min < threshold)) return 0.0;
  return c.singular_damping * (1.0 - std::pow(sv.min / threshold, 2));
}

/// The unconstrained minimizer of Eq. (1) without fixtures and with the joint terms:
/// H = 2JᵀCJ + 2ε·s_εW + 2λ²s·ppᵀ + λ₀²W/max W (λ₀²I with ε = 0), g = −2JᵀCΔx^d − 2ε·s_εWΔq°, s the operator terms'
/// largest curvature in the metric, s_ε = 2c_p(max(σ_min, σ_t)·dt)² the weakest translational
/// direction's, p = J_vᵀu/(σ_min·dt) with u that direction (only it is damped).
inline VecX expected_free_step(const RobotModel& m, const CycleConfig& c, const VecX& q, const OperatorInput& in) {
  const ToolState s = state_at(m, q);
  const int n = m.dof();
  const MatX Jv = s.jacobian.topRows<3>(), Jw = s.jacobian.bottomRows<3>();
  MatX H = 2 * c.position_weight * Jv.transpose() * Jv + 2 * c.orientation_weight * Jw.transpose() * Jw;
  VecX g = -2 * c.position_weight * Jv.transpose() * in.linear - 2 * c.orientation_weight * Jw.transpose() * in.angular;
  VecX W(n), target(n);
  double scale = 0.0;
  for (int k = 0; k < n; ++k) {
    const double d = m.velocity_limits()[k] * c.velocity_scale * c.dt;
    W[k] = (c.joint_weights.size() ? c.joint_weights[k] : 1.0) / (d * d);
    scale = std::max(scale, H(k, k) / W[k]);
    double nominal = c.posture_nominal.size() ? c.posture_nominal[k] : 0.0;
    if (!c.posture_nominal.size() && std::isfinite(m.lower_limits()[k]) && std::isfinite(m.upper_limits()[k]))
      nominal = 0.5 * (m.lower_limits()[k] + m.upper_limits()[k]);
    target[k] = std::clamp(-c.posture_weight * c.dt * (q[k] - nominal), -d, d);
  }
  const SpeedSingular sv = speed_singular(m, c, s);
  const double sigma = std::max(sv.min, c.singular_threshold * sv.max) * c.dt;
  const double eps = c.regularization * 2 * c.position_weight * sigma * sigma;
  const VecX p = Jv.transpose() * sv.u / (sv.min * c.dt);
  H += 2 * scale * expected_damping(m, c, s) * p * p.transpose();
  const double w_max = W.maxCoeff();
  for (int k = 0; k < n; ++k) {
    H(k, k) += 2 * W[k] * eps + c.damping * (c.regularization > 0.0 ? W[k] / w_max : 1.0);
    g[k] -= 2 * W[k] * eps * target[k];
  }
  return H.ldlt().solve(-g);
}

/// What a closed-loop free motion (q += Δq every cycle) did.
struct FreeMotion {
  double asked = 0.0;           ///< ‖v‖·T [m]
  double along = 0.0;           ///< tip displacement along v [m]
  double deviation = 0.0;       ///< largest distance of the tip from the asked line [m]
  double off_plane = 0.0;       ///< largest |Δtip_z| (no z asked) [m]
  double limit_distance = 1.0;  ///< smallest distance of a joint to a limit, fraction of its range
  VecX q_end;
  int held = 0;     ///< cycles that did not send motion
  int lost = 0;     ///< cycles reporting a lost direction
  Vec3 weak_first;  ///< the weak direction of the first cycle
};

inline FreeMotion run_free_motion(const RobotModel& m, const CycleConfig& c, VecX q, const Vec3& velocity,
                                  double seconds) {
  CycleSolver solver(m, {}, c);
  FreeMotion out;
  const Vec3 start = state_at(m, q).tip, u = velocity.normalized();
  OperatorInput in;
  in.linear = velocity * c.dt;
  const int cycles = static_cast<int>(std::lround(seconds / c.dt));
  for (int i = 0; i < cycles; ++i) {
    const CycleResult& r = solver.step(q, in);
    if (i == 0) out.weak_first = r.conditioning.weak_direction;
    if (r.conditioning.lost_directions > 0) ++out.lost;
    if (r.status != CycleStatus::ok) ++out.held;
    q += r.dq;
    const Vec3 d = r.after.tip - start;
    out.deviation = std::max(out.deviation, (d - d.dot(u) * u).norm());
    out.off_plane = std::max(out.off_plane, std::abs(d.z()));
    out.along = d.dot(u);
    for (int k = 0; k < m.dof(); ++k) {
      const double lo = m.lower_limits()[k], hi = m.upper_limits()[k];
      out.limit_distance = std::min(out.limit_distance, std::min(q[k] - lo, hi - q[k]) / (hi - lo));
    }
  }
  out.asked = velocity.norm() * cycles * c.dt;
  out.q_end = q;
  return out;
}

}  // namespace vfix::ptest
