#pragma once
// The pieces shared by the cycle benchmarks (bench/cycle.cpp, bench/cycle_growth.cpp): per-cycle
// timing statistics, the pivoting task of the retinal robot inside the eye, its fixture stack,
// the run loop and the table rows. Not a test: it prints, it does not judge.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "vfix/vfix.hpp"

namespace vfix_bench {

using namespace vfix;
using BenchClock = std::chrono::steady_clock;

using namespace vfix;

struct Stats {
  double median = 0, p99 = 0, p999 = 0, max = 0;
  double mean = 0;  ///< the run's total over its cycles: what a long run costs, tails included
};

inline Stats stats_of(std::vector<double> us) {
  Stats s;
  if (us.empty()) return s;
  std::sort(us.begin(), us.end());
  auto at = [&](double f) {
    const auto i = static_cast<std::size_t>(std::min<double>(us.size() - 1, std::floor(f * (us.size() - 1))));
    return us[i];
  };
  s.median = at(0.5);
  s.p99 = at(0.99);
  s.p999 = at(0.999);
  s.max = us.back();
  s.mean = std::accumulate(us.begin(), us.end(), 0.0) / static_cast<double>(us.size());
  return s;
}

/// A pivoting task: the tip follows a circle of `radius` about its start point in the plane
/// perpendicular to the shaft, with fixtures built by `make_fixtures` from the start state.
struct Task {
  const RobotModel* model = nullptr;
  VecX q0;
  Vec3 tip0, axis0;
};

inline Task make_task(const RobotModel& model, const VecX& q0) {
  KinematicsWorkspace ws(model);
  forward_kinematics(model, ws, q0);
  const Pose& tip = ws.link_pose(static_cast<int>(model.links().size()) - 1);
  return {&model, q0, tip.translation(), tip.linear() * Vec3::UnitZ()};
}

struct Geometry {
  Vec3 port, eye_center;
  double eye_radius = 0.012, eye_margin = 0.001;
};

/// Port 8 mm behind the tip on the shaft; the eye centre 12 mm from the port, 30° off the
/// shaft (a pars-plana port is angled), so the tip starts well inside the 11 mm safe sphere.
inline Geometry eye_geometry(const Task& t) {
  Geometry g;
  g.port = t.tip0 - 0.008 * t.axis0;
  Vec3 side = t.axis0.unitOrthogonal();
  const Vec3 inward = std::cos(M_PI / 6) * t.axis0 + std::sin(M_PI / 6) * side;
  g.eye_center = g.port + 0.012 * inward;
  return g;
}

inline std::vector<std::unique_ptr<Fixture>> surgical_stack(const Geometry& g, int facets, FixtureForm form) {
  std::vector<std::unique_ptr<Fixture>> f;
  FixtureOptions port;
  port.label = "port";
  port.facets_n = facets;
  port.facets_m = facets;
  port.form = form;
  f.push_back(std::make_unique<PortRcmFixture>(g.port, 2.5e-5, port));
  FixtureOptions eye = port;
  eye.label = "eye";
  f.push_back(std::make_unique<SphereFixture>(
      SphereSettings{.center = g.eye_center, .radius = g.eye_radius, .offset = g.eye_margin, .epsilon = 1e-5}, eye));
  return f;
}

struct RunResult {
  Stats cycle_us, solve_us;
  double worst_residual = -1e300;  ///< largest true residual of any hard fixture [m]
  int holds = 0, cycles = 0;
  double mean_rows = 0;
  double mean_iterations = 0;  ///< QP iterations per cycle
};

/// The operator's wanted tip displacement in cycle k, with the tip at `tip` [m].
using InputLaw = std::function<Vec3(int k, const Vec3& tip)>;

/// The pose and twist at time t of a frame turning ±5° at 0.25 Hz about the eye centre, about
/// the axis u.
inline FrameState turning_eye(const Geometry& g, const Vec3& u, double t) {
  const double w = 2 * M_PI * 0.25, a = 5.0 * M_PI / 180.0;
  FrameState eye;
  eye.pose.linear() = Eigen::AngleAxisd(a * std::sin(w * t), u).toRotationMatrix();
  eye.pose.translation() = g.eye_center - eye.pose.linear() * g.eye_center;
  eye.angular = a * w * std::cos(w * t) * u;
  eye.linear = eye.angular.cross(eye.pose.translation() - g.eye_center);
  return eye;
}

/// Drives the tip with `law`, `cycles` cycles. moving_eye: every fixture on an eye frame
/// turning ±5° at 0.25 Hz about the eye centre (turning_eye).
inline RunResult run(const Task& task, std::vector<std::unique_ptr<Fixture>> fixtures, CycleConfig cfg, int cycles,
                     const InputLaw& law, const Geometry* moving_eye = nullptr) {
  FrameSetup frames;
  if (moving_eye != nullptr) frames = FrameSetup{.frames = 1, .fixture_frames = std::vector<int>(fixtures.size(), 0)};
  CycleSolver solver(*task.model, std::move(fixtures), cfg, frames);
  const Vec3 eye_axis = task.axis0.unitOrthogonal();
  FrameState eye;
  VecX q = task.q0;
  std::vector<double> cycle_us, solve_us;
  cycle_us.reserve(static_cast<std::size_t>(cycles));
  solve_us.reserve(static_cast<std::size_t>(cycles));
  RunResult out;
  long rows = 0, iterations = 0;
  Vec3 tip = task.tip0;
  for (int k = 0; k < cycles; ++k) {
    OperatorInput in;
    in.linear = law(k, tip);
    if (moving_eye != nullptr) eye = turning_eye(*moving_eye, eye_axis, (k + 1) * cfg.dt);  // at t + dt, untimed
    const auto t0 = BenchClock::now();
    const CycleResult& res = solver.step(q, in, std::span<const FrameState>(&eye, moving_eye != nullptr ? 1 : 0));
    const auto t1 = BenchClock::now();
    cycle_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    solve_us.push_back(res.solve_time_s * 1e6);
    rows += res.rows;
    iterations += res.qp_iterations;
    if (is_hold(res.status)) {
      ++out.holds;
    } else {
      q += res.dq;
      tip = res.after.tip;
    }
    for (double resid : res.residuals) out.worst_residual = std::max(out.worst_residual, resid);
  }
  out.cycles = cycles;
  out.cycle_us = stats_of(cycle_us);
  out.solve_us = stats_of(solve_us);
  out.mean_rows = static_cast<double>(rows) / cycles;
  out.mean_iterations = static_cast<double>(iterations) / cycles;
  return out;
}

/// Drives the tip round a circle (radius `r` m, period 4 s at 1 kHz) in the plane ⊥ shaft.
inline RunResult run(const Task& task, std::vector<std::unique_ptr<Fixture>> fixtures, CycleConfig cfg, int cycles,
                     double r = 0.0015, const Geometry* moving_eye = nullptr) {
  const Vec3 u = task.axis0.unitOrthogonal(), v = task.axis0.cross(u);
  const double dt = cfg.dt;
  auto circle = [&](int k, const Vec3& tip) {
    const double phase = 2 * M_PI * (k + 1) * dt / 4.0;
    return Vec3(task.tip0 + r * (std::cos(phase) - 1.0) * u + r * std::sin(phase) * v - tip);
  };
  return run(task, std::move(fixtures), cfg, cycles, circle, moving_eye);
}

/// The wanted displacement toward the start tip plus a tremor of `rms` per axis (sums of
/// sines at 8–12 Hz, unlike per axis): the tip pushed on a dot at the start in a new direction
/// every cycle.
inline InputLaw tremor_about(const Task& task, double rms, double dt) {
  return [&task, rms, dt](int k, const Vec3& tip) {
    const double t = k * dt, w = 2.0 * M_PI;
    const Vec3 wave(std::sin(w * 10.0 * t) + std::sin(w * 8.3 * t + 1.0),
                    std::sin(w * 11.1 * t + 2.0) + std::sin(w * 9.2 * t + 0.5),
                    std::sin(w * 12.0 * t + 4.0) + std::sin(w * 8.8 * t + 3.0));
    return Vec3(task.tip0 + rms * wave - tip);  // each sum of two sines has RMS 1
  };
}

/// The retinal robot at the demo's start (RCM pitch j4 = −20°) and its pivoting task (which
/// points to the robot: not copyable).
struct RetinalTask {
  explicit RetinalTask(const std::string& root)
      : robot(load_urdf_file(root + "/data/urdf/retinal_robot.urdf", "tool_tip")), q0(VecX::Zero(6)) {
    q0[3] = -20.0 * M_PI / 180.0;
    task = make_task(robot, q0);
    geo = eye_geometry(task);
  }
  RetinalTask(const RetinalTask&) = delete;
  RetinalTask& operator=(const RetinalTask&) = delete;
  RobotModel robot;
  VecX q0;
  Task task;
  Geometry geo;
};

/// The cycle's configuration in `mode`, every other field at its default.
inline CycleConfig config_in(SolveMode mode) {
  CycleConfig c;
  c.mode = mode;
  return c;
}

/// `count` no-go planes tangent to the sphere of radius `distance` about `center`, outward
/// normals spread evenly over the sphere (a Fibonacci lattice): beyond each one is forbidden.
inline void add_no_go_planes(std::vector<std::unique_ptr<Fixture>>& f, const Vec3& center, double distance, int count) {
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < count; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / count, rho = std::sqrt(1.0 - z * z);
    const Vec3 n(rho * std::cos(golden * i), rho * std::sin(golden * i), z);
    FixtureOptions o;
    o.label = "no_go_" + std::to_string(i);
    f.push_back(std::make_unique<PlaneFixture>(center + distance * n, n, PlaneSide::below, 1e-5, o));
  }
}

inline void print_header(const char* title) {
  std::printf("\n%s\n", title);
  std::printf("%-34s %8s %9s %9s %9s %9s %9s %7s %7s %12s\n", "case", "cycles", "median", "p99", "p99.9", "max",
              "solve_med", "rows", "holds", "worst_res");
  std::printf("%-34s %8s %9s %9s %9s %9s %9s %7s %7s %12s\n", "", "", "[µs]", "[µs]", "[µs]", "[µs]", "[µs]", "(mean)",
              "", "[µm]");
}

inline void print_row(const std::string& name, const RunResult& r, double ratio_to, const char* ratio_name) {
  std::printf("%-34s %8d %9.2f %9.2f %9.2f %9.1f %9.2f %7.1f %7d %12.4g", name.c_str(), r.cycles, r.cycle_us.median,
              r.cycle_us.p99, r.cycle_us.p999, r.cycle_us.max, r.solve_us.median, r.mean_rows, r.holds,
              r.worst_residual * 1e6);
  if (ratio_to > 0) std::printf("   %.2fx %s", r.cycle_us.median / ratio_to, ratio_name);
  std::printf("\n");
}

/// A random serial chain of `dof` revolute joints (for the DOF scaling row of 20).
inline RobotModel random_chain(int dof, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<Joint> chain;
  for (int i = 0; i < dof; ++i) {
    Joint j;
    // snprintf, not std::string concatenation: GCC 12 warns falsely (-Wrestrict, PR105329).
    char name[32];
    std::snprintf(name, sizeof name, "j%d", i + 1);
    j.name = name;
    j.type = JointType::revolute;
    std::snprintf(name, sizeof name, "l%d", i);
    j.parent_link = name;
    std::snprintf(name, sizeof name, "l%d", i + 1);
    j.child_link = name;
    j.origin = Pose::Identity();
    j.origin.translation() = Vec3(0.02 * U(rng), 0.02 * U(rng), 0.05);
    j.origin.linear() = Eigen::AngleAxisd(0.5 * U(rng), Vec3(U(rng), U(rng), U(rng)).normalized()).toRotationMatrix();
    j.axis = Vec3(U(rng), U(rng), U(rng)).normalized();
    j.lower = -3.0;
    j.upper = 3.0;
    j.velocity = 2.0;
    chain.push_back(j);
  }
  return RobotModel(chain, "<random chain>");
}

inline int arg_int(int argc, char** argv, const std::string& key, int fallback) {
  for (int i = 1; i + 1 < argc; ++i)
    if (argv[i] == key) return std::atoi(argv[i + 1]);
  return fallback;
}

}  // namespace vfix_bench
