// The full control cycle (FK, Jacobians, fixture rows, solve, verification) timed per cycle,
// in one table with ratios. Not a test: it prints, it does not judge.
//
//   build/release/bench/vfix_bench_cycle [--cycles N] [--nonlinear-cycles N] [--seed S] [--chains K]
//
// Sections:
//   1. the retinal robot pivoting about the scleral port inside the eye (port RCM + eye sphere
//      + joint limits), modes linear (lazy facets), linear (every facet row formed), exact,
//      nonlinear (NLopt SLSQP), with each mode's worst true residual;
//   2. time against the facet count (4×4 … 48×48) in linear and exact mode;
//   3. time against the DOF (3, 6, 7, 12, 20) for the same kind of stack; then 12 and 20 DOF
//      over several random chains (--chains K: seeds 1…K, default 7), each chain's median and
//      the median over the chains: a chain's redundant joints drift with round-off, so one
//      chain's median can sit between a cluster of cycles without cut rounds and one with.
// Every figure is the median / p99 / p99.9 / max of steady_clock times of CycleSolver::step.

#include <tuple>

#include "cycle_harness.hpp"

using namespace vfix_bench;

int main(int argc, char** argv) {
  const int cycles = arg_int(argc, argv, "--cycles", 20000);
  const int nl_cycles = arg_int(argc, argv, "--nonlinear-cycles", 2000);
  const auto seed = static_cast<std::uint64_t>(arg_int(argc, argv, "--seed", 7));
  const int chains = arg_int(argc, argv, "--chains", 7);
  const std::string root = VFIX_SOURCE_DIR;

  const RetinalTask rt(root);
  const RobotModel& retinal = rt.robot;
  const VecX& q0 = rt.q0;
  const Task& task = rt.task;
  const Geometry& geo = rt.geo;

  const CycleConfig linear = config_in(SolveMode::linear);
  CycleConfig full = linear;
  full.lazy_rows = false;
  const CycleConfig exact = config_in(SolveMode::exact);
  const CycleConfig nonlinear = config_in(SolveMode::nonlinear);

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
  const RobotModel twelve = random_chain(12, seed);
  const RobotModel twenty = random_chain(20, seed);
  VecX q_three(3);
  q_three << 0.3, 0.6, -0.4;
  VecX q_panda(7);
  q_panda << 0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8;
  VecX q_twelve = VecX::Constant(12, 0.1);
  VecX q_twenty = VecX::Constant(20, 0.1);
  struct Row {
    const char* name;
    const RobotModel* model;
    VecX q;
  };
  for (const Row& r : {Row{"3 DOF three_link", &three, q_three}, Row{"6 DOF retinal", &retinal, q0},
                       Row{"7 DOF panda", &panda, q_panda}, Row{"12 DOF random chain", &twelve, q_twelve},
                       Row{"20 DOF random chain", &twenty, q_twenty}}) {
    const Task t = make_task(*r.model, r.q);
    const Geometry g = eye_geometry(t);
    const RunResult l = run(t, surgical_stack(g, 12, FixtureForm::linear), linear, cycles / 4);
    print_row(std::string(r.name) + ", linear", l, lin.cycle_us.median, "of 6-DOF linear");
    const RunResult e = run(t, surgical_stack(g, 12, FixtureForm::linear), exact, cycles / 4);
    print_row(std::string(r.name) + ", exact", e, ex.cycle_us.median, "of 6-DOF exact");
  }
  for (int dof : {12, 20})
    for (const auto& [name, config, reference] :
         {std::tuple{"linear", &linear, lin.cycle_us.median}, std::tuple{"exact", &exact, ex.cycle_us.median}}) {
      std::vector<double> medians;
      std::printf("%d DOF, %s, chains 1-%d:", dof, name, chains);
      for (int c = 1; c <= chains; ++c) {
        const RobotModel chain = random_chain(dof, static_cast<std::uint64_t>(c));
        const Task t = make_task(chain, VecX::Constant(dof, 0.1));
        const RunResult e = run(t, surgical_stack(eye_geometry(t), 12, FixtureForm::linear), *config, cycles / 4);
        medians.push_back(e.cycle_us.median);
        std::printf(" %.2f", e.cycle_us.median);
      }
      const double over_chains = stats_of(medians).median;
      std::printf("  median %.2f µs, %.2fx of 6-DOF %s\n", over_chains, over_chains / reference, name);
    }
  return 0;
}
