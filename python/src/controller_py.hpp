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
        labels_(cycle.labels()) {}

  Controller& get() noexcept { return controller_; }
  Clock& clock() noexcept { return *clock_; }
  const std::shared_ptr<const FixtureLabels>& labels() const noexcept { return labels_; }

 private:
  SimulatedClock own_clock_;
  Clock* clock_;
  Controller controller_;
  std::shared_ptr<const FixtureLabels> labels_;
};

void bind_controller_class(py::module_& m);

}  // namespace vfix::python
