// vfix run SCENARIO.yaml [--out TRAJ.csv] [--json] [--quiet]
//
// Runs a scenario (docs/scenario-format.md) on the loopback driver with a simulated clock, as
// fast as the machine allows: one CycleSolver per phase, the Controller switching between
// them. Writes the trajectory CSV, then prints a summary table (or, with --json, the summary
// object of the CLI contract). Exit 0 when the run completed, 2 for bad input.
//
// What the CSV and the summary report is measured here, independently of the solver: after
// every cycle the tool state at the joint positions of the row (the set-point written, or the
// measured position when nothing was written) is computed by forward kinematics and each
// fixture of the phase evaluates its true, nonlinear residual there.
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <numbers>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "commands.hpp"
#include "vfix/control/controller.hpp"
#include "vfix/control/operator_input.hpp"
#include "vfix/hardware/loopback_driver.hpp"
#include "vfix/io/scenario.hpp"
#include "vfix/kinematics/kinematics.hpp"

namespace vfix::tool {
namespace {

/// Buffered CSV output with shortest round-trip number formatting.
class CsvWriter {
 public:
  explicit CsvWriter(const std::string& path) : path_(path), file_(std::fopen(path.c_str(), "w")) {
    if (!file_) throw UsageError("--out: cannot write '" + path + "'");
    buffer_.reserve(1 << 16);
  }
  ~CsvWriter() {
    if (file_) std::fclose(file_);
  }
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  void text(std::string_view s) {
    sep();
    buffer_.append(s);
  }
  void number(double v) {
    sep();
    if (!std::isfinite(v)) {
      buffer_.append(std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf"));
      return;
    }
    char tmp[32];
    const auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
    buffer_.append(tmp, r.ptr);
  }
  void integer(long long v) {
    sep();
    char tmp[24];
    const auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
    buffer_.append(tmp, r.ptr);
  }
  void empty() { sep(); }
  void end_row() {
    buffer_.push_back('\n');
    first_ = true;
    if (buffer_.size() > (1 << 15)) flush();
  }
  void close() {
    flush();
    if (std::fclose(file_) != 0) {
      file_ = nullptr;
      throw UsageError("--out: error writing '" + path_ + "'");
    }
    file_ = nullptr;
  }

 private:
  void sep() {
    if (!first_) buffer_.push_back(',');
    first_ = false;
  }
  void flush() {
    if (!buffer_.empty() && std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size())
      throw UsageError("--out: error writing '" + path_ + "'");
    buffer_.clear();
  }
  std::string path_;
  std::FILE* file_;
  std::string buffer_;
  bool first_ = true;
};

/// Tool state (tip, axis, rotation, Jacobian) at q, as the cycle computes it.
class ToolStateProbe {
 public:
  ToolStateProbe(const RobotModel& model, const CycleConfig& cfg)
      : model_(model), ws_(model), state_(model.dof()),
        link_(cfg.tip_link >= 0 ? cfg.tip_link : static_cast<int>(model.links().size()) - 1),
        point_(cfg.tip_point), axis_(cfg.tool_axis.normalized()) {}
  const ToolState& at(const VecX& q) {
    forward_kinematics(model_, ws_, q);
    const Pose& pose = ws_.link_pose(link_);
    state_.tip = pose * point_;
    state_.rotation = pose.linear();
    state_.axis = (pose.linear() * axis_).normalized();
    point_jacobian(model_, ws_, link_, point_, state_.jacobian);
    return state_;
  }

 private:
  const RobotModel& model_;
  KinematicsWorkspace ws_;
  ToolState state_;
  int link_;
  Vec3 point_, axis_;
};

/// Unit of a fixture's residual, for the human summary: angles for direction and spin.
bool angular(FixtureType t) { return t == FixtureType::direction || t == FixtureType::spin; }

/// RMS of ‖x_k − trend_k‖ after removing the least-squares straight line of each axis (so
/// that a steady motion is not counted as tremor).
double detrended_rms(const std::vector<Vec3>& x) {
  const std::size_t n = x.size();
  if (n < 3) return 0.0;
  const double tm = 0.5 * static_cast<double>(n - 1);
  double stt = 0.0;
  Vec3 mean = Vec3::Zero(), sxt = Vec3::Zero();
  for (std::size_t k = 0; k < n; ++k) mean += x[k];
  mean /= static_cast<double>(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) - tm;
    stt += t * t;
    sxt += t * (x[k] - mean);
  }
  const Vec3 slope = sxt / stt;
  double sum = 0.0;
  for (std::size_t k = 0; k < n; ++k) sum += (x[k] - mean - slope * (static_cast<double>(k) - tm)).squaredNorm();
  return std::sqrt(sum / static_cast<double>(n));
}

/// How far past its tolerance a hard fixture's true residual may go by design of the form in
/// use: in linear mode the polyhedron of a ball reaches r/cos θ (θ the facets' coverage angle)
/// unless conservative; in exact mode the cutting planes stop at r·(1 + exact_tolerance).
/// The problem layer's verification allows the same.
double form_allowance(const Fixture& f, const ToolState& s, const CycleConfig& cfg, int dof) {
  std::vector<ConstraintBlock> blocks(static_cast<std::size_t>(f.block_count()), ConstraintBlock(dof));
  f.linearize(s, blocks);
  double allow = 0.0;
  for (const auto& b : blocks) {
    if (b.shape != BlockShape::ball && b.shape != BlockShape::shell) continue;
    const double r = std::max(b.radius, 0.0);
    if (cfg.mode == SolveMode::linear && b.facets != nullptr && !b.conservative)
      allow = std::max(allow, r * (1.0 / std::cos(b.facets->coverage_angle) - 1.0));
    else if (cfg.mode == SolveMode::exact)
      allow = std::max(allow, r * cfg.exact_tolerance);
  }
  return allow;
}

struct FixtureSummary {
  std::string label;
  FixtureType type;
  bool hard = true;
  double allowance = 0.0;  // [m or rad], see form_allowance
  double max_residual = -std::numeric_limits<double>::infinity();
  double initial_residual = 0.0;  // at the phase start, before its first cycle
  double final_residual = 0.0;    // after its last cycle
};

struct PhaseSummary {
  std::string name;
  std::int64_t cycles = 0;
  std::map<std::string, std::int64_t> status_counts;
  std::vector<FixtureSummary> fixtures;
  bool tremor = false;
  double tremor_input_rms = 0.0;  // [m]
  double tremor_tip_rms = 0.0;    // [m]
  std::int64_t hard_violations = 0;
};

std::string micro(double metres, bool is_angle) {
  char buf[64];
  if (is_angle) std::snprintf(buf, sizeof buf, "%.4g°", metres * 180.0 / std::numbers::pi);
  else std::snprintf(buf, sizeof buf, "%.4g µm", metres * 1e6);
  return buf;
}

void progress(std::int64_t done, std::int64_t total, const std::string& phase) {
  const int width = 30;
  const int filled = total > 0 ? static_cast<int>(width * done / total) : width;
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(width, ' ');
  std::fprintf(stderr, "\r[%s] %3d%%  %-20s", bar.c_str(), total > 0 ? static_cast<int>(100 * done / total) : 100,
               phase.c_str());
  std::fflush(stderr);
}

nlohmann::json timing_json(const TimingStats& s) {
  return {{"median", s.median * 1e6}, {"p99", s.p99 * 1e6}, {"p999", s.p999 * 1e6}, {"max", s.max * 1e6},
          {"mean", s.mean * 1e6}, {"count", s.count}};
}

}  // namespace

int cmd_run(const ArgList& args) {
  const Args a(args, {"out"}, {"json", "quiet"});
  if (a.positional().size() != 1)
    throw UsageError("expected one scenario file: vfix run SCENARIO.yaml [--out TRAJ.csv] [--json] [--quiet]");
  const bool json = a.flag("json"), quiet = a.flag("quiet");
  const auto wall0 = std::chrono::steady_clock::now();

  // ---- setup: everything that can be wrong is found here, before the first cycle ----
  const Scenario s = load_scenario(a.positional()[0]);
  const RobotModel model = load_robot(s);
  const VecX q0 = initial_positions(s, model);
  const CycleConfig cfg = make_cycle_config(s);
  const double dt = cfg.dt;

  std::vector<CycleSolver> solvers;
  std::vector<OperatorInputGenerator> inputs;
  solvers.reserve(s.phases.size());
  inputs.reserve(s.phases.size());
  for (const auto& phase : s.phases) {
    try {
      solvers.emplace_back(model, make_fixtures(s, phase), cfg);
    } catch (const ScenarioError&) {
      throw;
    } catch (const std::invalid_argument& e) {
      throw ScenarioError(s.file + ": " + phase.key_path + ": " + e.what());
    }
    try {
      inputs.emplace_back(phase.input, dt);
    } catch (const std::invalid_argument& e) {
      throw ScenarioError(s.file + ": " + phase.key_path + ".input: " + e.what());
    }
  }

  const std::int64_t total = s.total_cycles();
  LoopbackSettings ls = s.driver.loopback;
  ls.record_capacity = 0;
  std::optional<LoopbackDriver> driver;
  try {
    driver.emplace(q0, ls);
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(s.file + ": driver: " + e.what());
  }
  SimulatedClock clock;
  ControllerSettings cs = make_controller_settings(s);
  cs.timing_capacity = static_cast<int>(std::min<std::int64_t>(total, 50'000'000));
  std::optional<Controller> ctl;
  try {
    ctl.emplace(*driver, clock, solvers.front(), cs);
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(s.file + ": control: " + e.what());
  }

  // Residual columns: the union of the phases' labels, in order of first appearance.
  std::vector<std::string> labels;
  std::vector<std::vector<int>> column_of(s.phases.size());  // per phase, fixture → column
  for (std::size_t p = 0; p < s.phases.size(); ++p) {
    for (const auto& f : s.phases[p].fixtures) {
      auto it = std::find(labels.begin(), labels.end(), f.options.label);
      if (it == labels.end()) it = labels.insert(labels.end(), f.options.label);
      column_of[p].push_back(static_cast<int>(it - labels.begin()));
    }
  }

  std::optional<CsvWriter> csv;
  if (auto out = a.value("out")) {
    csv.emplace(*out);
    for (const char* c : {"cycle", "t", "phase", "status"}) csv->text(c);
    for (int k = 0; k < model.dof(); ++k) csv->text("q_" + model.joint(k).name);
    for (const char* c : {"tip_x", "tip_y", "tip_z", "axis_x", "axis_y", "axis_z", "solve_us", "cycle_us",
                          "qp_iterations", "in_dx", "in_dy", "in_dz", "in_rx", "in_ry", "in_rz", "tremor_x",
                          "tremor_y", "tremor_z"})
      csv->text(c);
    for (const auto& l : labels) csv->text("res_" + l);
    csv->end_row();
  }

  // ---- the run ----
  const bool show_progress = !quiet && !json && isatty(STDERR_FILENO);
  ToolStateProbe probe(model, cfg);
  ctl->start();
  const double slack = cfg.verify_tolerance + cfg.second_order_tolerance;
  std::vector<PhaseSummary> summaries;
  std::vector<double> residual_row(labels.size());
  std::vector<bool> residual_set(labels.size());
  VecX q_row = q0;
  ToolState current = probe.at(q0);  // the tool before the next cycle (what the input sees)
  std::int64_t cycle = 0;
  std::int64_t progress_step = std::max<std::int64_t>(1, total / 200);

  for (std::size_t p = 0; p < s.phases.size(); ++p) {
    const PhaseSpec& phase = s.phases[p];
    if (p > 0) ctl->set_cycle_solver(&solvers[p]);
    CycleSolver& solver = solvers[p];
    OperatorInputGenerator& gen = inputs[p];
    gen.start(current);

    PhaseSummary sum;
    sum.name = phase.name;
    sum.cycles = phase.cycles;
    sum.tremor = gen.has_tremor();
    const int nf = solver.fixture_count();
    std::vector<double> before(static_cast<std::size_t>(nf));
    for (int i = 0; i < nf; ++i) {
      const auto& spec = phase.fixtures[static_cast<std::size_t>(i)];
      sum.fixtures.push_back({spec.options.label, spec.type, spec.options.role == FixtureRole::hard,
                              form_allowance(solver.fixture(i), current, cfg, model.dof()),
                              -std::numeric_limits<double>::infinity()});
      before[static_cast<std::size_t>(i)] = solver.fixture(i).residual(current);
      sum.fixtures.back().initial_residual = before[static_cast<std::size_t>(i)];
    }
    std::vector<Vec3> tip_track, tremor_track;
    if (sum.tremor) {
      tip_track.reserve(static_cast<std::size_t>(phase.cycles));
      tremor_track.reserve(static_cast<std::size_t>(phase.cycles));
    }

    for (std::int64_t k = 0; k < phase.cycles; ++k, ++cycle) {
      const double t = std::max(ctl->next_cycle_time(), clock.now());
      const OperatorInput in = gen.next(current);
      const CycleTelemetry& tel = ctl->cycle(in, t);

      // The joints after the cycle: the set-point written, else the measured position.
      if (tel.wrote) q_row = tel.command;
      else if (tel.measured.allFinite()) q_row = tel.measured;
      current = probe.at(q_row);

      ++sum.status_counts[std::string(to_string(tel.status))];
      std::fill(residual_set.begin(), residual_set.end(), false);
      bool violated = false;
      for (int i = 0; i < nf; ++i) {
        const double r = solver.fixture(i).residual(current);
        auto& fs = sum.fixtures[static_cast<std::size_t>(i)];
        fs.max_residual = std::max(fs.max_residual, r);
        fs.final_residual = r;
        double& prev = before[static_cast<std::size_t>(i)];
        // A hard fixture is broken when it is violated beyond what its form allows and the
        // cycle let the violation grow (a violated fixture being brought back is recovering).
        if (fs.hard && r > fs.allowance + slack && r > prev + slack) violated = true;
        prev = r;
        const auto col = static_cast<std::size_t>(column_of[p][static_cast<std::size_t>(i)]);
        residual_row[col] = r;
        residual_set[col] = true;
      }
      if (violated) ++sum.hard_violations;
      if (sum.tremor) {
        tip_track.push_back(current.tip);
        tremor_track.push_back(gen.tremor_position());
      }

      if (csv) {
        csv->integer(cycle);
        csv->number(tel.time_s);
        csv->text(phase.name);
        csv->text(to_string(tel.status));
        for (int j = 0; j < model.dof(); ++j) csv->number(q_row[j]);
        for (int j = 0; j < 3; ++j) csv->number(current.tip[j]);
        for (int j = 0; j < 3; ++j) csv->number(current.axis[j]);
        csv->number(tel.solve_time_s * 1e6);
        csv->number(tel.cycle_time_s * 1e6);
        csv->integer(tel.qp_iterations);
        for (int j = 0; j < 3; ++j) csv->number(in.linear[j]);
        for (int j = 0; j < 3; ++j) csv->number(in.angular[j]);
        const Vec3 tr = gen.tremor_position();
        for (int j = 0; j < 3; ++j) csv->number(tr[j]);
        for (std::size_t c = 0; c < labels.size(); ++c) {
          if (residual_set[c]) csv->number(residual_row[c]);
          else csv->empty();
        }
        csv->end_row();
      }
      if (show_progress && cycle % progress_step == 0) progress(cycle, total, phase.name);
    }
    if (sum.tremor) {
      sum.tremor_input_rms = detrended_rms(tremor_track);
      sum.tremor_tip_rms = detrended_rms(tip_track);
    }
    summaries.push_back(std::move(sum));
  }
  if (show_progress) {
    progress(total, total, "done");
    std::fputc('\n', stderr);
  }
  if (csv) csv->close();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  // ---- summary ----
  const TimingStats solve = ctl->solve_times().stats();
  const TimingStats whole = ctl->cycle_times().stats();
  const ControllerCounters& cnt = ctl->counters();
  std::int64_t violations = 0, solver_failures = 0;
  for (const auto& ps : summaries) {
    violations += ps.hard_violations;
    for (const char* st : {"solver_failure", "verification_failed"})
      if (auto it = ps.status_counts.find(st); it != ps.status_counts.end()) solver_failures += it->second;
  }
  const bool completed = cnt.cycles == total;

  if (json) {
    nlohmann::json j;
    j["ok"] = completed && violations == 0 && solver_failures == 0;
    j["completed"] = completed;
    j["scenario"] = s.file;
    j["cycles"] = cnt.cycles;
    j["duration_s"] = static_cast<double>(total) * dt;
    j["rate_hz"] = s.control.rate_hz;
    j["hard_violations"] = violations;
    j["solver_failures"] = solver_failures;
    nlohmann::json phases = nlohmann::json::array();
    for (const auto& ps : summaries) {
      nlohmann::json pj;
      pj["name"] = ps.name;
      pj["cycles"] = ps.cycles;
      pj["max_residual"] = nlohmann::json::object();
      pj["initial_residual"] = nlohmann::json::object();
      pj["final_residual"] = nlohmann::json::object();
      for (const auto& f : ps.fixtures) {
        pj["max_residual"][f.label] = f.max_residual;
        pj["initial_residual"][f.label] = f.initial_residual;
        pj["final_residual"][f.label] = f.final_residual;
      }
      pj["status_counts"] = nlohmann::json::object();
      for (const auto& [k, v] : ps.status_counts) pj["status_counts"][k] = v;
      pj["hard_violations"] = ps.hard_violations;
      if (ps.tremor) {
        pj["tremor"] = {{"input_rms", ps.tremor_input_rms},
                        {"tip_rms", ps.tremor_tip_rms},
                        {"attenuation_db", ps.tremor_tip_rms > 0.0
                                               ? nlohmann::json(20.0 * std::log10(ps.tremor_input_rms / ps.tremor_tip_rms))
                                               : nlohmann::json(nullptr)}};
      }
      phases.push_back(std::move(pj));
    }
    j["phases"] = std::move(phases);
    j["solve_us"] = timing_json(solve);
    j["cycle_us"] = timing_json(whole);
    j["counters"] = {{"writes", cnt.writes},           {"motion", cnt.motion},
                     {"holds", cnt.holds},             {"silent", cnt.silent},
                     {"stale_input", cnt.stale_input}, {"stale_state", cnt.stale_state},
                     {"rejected", cnt.rejected},       {"failures", cnt.failures},
                     {"read_errors", cnt.read_errors}, {"write_errors", cnt.write_errors},
                     {"dropped_commands", driver->dropped_commands()},
                     {"stalled_commands", driver->stalled_commands()}};
    j["wall_s"] = wall_s;
    std::cout << j.dump() << "\n";
    return 0;
  }
  if (quiet) return 0;

  std::printf("vfix run %s: %lld cycles (%.3f s simulated at %g Hz) in %.2f s\n", s.file.c_str(),
              static_cast<long long>(cnt.cycles), static_cast<double>(total) * dt, s.control.rate_hz, wall_s);
  std::printf("%-16s %8s  %-28s %s\n", "phase", "cycles", "status", "largest residual per fixture (<= 0: satisfied)");
  for (const auto& ps : summaries) {
    std::string status;
    for (const auto& [k, v] : ps.status_counts) status += (status.empty() ? "" : " ") + k + " " + std::to_string(v);
    std::string res;
    for (const auto& f : ps.fixtures) {
      res += (res.empty() ? "" : ", ") + f.label + (f.hard ? "" : " (soft)") + " " + micro(f.max_residual, angular(f.type));
      // A fixture violated when the phase began was being brought back: say where it ended.
      if (f.initial_residual > f.allowance + slack)
        res += " (violated at the start: " + micro(f.initial_residual, angular(f.type)) + ", at the end " +
               micro(f.final_residual, angular(f.type)) + ")";
    }
    if (res.empty()) res = "(no fixtures)";
    std::printf("%-16s %8lld  %-28s %s\n", ps.name.c_str(), static_cast<long long>(ps.cycles), status.c_str(), res.c_str());
    if (ps.tremor) {
      const double db = ps.tremor_tip_rms > 0.0 ? 20.0 * std::log10(ps.tremor_input_rms / ps.tremor_tip_rms) : INFINITY;
      std::printf("%-16s %8s  tremor: input %.1f µm RMS, tip %.2f µm RMS (%.1f dB below)\n", "", "",
                  ps.tremor_input_rms * 1e6, ps.tremor_tip_rms * 1e6, db);
    }
  }
  std::printf("hard-fixture violations that grew: %lld%s\n", static_cast<long long>(violations),
              violations == 0 ? " (every hard fixture held or was being recovered)" : "");
  if (solver_failures > 0)
    std::printf("cycles the solver could not solve or verify (held still): %lld\n",
                static_cast<long long>(solver_failures));
  std::printf("solve time  [µs]: median %.2f  p99 %.2f  p99.9 %.2f  max %.2f\n", solve.median * 1e6, solve.p99 * 1e6,
              solve.p999 * 1e6, solve.max * 1e6);
  std::printf("cycle time  [µs]: median %.2f  p99 %.2f  p99.9 %.2f  max %.2f\n", whole.median * 1e6, whole.p99 * 1e6,
              whole.p999 * 1e6, whole.max * 1e6);
  std::printf("commands: %lld written (%lld motion, %lld hold), %lld dropped, %lld read / %lld write errors\n",
              static_cast<long long>(cnt.writes), static_cast<long long>(cnt.motion), static_cast<long long>(cnt.holds),
              static_cast<long long>(driver->dropped_commands()), static_cast<long long>(cnt.read_errors),
              static_cast<long long>(cnt.write_errors));
  return 0;
}

}  // namespace vfix::tool
