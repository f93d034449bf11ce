#include "vfix/hardware/loopback_driver.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace vfix {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument("loopback driver: " + what); }
void require_nonnegative(double v, const char* name) {
  if (!(std::isfinite(v) && v >= 0.0))
    bad(std::string(name) + ": expected a finite value >= 0, got " + std::to_string(v));
}
void require_probability(double v, const char* name) {
  if (!(v >= 0.0 && v <= 1.0)) bad(std::string(name) + ": expected a probability in [0, 1], got " + std::to_string(v));
}
}  // namespace

std::string_view to_string(FaultKind k) noexcept {
  switch (k) {
    case FaultKind::read_error:
      return "read_error";
    case FaultKind::write_error:
      return "write_error";
    case FaultKind::drop:
      return "drop";
    case FaultKind::stall:
      return "stall";
  }
  return "unknown";
}

void LoopbackRecording::reserve(int dof, int capacity) {
  const auto cap = static_cast<std::size_t>(std::max(capacity, 0));
  size = 0;
  time.assign(cap, kNaN);
  stamp.assign(cap, kNaN);
  read_return.assign(cap, DriverReturn::ok);
  write_return.assign(cap, DriverReturn::ok);
  events.assign(cap, 0);
  measured = MatX::Constant(dof, static_cast<Eigen::Index>(cap), kNaN);
  actual = MatX::Constant(dof, static_cast<Eigen::Index>(cap), kNaN);
  command = MatX::Constant(dof, static_cast<Eigen::Index>(cap), kNaN);
}

LoopbackDriver::LoopbackDriver(const VecX& initial, LoopbackSettings settings)
    : HardwareDriver(static_cast<int>(initial.size())), settings_(std::move(settings)), rng_(settings_.seed) {
  const LoopbackSettings& s = settings_;
  for (Eigen::Index k = 0; k < initial.size(); ++k)
    if (!std::isfinite(initial[k]))
      bad("initial position of joint " + std::to_string(k) + ": expected a finite value, got " +
          std::to_string(initial[k]));
  if (s.latency_cycles < 0 || s.latency_cycles > 100000)
    bad("latency_cycles: expected 0 ... 100000, got " + std::to_string(s.latency_cycles));
  require_nonnegative(s.lag_s, "lag_s");
  require_nonnegative(s.quantization, "quantization");
  require_nonnegative(s.noise, "noise");
  require_probability(s.read_error_rate, "read_error_rate");
  require_probability(s.write_error_rate, "write_error_rate");
  require_probability(s.drop_rate, "drop_rate");
  require_probability(s.stall_rate, "stall_rate");
  if (s.stall_rate > 0.0 && !(std::isfinite(s.stall_duration_s) && s.stall_duration_s > 0.0))
    bad("stall_duration_s: expected a positive duration with stall_rate > 0, got " +
        std::to_string(s.stall_duration_s));
  if (s.record_capacity < 0) bad("record_capacity: expected >= 0, got " + std::to_string(s.record_capacity));
  for (std::size_t i = 0; i < s.faults.size(); ++i) {
    const FaultEvent& e = s.faults[i];
    const std::string where = "faults[" + std::to_string(i) + "]";
    if (!std::isfinite(e.at)) bad(where + ".at: expected a finite time, got " + std::to_string(e.at));
    if (e.kind == FaultKind::stall && !(std::isfinite(e.duration) && e.duration > 0.0))
      bad(where + ".duration: a stall needs a positive duration, got " + std::to_string(e.duration));
  }
  schedule_ = s.faults;
  std::stable_sort(schedule_.begin(), schedule_.end(),
                   [](const FaultEvent& a, const FaultEvent& b) { return a.at < b.at; });
  fired_.assign(schedule_.size(), 0);

  x_ = initial;
  r_ = initial;
  last_measured_ = initial;
  const int slots = s.latency_cycles + 1;
  pending_ = MatX::Zero(initial.size(), slots);
  pending_tag_.assign(static_cast<std::size_t>(slots), -1);
  rec_.reserve(dof(), s.record_capacity);
}

void LoopbackDriver::replay(LoopbackRecording recording) {
  if (recording.size < 0 || recording.size > recording.capacity())
    bad("replay: the recording's size " + std::to_string(recording.size) + " exceeds its capacity " +
        std::to_string(recording.capacity()));
  if (recording.size > 0 && recording.measured.rows() != dof())
    bad("replay: the recording has " + std::to_string(recording.measured.rows()) + " joints, the driver " +
        std::to_string(dof()));
  replay_ = std::move(recording);
  replay_next_ = 0;
  replay_active_ = true;
}

void LoopbackDriver::set_actual_position(const VecX& q) {
  if (q.size() != dof() || !q.allFinite())
    bad("set_actual_position: expected " + std::to_string(dof()) + " finite values");
  x_ = q;
  r_ = q;
  std::fill(pending_tag_.begin(), pending_tag_.end(), -1);
}

bool LoopbackDriver::scheduled(FaultKind kind, double time_s) noexcept {
  for (std::size_t i = 0; i < schedule_.size(); ++i) {
    if (schedule_[i].at > time_s) break;
    if (!fired_[i] && schedule_[i].kind == kind) {
      fired_[i] = 1;
      if (kind == FaultKind::stall) stall_until_ = std::max(stall_until_, schedule_[i].at + schedule_[i].duration);
      return true;
    }
  }
  return false;
}

bool LoopbackDriver::random_event(double rate) noexcept { return rate > 0.0 && uniform_(rng_) < rate; }

void LoopbackDriver::open_slot(double time_s) noexcept {
  ++cycles_;
  in_cycle_stall_ = false;
  if (rec_.size < rec_.capacity()) {
    slot_ = rec_.size++;
    const auto i = static_cast<std::size_t>(slot_);
    rec_.time[i] = time_s;
    rec_.stamp[i] = kNaN;
    rec_.read_return[i] = DriverReturn::ok;
    rec_.write_return[i] = DriverReturn::ok;
    rec_.events[i] = 0;
    rec_.command.col(slot_).setConstant(kNaN);
    rec_.measured.col(slot_).setConstant(kNaN);
  } else {
    slot_ = -1;
  }
}

DriverReturn LoopbackDriver::do_read(double time_s, JointState& out) noexcept {
  if (replay_active_) return replay_read(time_s, out);
  const std::int64_t j = cycles_;  // this cycle
  open_slot(time_s);

  // Advance the joints to this cycle: the command of cycle j − 1 − L arrives.
  const int slots = settings_.latency_cycles + 1;
  const std::int64_t tag = j - 1 - settings_.latency_cycles;
  if (tag >= 0) {
    const auto s = static_cast<std::size_t>(tag % slots);
    if (pending_tag_[s] == tag) {
      r_ = pending_.col(static_cast<Eigen::Index>(s));
      have_setpoint_ = true;
      pending_tag_[s] = -1;
    }
  }
  if (j > 0) {
    if (settings_.lag_s > 0.0) {
      const double dt = time_s - last_time_;
      const double alpha = dt > 0.0 ? 1.0 - std::exp(-dt / settings_.lag_s) : 0.0;
      x_ += alpha * (r_ - x_);
    } else {
      x_ = r_;  // exact: x + (r − x) need not round to r
    }
  }
  last_time_ = time_s;
  if (slot_ >= 0) rec_.actual.col(slot_) = x_;

  // Faults of the read side.
  if (scheduled(FaultKind::read_error, time_s) || random_event(settings_.read_error_rate)) {
    ++read_errors_;
    if (slot_ >= 0) {
      rec_.read_return[static_cast<std::size_t>(slot_)] = DriverReturn::error;
      rec_.events[static_cast<std::size_t>(slot_)] |= LoopbackRecording::read_failed;
    }
    return DriverReturn::error;
  }
  const bool new_stall = scheduled(FaultKind::stall, time_s);
  if (!new_stall && !(time_s < stall_until_) && random_event(settings_.stall_rate))
    stall_until_ = time_s + settings_.stall_duration_s;

  if (time_s < stall_until_) {
    in_cycle_stall_ = true;
    ++stall_cycles_;
    if (slot_ >= 0) rec_.events[static_cast<std::size_t>(slot_)] |= LoopbackRecording::stalled;
  } else {
    for (Eigen::Index k = 0; k < x_.size(); ++k) {
      double v = x_[k];
      if (settings_.noise > 0.0) v += settings_.noise * gauss_(rng_);
      if (settings_.quantization > 0.0) v = settings_.quantization * std::round(v / settings_.quantization);
      last_measured_[k] = v;
    }
    last_stamp_ = time_s;
  }
  out.position = last_measured_;
  out.timestamp = last_stamp_;
  if (slot_ >= 0) {
    rec_.measured.col(slot_) = last_measured_;
    rec_.stamp[static_cast<std::size_t>(slot_)] = last_stamp_;
  }
  return DriverReturn::ok;
}

DriverReturn LoopbackDriver::do_write(const JointCommand& command) noexcept {
  if (replay_active_) return replay_write(command);
  ++writes_;
  const auto fail = [this](std::uint8_t extra) {
    ++write_errors_;
    if (slot_ >= 0) {
      rec_.write_return[static_cast<std::size_t>(slot_)] = DriverReturn::error;
      rec_.events[static_cast<std::size_t>(slot_)] |= LoopbackRecording::write_failed | extra;
    }
    return DriverReturn::error;
  };
  if (cycles_ == 0) return fail(0);  // a write before the first read: protocol error
  if (slot_ >= 0) {
    rec_.command.col(slot_) = command.position;
    rec_.events[static_cast<std::size_t>(slot_)] |= LoopbackRecording::wrote;
  }
  if (!command.position.allFinite()) return fail(0);
  if (scheduled(FaultKind::write_error, last_time_) || random_event(settings_.write_error_rate)) return fail(0);
  if (scheduled(FaultKind::drop, last_time_) || random_event(settings_.drop_rate)) {
    ++dropped_;
    if (slot_ >= 0) rec_.events[static_cast<std::size_t>(slot_)] |= LoopbackRecording::dropped;
    return DriverReturn::ok;  // the sender cannot tell: the packet is simply lost
  }
  if (in_cycle_stall_) {
    ++stalled_cmds_;
    return DriverReturn::ok;
  }
  const std::int64_t j = cycles_ - 1;
  const int slots = settings_.latency_cycles + 1;
  const auto s = static_cast<std::size_t>(j % slots);
  if (pending_tag_[s] == j) {
    ++superseded_;
    --applied_;
  }
  pending_.col(static_cast<Eigen::Index>(s)) = command.position;
  pending_tag_[s] = j;
  ++applied_;
  if (slot_ >= 0) rec_.events[static_cast<std::size_t>(slot_)] |= LoopbackRecording::applied;
  return DriverReturn::ok;
}

DriverReturn LoopbackDriver::replay_read(double time_s, JointState& out) noexcept {
  open_slot(time_s);
  const auto mark = [this](DriverReturn r) {
    if (slot_ >= 0) {
      rec_.read_return[static_cast<std::size_t>(slot_)] = r;
      if (r != DriverReturn::ok) rec_.events[static_cast<std::size_t>(slot_)] |= LoopbackRecording::read_failed;
    }
  };
  if (replay_next_ >= replay_.size) {
    mark(DriverReturn::deactivate);
    ++read_errors_;
    return DriverReturn::deactivate;  // end of the recording
  }
  const int i = replay_next_++;
  const auto iu = static_cast<std::size_t>(i);
  const DriverReturn r = replay_.read_return[iu];
  mark(r);
  if (slot_ >= 0) {
    rec_.actual.col(slot_) = replay_.actual.col(i);
    rec_.events[static_cast<std::size_t>(slot_)] |= replay_.events[iu] & LoopbackRecording::stalled;
  }
  in_cycle_stall_ = (replay_.events[iu] & LoopbackRecording::stalled) != 0;
  if (r != DriverReturn::ok) {
    ++read_errors_;
    return r;
  }
  if (in_cycle_stall_) ++stall_cycles_;
  out.position = replay_.measured.col(i);
  out.timestamp = replay_.stamp[iu];
  if (slot_ >= 0) {
    rec_.measured.col(slot_) = out.position;
    rec_.stamp[static_cast<std::size_t>(slot_)] = out.timestamp;
  }
  return DriverReturn::ok;
}

DriverReturn LoopbackDriver::replay_write(const JointCommand& command) noexcept {
  ++writes_;
  const int i = replay_next_ - 1;
  if (slot_ >= 0) {
    rec_.command.col(slot_) = command.position;
    rec_.events[static_cast<std::size_t>(slot_)] |= LoopbackRecording::wrote;
  }
  DriverReturn r = DriverReturn::ok;
  if (i >= 0 && i < replay_.size) r = replay_.write_return[static_cast<std::size_t>(i)];
  if (r != DriverReturn::ok) {
    ++write_errors_;
    if (slot_ >= 0) {
      rec_.write_return[static_cast<std::size_t>(slot_)] = r;
      rec_.events[static_cast<std::size_t>(slot_)] |= LoopbackRecording::write_failed;
    }
  } else {
    ++applied_;
    if (slot_ >= 0) rec_.events[static_cast<std::size_t>(slot_)] |= LoopbackRecording::applied;
  }
  return r;
}

}  // namespace vfix
