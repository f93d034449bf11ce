#pragma once
/// @file
/// Runs a parsed scenario (scenario.hpp) on the loopback driver: one CycleSolver per phase,
/// the Controller switching between them, the operator input of each phase. This is what
/// `vfix run` does; user programs and the Python bindings call the same function.
///
///     vfix::Scenario s = vfix::load_scenario("data/scenarios/dot.yaml");
///     vfix::TrajectoryTable table;                  // or CsvTrajectorySink csv("traj.csv")
///     vfix::TableTrajectorySink keep(table);
///     vfix::RunOptions options;
///     options.sinks = {&keep};
///     const vfix::RunReport report = vfix::run_scenario(s, options);
///     report.ok();  table.column("res_dot");
///
/// What the report and the trajectory say is measured by the runner, independently of the
/// solver: after every cycle the tool state at the row's joint positions (the set-point
/// written, or the measured position when nothing was written) comes from forward
/// kinematics and each fixture of the phase evaluates its true, nonlinear residual there.
///
/// Not real-time as a whole (setup, sinks and bookkeeping allocate); the control cycles it
/// drives are.

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vfix/control/clock.hpp"
#include "vfix/control/controller.hpp"
#include "vfix/control/realtime_loop.hpp"
#include "vfix/control/telemetry.hpp"
#include "vfix/io/scenario.hpp"
#include "vfix/io/trajectory.hpp"

namespace vfix {

/// Where the run is, for a progress display.
struct RunProgress {
  std::int64_t cycle = 0;  ///< cycles done
  std::int64_t total = 0;  ///< cycles of the whole scenario
  std::string_view phase;  ///< the phase running
  double wall_s = 0.0;     ///< wall time since run_scenario() began [s]
};

struct RunOptions {
  /// Receive the trajectory (not owned; each must outlive the call). Empty: none is kept.
  std::vector<TrajectorySink*> sinks;
  /// Hand every N-th cycle to the sinks (cycles 0, N, 2N, …), ≥ 1. The report covers all.
  std::int64_t every = 1;
  /// Called every ⌊total/200⌋ cycles (200 to 400 times over the run) and once at the end.
  /// May be empty.
  std::function<void(const RunProgress&)> progress;
  /// Called once per unit-slip warning (unit_slip_warnings() in scenario_checks.hpp) before
  /// the first cycle. May be empty.
  std::function<void(const std::string&)> warning;
  /// Unit-slip warnings are errors: the run throws ScenarioError before its first cycle.
  bool strict_units = false;
  /// The controller's clock (not owned). Null: a SimulatedClock that stands still, so the
  /// run goes as fast as the machine allows and every cycle starts on its grid time.
  Clock* clock = nullptr;
  /// Sleep on `clock` until each cycle's start time (a wall clock then paces the run at
  /// control.rate_hz). False: cycles run back to back.
  bool paced = false;
  /// Failing cycles (infeasible, verification_failed, solver_failure) whose QP is kept in
  /// RunReport::failures, the first ones of the run, ≥ 0.
  int failure_capacity = 0;

  // ---- wall-clock run ----
  /// Run the controller on a RealtimeLoop (realtime_loop.hpp) paced by the wall clock, the
  /// operator's inputs coming from an input thread (InputHandover, input_handover.hpp: cycle k
  /// uses the input made for cycle k; the closed-loop kinds steer on the control thread; the
  /// moving frames, tracker included, are made for each cycle on the control thread too) and
  /// the telemetry through the loop's ring to the calling thread, which records the phases and
  /// feeds the sinks. Unless an input was missed or a watchdog fired, the trajectory is the
  /// simulated-clock run's (on the ideal loopback driver). `clock` and `paced` are then not used. Fills RunReport::realtime.
  bool realtime = false;
  /// The loop's priority and lock_memory (its capacities and max_cycles are the run's).
  RealtimeSettings realtime_settings;
  /// Called on the input thread before the input of cycle k ≥ 1 is posted, e.g. a test's slow
  /// operator. May be empty; not real-time.
  std::function<void(std::int64_t)> before_input_post;
};

/// One fixture over one phase [m, or rad for direction and spin].
struct FixtureReport {
  std::string label;
  FixtureType type = FixtureType::dot;
  bool hard = true;
  double allowance = 0.0;         ///< how far past ε its form may end up by design
  double max_residual = 0.0;      ///< largest true residual over the phase
  double initial_residual = 0.0;  ///< at the phase start, before its first cycle
  double final_residual = 0.0;    ///< after its last cycle
  /// Violated beyond its allowance (plus the verification slack) when the phase began.
  bool violated_at_start = false;
  // ---- the summary's account of a violation ----
  /// Cycles in which it (hard) went past its allowance and got worse than before: its share
  /// of PhaseReport::hard_violations.
  std::int64_t violations = 0;
  std::string frame;     ///< the moving frame its geometry is in (FixtureSpec::frame); empty: the base
  double epsilon = 0.0;  ///< its tolerance ε (FixtureSpec::epsilon) [m or rad]
};

/// How much of the operator's motion reached the tip over one phase (tracking.hpp).
struct TrackingReport {
  double asked_path = 0.0;     ///< Σ‖Δx^d‖ of the operator's wanted increments [m]
  double achieved_path = 0.0;  ///< Σ Δtip·Δx^d/‖Δx^d‖: the tip's motion along the asked direction [m]
  /// achieved_path / asked_path; NaN when nothing was asked.
  double ratio() const noexcept;
  /// Largest angle between the tip's motion and the asked one over the cycles that asked for
  /// motion and moved (a fixture that refuses the motion makes it large) [rad].
  double worst_angle = 0.0;
  std::int64_t cycles_at_limit = 0;  ///< cycles after which some joint sat at a position limit
  /// Smallest singular value of the translational Jacobian seen (TaskConditioning) [m/s];
  /// +inf when no cycle was solved.
  double sigma_min = 0.0;
  /// Cycles in which a translational direction was near-singular (damped, followed in part).
  std::int64_t singular_cycles = 0;
  /// The phase's first cycle started near a singularity; weak_direction is the lost tip direction.
  bool singular_at_start = false;
  Vec3 weak_direction = Vec3::Zero();  ///< at the phase's first solved cycle (unit, base frame)
  double sigma_at_start = 0.0;         ///< σ_min there [m/s]
};

struct PhaseReport {
  std::string name;
  std::int64_t cycles = 0;
  std::map<std::string, std::int64_t> status_counts;  ///< status word → cycles
  std::vector<FixtureReport> fixtures;                ///< the phase's fixtures, file order
  /// Conflicts the cycles named: labels joined by '+' (scenario order) → cycles.
  std::map<std::string, std::int64_t> conflicts;
  /// Cycles in which a hard fixture went past its allowance and got worse than before.
  std::int64_t hard_violations = 0;
  bool has_tremor = false;
  double tremor_input_rms = 0.0;  ///< detrended RMS of the tremor displacement [m]
  double tremor_tip_rms = 0.0;    ///< detrended RMS of the tip position [m]
  /// 20·log10(input_rms / tip_rms) [dB]; +inf when the tip did not move.
  double tremor_attenuation_db() const noexcept;
  // ---- redundancy and singularities ----
  TrackingReport tracking;
};

/// A moving frame of the run and how the cycle learnt its pose: through a tracker with latency
/// and noise, so that the residuals (against the true pose) show what the tracker costs.
struct FrameReport {
  std::string name;
  TrackerSettings tracker;  ///< latency 0 and no noise: the cycle had the true pose
  /// The cycle was given a late or noisy pose.
  bool tracked() const noexcept {
    return tracker.latency_s > 0.0 || tracker.position_noise > 0.0 || tracker.angle_noise > 0.0;
  }
};

struct RunReport {
  std::string scenario;     ///< Scenario::file
  bool completed = false;   ///< every cycle ran
  std::int64_t cycles = 0;  ///< cycles run
  double duration_s = 0.0;  ///< simulated time [s]
  double rate_hz = 0.0;
  std::int64_t hard_violations = 0;  ///< sum over the phases
  std::int64_t solver_failures = 0;  ///< cycles with solver_failure or verification_failed
  std::int64_t held_cycles = 0;      ///< cycles whose status is neither ok nor dead_band
  std::vector<PhaseReport> phases;
  TimingStats solve_us;  ///< the solver alone [µs]
  TimingStats cycle_us;  ///< the whole controller cycle [µs]
  ControllerCounters counters;
  std::int64_t dropped_commands = 0;  ///< lost by the driver (drop faults)
  std::int64_t stalled_commands = 0;  ///< sent while the driver stalled
  double wall_s = 0.0;                ///< wall time of run_scenario() [s]
  std::vector<std::string> columns;   ///< TrajectoryLayout::column_names()
  std::vector<std::string> warnings;  ///< unit-slip warnings found at setup
  /// The first RunOptions::failure_capacity failing cycles, with their QP (write them with
  /// failure_dump.hpp; `vfix qp` replays them).
  std::vector<FailureDump> failures;

  // ---- wall-clock run (RunOptions::realtime) ----
  std::optional<RealtimeStats> realtime;  ///< the loop's period, wake-up latency, deadline misses
  std::int64_t input_misses = 0;          ///< cycles whose input was not in the newest window (Δx^d = 0)
  std::string scheduling;                 ///< what the control thread got of priority and lock_memory

  // ---- moving frames ----
  std::vector<FrameReport> frames;  ///< Scenario::frames, file order

  /// The run completed, no hard fixture was violated, and the solver solved and verified
  /// every cycle. Holds that answer the scenario (an infeasible set of fixtures, a watchdog,
  /// a driver fault) do not make it false; see held_cycles for those.
  bool ok() const noexcept { return completed && hard_violations == 0 && solver_failures == 0; }
};

/// Builds everything of `scenario` (robot, fixtures, inputs, driver, controller), then runs
/// every phase, feeding the sinks and filling the report.
/// @throws ScenarioError before the first cycle for anything the scenario gets wrong (one
///         line naming the file and the key path), and for unit slips with strict_units;
///         std::invalid_argument for bad options; whatever a sink throws.
RunReport run_scenario(const Scenario& scenario, const RunOptions& options = {});

}  // namespace vfix
