// 07 — RCM VF (paper §4.2, Eq. 16, Fig. 16): the tip stays at a point while the tool axis turns
// on a cone about a given axis.
//
// Robot: a Cartesian 6-DOF tool whose wrist turns 50 rad/s at 1 kHz (so that 2° per cycle is
// within its increment limits; the paper's simulation has no time scale). Apex P_t = the
// start tip, cone axis l̂_d = z, half-angle γ = 30°; tolerances ε = 1e-6 m at the apex and
// δ = 1e-3 rad on the cone angle. The axis starts on the cone. Per-cycle input (objective
// min ‖Δx_r − Δx_r^d‖²): turn the axis 2° about the cone axis d̂ = l̂_d; 180 cycles = one sweep.
// Second run, on the retinal robot at its real speeds: its mechanical RCM is not at the tip, so
// holding the tip while the shaft turns needs every joint. Cone axis −z (the shaft points
// down), γ = 15°, a quarter sweep at 0.2 rad/s (7.85 s).
// Prints the table, writes a CSV of every cycle (argv[1] or results/07_rcm_vf.csv).
#include <cstdio>

#include "example_support.hpp"

using namespace vfix;
using namespace vfix::examples;

namespace {

struct Setup {
  const char* robot_name;
  RobotModel robot;
  VecX q0;
  Vec3 cone_axis;
  double gamma, eps, delta, turn_per_cycle;
  int cycles;
};

}  // namespace

int main(int argc, char** argv) {
  std::vector<Setup> setups;
  {
    VecX q0 = VecX::Zero(6);
    q0[4] = 30.0 * kDeg;  // pitch: the axis on the cone
    setups.push_back(
        {"cartesian", cartesian_tool(0.01, 50.0), q0, Vec3::UnitZ(), 30.0 * kDeg, 1e-6, 1e-3, 2.0 * kDeg, 180});
  }
  {
    VecX q0(6);
    q0 << 0.3, -0.6, 0.0, 15.0 * kDeg, 0.0, 0.0;  // j4 tilts the shaft 15° off −z
    setups.push_back({"retinal", retinal_robot(), q0, -Vec3::UnitZ(), 15.0 * kDeg, 1e-6, 1e-3, 0.2e-3, 7854});
  }

  std::FILE* csv = std::fopen(csv_path(argc, argv, "07_rcm_vf").c_str(), "w");
  if (!csv) return 1;
  std::fprintf(csv, "robot,mode,cycle,axis_x,axis_y,axis_z,apex_err_um,cone_err_deg,azimuth_deg,status,solve_us\n");
  std::printf("RCM (cone) VF: tip held at the apex, axis swept about the cone axis\n");
  std::printf("%-9s %-9s %9s %14s %16s %12s %10s %10s\n", "robot", "mode", "gamma_deg", "max_apex_um",
              "max_cone_err_deg", "swept_deg", "solve_us", "cycle_us");
  int failures = 0;
  for (const Setup& st : setups) {
    const RobotModel& robot = st.robot;
    const Vec3 apex = state_at(robot, st.q0).tip;
    const Vec3 ld = st.cone_axis;
    const Vec3 axis0 = state_at(robot, st.q0).axis;
    const Vec3 ref = (axis0 - axis0.dot(ld) * ld).normalized();  // azimuth 0
    const Vec3 ref2 = ld.cross(ref);
    for (SolveMode mode : {SolveMode::nonlinear, SolveMode::linear, SolveMode::exact}) {
      FixtureOptions fo;
      fo.label = "rcm";
      CycleConfig cfg;
      cfg.mode = mode;
      CycleSolver solver(
          robot,
          one<RcmConeFixture>(
              RcmConeSettings{
                  .apex = apex, .axis = ld, .half_angle = st.gamma, .epsilon = st.eps, .angle_epsilon = st.delta},
              fo),
          cfg);
      const RunRecord r = run(solver, st.q0, st.cycles, [&](int, const ToolState& s) {
        // Turning the axis about d̂ by α: the rotation vector ⊥ the shaft that does it,
        // α(d̂ − (d̂·l̂_t) l̂_t) (the roll about the shaft, which the retinal robot lacks, is
        // not asked for).
        OperatorInput in;
        in.angular = st.turn_per_cycle * (ld - ld.dot(s.axis) * s.axis);
        return in;
      });
      int holds = 0;
      double worst_apex = 0.0, worst_cone = 0.0, swept = 0.0, prev_az = 0.0;
      for (std::size_t k = 0; k < r.axis.size(); ++k) {
        const double apex_err = (r.tip[k] - apex).norm();
        const double cone_err = angle_between(r.axis[k], ld) - st.gamma;
        const double az = std::atan2(r.axis[k].dot(ref2), r.axis[k].dot(ref));
        double d = az - prev_az;
        if (d < -std::numbers::pi) d += 2 * std::numbers::pi;
        if (d > std::numbers::pi) d -= 2 * std::numbers::pi;
        swept += d;
        prev_az = az;
        worst_apex = std::max(worst_apex, apex_err);
        worst_cone = std::max(worst_cone, std::abs(cone_err));
        holds += is_hold(r.status[k]) && r.status[k] != CycleStatus::dead_band;
        std::fprintf(csv, "%s,%s,%zu,%.9f,%.9f,%.9f,%.6f,%.9g,%.6f,%s,%.3f\n", st.robot_name, to_string(mode).data(), k,
                     r.axis[k].x(), r.axis[k].y(), r.axis[k].z(), apex_err * 1e6, cone_err / kDeg, az / kDeg,
                     std::string(to_string(r.status[k])).c_str(), r.solve_us[k]);
      }
      if (holds > 0) ++failures;
      std::printf("%-9s %-9s %9.1f %14.4e %16.4e %12.3f %10.2f %10.2f%s\n", st.robot_name, to_string(mode).data(),
                  st.gamma / kDeg, worst_apex * 1e6, worst_cone / kDeg, swept / kDeg, stats(r.solve_us).median,
                  stats(r.cycle_us).median, holds ? "  (holds!)" : "");
    }
  }
  std::fclose(csv);
  std::printf("paper: Fig. 16(b) shows the axis sweeping the cone with the tip fixed (no figure of merit given)\n");
  return failures == 0 ? 0 : 1;
}
