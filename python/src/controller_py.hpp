#pragma once
// The Python-side Controller, shared by bind_control.cpp (drivers, settings) and
// bind_controller.cpp (the class itself).
#include <memory>

#include "cycle_solver_py.hpp"
#include "vfix/control/controller.hpp"

namespace vfix::python {

/// The controller with the clock it runs on (a SimulatedClock of its own unless one is given).
class PyController {
 public:
  PyController(HardwareDriver& driver, PyCycleSolver& cycle, const ControllerSettings& settings, Clock* clock)
      : clock_(clock ? clock : &own_clock_),
        controller_(driver, *clock_, cycle.solver(), settings),
        labels_(cycle.labels()),
        cycle_(cycle) {}

  Controller& get() noexcept { return controller_; }
  Clock& clock() noexcept { return *clock_; }
  const std::shared_ptr<const FixtureLabels>& labels() const noexcept { return labels_; }
  UseFlag& cycle_in_use() noexcept { return cycle_.in_use; }
  UseFlag in_use;

 private:
  SimulatedClock own_clock_;
  Clock* clock_;
  Controller controller_;
  std::shared_ptr<const FixtureLabels> labels_;
  PyCycleSolver& cycle_;
};

/// Claims the controller and its cycle solver for one call.
struct ControllerClaim {
  explicit ControllerClaim(PyController& c)
      : controller(c.in_use, "Controller"), cycle(c.cycle_in_use(), "CycleSolver") {}
  UseFlag::Claim controller;
  UseFlag::Claim cycle;
};

void bind_controller_class(py::module_& m);

}  // namespace vfix::python
