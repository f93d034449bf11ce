#pragma once
/// @file
/// The hardware driver interface: how the controller talks to a robot's joints, in the spirit
/// of ros2_control's hardware components (lifecycle states, return codes, no exceptions in
/// the real-time path).
///
/// Lifecycle (a state machine; the transitions are the non-real-time member functions):
///
///     unconfigured --configure()--> inactive --activate()--> active
///          ^                         |    ^                     |
///          +------- cleanup() -------+    +--- deactivate() ----+
///     any state --shutdown()--> finalized   (terminal)
///
/// - unconfigured: constructed; no communication, no resources held.
/// - inactive: communication is set up; read() works, write() refuses (returns error).
/// - active: read() and write() work; commands move the joints.
/// - finalized: shut down; every call returns error.
///
/// Errors latch: once read() or write() returned DriverReturn::error, write() refuses every
/// command (returns error) until the driver is activated again (deactivate() + activate()).
/// This enforces "no motion after a driver error until explicit re-activation" at the driver
/// as well as in the controller.

#include <cstdint>
#include <limits>
#include <string_view>

#include "vfix/core/types.hpp"

namespace vfix {

/// Outcome of a driver call (as ros2_control's return_type / CallbackReturn).
enum class DriverReturn {
  ok,         ///< done
  error,      ///< failed: the controller must stop commanding motion (latched)
  deactivate  ///< the hardware asks to be deactivated (e.g. an emergency stop): no motion
};
/// "ok", "error" or "deactivate".
std::string_view to_string(DriverReturn r) noexcept;

enum class LifecycleState { unconfigured, inactive, active, finalized };
/// "unconfigured", "inactive", "active" or "finalized".
std::string_view to_string(LifecycleState s) noexcept;

/// One measurement of the joints.
struct JointState {
  VecX position;  ///< measured joint positions [m or rad], size dof
  /// When the sample was measured [s], in the clock passed to read(). A sample is fresh when its
  /// timestamp is newer than the previous one; a stalled driver returns the old timestamp.
  /// Timestamps must increase over the driver's whole life, across re-activation too: the
  /// controller treats a sample that is not newer than the last fresh one as stale.
  double timestamp = -std::numeric_limits<double>::infinity();

  JointState() = default;
  explicit JointState(int dof) : position(VecX::Zero(dof)) {}
};

/// One command to the joints: ABSOLUTE position set-points (not increments). The controller
/// computes them as the MEASURED state + Δq of the cycle (or a hold set-point), so a lost
/// command cannot accumulate into a drift, and re-activation needs no increment history.
struct JointCommand {
  VecX position;           ///< position set-points [m or rad], size dof
  double timestamp = 0.0;  ///< controller clock when the command was computed [s]

  JointCommand() = default;
  explicit JointCommand(int dof) : position(VecX::Zero(dof)) {}
};

/// Base class of every driver. The lifecycle bookkeeping lives here (non-virtual public
/// functions); a driver implements the on_*() hooks and do_read()/do_write().
class HardwareDriver {
 public:
  virtual ~HardwareDriver() = default;
  HardwareDriver(const HardwareDriver&) = delete;
  HardwareDriver& operator=(const HardwareDriver&) = delete;

  /// Number of joints read and commanded.
  int dof() const noexcept { return dof_; }
  LifecycleState state() const noexcept { return state_; }
  /// True after read()/write() returned error or deactivate, until the next activate().
  bool error_latched() const noexcept { return latched_; }
  /// write() calls refused by the lifecycle (not active, or an error latched): counted, so
  /// that nothing is lost without being counted.
  std::int64_t refused_writes() const noexcept { return refused_; }

  /// unconfigured → inactive. Not real-time. Returns error from any other state.
  DriverReturn configure();
  /// inactive → active; clears the error latch. Not real-time. Returns error otherwise.
  DriverReturn activate();
  /// active → inactive. Not real-time. Returns error from any other state.
  DriverReturn deactivate();
  /// inactive → unconfigured. Not real-time.
  DriverReturn cleanup();
  /// any → finalized (deactivates first when active). Not real-time. Idempotent.
  DriverReturn shutdown();

  /// Real-time: read the joints. Valid in the inactive and active states (error otherwise).
  /// @param time_s the controller's clock now [s]; a real driver may stamp samples with its
  ///        own clock instead, a simulated one uses it as the simulation time.
  /// @param out sized dof by the caller; filled on ok (on error its content is unspecified).
  /// An error or deactivate answer latches (see the file comment). Never throws.
  DriverReturn read(double time_s, JointState& out) noexcept;
  /// Real-time: send position set-points. Valid in the active state without a latched error;
  /// returns error otherwise (and does not pass the command on). Never throws.
  DriverReturn write(const JointCommand& command) noexcept;

 protected:
  /// @throws std::invalid_argument if dof < 1.
  explicit HardwareDriver(int dof);

  virtual DriverReturn on_configure() { return DriverReturn::ok; }
  virtual DriverReturn on_activate() { return DriverReturn::ok; }
  virtual DriverReturn on_deactivate() { return DriverReturn::ok; }
  virtual DriverReturn on_cleanup() { return DriverReturn::ok; }
  virtual DriverReturn on_shutdown() { return DriverReturn::ok; }
  /// Real-time hooks, called only in a state where the call is valid.
  virtual DriverReturn do_read(double time_s, JointState& out) noexcept = 0;
  virtual DriverReturn do_write(const JointCommand& command) noexcept = 0;

 private:
  int dof_;
  LifecycleState state_ = LifecycleState::unconfigured;
  bool latched_ = false;
  std::int64_t refused_ = 0;
};

}  // namespace vfix
