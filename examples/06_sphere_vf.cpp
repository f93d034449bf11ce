// 06 — sphere VF on the surface (paper §4.1.6, Eq. 15 with ε₆ = 0, Fig. 15): the tip slides on
// a sphere (a surface parallel to the retina).
//
// Robot: the retinal robot at 1 kHz. Sphere: radius 12 mm (the eye, axial length ≈ 23.5 mm),
// centred 12 mm above the start tip, so the tip starts on the bottom of the sphere; mode
// surface, offset ε₆ = 0, tolerance ε = 1e-5 m (the band |‖x − c‖ − R| ≤ ε). Per-cycle input
// (objective ‖Δx_p − Δx_p^d‖²): 5 mm/s along x for 1.5 s, i.e. 7.5 mm (36° of arc) if it were
// free; the fixture bends the motion onto the sphere.
// Prints the table, writes a CSV of every cycle (argv[1] or results/06_sphere_vf.csv).
#include <cstdio>

#include "example_support.hpp"

using namespace vfix;
using namespace vfix::examples;

int main(int argc, char** argv) {
  const RobotModel robot = retinal_robot();
  VecX q0(6);
  q0 << 0.3, -0.6, 0.0, 0.1, 0.1, 0.0;
  const Vec3 tip0 = state_at(robot, q0).tip;
  const double R = 0.012, eps = 1e-5;
  const Vec3 c = tip0 + Vec3(0, 0, R);
  const int cycles = 1500;

  std::FILE* csv = std::fopen(csv_path(argc, argv, "06_sphere_vf").c_str(), "w");
  if (!csv) return 1;
  std::fprintf(csv, "mode,cycle,x_mm,y_mm,z_mm,surface_err_um,arc_deg,status,solve_us\n");
  std::printf("sphere VF (surface, eps6 = 0) on the retinal robot, R = 12 mm, eps = %.0e m, input 5 mm/s along x\n",
              eps);
  std::printf("%-9s %18s %12s %10s %10s\n", "mode", "max_surface_err_um", "arc_deg", "solve_us", "cycle_us");
  int failures = 0;
  for (SolveMode mode : {SolveMode::nonlinear, SolveMode::linear, SolveMode::exact}) {
    FixtureOptions fo;
    fo.label = "sphere";
    CycleConfig cfg;
    cfg.mode = mode;
    CycleSolver solver(
        robot,
        one<SphereFixture>(SphereSettings{.center = c, .radius = R, .mode = SphereMode::surface, .epsilon = eps}, fo),
        cfg);
    const RunRecord r = run(solver, q0, cycles, [&](int, const ToolState&) {
      OperatorInput in;
      in.linear = Vec3(5e-6, 0, 0);
      return in;
    });
    int holds = 0;
    double worst = 0.0;
    for (std::size_t k = 0; k < r.tip.size(); ++k) {
      const double e = (r.tip[k] - c).norm() - R;
      worst = std::max(worst, std::abs(e));
      const Vec3 d = r.tip[k] - c;
      const double arc = std::atan2(d.x(), -d.z()) / kDeg;
      holds += is_hold(r.status[k]) && r.status[k] != CycleStatus::dead_band;
      std::fprintf(csv, "%s,%zu,%.9f,%.9f,%.9f,%.6f,%.6f,%s,%.3f\n", to_string(mode).data(), k,
                   (r.tip[k] - tip0).x() * 1e3, (r.tip[k] - tip0).y() * 1e3, (r.tip[k] - tip0).z() * 1e3, e * 1e6, arc,
                   std::string(to_string(r.status[k])).c_str(), r.solve_us[k]);
    }
    const Vec3 d = r.tip.back() - c;
    if (holds > 0) ++failures;
    std::printf("%-9s %18.4f %12.3f %10.2f %10.2f%s\n", to_string(mode).data(), worst * 1e6,
                std::atan2(d.x(), -d.z()) / kDeg, stats(r.solve_us).median, stats(r.cycle_us).median,
                holds ? "  (holds!)" : "");
  }
  std::fclose(csv);
  std::printf("paper: Fig. 15(b) shows the tip moving on the sphere (no figure of merit given)\n");
  return failures == 0 ? 0 : 1;
}
