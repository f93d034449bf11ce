// run_scenario (scenario_runner.hpp): setup of every object the scenario names, then the
// phases, each cycle's row handed to the sinks and recorded in the phase's report.
#include "vfix/io/scenario_runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>

#include "frame_track.hpp"
#include "phase_recorder.hpp"
#include "realtime_run.hpp"
#include "tracking.hpp"
#include "vfix/hardware/loopback_driver.hpp"
#include "vfix/io/scenario_checks.hpp"
#include "vfix/problem/tool_probe.hpp"

namespace vfix {
namespace {

/// Timing samples kept at most (the statistics cover the first ones of a longer run).
constexpr std::int64_t kMaxTimingSamples = 50'000'000;
/// Progress callbacks over a run.
constexpr std::int64_t kProgressSteps = 200;

/// Rethrows a constructor's std::invalid_argument as a ScenarioError at `where`.
template <class Build>
auto scenario_step(const Scenario& s, const std::string& where, Build&& build) {
  try {
    return build();
  } catch (const ScenarioError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(s.file + ": " + where + ": " + e.what());
  }
}

/// Everything a run needs, built (and validated) before its first cycle. Not movable: the
/// solvers and the controller keep references into it.
struct RunSetup {
  RunSetup(const Scenario& s, const RunOptions& options);
  RunSetup(const RunSetup&) = delete;
  RunSetup& operator=(const RunSetup&) = delete;

  RobotModel model;
  VecX q0;
  CycleConfig config;
  std::vector<CycleSolver> solvers;
  std::vector<OperatorInputGenerator> inputs;
  std::optional<LoopbackDriver> driver;
  SimulatedClock still_clock;
  MonotonicClock wall_clock;  // RunOptions::realtime
  Clock* clock;
  std::optional<Controller> controller;
  TrajectoryLayout layout;
  std::vector<std::vector<int>> columns;  // per phase, fixture → residual column
  std::vector<std::string> warnings;
};

void check_units(const Scenario& s, const RobotModel& model, const RunOptions& options,
                 std::vector<std::string>& warnings) {
  warnings = unit_slip_warnings(s, model);
  if (options.strict_units && !warnings.empty())
    throw ScenarioError(warnings.front() + " (unit slips are errors in strict mode)");
  if (options.warning)
    for (const auto& w : warnings) options.warning(w);
}

RunSetup::RunSetup(const Scenario& s, const RunOptions& options)
    : model(load_robot(s)),
      q0(initial_positions(s, model)),
      config(make_cycle_config(s, model)),
      clock(options.realtime           ? &wall_clock
            : options.clock != nullptr ? options.clock
                                       : &still_clock) {
  if (options.every < 1) throw std::invalid_argument("run_scenario: every must be at least 1");
  if (options.failure_capacity < 0) throw std::invalid_argument("run_scenario: failure_capacity must be >= 0");
  solvers.reserve(s.phases.size());
  inputs.reserve(s.phases.size());
  for (const auto& phase : s.phases) {
    solvers.push_back(scenario_step(s, phase.key_path, [&] {
      return CycleSolver(model, make_fixtures(s, phase), config, make_frame_setup(s, phase));
    }));
    inputs.push_back(
        scenario_step(s, phase.key_path + ".input", [&] { return OperatorInputGenerator(phase.input, config.dt); }));
  }
  check_units(s, model, options, warnings);
  LoopbackSettings loopback = s.driver.loopback;
  loopback.record_capacity = 0;
  scenario_step(s, "driver", [&] {
    driver.emplace(q0, loopback);
    return 0;
  });
  ControllerSettings cs = make_controller_settings(s);
  cs.timing_capacity = static_cast<int>(std::min(s.total_cycles(), kMaxTimingSamples));
  cs.dump_capacity = options.failure_capacity;
  scenario_step(s, "control", [&] {
    controller.emplace(*driver, *clock, solvers.front(), cs);
    return 0;
  });

  for (int k = 0; k < model.dof(); ++k) layout.joint_names.push_back(model.joint(k).name);
  for (const auto& f : s.frames) layout.frame_names.push_back(f.name);
  columns.resize(s.phases.size());
  auto& labels = layout.fixture_labels;
  for (std::size_t p = 0; p < s.phases.size(); ++p) {
    for (const auto& f : s.phases[p].fixtures) {
      auto it = std::find(labels.begin(), labels.end(), f.options.label);
      if (it == labels.end()) it = labels.insert(labels.end(), f.options.label);
      columns[p].push_back(static_cast<int>(it - labels.begin()));
    }
  }
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Runs the phases cycle by cycle: the trajectory rows to the sinks, the phases' summaries
/// into the report.
class PhaseLoop {
 public:
  PhaseLoop(const Scenario& s, RunSetup& setup, const RunOptions& options, std::chrono::steady_clock::time_point t0,
            detail::RealtimeRun* realtime)
      : s_(s),
        setup_(setup),
        options_(options),
        t0_(t0),
        probe_(setup.model, setup.config),
        frames_(s, setup.model.dof()),
        frame_cells_(7 * s.frames.size()),
        residuals_(setup.layout.fixture_labels.size()),
        active_(setup.layout.fixture_labels.size()),
        q_row_(setup.q0),
        total_(s.total_cycles()),
        progress_step_(std::max<std::int64_t>(1, total_ / kProgressSteps)),
        realtime_(realtime) {}

  std::vector<PhaseReport> run() {
    std::vector<PhaseReport> phases;
    Controller& ctl = *setup_.controller;
    realtime_ ? realtime_->start() : ctl.start();
    ToolState current = probe_.at(setup_.q0);  // the tool before the next cycle (what the input sees)
    for (std::size_t p = 0; p < s_.phases.size(); ++p) {
      if (p > 0 && !realtime_) ctl.set_cycle_solver(&setup_.solvers[p]);  // else the control thread
      OperatorInputGenerator& input = setup_.inputs[p];
      const int input_frame = frame_index(s_, s_.phases[p].input_frame);
      input.start(frames_.now_in(input_frame, current));
      detail::PhaseRecorder recorder(s_.phases[p], setup_.solvers[p], input, current, setup_.columns[p], &frames_,
                                     make_frame_setup(s_, s_.phases[p]).fixture_frames);
      detail::TrackingRecorder tracking(setup_.model, frames_.after_in(input_frame, current));
      for (std::int64_t k = 0; k < s_.phases[p].cycles; ++k)
        cycle(s_.phases[p], setup_.solvers[p], input_frame, input, recorder, tracking, current);
      phases.push_back(recorder.finish());
      finish_tracking(tracking, phases.back());
    }
    report_progress("done");
    return phases;
  }

 private:
  /// One cycle from the tool state `current`, which becomes the state after it.
  void cycle(const PhaseSpec& phase, CycleSolver& solver, int input_frame, OperatorInputGenerator& input,
             detail::PhaseRecorder& recorder, detail::TrackingRecorder& tracking, ToolState& current) {
    Controller& ctl = *setup_.controller;
    if (options_.paced && !realtime_) setup_.clock->sleep_until(ctl.next_cycle_time());
    const double t = realtime_ ? 0.0 : std::max(ctl.next_cycle_time(), setup_.clock->now());
    if (!frames_.empty()) advance_frames(solver);
    // wall clock: keeps the tremor in step; `in` becomes the cycle's
    OperatorInput in = input.next(frames_.now_in(input_frame, current));
    in.frame = input_frame;
    const CycleTelemetry& tel = realtime_ ? realtime_->next(in) : ctl.cycle(in, t);
    detail::update_row_joints(tel, q_row_);
    current = probe_.at(q_row_);
    const std::string& conflict = recorder.record(tel, current, residuals_, active_);
    achieved_ = tracking.record(in, tel, q_row_, frames_.after_in(input_frame, current));  // in the input's frame
    if (cycle_ % options_.every == 0 && !options_.sinks.empty()) write_row(phase, tel, in, input, current, conflict);
    ++cycle_;
    if (cycle_ % progress_step_ == 0) report_progress(phase.name);
  }

  void write_row(const PhaseSpec& phase, const CycleTelemetry& tel, const OperatorInput& in,
                 const OperatorInputGenerator& input, const ToolState& after, const std::string& conflict) {
    TrajectoryRow row;
    row.cycle = cycle_;
    row.time_s = tel.time_s;
    row.phase = phase.name;
    row.status = to_string(tel.status);
    row.q = std::span<const double>(q_row_.data(), static_cast<std::size_t>(q_row_.size()));
    row.tip = after.tip;
    row.axis = after.axis;
    row.solve_us = tel.solve_time_s * 1e6;
    row.cycle_us = tel.cycle_time_s * 1e6;
    row.qp_iterations = tel.qp_iterations;
    row.input_linear = in.linear;
    row.input_angular = in.angular;
    row.tremor = input.tremor_position();
    row.residuals = residuals_;
    row.residual_active = active_;
    row.frames = frame_cells_;
    row.conflict = conflict;
    row.achieved = achieved_;
    row.sigma_min =
        tel.result != nullptr ? tel.result->conditioning.sigma_min : std::numeric_limits<double>::quiet_NaN();
    for (TrajectorySink* sink : options_.sinks) sink->row(row);
  }

  /// The phase's tracking figures, and the warning when it started near a singularity.
  void finish_tracking(const detail::TrackingRecorder& tracking, PhaseReport& phase) {
    phase.tracking = tracking.finish();
    const std::string warning = detail::singular_start_warning(phase.name, phase.tracking);
    if (warning.empty()) return;
    setup_.warnings.push_back(warning);
    if (options_.warning) options_.warning(warning);
  }

  /// The frames at the time the coming step is reached (scenario time, continuous over the
  /// phases): the tracker's poses to the cycle (a real-time run's control thread makes them
  /// itself, in the same order), the true ones to the CSV and the residuals.
  void advance_frames(CycleSolver& solver) {
    frames_.advance(static_cast<double>(cycle_ + 1) * setup_.config.dt);
    if (!realtime_) solver.set_frames(frames_.reported());  // else the control thread's own track
    for (int i = 0; i < frames_.count(); ++i) {
      const Pose& p = frames_.truth(i);
      const Eigen::Quaterniond q(p.linear());
      const double cells[7] = {
          p.translation().x(), p.translation().y(), p.translation().z(), q.w(), q.x(), q.y(), q.z()};
      std::copy(std::begin(cells), std::end(cells), frame_cells_.begin() + 7 * i);
    }
  }

  void report_progress(std::string_view phase) {
    if (options_.progress) options_.progress({cycle_, total_, phase, seconds_since(t0_)});
  }

  const Scenario& s_;
  RunSetup& setup_;
  const RunOptions& options_;
  std::chrono::steady_clock::time_point t0_;
  ToolProbe probe_;
  detail::FrameTrack frames_;
  std::vector<double> frame_cells_;  // per frame x, y, z, qw, qx, qy, qz at t + dt
  std::vector<double> residuals_;
  std::vector<std::uint8_t> active_;
  VecX q_row_;
  Vec3 achieved_ = Vec3::Zero();  // the tip's displacement in the last cycle, in the input's frame
  std::int64_t cycle_ = 0;
  std::int64_t total_;
  std::int64_t progress_step_;
  detail::RealtimeRun* realtime_;  // null: the controller runs on this thread
};

TimingStats in_microseconds(TimingStats s) {
  for (double* v : {&s.median, &s.p99, &s.p999, &s.max, &s.mean}) *v *= 1e6;
  return s;
}

void summarize(const Scenario& s, const RunSetup& setup, RunReport& report) {
  const Controller& ctl = *setup.controller;
  report.scenario = s.file;
  report.counters = ctl.counters();
  report.cycles = report.counters.cycles;
  report.completed = report.cycles == s.total_cycles();
  report.duration_s = static_cast<double>(s.total_cycles()) * setup.config.dt;
  report.rate_hz = s.control.rate_hz;
  for (const auto& phase : report.phases) {
    report.hard_violations += phase.hard_violations;
    for (const auto& [status, n] : phase.status_counts) {
      if (status == "solver_failure" || status == "verification_failed") report.solver_failures += n;
      if (status != "ok" && status != "dead_band") report.held_cycles += n;
    }
  }
  report.solve_us = in_microseconds(ctl.solve_times().stats());
  report.cycle_us = in_microseconds(ctl.cycle_times().stats());
  report.dropped_commands = setup.driver->dropped_commands();
  report.stalled_commands = setup.driver->stalled_commands();
  report.columns = setup.layout.column_names();
  report.warnings = setup.warnings;
  for (const auto& f : s.frames) report.frames.push_back({f.name, f.tracker});
  const auto dumps = ctl.failure_dumps();
  report.failures.assign(dumps.begin(), dumps.end());
}

}  // namespace

double PhaseReport::tremor_attenuation_db() const noexcept {
  if (!(tremor_tip_rms > 0.0)) return std::numeric_limits<double>::infinity();
  return 20.0 * std::log10(tremor_input_rms / tremor_tip_rms);
}

RunReport run_scenario(const Scenario& scenario, const RunOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  RunSetup setup(scenario, options);
  for (TrajectorySink* sink : options.sinks) sink->begin(setup.layout);
  std::optional<detail::RealtimeRun> realtime;
  if (options.realtime)
    realtime.emplace(detail::RealtimeRunParts{scenario, setup.model, setup.config, setup.q0, *setup.controller,
                                              setup.wall_clock, setup.solvers, setup.inputs},
                     options);
  RunReport report;
  report.phases = PhaseLoop(scenario, setup, options, t0, realtime ? &*realtime : nullptr).run();
  if (realtime) realtime->finish(report);
  for (TrajectorySink* sink : options.sinks) sink->end();
  summarize(scenario, setup, report);
  report.wall_s = seconds_since(t0);
  return report;
}

}  // namespace vfix
