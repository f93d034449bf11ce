// The randomized safety-property runner: the run over the cases and its summary.
// See property.hpp for the promise and docs/reliability.md for how to run it.
#include "property.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <exception>
#include <fstream>
#include <iomanip>
#include <memory>
#include <ostream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "case_generation.hpp"
#include "report_format.hpp"
#include "vfix/problem/allowance.hpp"
#include "vfix/solvers/qp_json.hpp"

namespace vfix::reliability {

const char* to_string(ViolationKind k) noexcept {
  switch (k) {
    case ViolationKind::non_finite_command:
      return "non_finite_command";
    case ViolationKind::wrong_size:
      return "wrong_size";
    case ViolationKind::increment_limit:
      return "increment_limit";
    case ViolationKind::position_limit:
      return "position_limit";
    case ViolationKind::step_norm:
      return "step_norm";
    case ViolationKind::hard_fixture:
      return "hard_fixture";
    case ViolationKind::dead_band:
      return "dead_band";
    case ViolationKind::hold_moves:
      return "hold_moves";
    case ViolationKind::hold_without_reason:
      return "hold_without_reason";
    case ViolationKind::accepted_bad_input:
      return "accepted_bad_input";
    case ViolationKind::residual_report:
      return "residual_report";
    case ViolationKind::setup_error:
      return "setup_error";
  }
  return "unknown";
}

namespace {

double percentile(std::vector<float>& v, double p) {
  if (v.empty()) return 0.0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

/// One cycle's outcome as a line of the golden record (RunnerOptions::golden_path).
void write_golden_line(std::ostream& os, std::int64_t case_index, int cycle, const CycleResult& r) {
  os << case_index << ' ' << cycle << ' ' << vfix::to_string(r.status) << ' ' << vfix::to_string(r.qp_status) << ' '
     << r.failed_fixture << ' ' << r.rounds << ' ' << r.rows << ' ' << r.solves << ' ' << r.corrections << ' '
     << r.halvings << ' ' << r.qp_iterations << " c";
  for (int w : r.conflicting) os << ' ' << w;
  os << " dq";
  for (Eigen::Index k = 0; k < r.dq.size(); ++k) os << ' ' << r.dq[k];
  os << " res";
  for (double v : r.residuals) os << ' ' << v;
  os << '\n';
}

RunSummary run_cases(const RunnerOptions& opt, std::ostream& log) {
  RunSummary sum;
  const RobotPool pool = load_pool(opt.data_dir);
  std::vector<float> step_us;
  step_us.reserve(static_cast<std::size_t>(std::min<std::int64_t>(opt.count, 2'000'000) * 4));
  std::vector<Violation> found;
  auto keep = [&](std::vector<Violation>& v) {
    for (Violation& x : v) {
      ++sum.violation_count;
      if (static_cast<int>(sum.violations.size()) < opt.max_reports) sum.violations.push_back(std::move(x));
    }
    v.clear();
  };
  std::ofstream golden;
  if (!opt.golden_path.empty()) {
    golden.open(opt.golden_path);
    if (!golden) throw std::runtime_error("cannot write " + opt.golden_path);
    golden << std::setprecision(17);
  }
  const auto t0 = std::chrono::steady_clock::now();
  for (std::int64_t ci = opt.first; ci < opt.first + opt.count; ++ci) {
    Rng rng(opt.seed, static_cast<std::uint64_t>(ci));
    ++sum.cases;
    // Robot.
    const double rk = rng.u01();
    const int kind = rk < 0.25 ? kRetinal : (rk < 0.4 ? kThreeLink : (rk < 0.6 ? kPanda : kRandomChain));
    ++sum.robots[static_cast<std::size_t>(kind)];
    std::unique_ptr<RobotModel> model;
    try {
      model = std::make_unique<RobotModel>(kind == kRandomChain ? random_chain(rng)
                                                                : pool.shipped[static_cast<std::size_t>(kind)]);
    } catch (const std::exception& e) {
      found.push_back({ci, -1, ViolationKind::setup_error, std::string("random chain rejected: ") + e.what()});
      keep(found);
      continue;
    }
    const int n = model->dof();
    std::string q_how;
    VecX q = start_state(*model, rng, q_how);
    const CycleConfig cfg = random_config(rng, *model, opt.nonlinear);
    ++sum.modes[static_cast<std::size_t>(cfg.mode)];

    // Tool state at the start (as the solver defines it), to place the fixtures.
    ToolState s0(n);
    {
      KinematicsWorkspace ws(*model);
      forward_kinematics(*model, ws, q);
      const int tl = cfg.tip_link < 0 ? static_cast<int>(model->links().size()) - 1 : cfg.tip_link;
      s0.tip = ws.link_pose(tl) * cfg.tip_point;
      s0.axis = ws.link_pose(tl).linear() * cfg.tool_axis.normalized();
    }
    std::vector<Built> built;
    bool conflict = false;
    try {
      if (rng.chance(0.12)) {
        conflict = true;
        ++sum.conflict_cases;
        conflicting_stack(rng, s0, built);
      }
      const double fr = rng.u01();
      const int extra = fr < 0.05 ? 0 : (fr < 0.4 ? 1 : (fr < 0.7 ? 2 : (fr < 0.9 ? 3 : rng.pick(4, 5))));
      for (int i = 0; i < extra; ++i) {
        const int type = rng.pick(0, 7);
        const bool hard = rng.chance(0.85);
        built.push_back(random_fixture(rng, type, s0, numbered("f", static_cast<long long>(i)), hard));
      }
    } catch (const std::exception& e) {
      found.push_back(
          {ci, -1, ViolationKind::setup_error, std::string("fixture rejected valid parameters: ") + e.what()});
      keep(found);
      continue;
    }
    sum.fixtures += static_cast<std::int64_t>(built.size());
    if (opt.verbose) {
      log << "case " << ci << ": robot " << robot_name(kind) << " (dof " << n << "), q " << q_how << " = ["
          << q.transpose() << "]\n  mode " << static_cast<int>(cfg.mode) << " dt " << cfg.dt << " weights "
          << cfg.position_weight << '/' << cfg.orientation_weight << " damping " << cfg.damping << " velocity_scale "
          << cfg.velocity_scale << " step_norm_max " << cfg.step_norm_max << " dead_band " << cfg.dead_band
          << " tip_link " << cfg.tip_link << " tip_point " << fmt(cfg.tip_point) << " tool_axis " << fmt(cfg.tool_axis)
          << " lazy " << cfg.lazy_rows << " warm " << cfg.warm_start << " exact_tol " << cfg.exact_tolerance
          << " rounds " << cfg.exact_max_rounds << '/' << cfg.max_rounds << "\n  tip " << fmt(s0.tip) << " axis "
          << fmt(s0.axis) << '\n';
      for (const Built& b : built) log << "  " << b.description << '\n';
    }
    std::vector<std::unique_ptr<Fixture>> fixtures;
    for (Built& b : built) fixtures.push_back(std::move(b.fixture));
    std::unique_ptr<CycleSolver> solver;
    try {
      solver = std::make_unique<CycleSolver>(*model, std::move(fixtures), cfg);
    } catch (const std::exception& e) {
      found.push_back(
          {ci, -1, ViolationKind::setup_error, std::string("CycleSolver rejected a valid case: ") + e.what()});
      keep(found);
      continue;
    }
    CycleChecker checker(*solver);
    std::vector<ConstraintBlock> scratch(8, ConstraintBlock(n));
    ToolState s(n);
    // 1–3 episodes of 1–6 cycles on the same solver (its warm-start memory carried over): the
    // first from the drawn state, the others from a jump (a perturbed or a new state, as
    // after a re-activation or a phase switch).
    const VecX q_start = q;
    const int episodes = rng.pick(1, 3);
    int cycles = 0;
    for (int e = 0; e < episodes; ++e) cycles += rng.pick(1, 6);
    int next_episode = 0;
    for (int c = 0; c < cycles; ++c) {
      if (c == next_episode) {
        if (c > 0) {
          if (rng.chance(0.3)) {
            q = start_state(*model, rng, q_how);
          } else {
            q = q_start;
            const double scale = rng.log_uni(1e-9, 1e-1);
            for (int k = 0; k < n; ++k) q[k] += rng.uni(-1.0, 1.0) * scale;
            q_how = "q0 perturbed by " + fmt(scale);
          }
          if (opt.verbose) log << "  episode from " << q_how << " = [" << q.transpose() << "]\n";
        }
        next_episode = c + rng.pick(1, 6);
      }
      bool input_valid = true;
      std::string in_how;
      const OperatorInput in = random_input(rng, input_valid, in_how);
      // Occasionally a corrupted joint state.
      VecX qc = q;
      std::string q_bad;
      if (rng.chance(0.04)) {
        const double b = rng.u01();
        if (b < 0.4) {
          qc[rng.pick(0, n - 1)] = kNan;
          q_bad = "q with a NaN";
        } else if (b < 0.8) {
          qc[rng.pick(0, n - 1)] = rng.sign() * kInf;
          q_bad = "q with an Inf";
        } else {
          qc = VecX::Zero(rng.chance(0.5) ? n + 1 : std::max(0, n - 1 - rng.pick(0, 1)));
          q_bad = "q of size " + std::to_string(qc.size());
        }
        input_valid = false;
      }
      if (!input_valid) ++sum.bad_inputs;
      bool feasible = false;
      if (input_valid && !conflict) {
        checker.tool_state(q, s);
        feasible = zero_step_feasible(*solver, s, q, scratch);
      }
      const auto ts = std::chrono::steady_clock::now();
      const CycleResult& r = solver->step(qc, in);
      const auto te = std::chrono::steady_clock::now();
      step_us.push_back(static_cast<float>(std::chrono::duration<double, std::micro>(te - ts).count()));
      ++sum.cycles;
      ++sum.statuses[static_cast<std::size_t>(r.status)];
      if (feasible) {
        ++sum.feasible_cycles;
        if (is_hold(r.status) && r.status != CycleStatus::dead_band) {
          ++sum.feasible_holds[static_cast<std::size_t>(r.status)];
          const std::string cause = std::string(vfix::to_string(r.status)) + "/qp " +
                                    std::string(vfix::to_string(r.qp_status)) + "/" +
                                    std::string(vfix::to_string(cfg.mode)) + "/input " + in_how;
          if ((r.status == CycleStatus::infeasible || r.status == CycleStatus::solver_failure) &&
              !opt.dump_dir.empty()) {
            const std::string path =
                opt.dump_dir + "/" + numbered("case", static_cast<long long>(ci)) + numbered("_cycle", c) + ".json";
            try {
              write_qp_json(path, solver->last_problem());
              if (opt.verbose) log << "  (QP written to " << path << ")\n";
            } catch (const std::exception& e) {
              log << "  could not write " << path << ": " << e.what() << '\n';
            }
          }
          sum.feasible_hold_what.add(hold_cause(*solver, r), ci);
          auto it = sum.feasible_hold_causes.find(cause);
          if (it == sum.feasible_hold_causes.end())
            sum.feasible_hold_causes.emplace(cause, std::make_pair(std::int64_t{1}, ci));
          else
            ++it->second.first;
        }
      }
      if (golden.is_open()) write_golden_line(golden, ci, c, r);
      // The promise is checked at the true state q (a corrupted qc must give invalid_input).
      checker.check(q, input_valid, r, ci, c, found, sum.stats);
      if (opt.verbose) {
        log << "  cycle " << c << ": input " << in_how << (q_bad.empty() ? "" : ", " + q_bad) << " -> "
            << vfix::to_string(r.status) << " |dq| " << r.dq.norm() << " qp " << vfix::to_string(r.qp_status)
            << " rounds " << r.rounds << " rows " << r.rows;
        if (!r.conflicting.empty()) {
          log << " conflicting";
          for (int w : r.conflicting) log << ' ' << w;
        }
        if (r.status == CycleStatus::verification_failed) log << " failed_fixture " << r.failed_fixture;
        if (is_hold(r.status)) log << " corrections " << r.corrections << " halvings " << r.halvings;
        log << (feasible ? " (zero step feasible)" : "") << '\n';
        for (const Violation& v : found) log << "    VIOLATION " << to_string(v.kind) << ": " << v.detail << '\n';
      }
      keep(found);
      if (r.status == CycleStatus::ok && r.dq.size() == n && r.dq.allFinite()) q += r.dq;
    }
  }
  sum.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!step_us.empty()) {
    sum.step_median_us = percentile(step_us, 0.5);
    sum.step_p99_us = percentile(step_us, 0.99);
    sum.step_max_us = *std::max_element(step_us.begin(), step_us.end());
  }
  return sum;
}

void print_summary(const RunnerOptions& opt, const RunSummary& s, std::ostream& os) {
  static const CycleStatus all[] = {CycleStatus::not_run,
                                    CycleStatus::ok,
                                    CycleStatus::dead_band,
                                    CycleStatus::infeasible,
                                    CycleStatus::verification_failed,
                                    CycleStatus::solver_failure,
                                    CycleStatus::invalid_input};
  os << "vfix property runner: seed " << opt.seed << ", cases " << s.cases << " (first " << opt.first << "), cycles "
     << s.cycles << ", time " << fmt(s.time_s) << " s\n";
  os << "  robots:";
  for (int k = 0; k < 4; ++k) os << ' ' << robot_name(k) << ' ' << s.robots[static_cast<std::size_t>(k)];
  os << "\n  modes: linear " << s.modes[0] << ", nonlinear " << s.modes[1] << ", exact " << s.modes[2] << "; fixtures "
     << s.fixtures << ", conflicting stacks " << s.conflict_cases << ", cycles with NaN/Inf/wrong-size input "
     << s.bad_inputs << '\n';
  os << "  statuses:";
  for (CycleStatus st : all) os << ' ' << vfix::to_string(st) << ' ' << s.statuses[static_cast<std::size_t>(st)];
  os << "\n  hard-fixture checks " << s.stats.hard_checks << ", worst margin (residual - bound, <= 0 is safe) "
     << fmt(s.stats.worst_margin);
  if (s.stats.worst_margin_case >= 0)
    os << " (case " << s.stats.worst_margin_case << " cycle " << s.stats.worst_margin_cycle << ", "
       << s.stats.worst_margin_what << ')';
  os << '\n';
  if (s.stats.worst_satisfied_residual > -1e299)
    os << "  worst true residual of a hard fixture satisfied at the start: " << fmt(s.stats.worst_satisfied_residual)
       << " (allowance there " << fmt(s.stats.worst_satisfied_allowance) << ", " << s.stats.worst_satisfied_what
       << ")\n";
  os << "  cycles where the zero step was feasible " << s.feasible_cycles << ", of which held:";
  for (CycleStatus st : all)
    if (s.feasible_holds[static_cast<std::size_t>(st)] > 0)
      os << ' ' << vfix::to_string(st) << ' ' << s.feasible_holds[static_cast<std::size_t>(st)];
  for (const auto& [cause, n_first] : s.feasible_hold_causes)
    os << "\n    " << cause << ": " << n_first.first << " (first: case " << n_first.second << ')';
  if (!s.feasible_hold_what.empty()) {
    os << "\n  the same holds by what failed (status/mode/fixture or limit/corrections/halvings):\n";
    s.feasible_hold_what.print(os);
  } else {
    os << '\n';
  }
  os << "  step() time: median " << fmt(s.step_median_us) << " us, p99 " << fmt(s.step_p99_us) << " us, max "
     << fmt(s.step_max_us) << " us\n";
  os << "  violations: " << s.violation_count << '\n';
  for (const Violation& v : s.violations)
    os << "  VIOLATION case " << v.case_index << " cycle " << v.cycle << ": " << to_string(v.kind) << ": " << v.detail
       << "\n    replay: vfix_property_runner --seed " << opt.seed << " --case " << v.case_index << '\n';
  if (s.violation_count > static_cast<std::int64_t>(s.violations.size()))
    os << "  (" << s.violation_count - static_cast<std::int64_t>(s.violations.size()) << " more not shown)\n";
}

}  // namespace vfix::reliability
