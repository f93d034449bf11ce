#include "vfix/hardware/driver.hpp"

#include <stdexcept>
#include <string>

namespace vfix {

std::string_view to_string(DriverReturn r) noexcept {
  switch (r) {
    case DriverReturn::ok:
      return "ok";
    case DriverReturn::error:
      return "error";
    case DriverReturn::deactivate:
      return "deactivate";
  }
  return "unknown";
}

std::string_view to_string(LifecycleState s) noexcept {
  switch (s) {
    case LifecycleState::unconfigured:
      return "unconfigured";
    case LifecycleState::inactive:
      return "inactive";
    case LifecycleState::active:
      return "active";
    case LifecycleState::finalized:
      return "finalized";
  }
  return "unknown";
}

HardwareDriver::HardwareDriver(int dof) : dof_(dof) {
  if (dof < 1) throw std::invalid_argument("driver: expected at least one joint, got dof = " + std::to_string(dof));
}

DriverReturn HardwareDriver::configure() {
  if (state_ != LifecycleState::unconfigured) return DriverReturn::error;
  const DriverReturn r = on_configure();
  if (r == DriverReturn::ok) state_ = LifecycleState::inactive;
  return r;
}

DriverReturn HardwareDriver::activate() {
  if (state_ != LifecycleState::inactive) return DriverReturn::error;
  const DriverReturn r = on_activate();
  if (r == DriverReturn::ok) {
    state_ = LifecycleState::active;
    latched_ = false;
  }
  return r;
}

DriverReturn HardwareDriver::deactivate() {
  if (state_ != LifecycleState::active) return DriverReturn::error;
  const DriverReturn r = on_deactivate();
  // Deactivation always leaves the active state: a driver that cannot stop cleanly must not
  // keep accepting commands.
  state_ = LifecycleState::inactive;
  return r;
}

DriverReturn HardwareDriver::cleanup() {
  if (state_ != LifecycleState::inactive) return DriverReturn::error;
  const DriverReturn r = on_cleanup();
  if (r == DriverReturn::ok) state_ = LifecycleState::unconfigured;
  return r;
}

DriverReturn HardwareDriver::shutdown() {
  if (state_ == LifecycleState::finalized) return DriverReturn::ok;
  if (state_ == LifecycleState::active) on_deactivate();
  const DriverReturn r = on_shutdown();
  state_ = LifecycleState::finalized;
  return r;
}

DriverReturn HardwareDriver::read(double time_s, JointState& out) noexcept {
  if (state_ != LifecycleState::active && state_ != LifecycleState::inactive) return DriverReturn::error;
  if (out.position.size() != dof_) return DriverReturn::error;
  const DriverReturn r = do_read(time_s, out);
  if (r != DriverReturn::ok) latched_ = true;
  return r;
}

DriverReturn HardwareDriver::write(const JointCommand& command) noexcept {
  if (state_ != LifecycleState::active || latched_ || command.position.size() != dof_) {
    ++refused_;
    return DriverReturn::error;
  }
  const DriverReturn r = do_write(command);
  if (r != DriverReturn::ok) latched_ = true;
  return r;
}

}  // namespace vfix
