// One case of the cycle benchmarks, run alone and long, for a sampling profiler: this VM has no
// hardware counters, but perf's software clock samples wall time (docs/performance.md):
//
//   perf record -e cpu-clock -F 20000 build/release/bench/vfix_bench_one_case --case hold
//   perf report --no-children; perf annotate -s <symbol>
//
// Compare builds pinned to one CPU (taskset -c 0 …) and alternated: a VM's vCPUs can differ
// in speed by a third (docs/performance.md, "Which CPU").
//
//   build/release/bench/vfix_bench_one_case [--case pivot|dof|hold] [--linear] [--dof N]
//                                           [--seed S] [--cycles N] [--no-go N]
// Cases (as in vfix_bench_cycle and vfix_bench_cycle_growth):
//   pivot  the retinal robot pivoting about the port inside the eye (section 1 of the cycle bench),
//          with --no-go N inactive no-go planes about the eye (the growth bench, section 1);
//   dof    the same stack on a random chain of --dof revolute joints (default 20; section 3);
//   hold   pivot's stack and a 5 µm dot at the start tip under 150 µm RMS tremor (growth bench, 4).
// Exact mode unless --linear. Prints the median, mean and p99 of CycleSolver::step, the median
// of its solve stage (CycleResult::solve_time_s) and the QP iterations per cycle.

#include "cycle_harness.hpp"

using namespace vfix_bench;

namespace {

bool has_flag(int argc, char** argv, const std::string& flag) {
  for (int i = 1; i < argc; ++i)
    if (argv[i] == flag) return true;
  return false;
}

std::string arg_string(int argc, char** argv, const std::string& key, const std::string& fallback) {
  for (int i = 1; i + 1 < argc; ++i)
    if (argv[i] == key) return argv[i + 1];
  return fallback;
}

}  // namespace

int main(int argc, char** argv) {
  const int cycles = arg_int(argc, argv, "--cycles", 100000);
  const std::string which = arg_string(argc, argv, "--case", "pivot");
  const CycleConfig config = config_in(has_flag(argc, argv, "--linear") ? SolveMode::linear : SolveMode::exact);
  const RetinalTask rt(VFIX_SOURCE_DIR);
  RunResult r;
  if (which == "pivot") {
    auto f = surgical_stack(rt.geo, 12, FixtureForm::linear);
    add_no_go_planes(f, rt.geo.eye_center, rt.geo.eye_radius - rt.geo.eye_margin + 5e-4,
                     arg_int(argc, argv, "--no-go", 0));
    r = run(rt.task, std::move(f), config, cycles);
  } else if (which == "dof") {
    const auto seed = static_cast<std::uint64_t>(arg_int(argc, argv, "--seed", 7));
    const RobotModel chain = random_chain(arg_int(argc, argv, "--dof", 20), seed);
    const Task t = make_task(chain, VecX::Constant(chain.dof(), 0.1));
    r = run(t, surgical_stack(eye_geometry(t), 12, FixtureForm::linear), config, cycles);
  } else if (which == "hold") {
    auto f = surgical_stack(rt.geo, 12, FixtureForm::linear);
    FixtureOptions o;
    o.label = "dot";
    f.push_back(std::make_unique<DotFixture>(rt.task.tip0, 5e-6, o));
    r = run(rt.task, std::move(f), config, cycles, tremor_about(rt.task, 1.5e-4, config.dt));
  } else {
    std::fprintf(stderr, "unknown --case '%s' (pivot, dof, hold)\n", which.c_str());
    return 2;
  }
  std::printf(
      "%s, %s: %d cycles, median %.3f us, mean %.3f us, p99 %.3f us, solve stage median %.3f us, QP iterations "
      "per cycle %.2f\n",
      which.c_str(), to_string(config.mode).data(), cycles, r.cycle_us.median, r.cycle_us.mean, r.cycle_us.p99,
      r.solve_us.median, r.mean_iterations);
  return 0;
}
