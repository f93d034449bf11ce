// 05 — plane VF (paper §4.1.5, Eq. 13, Fig. 14): the tip moves on a plane.
//
// Robot: the retinal robot (data/urdf/retinal_robot.urdf) at 1 kHz. Plane: through the start
// tip position with normal n̂ = (0, 1, 1)/√2, "on" (|n̂·(x − p₀)| ≤ ε₅, ε₅ = 1e-5 m); the
// half-space form "below" is run too. Per-cycle input (the paper's Δx_p^d = [1, 1, 0]ᵀ,
// objective ‖Δx_p − Δx_p^d‖²), scaled to the robot: [1, 1, 0] · 3.5 µm per cycle (5 mm/s).
// The motion's component along the normal must vanish; the in-plane part of the wanted step
// is what the tip does.
// Prints the table, writes a CSV of every cycle (argv[1] or results/05_plane_vf.csv).
#include <cstdio>

#include "example_support.hpp"

using namespace vfix;
using namespace vfix::examples;

int main(int argc, char** argv) {
  const RobotModel robot = retinal_robot();
  VecX q0(6);
  q0 << 0.3, -0.6, 0.0, 0.1, 0.1, 0.0;
  const Vec3 p0 = state_at(robot, q0).tip;
  const Vec3 nrm = Vec3(0, 1, 1).normalized();
  const double eps = 1e-5;
  const int cycles = 1000;
  const Vec3 wanted = 3.5e-6 * Vec3(1, 1, 0);
  const Vec3 in_plane = wanted - wanted.dot(nrm) * nrm;

  std::FILE* csv = std::fopen(csv_path(argc, argv, "05_plane_vf").c_str(), "w");
  if (!csv) return 1;
  std::fprintf(csv, "mode,side,cycle,x_mm,y_mm,z_mm,normal_um,travel_mm,status,solve_us\n");
  std::printf("plane VF on the retinal robot, n = (0,1,1)/sqrt2, eps = %.0e m, input [1,1,0] x 3.5 um/cycle\n", eps);
  std::printf("%-9s %-6s %16s %18s %16s %10s %10s\n", "mode", "side", "max_normal_um", "travel_mm(ideal)",
              "normal_comp_um", "solve_us", "cycle_us");
  int failures = 0;
  for (PlaneSide side : {PlaneSide::on, PlaneSide::below}) {
    for (SolveMode mode : {SolveMode::nonlinear, SolveMode::linear, SolveMode::exact}) {
      FixtureOptions fo;
      fo.label = "plane";
      CycleConfig cfg;
      cfg.mode = mode;
      CycleSolver solver(robot, one<PlaneFixture>(p0, nrm, side, eps, fo), cfg);
      const RunRecord r = run(solver, q0, cycles, [&](int, const ToolState&) {
        OperatorInput in;
        in.linear = wanted;
        return in;
      });
      const char* side_name = side == PlaneSide::on ? "on" : "below";
      int holds = 0;
      double worst = 0.0;
      for (std::size_t k = 0; k < r.tip.size(); ++k) {
        const double off = nrm.dot(r.tip[k] - p0);
        worst = std::max(worst, side == PlaneSide::on ? std::abs(off) : off);
        holds += is_hold(r.status[k]) && r.status[k] != CycleStatus::dead_band;
        std::fprintf(csv, "%s,%s,%zu,%.9f,%.9f,%.9f,%.6f,%.9f,%s,%.3f\n", to_string(mode).data(), side_name, k,
                     (r.tip[k] - p0).x() * 1e3, (r.tip[k] - p0).y() * 1e3, (r.tip[k] - p0).z() * 1e3, off * 1e6,
                     (r.tip[k] - p0).dot(in_plane.normalized()) * 1e3, std::string(to_string(r.status[k])).c_str(),
                     r.solve_us[k]);
      }
      const Vec3 moved = r.tip.back() - p0;
      if (holds > 0) ++failures;
      std::printf("%-9s %-6s %16.4f %9.3f(%6.3f) %16.4f %10.2f %10.2f%s\n", to_string(mode).data(), side_name,
                  worst * 1e6, moved.dot(in_plane.normalized()) * 1e3, in_plane.norm() * cycles * 1e3,
                  moved.dot(nrm) * 1e6, stats(r.solve_us).median, stats(r.cycle_us).median, holds ? "  (holds!)" : "");
    }
  }
  std::fclose(csv);
  std::printf("paper: Fig. 14: the component of the motion along the plane normal is 0\n");
  return failures == 0 ? 0 : 1;
}
