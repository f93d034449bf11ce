// 02 — direction VF (paper §4.1.2, Figs. 9–10): bring the tool axis to a direction and hold it.
//
// Robot: a Cartesian 6-DOF tool (x, y, z slides and a yaw-pitch-roll wrist, 1 rad/s, 1 kHz):
// the target axis is horizontal, which the retinal robot's ±30° RCM cannot reach. Target: the
// 45° line of the first quadrant, l̂_d = (1, 1, 0)/√2. Six start axes 10°–120° away from it.
// ε₂ = 1e-4 rad (the paper's ≈ 0.0057°). Per-cycle input: phase 1 none (the fixture turns the
// axis back as fast as the wrist allows); phase 2 (300 cycles) the operator turns the tool
// away at 0.1 rad/s about an axis ⊥ l̂_d, so the axis rests on the fixture's boundary: the
// ε-cone (nonlinear, exact) or its polygon (linear, n = 12 directions).
// Prints the table, writes a CSV of every cycle (argv[1] or results/02_direction_vf.csv).
#include <cstdio>

#include "example_support.hpp"

using namespace vfix;
using namespace vfix::examples;

int main(int argc, char** argv) {
  const RobotModel robot = cartesian_tool(0.01, 1.0);
  const Vec3 target = Vec3(1, 1, 0).normalized();
  const double eps = 1e-4;
  const double start_deg[6] = {10, 20, 40, 60, 90, 120};
  const int approach_cycles = 3000, hold_cycles = 300;

  std::FILE* csv = std::fopen(csv_path(argc, argv, "02_direction_vf").c_str(), "w");
  if (!csv) return 1;
  std::fprintf(csv, "mode,start_deg,cycle,phase,axis_x,axis_y,axis_z,err_deg,status,solve_us\n");
  std::printf("direction VF on a Cartesian 6-DOF tool, target (1,1,0)/sqrt2, eps = %.0e rad, 1 kHz\n", eps);
  std::printf("%-9s %9s %8s %15s %15s %10s %10s\n", "mode", "start_deg", "cycles", "arrival_err_deg", "pushed_err_deg",
              "solve_us", "cycle_us");
  int failures = 0;
  for (SolveMode mode : {SolveMode::nonlinear, SolveMode::linear, SolveMode::exact}) {
    for (int i = 0; i < 6; ++i) {
      // Start axis: start_deg from the target, in a plane through it turned by 60° per start.
      const Vec3 perp = Eigen::AngleAxisd(i * 60.0 * kDeg, target) * Vec3::UnitZ();
      const Vec3 axis0 = std::cos(start_deg[i] * kDeg) * target + std::sin(start_deg[i] * kDeg) * perp;
      VecX q0 = VecX::Zero(6);
      q0[3] = std::atan2(axis0.y(), axis0.x());             // yaw
      q0[4] = std::acos(std::clamp(axis0.z(), -1.0, 1.0));  // pitch: z → axis0
      FixtureOptions fo;
      fo.label = "direction";
      CycleConfig cfg;
      cfg.mode = mode;
      CycleSolver solver(robot, one<DirectionFixture>(target, eps, fo), cfg);
      const auto& facets = static_cast<const DirectionFixture&>(solver.fixture(0)).facets();
      const double form_err = mode == SolveMode::linear  ? eps / std::cos(facets.coverage_angle) - eps
                              : mode == SolveMode::exact ? 1e-6 * eps
                                                         : 1e-10;
      const RunRecord a = run(solver, q0, approach_cycles, [](int, const ToolState&) { return OperatorInput{}; });
      int arrive = -1;
      for (int k = 0; k < approach_cycles; ++k)
        if (arrive < 0 && a.residual[static_cast<std::size_t>(k)] <= form_err + 1e-12) arrive = k + 1;
      const Vec3 away = target.cross(perp).normalized();  // turning about it moves the axis off
      const RunRecord h = run(solver, a.q.back(), hold_cycles, [&](int, const ToolState&) {
        OperatorInput in;
        in.angular = 0.1 * cfg.dt * away;
        return in;
      });
      auto err_deg = [&](const Vec3& ax) { return angle_between(ax, target) / kDeg; };
      double pushed = 0.0;
      for (const Vec3& ax : h.axis) pushed = std::max(pushed, err_deg(ax));
      std::vector<double> solve_us = a.solve_us, cycle_us = a.cycle_us;
      solve_us.insert(solve_us.end(), h.solve_us.begin(), h.solve_us.end());
      cycle_us.insert(cycle_us.end(), h.cycle_us.begin(), h.cycle_us.end());
      int holds = 0;
      for (const RunRecord* r : {&a, &h}) {
        const int phase = r == &a ? 1 : 2;
        for (std::size_t k = 0; k < r->axis.size(); ++k) {
          const Vec3& ax = r->axis[k];
          holds += is_hold(r->status[k]) && r->status[k] != CycleStatus::dead_band;
          std::fprintf(csv, "%s,%g,%zu,%d,%.9f,%.9f,%.9f,%.9g,%s,%.3f\n", to_string(mode).data(), start_deg[i],
                       k + (phase == 2 ? a.axis.size() : 0), phase, ax.x(), ax.y(), ax.z(), err_deg(ax),
                       std::string(to_string(r->status[k])).c_str(), r->solve_us[k]);
        }
      }
      if (arrive < 0 || holds > 0) ++failures;
      std::printf("%-9s %9.0f %8d %15.3e %15.3e %10.2f %10.2f%s\n", to_string(mode).data(), start_deg[i], arrive,
                  err_deg(a.axis.back()), pushed, stats(solve_us).median, stats(cycle_us).median,
                  holds ? "  (holds!)" : "");
    }
  }
  std::fclose(csv);
  std::printf("paper: nonlinear angle error about 0.0057 deg; linear < 3 deg\n");
  return failures == 0 ? 0 : 1;
}
