// vfix.load_scenario: a scenario file read and validated (include/vfix/io/scenario.hpp); its
// errors are vfix.Error with the one line `vfix run` prints (file, key path, what was expected).
#include <memory>
#include <string>

#include "bindings.hpp"
#include "convert.hpp"
#include "vfix/io/scenario.hpp"

namespace vfix::python {

void bind_scenario(py::module_& m) {
  py::class_<Scenario, std::shared_ptr<Scenario>>(m, "Scenario", "A validated scenario file (docs/scenario-format.md)")
      .def_property_readonly("file", [](const Scenario& s) { return name_str(s.file); })
      .def_property_readonly("rate_hz", [](const Scenario& s) { return s.control.rate_hz; })
      .def_property_readonly("dt", &Scenario::dt)
      .def_property_readonly("total_cycles", &Scenario::total_cycles)
      .def_property_readonly("duration_s", &Scenario::total_duration)
      .def_property_readonly("phases", [](const Scenario& s) {
        py::list names;
        for (const PhaseSpec& p : s.phases) names.append(name_str(p.name));
        return names;
      }, "phase names, in order")
      .def("load_robot", [](const Scenario& s) { return std::make_shared<RobotModel>(load_robot(s)); },
           "the robot of robot: (URDF, base, tip), q0 checked against it")
      .def("initial_positions", [](const Scenario& s, const RobotModel& r) { return initial_positions(s, r); },
           py::arg("robot"), "robot.q0 as a vector (zeros elsewhere)")
      .def("cycle_config", &make_cycle_config, "the CycleConfig of control: and robot:")
      .def("__repr__", [](const Scenario& s) { return "<vfix.Scenario " + s.file + ">"; });
  m.def("load_scenario",
        [](const py::handle& path) { return std::make_shared<Scenario>(load_scenario(to_string_arg(path, "path"))); },
        py::arg("path"), "Reads and validates a scenario file; vfix.Error names the file, key and what was expected");
}

}  // namespace vfix::python
