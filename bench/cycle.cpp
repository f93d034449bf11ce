// The full control cycle (FK, Jacobians, fixture rows, solve, verification) timed per cycle,
// in one table with ratios. Not a test: it prints, it does not judge.
//
//   build/release/bench/vfix_bench_cycle [--cycles N] [--nonlinear-cycles N] [--seed S]
//
// Sections:
//   1. the retinal robot pivoting about the scleral port inside the eye (port RCM + eye sphere
//      + joint limits), modes linear (lazy facets), linear (every facet row formed), exact,
//      nonlinear (NLopt SLSQP), with each mode's worst true residual;
//   2. time against the facet count (4×4 … 48×48) in linear and exact mode;
//   3. time against the DOF (3, 6, 7, 20) for the same kind of stack.
// Every figure is the median / p99 / p99.9 / max of steady_clock times of CycleSolver::step.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "vfix/vfix.hpp"

namespace {

using namespace vfix;
using Clock = std::chrono::steady_clock;

struct Stats {
  double median = 0, p99 = 0, p999 = 0, max = 0;
};

Stats stats_of(std::vector<double> us) {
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
  return s;
}

/// A pivoting task: the tip follows a circle of `radius` about its start point in the plane
/// perpendicular to the shaft, with fixtures built by `make_fixtures` from the start state.
struct Task {
  const RobotModel* model = nullptr;
  VecX q0;
  Vec3 tip0, axis0;
};

Task make_task(const RobotModel& model, const VecX& q0) {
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
Geometry eye_geometry(const Task& t) {
  Geometry g;
  g.port = t.tip0 - 0.008 * t.axis0;
  Vec3 side = t.axis0.unitOrthogonal();
  const Vec3 inward = std::cos(M_PI / 6) * t.axis0 + std::sin(M_PI / 6) * side;
  g.eye_center = g.port + 0.012 * inward;
  return g;
}

std::vector<std::unique_ptr<Fixture>> surgical_stack(const Geometry& g, int facets, FixtureForm form) {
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
};

/// Drives the tip round a circle (radius `r` m, period 4 s at 1 kHz) in the plane ⊥ shaft.
/// moving_eye: every fixture on an eye frame turning ±5° at 0.25 Hz about the eye centre.
RunResult run(const Task& task, std::vector<std::unique_ptr<Fixture>> fixtures, CycleConfig cfg, int cycles,
              double r = 0.0015, const Geometry* moving_eye = nullptr) {
  FrameSetup frames;
  if (moving_eye != nullptr) frames = FrameSetup{.frames = 1, .fixture_frames = std::vector<int>(fixtures.size(), 0)};
  CycleSolver solver(*task.model, std::move(fixtures), cfg, frames);
  FrameState eye;
  VecX q = task.q0;
  const Vec3 u = task.axis0.unitOrthogonal(), v = task.axis0.cross(u);
  std::vector<double> cycle_us, solve_us;
  cycle_us.reserve(static_cast<std::size_t>(cycles));
  solve_us.reserve(static_cast<std::size_t>(cycles));
  RunResult out;
  long rows = 0;
  Vec3 tip = task.tip0;
  for (int k = 0; k < cycles; ++k) {
    const double phase = 2 * M_PI * (k + 1) * cfg.dt / 4.0;
    const Vec3 target = task.tip0 + r * (std::cos(phase) - 1.0) * u + r * std::sin(phase) * v;
    OperatorInput in;
    in.linear = target - tip;
    if (moving_eye != nullptr) {  // the frame at t + dt, computed outside the timed step
      const double w = 2 * M_PI * 0.25, t = (k + 1) * cfg.dt, a = 5.0 * M_PI / 180.0;
      eye.pose.linear() = Eigen::AngleAxisd(a * std::sin(w * t), u).toRotationMatrix();
      eye.pose.translation() = moving_eye->eye_center - eye.pose.linear() * moving_eye->eye_center;
      eye.angular = a * w * std::cos(w * t) * u;
      eye.linear = eye.angular.cross(eye.pose.translation() - moving_eye->eye_center);
    }
    const auto t0 = Clock::now();
    const CycleResult& res = solver.step(q, in, std::span<const FrameState>(&eye, moving_eye != nullptr ? 1 : 0));
    const auto t1 = Clock::now();
    cycle_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    solve_us.push_back(res.solve_time_s * 1e6);
    rows += res.rows;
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
  return out;
}

void print_header(const char* title) {
  std::printf("\n%s\n", title);
  std::printf("%-34s %8s %9s %9s %9s %9s %9s %7s %7s %12s\n", "case", "cycles", "median", "p99", "p99.9", "max",
              "solve_med", "rows", "holds", "worst_res");
  std::printf("%-34s %8s %9s %9s %9s %9s %9s %7s %7s %12s\n", "", "", "[µs]", "[µs]", "[µs]", "[µs]", "[µs]", "(mean)",
              "", "[µm]");
}

void print_row(const std::string& name, const RunResult& r, double ratio_to, const char* ratio_name) {
  std::printf("%-34s %8d %9.2f %9.2f %9.2f %9.1f %9.2f %7.1f %7d %12.4g", name.c_str(), r.cycles, r.cycle_us.median,
              r.cycle_us.p99, r.cycle_us.p999, r.cycle_us.max, r.solve_us.median, r.mean_rows, r.holds,
              r.worst_residual * 1e6);
  if (ratio_to > 0) std::printf("   %.2fx %s", r.cycle_us.median / ratio_to, ratio_name);
  std::printf("\n");
}

/// A random serial chain of `dof` revolute joints (for the DOF scaling row of 20).
RobotModel random_chain(int dof, std::uint64_t seed) {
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

int arg_int(int argc, char** argv, const std::string& key, int fallback) {
  for (int i = 1; i + 1 < argc; ++i)
    if (argv[i] == key) return std::atoi(argv[i + 1]);
  return fallback;
}

}  // namespace

int main(int argc, char** argv) {
  const int cycles = arg_int(argc, argv, "--cycles", 20000);
  const int nl_cycles = arg_int(argc, argv, "--nonlinear-cycles", 2000);
  const auto seed = static_cast<std::uint64_t>(arg_int(argc, argv, "--seed", 7));
  const std::string root = VFIX_SOURCE_DIR;

  const RobotModel retinal = load_urdf_file(root + "/data/urdf/retinal_robot.urdf", "tool_tip");
  VecX q0 = VecX::Zero(6);
  q0[3] = -20.0 * M_PI / 180.0;  // RCM pitch −20°, as in the demo
  const Task task = make_task(retinal, q0);
  const Geometry geo = eye_geometry(task);

  CycleConfig linear;
  linear.mode = SolveMode::linear;
  CycleConfig full = linear;
  full.lazy_rows = false;
  CycleConfig exact = linear;
  exact.mode = SolveMode::exact;
  CycleConfig nonlinear = linear;
  nonlinear.mode = SolveMode::nonlinear;

  std::printf("vfix cycle benchmark: CycleSolver::step timed with steady_clock, per cycle\n");
  print_header("1. retinal robot, port RCM (ε 25 µm) + eye sphere (11 mm) + joint limits, 12×12 facets");
  const RunResult lin = run(task, surgical_stack(geo, 12, FixtureForm::linear), linear, cycles);
  print_row("linear, lazy facets", lin, 0, "");
  const RunResult lin_full = run(task, surgical_stack(geo, 12, FixtureForm::linear), full, cycles);
  print_row("linear, every facet row formed", lin_full, lin.cycle_us.median, "of lazy");
  const RunResult ex = run(task, surgical_stack(geo, 12, FixtureForm::linear), exact, cycles);
  print_row("exact (cutting planes)", ex, lin.cycle_us.median, "of linear");
  const RunResult nl = run(task, surgical_stack(geo, 12, FixtureForm::nonlinear), nonlinear, nl_cycles);
  print_row("nonlinear (NLopt SLSQP)", nl, lin.cycle_us.median, "of linear");
  const RunResult lin_eye = run(task, surgical_stack(geo, 12, FixtureForm::linear), linear, cycles, 0.0015, &geo);
  print_row("linear, on a moving eye frame", lin_eye, lin.cycle_us.median, "of static");
  const RunResult ex_eye = run(task, surgical_stack(geo, 12, FixtureForm::linear), exact, cycles, 0.0015, &geo);
  print_row("exact, on a moving eye frame", ex_eye, ex.cycle_us.median, "of static");
  if (nl.cycle_us.median > 0 && ex.cycle_us.median > 0)
    std::printf("   exact is %.1fx faster than SLSQP; worst residual exact %.3g µm vs SLSQP %.3g µm\n",
                nl.cycle_us.median / ex.cycle_us.median, ex.worst_residual * 1e6, nl.worst_residual * 1e6);

  print_header("2. facet count (same task)");
  for (int f : {4, 8, 12, 24, 48}) {
    const RunResult l = run(task, surgical_stack(geo, f, FixtureForm::linear), linear, cycles / 4);
    print_row("linear " + std::to_string(f) + "x" + std::to_string(f), l, lin.cycle_us.median, "of 12x12");
    const RunResult e = run(task, surgical_stack(geo, f, FixtureForm::linear), exact, cycles / 4);
    print_row("exact  " + std::to_string(f) + "x" + std::to_string(f), e, lin.cycle_us.median, "of 12x12 linear");
  }

  print_header("3. degrees of freedom (port RCM + sphere about the start pose, 12×12, linear / exact)");
  const RobotModel three = load_urdf_file(root + "/data/urdf/three_link.urdf", "tip");
  const RobotModel panda = load_urdf_file(root + "/data/urdf/panda.urdf", "tool_tip");
  const RobotModel twenty = random_chain(20, seed);
  VecX q_three(3);
  q_three << 0.3, 0.6, -0.4;
  VecX q_panda(7);
  q_panda << 0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8;
  VecX q_twenty = VecX::Constant(20, 0.1);
  struct Row {
    const char* name;
    const RobotModel* model;
    VecX q;
  };
  for (const Row& r : {Row{"3 DOF three_link", &three, q_three}, Row{"6 DOF retinal", &retinal, q0},
                       Row{"7 DOF panda", &panda, q_panda}, Row{"20 DOF random chain", &twenty, q_twenty}}) {
    const Task t = make_task(*r.model, r.q);
    const Geometry g = eye_geometry(t);
    const RunResult l = run(t, surgical_stack(g, 12, FixtureForm::linear), linear, cycles / 4);
    print_row(std::string(r.name) + ", linear", l, lin.cycle_us.median, "of 6-DOF linear");
    const RunResult e = run(t, surgical_stack(g, 12, FixtureForm::linear), exact, cycles / 4);
    print_row(std::string(r.name) + ", exact", e, lin.cycle_us.median, "of 6-DOF linear");
  }
  return 0;
}
