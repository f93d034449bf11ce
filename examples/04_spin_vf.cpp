// 04 — spin VF (paper §4.1.4, Fig. 12): the tool axis turns about a line while it stays
// perpendicular to it.
//
// Robot: a Cartesian 6-DOF tool whose wrist turns 50 rad/s at 1 kHz, so that the paper's
// "2° per step" (0.035 rad per cycle) is within its increment limits (the paper's simulation
// is kinematic, without a time scale). Line direction l̂_d = z, ε₄ = 1e-3 rad. The axis starts
// 20° off the plane ⊥ l̂_d. Per-cycle input (the paper's objective min ‖Δx_r − Δx_r^d‖²):
// turn 2° about l̂_d. 360 cycles = two turns.
// Prints the table, writes a CSV of every cycle (argv[1] or results/04_spin_vf.csv).
#include <cstdio>

#include "example_support.hpp"

using namespace vfix;
using namespace vfix::examples;

int main(int argc, char** argv) {
  const RobotModel robot = cartesian_tool(0.01, 50.0);
  const Vec3 ld = Vec3::UnitZ();
  const double eps = 1e-3;
  const int cycles = 360;
  VecX q0 = VecX::Zero(6);
  q0[4] = (90.0 - 20.0) * kDeg;  // pitch: the axis 20° above the xy plane

  std::FILE* csv = std::fopen(csv_path(argc, argv, "04_spin_vf").c_str(), "w");
  if (!csv) return 1;
  std::fprintf(csv, "mode,cycle,axis_x,axis_y,axis_z,out_of_plane_deg,azimuth_deg,status,solve_us\n");
  std::printf("spin VF on a Cartesian tool, l_d = z, eps = %.0e rad, input 2 deg per cycle about l_d\n", eps);
  std::printf("%-9s %8s %20s %16s %10s %10s\n", "mode", "arrive", "max_out_of_plane_deg", "turn_deg_per_cyc",
              "solve_us", "cycle_us");
  int failures = 0;
  for (SolveMode mode : {SolveMode::nonlinear, SolveMode::linear, SolveMode::exact}) {
    FixtureOptions fo;
    fo.label = "spin";
    CycleConfig cfg;
    cfg.mode = mode;
    CycleSolver solver(robot, one<SpinFixture>(ld, eps, fo), cfg);
    const RunRecord r = run(solver, q0, cycles, [&](int, const ToolState&) {
      OperatorInput in;
      in.angular = 2.0 * kDeg * ld;
      return in;
    });
    auto out_of_plane = [&](const Vec3& ax) { return std::asin(std::clamp(ax.dot(ld), -1.0, 1.0)) / kDeg; };
    auto azimuth = [&](const Vec3& ax) { return std::atan2(ax.y(), ax.x()) / kDeg; };
    int arrive = -1, holds = 0;
    double worst = 0.0, turned = 0.0;
    int turn_cycles = 0;
    for (std::size_t k = 0; k < r.axis.size(); ++k) {
      const double o = out_of_plane(r.axis[k]);
      if (arrive < 0 && r.residual[k] <= 1e-9) arrive = static_cast<int>(k) + 1;
      if (arrive >= 0) {
        worst = std::max(worst, std::abs(o));
        if (k > 0) {
          double d = azimuth(r.axis[k]) - azimuth(r.axis[k - 1]);
          if (d < -180) d += 360;
          if (d > 180) d -= 360;
          turned += d;
          ++turn_cycles;
        }
      }
      holds += is_hold(r.status[k]) && r.status[k] != CycleStatus::dead_band;
      std::fprintf(csv, "%s,%zu,%.9f,%.9f,%.9f,%.9g,%.6f,%s,%.3f\n", to_string(mode).data(), k, r.axis[k].x(),
                   r.axis[k].y(), r.axis[k].z(), o, azimuth(r.axis[k]), std::string(to_string(r.status[k])).c_str(),
                   r.solve_us[k]);
    }
    if (arrive < 0 || holds > 0) ++failures;
    std::printf("%-9s %8d %20.3e %16.4f %10.2f %10.2f%s\n", to_string(mode).data(), arrive, worst,
                turn_cycles ? turned / turn_cycles : 0.0, stats(r.solve_us).median, stats(r.cycle_us).median,
                holds ? "  (holds!)" : "");
  }
  std::fclose(csv);
  std::printf("paper: Fig. 12(b): the axis starts off-perpendicular and is perpendicular to L after the increments\n");
  return failures == 0 ? 0 : 1;
}
