#pragma once
/// @file
/// A simulated driver: each command becomes the next state, optionally through latency, a
/// first-order lag, encoder quantization and noise, with injected faults. It records every
/// cycle and can replay a recording. The tests and `vfix run` use it.
///
/// Model (one driver cycle = one read()): let u_k be the command written in cycle k and x the
/// true joint position. At the read of cycle j (time t_j) the driver first advances
///     r  = u_{j−1−L}                      (L = latency_cycles; r keeps its last value when
///                                          that command was dropped, lost or never sent)
///     x ← x + α (r − x),  α = 1 − exp(−(t_j − t_{j−1}) / τ)   (α = 1 when τ = lag_s = 0)
/// and then returns  measured = Q(x + σ·n),  n ~ N(0, 1) per joint (seeded),
/// Q(v) = quantization · round(v / quantization) (identity when quantization = 0).
/// With L = 0 and τ = 0 the command written in cycle k is the state read in cycle k + 1.
///
/// Faults (scheduled by time and/or random with a per-cycle probability, seeded):
/// - read_error: read() returns error (the driver latches, see driver.hpp).
/// - write_error: write() returns error; the command is not applied.
/// - drop: write() returns ok but the command is lost (counted in dropped_commands()).
/// - stall: for `duration` seconds read() returns ok with the previous sample and timestamp
///   (no fresh data), and commands written meanwhile are lost (counted in stalled_commands()).
///   The joints keep moving toward the last set-point that arrived.
/// A scheduled event fires at the first read() (read_error, stall) or write() (write_error,
/// drop) whose time is ≥ its `at`; a write's time is the time of the cycle's read. A stall
/// lasts until at + duration.
/// The driver itself refuses (error, counted in write_errors()) a command with a non-finite
/// value and a write() before the first read().

#include <cstdint>
#include <random>
#include <string_view>
#include <vector>

#include "vfix/hardware/driver.hpp"

namespace vfix {

enum class FaultKind { read_error, write_error, drop, stall };
/// "read_error", "write_error", "drop" or "stall".
std::string_view to_string(FaultKind k) noexcept;

/// One scheduled fault.
struct FaultEvent {
  double at = 0.0;  ///< time [s] (clock of read()/the command timestamp) from which it fires
  FaultKind kind = FaultKind::drop;
  double duration = 0.0;  ///< stall length [s]; ignored for other kinds
};

struct LoopbackSettings {
  int latency_cycles = 0;          ///< L: a command takes effect L cycles later [cycles], ≥ 0
  double lag_s = 0.0;              ///< τ: first-order lag time constant [s], ≥ 0 (0: none)
  double quantization = 0.0;       ///< encoder resolution [m or rad], ≥ 0 (0: none)
  double noise = 0.0;              ///< σ: encoder noise standard deviation [m or rad], ≥ 0
  std::uint64_t seed = 1;          ///< seeds the noise and the random faults
  std::vector<FaultEvent> faults;  ///< scheduled faults (any order)
  double read_error_rate = 0.0;    ///< probability per read() of a random read_error, in [0, 1]
  double write_error_rate = 0.0;   ///< probability per write() of a random write_error
  double drop_rate = 0.0;          ///< probability per write() of a random drop
  double stall_rate = 0.0;         ///< probability per read() that a random stall begins
  double stall_duration_s = 0.01;  ///< length of a random stall [s], > 0 when stall_rate > 0
  int record_capacity = 0;         ///< cycles recorded (preallocated); later cycles are counted only
};

/// What the driver saw and did, one column / entry per cycle (per read()). Storage is reserved
/// once; `size` entries are in use.
struct LoopbackRecording {
  /// Bits of `events`.
  enum Event : std::uint8_t {
    wrote = 1,         ///< write() was called in this cycle
    applied = 2,       ///< the command reached the joints (not dropped / lost / refused)
    dropped = 4,       ///< drop fault
    stalled = 8,       ///< read during a stall (stale sample); commands in it are lost
    read_failed = 16,  ///< read() returned error or deactivate
    write_failed = 32  ///< write() returned error
  };
  int size = 0;               ///< cycles recorded
  std::vector<double> time;   ///< time passed to read() [s]
  std::vector<double> stamp;  ///< timestamp returned by read() [s]
  std::vector<DriverReturn> read_return;
  std::vector<DriverReturn> write_return;  ///< ok when no write() happened in the cycle
  std::vector<std::uint8_t> events;        ///< Event bits
  MatX measured;                           ///< dof × capacity: what read() returned
  MatX actual;                             ///< dof × capacity: true joint position after the advance
  MatX command;                            ///< dof × capacity: what write() received (NaN if none)

  /// Setup: reserve `capacity` cycles of `dof` joints (allocates), size = 0.
  void reserve(int dof, int capacity);
  int capacity() const noexcept { return static_cast<int>(time.size()); }
};

class LoopbackDriver final : public HardwareDriver {
 public:
  /// @param initial the true joint position at start [m or rad], size = dof
  /// @throws std::invalid_argument naming the setting that is out of range (negative lag,
  ///         latency, noise, quantization, rates outside [0, 1], non-finite values, a stall
  ///         without a positive duration, a non-finite initial position).
  LoopbackDriver(const VecX& initial, LoopbackSettings settings = {});

  /// Setup: switch to replay. Each read() returns the next recorded cycle (return code,
  /// measured position, timestamp) and each write() the recorded write return code, so a
  /// deterministic controller reproduces the recorded run; the commands it writes are recorded
  /// anew. After the last recorded cycle read() returns deactivate. Faults, noise and the joint
  /// model are not applied in replay. @throws std::invalid_argument if the dof differs.
  void replay(LoopbackRecording recording);
  bool replaying() const noexcept { return replay_active_; }

  const LoopbackSettings& settings() const noexcept { return settings_; }
  const LoopbackRecording& recording() const noexcept { return rec_; }
  /// Cycles run: read() calls that reached the driver (inactive or active state).
  std::int64_t cycles() const noexcept { return cycles_; }
  /// Cycles beyond record_capacity (counted, not recorded): cycles() = recording().size + this.
  std::int64_t unrecorded_cycles() const noexcept { return cycles_ - rec_.size; }
  std::int64_t commands_received() const noexcept { return writes_; }
  std::int64_t commands_applied() const noexcept { return applied_; }
  std::int64_t dropped_commands() const noexcept { return dropped_; }
  std::int64_t stalled_commands() const noexcept { return stalled_cmds_; }
  std::int64_t read_errors() const noexcept { return read_errors_; }
  std::int64_t write_errors() const noexcept { return write_errors_; }
  std::int64_t stall_cycles() const noexcept { return stall_cycles_; }
  /// Commands replaced by a second write() in the same cycle (only the last one is applied).
  std::int64_t superseded_commands() const noexcept { return superseded_; }
  /// Not real-time: displace the joints (the arm pushed by hand, or back-driven while the
  /// controller was faulted). The set-point the joints follow becomes `q` as well, as a
  /// position-controlled joint that is moved by hand and then re-enabled would do; commands
  /// still in flight (latency) are discarded.
  /// @throws std::invalid_argument on a wrong size or a non-finite value.
  void set_actual_position(const VecX& q);
  /// True joint position now (the simulation's ground truth) [m or rad].
  const VecX& actual_position() const noexcept { return x_; }
  /// The set-point the joints are moving toward [m or rad].
  const VecX& active_setpoint() const noexcept { return r_; }

 protected:
  DriverReturn do_read(double time_s, JointState& out) noexcept override;
  DriverReturn do_write(const JointCommand& command) noexcept override;

 private:
  bool scheduled(FaultKind kind, double time_s) noexcept;
  bool random_event(double rate) noexcept;
  void open_slot(double time_s) noexcept;
  DriverReturn replay_read(double time_s, JointState& out) noexcept;
  DriverReturn replay_write(const JointCommand& command) noexcept;

  LoopbackSettings settings_;
  std::vector<FaultEvent> schedule_;  // sorted by time
  std::vector<char> fired_;           // one per schedule_ entry
  std::mt19937_64 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};

  VecX x_, r_;  // true position, active set-point
  bool have_setpoint_ = false;
  MatX pending_;                           // dof × (L+1) ring of commands by cycle
  std::vector<std::int64_t> pending_tag_;  // cycle of each ring slot, −1 if empty/lost
  VecX last_measured_;
  double last_stamp_ = -std::numeric_limits<double>::infinity();
  double last_time_ = std::numeric_limits<double>::quiet_NaN();
  double stall_until_ = -std::numeric_limits<double>::infinity();
  std::int64_t cycles_ = 0;  // read() calls; the current cycle is cycles_ − 1
  std::int64_t writes_ = 0, applied_ = 0, dropped_ = 0, stalled_cmds_ = 0;
  std::int64_t read_errors_ = 0, write_errors_ = 0, stall_cycles_ = 0, superseded_ = 0;
  bool in_cycle_stall_ = false;  // the current cycle's read was stale
  int slot_ = -1;                // recording slot of the current cycle, −1 if none
  LoopbackRecording rec_;
  LoopbackRecording replay_;
  int replay_next_ = 0;
  bool replay_active_ = false;
};

}  // namespace vfix
