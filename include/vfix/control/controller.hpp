#pragma once
/// @file
/// The control loop: at a fixed rate, read the joints, take the operator's input, solve one
/// cycle of Eq. (1) (CycleSolver::step), verify the command, write it; with the safety layer
/// around it (watchdogs, fault latch, explicit re-activation, limit checks, deadline counting,
/// failing-cycle QP capture).
///
/// One cycle (cycle()):
///  1. sleep until the cycle's start (Clock), read the driver (always, also when faulted, so
///     that the measured state and the driver's cycle count stay current);
///  2. a read or write answer of error/deactivate latches the controller: status `fault` /
///     `inactive` and NO command is written from then on, until reactivate();
///  3. watchdogs: operator input older than input_timeout_s, or no fresh driver sample for
///     longer than state_timeout_s → status `hold` (so a hold comes at most T + one period
///     after the last fresh input or sample);
///  4. otherwise the cycle solver runs at the measured q; a command q_cmd = q_measured + Δq is
///     written only if the cycle says ok AND the controller's own check passes:
///        every component finite,
///        |q_cmd − q_measured| ≤ velocity_scale · q̇_max · period  (+ limit_tolerance),
///        q_min − limit_tolerance ≤ q_cmd ≤ q_max + limit_tolerance;
///     else status `rejected` (or the cycle's status) and a hold. The hold set-point passes
///     the same check before it is written.
///
/// Hold set-point: the LAST COMMANDED position, projected onto the box
///     [q_measured − s, q_measured + s] ∩ [q_min, q_max],   s = velocity_scale · q̇_max · period
/// If that box is empty (q_measured outside the limits by more than s, e.g. the arm was pushed
/// there), no command satisfies both the limits and the increment bound: nothing is written
/// (the driver keeps its last set-point, which was within the limits).
/// Why the commanded and not the measured position: commanding the measured position lets a
/// joint under load or with lag creep (ros_controllers #297) and turns encoder noise into
/// motion; commanding the last set-point keeps the joints where they were told to be. The
/// projection guarantees that even a stale set-point cannot make a jump larger than one
/// cycle's step (ros2_control #674, #2318). Before the first command (after start() or
/// reactivate()) there is no set-point, and the hold set-point is the measured position.
/// With no valid measurement at all, nothing is written.
///
/// Re-activation (reactivate(), not real-time): re-activates the driver, forgets the old
/// set-point and the old measurement, and commands nothing until a fresh sample arrives; from
/// that sample on, motion resumes as measured + Δq: no jump to a stale set-point.
///
/// Switching the cycle solver between phases (set_cycle_solver()) keeps the measured state and
/// the last set-point, so the next cycle continues from where the robot is.
///
/// The production type is `Controller` = BasicController<CycleSolver>; tests may instantiate
/// it with any type that satisfies CycleLike. Not thread-safe: one thread runs the cycles and
/// calls the non-real-time functions between them.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "vfix/control/clock.hpp"
#include "vfix/control/telemetry.hpp"
#include "vfix/hardware/driver.hpp"
#include "vfix/kinematics/robot_model.hpp"
#include "vfix/problem/cycle_solver.hpp"
#include "vfix/solvers/qp_problem.hpp"

namespace vfix {

/// What the controller needs from a cycle of Eq. (1): CycleSolver, or a test double.
template <class C>
concept CycleLike = requires(C& c, const C& cc, const Eigen::Ref<const VecX>& q, const OperatorInput& in) {
  { c.step(q, in) } -> std::same_as<const CycleResult&>;
  requires noexcept(c.step(q, in));
  { cc.last_problem() } -> std::same_as<const QpProblem&>;
};

/// Position and velocity limits of the commanded joints.
struct JointLimits {
  VecX lower;     ///< q_min [m or rad]
  VecX upper;     ///< q_max [m or rad]
  VecX velocity;  ///< q̇_max [m/s or rad/s], > 0
  static JointLimits from(const RobotModel& model) {
    return {model.lower_limits(), model.upper_limits(), model.velocity_limits()};
  }
};

struct ControllerSettings {
  double period_s = 1e-3;         ///< cycle period [s], > 0; must equal the cycle's dt
  double input_timeout_s = 0.03;  ///< operator watchdog: older input → hold [s], > 0 (dVRK: 30 ms)
  double state_timeout_s = 0.03;  ///< driver watchdog: no fresh sample for longer → hold [s], > 0
  double velocity_scale = 1.0;    ///< increment check uses scale·q̇_max·period, in (0, 1]
  double limit_tolerance = 1e-9;  ///< slack of the position and increment checks [m or rad], ≥ 0
  int dump_capacity = 1;          ///< failing cycles whose QP is kept (the first ones), ≥ 0
  int timing_capacity = 0;        ///< cycle/solve-time samples kept for statistics, ≥ 0
};

/// A failing cycle, captured in the real-time path into preallocated storage; written out
/// (e.g. as JSON with solvers/qp_json.hpp) after the run.
struct FailureDump {
  std::int64_t cycle = -1;
  double time_s = 0.0;  ///< controller clock [s]
  CycleStatus status = CycleStatus::not_run;
  VecX q;  ///< measured position the cycle ran at
  OperatorInput input;
  QpProblem problem;                       ///< the cycle's last_problem() (leading n/m/p)
  bool complete = true;                    ///< false if the QP did not fit the slot
  QpStatus qp_status = QpStatus::not_run;  ///< outcome of the cycle's last QP solve
  /// Fixture indices of the conflict the cycle named (CycleResult::conflicting), at most
  /// kMaxConflicting of them (storage reserved at setup).
  std::vector<int> conflicting;
  static constexpr std::size_t kMaxConflicting = 64;
};

/// Real-time: copy the leading n/m/p part of `src` into `dst` without allocating. Returns
/// false (and copies nothing) if `dst` is too small.
inline bool copy_qp_into(const QpProblem& src, QpProblem& dst) noexcept {
  const int n = src.n, m = src.m, p = src.p;
  if (n > dst.max_vars() || m > dst.max_rows() || p > dst.max_eq() || n > src.max_vars() || m > src.max_rows() ||
      p > src.max_eq() || n < 0 || m < 0 || p < 0)
    return false;
  dst.n = n;
  dst.m = m;
  dst.p = p;
  dst.H.topLeftCorner(n, n) = src.H.topLeftCorner(n, n);
  dst.g.head(n) = src.g.head(n);
  dst.A.topLeftCorner(m, n) = src.A.topLeftCorner(m, n);
  dst.b.head(m) = src.b.head(m);
  dst.E.topLeftCorner(p, n) = src.E.topLeftCorner(p, n);
  dst.f.head(p) = src.f.head(p);
  dst.lb.head(n) = src.lb.head(n);
  dst.ub.head(n) = src.ub.head(n);
  return true;
}

template <CycleLike Cycle>
class BasicController {
 public:
  /// Setup (allocates). @throws std::invalid_argument naming the setting or limit that is
  /// wrong: sizes that differ from driver.dof(), lower > upper, a non-positive or non-finite
  /// velocity limit, a period/timeout that is not positive and finite, velocity_scale outside
  /// (0, 1], a cycle whose dt differs from period_s.
  BasicController(HardwareDriver& driver, Clock& clock, Cycle& cycle, JointLimits limits,
                  ControllerSettings settings = {});
  /// Setup with the limits of the cycle's robot model (CycleSolver::model()).
  BasicController(HardwareDriver& driver, Clock& clock, Cycle& cycle, ControllerSettings settings = {}) requires
      requires(const Cycle& c) {
    { c.model() } -> std::convertible_to<const RobotModel&>;
  } : BasicController(driver, clock, cycle, JointLimits::from(cycle.model()), settings) {
  }

  /// Not real-time: brings the driver to active (configure, activate as needed) and starts the
  /// cycle grid at the clock's now. @throws std::runtime_error if the driver refuses.
  void start();
  /// Not real-time: deactivates the driver; later cycles write nothing (status inactive).
  void stop();
  /// Not real-time: after a fault or a deactivate request, re-activates the driver (deactivate
  /// + activate) and clears the latch. Motion resumes from the next FRESH sample as measured
  /// + Δq (the old set-point is forgotten). Returns false if the driver refused.
  bool reactivate();

  /// Real-time: one cycle (see the file comment). No allocation, no exception.
  /// @param input the operator's wanted tip motion for this cycle (any values: NaN/Inf give
  ///        invalid_input, never motion)
  /// @param input_time_s when the input was produced [s], controller clock (watchdog)
  const CycleTelemetry& cycle(const OperatorInput& input, double input_time_s) noexcept;

  /// Runs `cycles` cycles; `input(t)` returns the OperatorInput for the cycle starting at t
  /// (stamped with t), `on_cycle(telemetry)` is called after each. Not real-time itself only
  /// as far as the callbacks are not.
  template <class InputFn, class OnCycle>
  void run(std::int64_t cycles, InputFn&& input, OnCycle&& on_cycle) {
    for (std::int64_t k = 0; k < cycles; ++k) {
      const double t = std::max(next_start_, clock_.now());
      const OperatorInput in = input(t);
      on_cycle(cycle(in, t));
    }
  }

  /// Switch the cycle between phases; the next cycle uses it, starting from the measured state
  /// and keeping the last set-point (no jump). Call between cycles. Not real-time if the new
  /// cycle's QP is larger than the dump slots (they grow).
  /// @throws std::invalid_argument if its dt or robot dof do not match.
  void set_cycle_solver(Cycle* cycle);
  Cycle& cycle_solver() noexcept { return *cycle_; }

  /// Start time of the next cycle on the controller clock [s].
  double next_cycle_time() const noexcept { return next_start_; }
  const CycleTelemetry& telemetry() const noexcept { return tel_; }
  const ControllerCounters& counters() const noexcept { return counters_; }
  /// True while a driver error or deactivate request blocks every command.
  bool faulted() const noexcept { return mode_ == Mode::faulted || mode_ == Mode::inactive; }
  bool running() const noexcept { return mode_ == Mode::running; }
  const ControllerSettings& settings() const noexcept { return settings_; }
  const JointLimits& limits() const noexcept { return limits_; }
  /// The last set-point written (meaningful if has_setpoint()).
  const VecX& last_command() const noexcept { return last_cmd_; }
  bool has_setpoint() const noexcept { return have_cmd_; }
  /// The failing cycles captured so far (at most dump_capacity).
  std::span<const FailureDump> failure_dumps() const noexcept {
    return std::span<const FailureDump>(dumps_.data(), static_cast<std::size_t>(dumps_used_));
  }
  /// Whole-cycle and solve times of the first timing_capacity cycles [s].
  const SampleRecorder& cycle_times() const noexcept { return cycle_times_; }
  const SampleRecorder& solve_times() const noexcept { return solve_times_; }

  /// Real-time: the controller's check of a command against the measured state (file
  /// comment, step 4). Exposed for tests.
  bool command_is_safe(const VecX& command, const VecX& measured) const noexcept;
  /// Real-time: the hold set-point for the measured state (file comment), into `out`.
  /// Returns false if there is none (the box is empty).
  bool hold_setpoint(const VecX& measured, VecX& out) const noexcept;

 private:
  enum class Mode { idle, running, faulted, inactive, stopped };

  void size_dumps(const QpProblem& like);
  void capture_failure(const CycleResult& r, const OperatorInput& input, double t) noexcept;
  void finish(std::chrono::steady_clock::time_point t0, double start_nominal) noexcept;
  // The parts of cycle(), in order: read the driver (true: the sample was invalid), solve
  // (true: a checked motion command is in cmd_), write the command.
  bool read_state(double t) noexcept;
  bool solve_command(const OperatorInput& input, double t, bool invalid_sample) noexcept;
  void write_command(double t, bool motion) noexcept;

  HardwareDriver& driver_;
  Clock& clock_;
  Cycle* cycle_;
  JointLimits limits_;
  ControllerSettings settings_;
  int dof_;
  VecX step_;  // s = velocity_scale · q̇_max · period

  Mode mode_ = Mode::idle;
  JointState state_;
  JointCommand cmd_;
  VecX measured_, last_cmd_;
  bool have_measured_ = false, have_cmd_ = false;
  double last_stamp_ = -std::numeric_limits<double>::infinity();
  double last_fresh_time_ = -std::numeric_limits<double>::infinity();
  double next_start_ = 0.0;

  CycleTelemetry tel_;
  ControllerCounters counters_;
  std::vector<FailureDump> dumps_;
  int dumps_used_ = 0;
  SampleRecorder cycle_times_, solve_times_;
};

/// The production controller, running the cycle of Eq. (1).
using Controller = BasicController<CycleSolver>;

}  // namespace vfix

#include "vfix/control/impl/controller_impl.hpp"
