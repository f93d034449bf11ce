// 03 — line VF (paper §4.1.3, Fig. 11): the tip of a planar three-link arm moves along a line.
//
// Robot: data/urdf/three_link.urdf (links 0.30, 0.25, 0.15 m, 1 rad/s, 1 kHz), objective
// min ‖JΔq − Δx_d‖² (position only) as in the paper. Line: through (0.45, 0.15, 0) along
// (1, −0.5, 0)/‖·‖, ε₃ = 1e-5 m. The tip starts 2 mm off the line. Per-cycle input: the
// operator asks for 20 mm/s along (1, 1, 0)/√2 — not along the line — for 1.5 s; the fixture
// keeps the part of the motion along the line and removes the rest.
// Prints the table, writes a CSV of every cycle (argv[1] or results/03_line_vf.csv).
#include <cstdio>

#include "example_support.hpp"

using namespace vfix;
using namespace vfix::examples;

int main(int argc, char** argv) {
  const RobotModel robot = three_link_arm();
  const Vec3 p0(0.45, 0.15, 0.0);
  const Vec3 dir = Vec3(1.0, -0.5, 0.0).normalized();
  const double eps = 1e-5;
  const int cycles = 1500;
  const Vec3 wanted = 0.02 * 1e-3 * Vec3(1, 1, 0).normalized();  // 20 mm/s at 1 kHz

  // Start: 2 mm off the line, beside p0 (IK from a bent elbow).
  VecX q_seed(3);
  q_seed << 0.2, 0.6, -0.9;
  const Vec3 normal = Vec3::UnitZ().cross(dir);
  const VecX q0 = position_ik(robot, q_seed, p0 + 0.002 * normal);

  std::FILE* csv = std::fopen(csv_path(argc, argv, "03_line_vf").c_str(), "w");
  if (!csv) return 1;
  std::fprintf(csv, "mode,cycle,x_mm,y_mm,dist_um,along_mm,status,solve_us\n");
  std::printf("line VF on the planar three-link arm, eps = %.0e m, input 20 mm/s at 45 deg, 1 kHz\n", eps);
  std::printf("%-9s %8s %16s %14s %12s %10s %10s\n", "mode", "arrive", "max_dist_um_after", "travel_mm", "final_um",
              "solve_us", "cycle_us");
  int failures = 0;
  for (SolveMode mode : {SolveMode::nonlinear, SolveMode::linear, SolveMode::exact}) {
    FixtureOptions fo;
    fo.label = "line";
    CycleConfig cfg;
    cfg.mode = mode;
    cfg.orientation_weight = 0.0;  // the paper's objective: position only
    CycleSolver solver(robot, one<LineFixture>(p0, dir, eps, fo), cfg);
    const RunRecord r = run(solver, q0, cycles, [&](int, const ToolState&) {
      OperatorInput in;
      in.linear = wanted;
      return in;
    });
    auto dist = [&](const Vec3& t) { return ((t - p0) - (t - p0).dot(dir) * dir).norm(); };
    int arrive = -1, holds = 0;
    double worst_after = 0.0;
    for (std::size_t k = 0; k < r.tip.size(); ++k) {
      const double d = dist(r.tip[k]);
      if (arrive < 0 && r.residual[k] <= 0.1 * eps) arrive = static_cast<int>(k) + 1;
      if (arrive >= 0) worst_after = std::max(worst_after, d);
      holds += is_hold(r.status[k]) && r.status[k] != CycleStatus::dead_band;
      std::fprintf(csv, "%s,%zu,%.9f,%.9f,%.6f,%.9f,%s,%.3f\n", to_string(mode).data(), k, r.tip[k].x() * 1e3,
                   r.tip[k].y() * 1e3, d * 1e6, (r.tip[k] - p0).dot(dir) * 1e3,
                   std::string(to_string(r.status[k])).c_str(), r.solve_us[k]);
    }
    const double travel = (r.tip.back() - r.tip[static_cast<std::size_t>(std::max(arrive, 1) - 1)]).dot(dir);
    if (arrive < 0 || holds > 0) ++failures;
    std::printf("%-9s %8d %16.4f %14.3f %12.4f %10.2f %10.2f%s\n", to_string(mode).data(), arrive, worst_after * 1e6,
                travel * 1e3, dist(r.tip.back()) * 1e6, stats(r.solve_us).median, stats(r.cycle_us).median,
                holds ? "  (holds!)" : "");
  }
  std::fclose(csv);
  std::printf("expected: travel along the line = the input's component along it, %.3f mm per 1000 cycles\n",
              wanted.dot(dir) * 1e6);
  std::printf("paper: Fig. 11(b) shows the arm's tip moving along the line (no figure of merit given)\n");
  return failures == 0 ? 0 : 1;
}
