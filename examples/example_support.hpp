#pragma once
// Shared helpers of the paper-reproduction examples (examples/NN_*.cpp): robot models, a tiny
// position IK for start poses, an ideal loopback run of the cycle, timing statistics and CSV
// output. Not an example itself (only *.cpp files become executables).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "vfix/fixtures/fixtures.hpp"
#include "vfix/kinematics/kinematics.hpp"
#include "vfix/kinematics/urdf.hpp"
#include "vfix/problem/cycle_solver.hpp"
#include "vfix/problem/tool_probe.hpp"

namespace vfix::examples {

inline constexpr double kDeg = std::numbers::pi / 180.0;

/// The retinal robot of data/urdf/retinal_robot.urdf, base_link → tool_tip.
inline RobotModel retinal_robot() {
  return load_urdf_file(std::string(VFIX_SOURCE_DIR) + "/data/urdf/retinal_robot.urdf", "tool_tip", "base_link");
}

/// The planar three-link arm of data/urdf/three_link.urdf (the paper's line-VF simulation).
inline RobotModel three_link_arm() {
  return load_urdf_file(std::string(VFIX_SOURCE_DIR) + "/data/urdf/three_link.urdf", "tip", "base_link");
}

/// A Cartesian 6-DOF tool: prismatic x, y, z, then revolute about z, y, x at the tip, so the tip
/// translates and the tool frame turns freely (the "ideal tool" used for the orientation
/// primitives, whose targets the retinal robot's ±30° RCM cannot reach).
/// @param speed linear velocity limit [m/s]; @param turn angular velocity limit [rad/s]
inline RobotModel cartesian_tool(double speed, double turn, double travel = 0.5) {
  std::vector<Joint> chain;
  const char* names[6] = {"x", "y", "z", "yaw", "pitch", "roll"};
  const Vec3 axes[6] = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ(), Vec3::UnitZ(), Vec3::UnitY(), Vec3::UnitX()};
  std::string parent = "world";
  for (int i = 0; i < 6; ++i) {
    Joint j;
    j.name = names[i];
    j.type = i < 3 ? JointType::prismatic : JointType::revolute;
    j.parent_link = parent;
    j.child_link = std::string(names[i]) + "_link";
    j.axis = axes[i];
    j.lower = i < 3 ? -travel : -2.0 * std::numbers::pi;
    j.upper = i < 3 ? travel : 2.0 * std::numbers::pi;
    j.velocity = i < 3 ? speed : turn;
    chain.push_back(j);
    parent = j.child_link;
  }
  return RobotModel(std::move(chain), "<cartesian tool>");
}

/// Tool state at q (tip, rotation, axis, Jacobian), for a point on the chain's last link.
inline ToolState state_at(const RobotModel& model, const VecX& q, const Vec3& tool_axis = Vec3::UnitZ()) {
  CycleConfig config;
  config.tool_axis = tool_axis;
  ToolProbe probe(model, config);
  return probe.at(q);
}

/// Damped Newton position IK: joint positions near q0 that put the tip at `target` (setup of
/// the start poses only; throws if it does not converge).
inline VecX position_ik(const RobotModel& model, VecX q, const Vec3& target, double tol = 1e-12) {
  for (int it = 0; it < 200; ++it) {
    const ToolState s = state_at(model, q);
    const Vec3 e = target - s.tip;
    if (e.norm() < tol) return q;
    const Eigen::Matrix<double, 3, Eigen::Dynamic> J = s.jacobian.topRows<3>();
    const Mat3 JJt = J * J.transpose() + 1e-12 * Mat3::Identity();
    q += J.transpose() * JJt.ldlt().solve(e);
    for (int k = 0; k < model.dof(); ++k) q[k] = std::clamp(q[k], model.lower_limits()[k], model.upper_limits()[k]);
  }
  throw std::runtime_error("position_ik: no convergence");
}

/// Median, 99th percentile and maximum of a sample (microseconds in, microseconds out).
struct Stats {
  double median = 0.0, p99 = 0.0, max = 0.0, mean = 0.0;
};
inline Stats stats(std::vector<double> v) {
  Stats s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.median = v[v.size() / 2];
  s.p99 = v[std::min(v.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(v.size())))];
  s.max = v.back();
  double sum = 0.0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  return s;
}

/// The CSV path: argv[1] if given, else results/<name>.csv next to the executable.
inline std::string csv_path(int argc, char** argv, const std::string& name) {
  std::filesystem::path p;
  if (argc > 1) {
    p = argv[1];
  } else {
    std::filesystem::path exe = argc > 0 ? std::filesystem::path(argv[0]) : std::filesystem::path(".");
    p = exe.parent_path() / "results" / (name + ".csv");
  }
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  return p.string();
}

/// One run of the cycle on an ideal loopback (q ← q + Δq), with per-cycle bookkeeping.
struct RunRecord {
  std::vector<VecX> q;           ///< after each cycle
  std::vector<Vec3> tip, axis;   ///< after each cycle
  std::vector<double> residual;  ///< of fixture 0 after each cycle
  std::vector<CycleStatus> status;
  std::vector<double> solve_us, cycle_us;
  std::vector<int> rounds;
};

/// Runs `cycles` cycles from q; input(k, state) gives the operator input of cycle k.
inline RunRecord run(CycleSolver& solver, VecX q, int cycles,
                     const std::function<OperatorInput(int, const ToolState&)>& input) {
  RunRecord rec;
  using Clock = std::chrono::steady_clock;
  ToolState s = state_at(solver.model(), q, solver.config().tool_axis);
  for (int k = 0; k < cycles; ++k) {
    const OperatorInput in = input(k, s);
    const auto t0 = Clock::now();
    const CycleResult& r = solver.step(q, in);
    const auto t1 = Clock::now();
    q += r.dq;
    s = r.after;
    rec.q.push_back(q);
    rec.tip.push_back(r.after.tip);
    rec.axis.push_back(r.after.axis);
    rec.residual.push_back(r.residuals.empty() ? 0.0 : r.residuals[0]);
    rec.status.push_back(r.status);
    rec.solve_us.push_back(r.solve_time_s * 1e6);
    rec.cycle_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    rec.rounds.push_back(r.rounds);
  }
  return rec;
}

/// Fixture list helper: one fixture.
template <class F, class... Args>
std::vector<std::unique_ptr<Fixture>> one(Args&&... args) {
  std::vector<std::unique_ptr<Fixture>> v;
  v.push_back(std::make_unique<F>(std::forward<Args>(args)...));
  return v;
}

}  // namespace vfix::examples
