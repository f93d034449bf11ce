// How the cycle's cost grows with the work, each row with its ratio to the base case (the
// growth table of docs/performance.md). Not a test: it prints, it does not judge.
//
//   build/release/bench/vfix_bench_cycle_growth [--cycles N] [--seed S]
//
// Sections (the facet and DOF axes are sections 2 and 3 of vfix_bench_cycle):
//   1. inactive no-go half-spaces: the pivoting task of vfix_bench_cycle (retinal robot, port
//      RCM + eye sphere, exact mode) with 0, 1, 8, 32, 128, 512 planes tangent to a sphere
//      0.5 mm outside the eye's safe sphere, none of which the tip can reach;
//   2. active constraints: the same stack with the tip pushed into the corner of K planes
//      (normals 25° off the push, spread about it), up to three of them active at once;
//   3. the demo (data/scenarios/retinal_vein_cannulation.yaml) per phase: the hold at the
//      vessel under 150 µm RMS tremor against the approach and pivot phases of the same run;
//   4. the hold in the harness: the stack of section 1 and a dot (ε = 5 µm) at the start tip,
//      the hand's 150 µm RMS tremor pushing on it, exact mode with and without the boundary
//      cuts (CycleConfig::exact_boundary_cuts) and with every bound from the first solve
//      (CycleConfig::lazy_bounds false), against the pivoting task without the dot.
// Every figure is the median / p99 / p99.9 / max of steady_clock times of CycleSolver::step
// (section 3: of the controller's cycle, as `vfix run` reports it).

#include <map>

#include "cycle_harness.hpp"

using namespace vfix_bench;

namespace {

/// K planes 30 µm ahead of the start tip, normals 25° off the push direction p and spread
/// about it: a tip pushed along p ends in their common corner, with up to three of them active.
void add_corner(std::vector<std::unique_ptr<Fixture>>& f, const Task& t, const Vec3& p, int count) {
  const Vec3 a = p.unitOrthogonal(), b = p.cross(a);
  const double tilt = 25.0 * M_PI / 180.0;
  for (int i = 0; i < count; ++i) {
    const double angle = 2.0 * M_PI * i / count;
    const Vec3 n = std::cos(tilt) * p + std::sin(tilt) * (std::cos(angle) * a + std::sin(angle) * b);
    FixtureOptions o;
    o.label = "corner_" + std::to_string(i);
    f.push_back(std::make_unique<PlaneFixture>(t.tip0 + 3e-5 * n, n, PlaneSide::below, 1e-6, o));
  }
}

void no_go_section(const Task& task, const Geometry& geo, const CycleConfig& exact, const CycleConfig& linear,
                   int cycles) {
  print_header("1. inactive no-go half-spaces (tangent to a sphere 11.5 mm about the eye centre), exact mode");
  double base = 0;
  for (int count : {0, 1, 8, 32, 128, 512}) {
    auto f = surgical_stack(geo, 12, FixtureForm::linear);
    add_no_go_planes(f, geo.eye_center, geo.eye_radius - geo.eye_margin + 5e-4, count);
    const RunResult r = run(task, std::move(f), exact, cycles);
    if (count == 0) base = r.cycle_us.median;
    print_row("exact, " + std::to_string(count) + " no-go planes", r, base, "of none");
  }
  double linear_base = 0;
  for (int count : {0, 128}) {
    auto f = surgical_stack(geo, 12, FixtureForm::linear);
    add_no_go_planes(f, geo.eye_center, geo.eye_radius - geo.eye_margin + 5e-4, count);
    const RunResult r = run(task, std::move(f), linear, cycles);
    if (count == 0) linear_base = r.cycle_us.median;
    print_row("linear, " + std::to_string(count) + " no-go planes", r, linear_base, "of none");
  }
}

void active_section(const Task& task, const Geometry& geo, const CycleConfig& exact, int cycles) {
  print_header("2. active constraints: the tip pushed (5 µm per cycle) into the corner of K planes, exact");
  const Vec3 p = task.axis0.unitOrthogonal();
  const InputLaw push = [&](int, const Vec3&) { return Vec3(5e-6 * p); };
  double base = 0;
  for (int count : {0, 1, 2, 3, 4, 6}) {
    auto f = surgical_stack(geo, 12, FixtureForm::linear);
    add_corner(f, task, p, count);
    const RunResult r = run(task, std::move(f), exact, cycles, push);
    if (count == 0) base = r.cycle_us.median;
    print_row("exact, " + std::to_string(count) + " corner planes", r, base, "of none");
    std::printf("%-34s %8s QP iterations per cycle (mean) %.2f\n", "", "", r.mean_iterations);
  }
}

void demo_section(const std::string& root) {
  print_header("3. the demo per phase (controller cycle; hold: 150 µm RMS tremor at 10 Hz)");
  const Scenario s = load_scenario(root + "/data/scenarios/retinal_vein_cannulation.yaml");
  TrajectoryTable table;
  TableTrajectorySink keep(table);
  RunOptions options;
  options.sinks = {&keep};
  run_scenario(s, options);
  const std::vector<double>& us = table.column("cycle_us");
  const std::vector<double>& iterations = table.column("qp_iterations");
  std::map<std::string, std::vector<double>> per_phase;
  std::map<std::string, double> phase_iterations;
  std::vector<std::string> order;
  for (std::size_t i = 0; i < table.rows(); ++i) {
    if (!per_phase.count(table.phase[i])) order.push_back(table.phase[i]);
    per_phase[table.phase[i]].push_back(us[i]);
    phase_iterations[table.phase[i]] += iterations[i];
  }
  const double approach = stats_of(per_phase["approach"]).median;
  for (const std::string& name : order) {
    const std::vector<double>& v = per_phase[name];
    const Stats st = stats_of(v);
    std::printf("%-34s %8zu %9.2f %9.2f %9.2f %9.1f   %.2fx of approach, QP iterations %.2f\n", name.c_str(), v.size(),
                st.median, st.p99, st.p999, st.max, st.median / approach,
                phase_iterations[name] / static_cast<double>(v.size()));
  }
}

void hold_section(const Task& task, const Geometry& geo, const CycleConfig& exact, int cycles) {
  print_header("4. the hold: port + eye + a 5 µm dot at the start tip, 150 µm RMS tremor on it, exact");
  const RunResult pivot = run(task, surgical_stack(geo, 12, FixtureForm::linear), exact, cycles);
  print_row("pivot (no dot)", pivot, pivot.cycle_us.median, "of pivot");
  struct Variant {
    const char* name;
    bool boundary_cuts, lazy_bounds;
  };
  for (const Variant& v :
       {Variant{"hold, boundary cuts", true, true}, Variant{"hold, bounds from the start", true, false},
        Variant{"hold, cuts at v/|v|", false, true}}) {
    CycleConfig c = exact;
    c.exact_boundary_cuts = v.boundary_cuts;
    c.lazy_bounds = v.lazy_bounds;
    auto f = surgical_stack(geo, 12, FixtureForm::linear);
    FixtureOptions o;
    o.label = "dot";
    f.push_back(std::make_unique<DotFixture>(task.tip0, 5e-6, o));
    const RunResult r = run(task, std::move(f), c, cycles, tremor_about(task, 1.5e-4, c.dt));
    print_row(v.name, r, pivot.cycle_us.median, "of pivot");
    std::printf("%-34s %8s QP iterations per cycle (mean) %.2f, p99 / pivot %.2fx\n", "", "", r.mean_iterations,
                r.cycle_us.p99 / pivot.cycle_us.median);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const int cycles = arg_int(argc, argv, "--cycles", 5000);
  const std::string root = VFIX_SOURCE_DIR;
  const RetinalTask rt(root);
  const CycleConfig linear = config_in(SolveMode::linear), exact = config_in(SolveMode::exact);
  std::printf("vfix cycle growth benchmark: CycleSolver::step timed with steady_clock, per cycle\n");
  no_go_section(rt.task, rt.geo, exact, linear, cycles);
  active_section(rt.task, rt.geo, exact, cycles);
  demo_section(root);
  hold_section(rt.task, rt.geo, exact, cycles);
  return 0;
}
