// 01 — dot VF (paper §4.1.1, Figs. 6–7): bring the tool tip to a point and hold it there.
//
// Robot: the retinal robot (data/urdf/retinal_robot.urdf) at 1 kHz with its URDF velocity
// limits. Target: the tip position at a mid-range pose. Eight starts at 0.5, 1, 2, …, 7 mm
// from the target, in eight different directions. ε₁ = 1e-7 m (the paper's 1e-4 mm).
// Per-cycle input: phase 1 (approach) no operator motion — the violated fixture brings the
// tip back as fast as the increment limits allow; phase 2 (hold, 300 cycles) the operator
// pushes outward at 1 mm/s along the start direction, so the tip rests on the boundary of the
// fixture's form: the ε-ball (nonlinear, exact) or its polyhedron (linear, n = m = 12).
// Prints the table, writes a CSV of every cycle (argv[1] or results/01_dot_vf.csv).
#include <cstdio>

#include "example_support.hpp"

using namespace vfix;
using namespace vfix::examples;

int main(int argc, char** argv) {
  const RobotModel robot = retinal_robot();
  VecX q_nom(6);
  q_nom << 0.3, -0.6, 0.0, 0.1, 0.1, 0.0;
  const Vec3 target = state_at(robot, q_nom).tip;
  const double eps = 1e-7;
  const double starts_mm[8] = {0.5, 1, 2, 3, 4, 5, 6, 7};
  const int approach_cycles = 3000, hold_cycles = 300;

  std::FILE* csv = std::fopen(csv_path(argc, argv, "01_dot_vf").c_str(), "w");
  if (!csv) return 1;
  std::fprintf(csv, "mode,start_mm,cycle,phase,x_mm,y_mm,z_mm,err_mm,status,solve_us\n");
  std::printf("dot VF on the retinal robot, eps = %.0e m, 1 kHz; facets 12x12 (linear)\n", eps);
  std::printf("%-9s %8s %8s %14s %14s %10s %10s\n", "mode", "start_mm", "cycles", "arrival_err_mm", "pushed_err_mm",
              "solve_us", "cycle_us");
  const SolveMode modes[3] = {SolveMode::nonlinear, SolveMode::linear, SolveMode::exact};
  int failures = 0;
  for (SolveMode mode : modes) {
    for (int i = 0; i < 8; ++i) {
      // Start direction: a spiral over the sphere (Fibonacci), one per start.
      const double z = 1.0 - (2.0 * i + 1.0) / 8.0, phi = i * 2.399963229728653;
      const Vec3 u(std::sqrt(1 - z * z) * std::cos(phi), std::sqrt(1 - z * z) * std::sin(phi), z);
      const VecX q0 = position_ik(robot, q_nom, target + starts_mm[i] * 1e-3 * u);

      FixtureOptions fo;
      fo.label = "dot";
      CycleConfig cfg;
      cfg.mode = mode;
      CycleSolver solver(robot, one<DotFixture>(target, eps, fo), cfg);
      const RunRecord a = run(solver, q0, approach_cycles, [](int, const ToolState&) { return OperatorInput{}; });
      // Arrived: within the form's own accuracy (the polyhedron's ε/cos θ − ε for linear, the
      // cutting planes' 1e-6 ε for exact, SLSQP's 1e-10 m feasibility for nonlinear).
      const auto& facets = static_cast<const DotFixture&>(solver.fixture(0)).facets();
      const double form_err = mode == SolveMode::linear  ? eps / std::cos(facets.coverage_angle) - eps
                              : mode == SolveMode::exact ? 1e-6 * eps
                                                         : 1e-10;
      int arrive = -1;
      for (int k = 0; k < approach_cycles; ++k)
        if (arrive < 0 && a.residual[static_cast<std::size_t>(k)] <= form_err + 1e-12) arrive = k + 1;
      const RunRecord h = run(solver, a.q.back(), hold_cycles, [&](int, const ToolState&) {
        OperatorInput in;
        in.linear = 1e-3 * cfg.dt * u;  // 1 mm/s outward
        return in;
      });
      double pushed = 0.0;
      for (const Vec3& t : h.tip) pushed = std::max(pushed, (t - target).norm());
      const double arrival_err = (a.tip.back() - target).norm();
      std::vector<double> solve_us = a.solve_us, cycle_us = a.cycle_us;
      solve_us.insert(solve_us.end(), h.solve_us.begin(), h.solve_us.end());
      cycle_us.insert(cycle_us.end(), h.cycle_us.begin(), h.cycle_us.end());
      for (const RunRecord* r : {&a, &h}) {
        const int phase = r == &a ? 1 : 2;
        for (std::size_t k = 0; k < r->tip.size(); ++k) {
          const Vec3 d = (r->tip[k] - target) * 1e3;
          std::fprintf(csv, "%s,%g,%zu,%d,%.9g,%.9g,%.9g,%.9g,%s,%.3f\n", to_string(mode).data(), starts_mm[i],
                       k + (phase == 2 ? a.tip.size() : 0), phase, d.x(), d.y(), d.z(), d.norm(),
                       std::string(to_string(r->status[k])).c_str(), r->solve_us[k]);
        }
      }
      int holds = 0;
      for (CycleStatus s : a.status) holds += is_hold(s) && s != CycleStatus::dead_band;
      for (CycleStatus s : h.status) holds += is_hold(s) && s != CycleStatus::dead_band;
      if (arrive < 0 || holds > 0) ++failures;
      std::printf("%-9s %8.1f %8d %14.3e %14.3e %10.2f %10.2f%s\n", to_string(mode).data(), starts_mm[i], arrive,
                  arrival_err * 1e3, pushed * 1e3, stats(solve_us).median, stats(cycle_us).median,
                  holds ? "  (holds!)" : "");
    }
  }
  std::fclose(csv);
  std::printf("paper: nonlinear every final error < 1e-4 mm; linear (12x12) < 0.2 mm\n");
  return failures == 0 ? 0 : 1;
}
