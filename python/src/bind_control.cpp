// vfix.Controller, vfix.LoopbackDriver, their settings and the clocks (include/vfix/control/,
// include/vfix/hardware/): the control loop around the cycle, on a simulated driver.
#include <memory>
#include <string>

#include "bindings.hpp"
#include "controller_py.hpp"
#include "cycle_solver_py.hpp"
#include "settings_class.hpp"
#include "vfix/control/controller.hpp"
#include "vfix/hardware/loopback_driver.hpp"

namespace vfix::python {
namespace {

constexpr std::initializer_list<std::pair<const char*, FaultKind>> kFaultKinds = {
    {"read_error", FaultKind::read_error},
    {"write_error", FaultKind::write_error},
    {"drop", FaultKind::drop},
    {"stall", FaultKind::stall}};

/// faults = [{"at": s, "kind": "stall", "duration": s}, ...], as in the scenario's driver.faults.
std::vector<FaultEvent> read_faults(py::handle list) {
  if (!py::isinstance<py::sequence>(list) || py::isinstance<py::str>(list))
    fail("LoopbackSettings.faults: expected a list of {at, kind, duration} dicts, got " + describe(list));
  std::vector<FaultEvent> out;
  for (const py::handle item : list) {
    const std::string who = "LoopbackSettings.faults[" + std::to_string(out.size()) + "]";
    if (!py::isinstance<py::dict>(item)) fail(who + ": expected a dict {at, kind, duration}, got " + describe(item));
    const py::dict d = py::reinterpret_borrow<py::dict>(item);
    for (const auto& [k, v] : d) {
      const std::string key = py::str(k).cast<std::string>();
      if (key != "at" && key != "kind" && key != "duration")
        fail(who + ": unknown key '" + key + "' (allowed: at, kind, duration)");
    }
    if (!d.contains("at") || !d.contains("kind")) fail(who + ": expected the keys at and kind");
    FaultEvent e;
    e.at = to_double(d["at"], who + ".at");
    e.kind = to_choice<FaultKind>(d["kind"], who + ".kind", kFaultKinds);
    if (d.contains("duration")) e.duration = to_double(d["duration"], who + ".duration");
    out.push_back(e);
  }
  return out;
}

py::list faults_list(const LoopbackSettings& s) {
  py::list l;
  for (const FaultEvent& e : s.faults) {
    py::dict d;
    d["at"] = e.at;
    d["kind"] = std::string(to_string(e.kind));
    d["duration"] = e.duration;
    l.append(d);
  }
  return l;
}

void bind_settings(py::module_& m) {
  SettingsClass<ControllerSettings>(m, "ControllerSettings", "Settings of the control loop (controller.hpp)")
      .real("period_s", &ControllerSettings::period_s, "cycle period [s]; must equal the cycle's dt")
      .real("input_timeout_s", &ControllerSettings::input_timeout_s, "operator-input watchdog [s]")
      .real("state_timeout_s", &ControllerSettings::state_timeout_s, "driver watchdog [s]")
      .real("velocity_scale", &ControllerSettings::velocity_scale, "increment check uses scale * qdot_max * period")
      .real("limit_tolerance", &ControllerSettings::limit_tolerance, "slack of the limit checks [m or rad]")
      .integer("dump_capacity", &ControllerSettings::dump_capacity, "failing cycles whose QP is kept")
      .integer("timing_capacity", &ControllerSettings::timing_capacity, "timing samples kept")
      .finish();

  SettingsClass<LoopbackSettings>(m, "LoopbackSettings",
                                  "The simulated driver (the scenario's driver: section, loopback_driver.hpp)")
      .integer("latency_cycles", &LoopbackSettings::latency_cycles, "a command takes effect this many cycles later")
      .real("lag_s", &LoopbackSettings::lag_s, "first-order lag time constant [s]")
      .real("quantization", &LoopbackSettings::quantization, "encoder resolution [m or rad]")
      .real("noise", &LoopbackSettings::noise, "encoder noise standard deviation [m or rad]")
      .custom(
          "seed", [](const LoopbackSettings& s) { return s.seed; },
          [](LoopbackSettings& s, py::handle v) {
            const int seed = to_int(v, "LoopbackSettings.seed");
            if (seed < 0) fail("LoopbackSettings.seed: expected an integer >= 0, got " + std::to_string(seed));
            s.seed = static_cast<std::uint64_t>(seed);
          },
          "seeds the noise and the random faults")
      .custom(
          "faults", &faults_list, [](LoopbackSettings& s, py::handle v) { s.faults = read_faults(v); },
          "scheduled faults: list of {at [s], kind, duration [s]}")
      .real("read_error_rate", &LoopbackSettings::read_error_rate, "probability per read of a read_error")
      .real("write_error_rate", &LoopbackSettings::write_error_rate, "probability per write of a write_error")
      .real("drop_rate", &LoopbackSettings::drop_rate, "probability per write of a drop")
      .real("stall_rate", &LoopbackSettings::stall_rate, "probability per read that a stall begins")
      .real("stall_duration_s", &LoopbackSettings::stall_duration_s, "length of a random stall [s]")
      .integer("record_capacity", &LoopbackSettings::record_capacity, "cycles recorded")
      .finish();
}

void bind_driver(py::module_& m) {
  auto ret = [](DriverReturn r) { return std::string(to_string(r)); };
  py::class_<HardwareDriver>(m, "HardwareDriver", "Base of the drivers: lifecycle and counters")
      .def_property_readonly("dof", &HardwareDriver::dof)
      .def_property_readonly("state", [](const HardwareDriver& d) { return std::string(to_string(d.state())); })
      .def_property_readonly("error_latched", &HardwareDriver::error_latched)
      .def_property_readonly("refused_writes", &HardwareDriver::refused_writes)
      .def("configure", [ret](HardwareDriver& d) { return ret(d.configure()); })
      .def("activate", [ret](HardwareDriver& d) { return ret(d.activate()); })
      .def("deactivate", [ret](HardwareDriver& d) { return ret(d.deactivate()); })
      .def("cleanup", [ret](HardwareDriver& d) { return ret(d.cleanup()); })
      .def("shutdown", [ret](HardwareDriver& d) { return ret(d.shutdown()); });

  py::class_<LoopbackDriver, HardwareDriver>(m, "LoopbackDriver",
                                             "Simulated joints: each command becomes the next state")
      .def(py::init([](const py::handle& initial, const py::object& settings) {
             return std::make_unique<LoopbackDriver>(
                 to_vector(initial, "initial"),
                 settings.is_none() ? LoopbackSettings{} : settings.cast<LoopbackSettings>());
           }),
           py::arg("initial"), py::arg("settings") = py::none())
      .def_property_readonly("settings", &LoopbackDriver::settings)
      .def_property_readonly("actual_position", [](const LoopbackDriver& d) { return VecX(d.actual_position()); })
      .def_property_readonly("active_setpoint", [](const LoopbackDriver& d) { return VecX(d.active_setpoint()); })
      .def(
          "set_actual_position",
          [](LoopbackDriver& d, const py::handle& q) { d.set_actual_position(to_vector(q, "q", d.dof())); },
          py::arg("q"), "displace the joints (pushed by hand)")
      .def_property_readonly("cycles", &LoopbackDriver::cycles)
      .def_property_readonly("commands_received", &LoopbackDriver::commands_received)
      .def_property_readonly("commands_applied", &LoopbackDriver::commands_applied)
      .def_property_readonly("dropped_commands", &LoopbackDriver::dropped_commands)
      .def_property_readonly("stalled_commands", &LoopbackDriver::stalled_commands)
      .def_property_readonly("read_errors", &LoopbackDriver::read_errors)
      .def_property_readonly("write_errors", &LoopbackDriver::write_errors)
      .def_property_readonly("stall_cycles", &LoopbackDriver::stall_cycles);

  py::class_<Clock>(m, "Clock", "Time source of the control loop [s]").def("now", &Clock::now);
  py::class_<SimulatedClock, Clock>(m, "SimulatedClock", "Simulated time: sleeping jumps there at once")
      .def(py::init<double>(), py::arg("start") = 0.0)
      .def("advance", &SimulatedClock::advance, py::arg("dt"));
  py::class_<SteadyClock, Clock>(m, "SteadyClock", "The steady clock; the controller sleeps until each period")
      .def(py::init<>());
}

}  // namespace

void bind_control(py::module_& m) {
  bind_settings(m);
  bind_driver(m);
  bind_controller_class(m);
}

}  // namespace vfix::python
