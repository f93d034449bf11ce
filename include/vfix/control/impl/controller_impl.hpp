#pragma once
// Implementation of BasicController (controller.hpp). Not a public header on its own.

#include <cmath>
#include <string>

namespace vfix {

namespace detail {
inline bool all_finite(const VecX& v) noexcept {
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}
inline std::string num(double v) { return std::to_string(v); }
}  // namespace detail

template <CycleLike Cycle>
BasicController<Cycle>::BasicController(HardwareDriver& driver, Clock& clock, Cycle& cycle, JointLimits limits,
                                        ControllerSettings settings)
    : driver_(driver),
      clock_(clock),
      cycle_(&cycle),
      limits_(std::move(limits)),
      settings_(settings),
      dof_(driver.dof()) {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  const auto bad = [](const std::string& what) { throw std::invalid_argument("controller: " + what); };
  if (!positive(settings_.period_s))
    bad("period_s: expected a positive finite period, got " + detail::num(settings_.period_s));
  if (!positive(settings_.input_timeout_s))
    bad("input_timeout_s: expected a positive finite time, got " + detail::num(settings_.input_timeout_s));
  if (!positive(settings_.state_timeout_s))
    bad("state_timeout_s: expected a positive finite time, got " + detail::num(settings_.state_timeout_s));
  if (!(settings_.velocity_scale > 0.0 && settings_.velocity_scale <= 1.0))
    bad("velocity_scale: expected a value in (0, 1], got " + detail::num(settings_.velocity_scale));
  if (!(settings_.limit_tolerance >= 0.0 && std::isfinite(settings_.limit_tolerance)))
    bad("limit_tolerance: expected a finite value >= 0, got " + detail::num(settings_.limit_tolerance));
  if (settings_.dump_capacity < 0) bad("dump_capacity: expected >= 0, got " + std::to_string(settings_.dump_capacity));
  if (settings_.timing_capacity < 0)
    bad("timing_capacity: expected >= 0, got " + std::to_string(settings_.timing_capacity));
  const auto n = static_cast<Eigen::Index>(dof_);
  if (limits_.lower.size() != n || limits_.upper.size() != n || limits_.velocity.size() != n)
    bad("joint limits: expected " + std::to_string(dof_) + " entries (the driver's dof), got " +
        std::to_string(limits_.lower.size()) + "/" + std::to_string(limits_.upper.size()) + "/" +
        std::to_string(limits_.velocity.size()) + " (lower/upper/velocity)");
  for (int k = 0; k < dof_; ++k) {
    const double lo = limits_.lower[k], hi = limits_.upper[k], v = limits_.velocity[k];
    if (std::isnan(lo) || std::isnan(hi) || !(lo <= hi))
      bad("joint " + std::to_string(k) + ": lower limit " + detail::num(lo) + " is not below the upper limit " +
          detail::num(hi));
    if (!positive(v))
      bad("joint " + std::to_string(k) + ": expected a positive finite velocity limit, got " + detail::num(v));
  }
  step_ = limits_.velocity * (settings_.velocity_scale * settings_.period_s);
  state_ = JointState(dof_);
  cmd_ = JointCommand(dof_);
  measured_ = VecX::Zero(n);
  last_cmd_ = VecX::Constant(n, std::numeric_limits<double>::quiet_NaN());
  tel_.measured = VecX::Constant(n, std::numeric_limits<double>::quiet_NaN());
  tel_.command = VecX::Constant(n, std::numeric_limits<double>::quiet_NaN());
  cycle_times_.reserve(static_cast<std::size_t>(settings_.timing_capacity));
  solve_times_.reserve(static_cast<std::size_t>(settings_.timing_capacity));
  cycle_ = nullptr;
  set_cycle_solver(&cycle);
}

template <CycleLike Cycle>
void BasicController<Cycle>::set_cycle_solver(Cycle* cycle) {
  if (cycle == nullptr) throw std::invalid_argument("controller: set_cycle_solver: null cycle");
  if constexpr (requires(const Cycle& c) { c.config().dt; }) {
    const double dt = cycle->config().dt;
    if (!(std::abs(dt - settings_.period_s) <= 1e-12 * settings_.period_s))
      throw std::invalid_argument("controller: the cycle's dt " + detail::num(dt) +
                                  " s differs from the controller period " + detail::num(settings_.period_s) + " s");
  }
  if constexpr (requires(const Cycle& c) { c.model().dof(); }) {
    if (cycle->model().dof() != dof_)
      throw std::invalid_argument("controller: the cycle's robot has " + std::to_string(cycle->model().dof()) +
                                  " joints, the driver " + std::to_string(dof_));
  }
  size_dumps(cycle->last_problem());
  cycle_ = cycle;
}

template <CycleLike Cycle>
void BasicController<Cycle>::size_dumps(const QpProblem& like) {
  dumps_.resize(static_cast<std::size_t>(settings_.dump_capacity));
  for (auto& d : dumps_) {
    if (d.q.size() != dof_) d.q = VecX::Zero(dof_);
    d.conflicting.reserve(FailureDump::kMaxConflicting);
    const QpProblem& p = d.problem;
    if (p.max_vars() < like.max_vars() || p.max_rows() < like.max_rows() || p.max_eq() < like.max_eq())
      d.problem.reserve(std::max(p.max_vars(), like.max_vars()), std::max(p.max_rows(), like.max_rows()),
                        std::max(p.max_eq(), like.max_eq()));
  }
}

template <CycleLike Cycle>
void BasicController<Cycle>::start() {
  if (driver_.state() == LifecycleState::unconfigured && driver_.configure() != DriverReturn::ok)
    throw std::runtime_error("controller: the driver refused to configure");
  if (driver_.state() == LifecycleState::inactive && driver_.activate() != DriverReturn::ok)
    throw std::runtime_error("controller: the driver refused to activate");
  if (driver_.state() != LifecycleState::active)
    throw std::runtime_error(std::string("controller: the driver is ") + std::string(to_string(driver_.state())) +
                             ", expected active");
  mode_ = Mode::running;
  next_start_ = clock_.now();
}

template <CycleLike Cycle>
void BasicController<Cycle>::stop() {
  if (driver_.state() == LifecycleState::active) driver_.deactivate();
  mode_ = Mode::stopped;
}

template <CycleLike Cycle>
bool BasicController<Cycle>::reactivate() {
  if (driver_.state() == LifecycleState::active && driver_.deactivate() != DriverReturn::ok) return false;
  if (driver_.state() == LifecycleState::unconfigured && driver_.configure() != DriverReturn::ok) return false;
  if (driver_.state() != LifecycleState::inactive || driver_.activate() != DriverReturn::ok) return false;
  mode_ = Mode::running;
  // Forget everything from before the fault: motion restarts from a fresh measurement.
  have_measured_ = false;
  have_cmd_ = false;
  last_cmd_.setConstant(std::numeric_limits<double>::quiet_NaN());
  last_fresh_time_ = -std::numeric_limits<double>::infinity();
  ++counters_.reactivations;
  if (next_start_ < clock_.now()) next_start_ = clock_.now();
  return true;
}

template <CycleLike Cycle>
bool BasicController<Cycle>::command_is_safe(const VecX& command, const VecX& measured) const noexcept {
  if (command.size() != dof_ || measured.size() != dof_) return false;
  const double tol = settings_.limit_tolerance;
  for (int k = 0; k < dof_; ++k) {
    const double c = command[k], m = measured[k];
    if (!std::isfinite(c) || !std::isfinite(m)) return false;
    if (!(std::abs(c - m) <= step_[k] + tol)) return false;
    if (!(c >= limits_.lower[k] - tol && c <= limits_.upper[k] + tol)) return false;
  }
  return true;
}

template <CycleLike Cycle>
bool BasicController<Cycle>::hold_setpoint(const VecX& measured, VecX& out) const noexcept {
  bool possible = true;
  for (int k = 0; k < dof_; ++k) {
    const double m = measured[k], s = step_[k];
    const double lo = std::max(limits_.lower[k], m - s), hi = std::min(limits_.upper[k], m + s);
    const double want = (have_cmd_ && std::isfinite(last_cmd_[k])) ? last_cmd_[k] : m;
    if (lo <= hi)
      out[k] = std::clamp(want, lo, hi);
    else
      possible = false;
    if (!std::isfinite(out[k])) possible = false;
  }
  return possible;
}

template <CycleLike Cycle>
void BasicController<Cycle>::capture_failure(const CycleResult& r, const OperatorInput& input, double t) noexcept {
  ++counters_.failures;
  if (dumps_used_ >= static_cast<int>(dumps_.size())) return;
  FailureDump& d = dumps_[static_cast<std::size_t>(dumps_used_)];
  d.cycle = counters_.cycles;
  d.time_s = t;
  d.status = r.status;
  d.q = measured_;
  d.input = input;
  d.complete = copy_qp_into(cycle_->last_problem(), d.problem);
  d.qp_status = r.qp_status;
  d.conflicting.clear();
  for (int i : r.conflicting) {
    if (d.conflicting.size() >= FailureDump::kMaxConflicting) break;
    d.conflicting.push_back(i);
  }
  ++dumps_used_;
  ++counters_.failures_dumped;
}

template <CycleLike Cycle>
const CycleTelemetry& BasicController<Cycle>::cycle(const OperatorInput& input, double input_time_s) noexcept {
  const double start_nominal = next_start_;
  clock_.sleep_until(next_start_);
  const double t = clock_.now();
  const auto t0 = std::chrono::steady_clock::now();

  tel_.cycle = counters_.cycles;
  tel_.time_s = t;
  tel_.cycle_status = CycleStatus::not_run;
  tel_.wrote = tel_.fresh_state = tel_.stale_state = tel_.stale_input = false;
  tel_.read_return = tel_.write_return = DriverReturn::ok;
  tel_.solve_time_s = 0.0;
  tel_.qp_iterations = 0;
  tel_.result = nullptr;

  // 1. Read, in every mode in which the driver answers.
  const bool invalid_sample = read_state(t);

  // 2. Latched: no command at all.
  if (mode_ != Mode::running) {
    tel_.status = mode_ == Mode::faulted ? ControlStatus::fault : ControlStatus::inactive;
    ++counters_.silent;
    finish(t0, start_nominal);
    return tel_;
  }

  // 3. Watchdogs.
  tel_.stale_state = !have_measured_ || !(t - last_fresh_time_ <= settings_.state_timeout_s);
  tel_.stale_input = !(std::isfinite(input_time_s) && t - input_time_s <= settings_.input_timeout_s);
  if (tel_.stale_state) ++counters_.stale_state;
  if (tel_.stale_input) ++counters_.stale_input;

  if (!have_measured_) {  // nothing to hold against: write nothing
    tel_.status = invalid_sample ? ControlStatus::invalid_input : ControlStatus::hold;
    ++counters_.silent;
    finish(t0, start_nominal);
    return tel_;
  }

  // 4. Solve and check, or hold.
  const bool motion = solve_command(input, t, invalid_sample);
  if (!motion) {
    // The check is repeated on the hold set-point: it fails only if there is none.
    if (!hold_setpoint(measured_, cmd_.position) || !command_is_safe(cmd_.position, measured_)) {
      ++counters_.silent;
      finish(t0, start_nominal);
      return tel_;
    }
  }

  // 5. Write.
  write_command(t, motion);
  finish(t0, start_nominal);
  return tel_;
}

template <CycleLike Cycle>
bool BasicController<Cycle>::read_state(double t) noexcept {
  bool invalid_sample = false;
  const LifecycleState ds = driver_.state();
  if (ds == LifecycleState::active || ds == LifecycleState::inactive) {
    const DriverReturn rr = driver_.read(t, state_);
    tel_.read_return = rr;
    if (rr != DriverReturn::ok) {
      ++counters_.read_errors;
      if (mode_ == Mode::running) mode_ = rr == DriverReturn::error ? Mode::faulted : Mode::inactive;
    } else if (state_.position.size() != dof_ || !detail::all_finite(state_.position) || std::isnan(state_.timestamp)) {
      invalid_sample = true;
    } else if (state_.timestamp > last_stamp_) {
      last_stamp_ = state_.timestamp;
      last_fresh_time_ = t;
      measured_ = state_.position;
      have_measured_ = true;
      tel_.fresh_state = true;
    }
  } else if (mode_ == Mode::running) {
    mode_ = Mode::inactive;  // someone deactivated the driver behind our back
  }
  return invalid_sample;
}

template <CycleLike Cycle>
bool BasicController<Cycle>::solve_command(const OperatorInput& input, double t, bool invalid_sample) noexcept {
  bool motion = false;
  if (tel_.stale_state || tel_.stale_input) {
    tel_.status = ControlStatus::hold;
  } else if (invalid_sample) {
    tel_.status = ControlStatus::invalid_input;
  } else {
    const CycleResult& r = cycle_->step(measured_, input);
    tel_.result = &r;
    tel_.cycle_status = r.status;
    tel_.solve_time_s = r.solve_time_s;
    tel_.qp_iterations = r.qp_iterations;
    tel_.status = to_control_status(r.status);
    if (r.status == CycleStatus::ok) {
      if (r.dq.size() == dof_) {
        cmd_.position = measured_ + r.dq;
        motion = command_is_safe(cmd_.position, measured_);
      }
      if (!motion) {
        tel_.status = ControlStatus::rejected;
        ++counters_.rejected;
      }
    } else if (r.status == CycleStatus::infeasible || r.status == CycleStatus::verification_failed ||
               r.status == CycleStatus::solver_failure) {
      capture_failure(r, input, t);
    }
  }
  return motion;
}

template <CycleLike Cycle>
void BasicController<Cycle>::write_command(double t, bool motion) noexcept {
  cmd_.timestamp = t;
  const DriverReturn wr = driver_.write(cmd_);
  tel_.write_return = wr;
  if (wr == DriverReturn::ok) {
    tel_.wrote = true;
    last_cmd_ = cmd_.position;
    have_cmd_ = true;
    ++counters_.writes;
    if (motion)
      ++counters_.motion;
    else
      ++counters_.holds;
  } else {
    ++counters_.write_errors;
    mode_ = wr == DriverReturn::error ? Mode::faulted : Mode::inactive;
    tel_.status = wr == DriverReturn::error ? ControlStatus::fault : ControlStatus::inactive;
  }
}

template <CycleLike Cycle>
void BasicController<Cycle>::finish(std::chrono::steady_clock::time_point t0, double start_nominal) noexcept {
  tel_.measured = measured_;
  if (!have_measured_) tel_.measured.setConstant(std::numeric_limits<double>::quiet_NaN());
  tel_.command = last_cmd_;
  tel_.cycle_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  cycle_times_.push(tel_.cycle_time_s);
  if (tel_.result) solve_times_.push(tel_.solve_time_s);
  const double end = clock_.now();
  const double deadline = start_nominal + settings_.period_s;
  tel_.deadline_missed = end > deadline;
  if (tel_.deadline_missed) ++counters_.deadline_misses;
  next_start_ = start_nominal + settings_.period_s;
  if (next_start_ < end) next_start_ = end;  // late: restart the grid, do not burst
  ++counters_.cycles;
}

}  // namespace vfix
