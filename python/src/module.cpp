// vfix._vfix: the compiled part of the Python package (python/vfix/__init__.py re-exports it).
#include <stdexcept>

#include "bindings.hpp"
#include "convert.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_vfix, m) {
  m.doc() = "Virtual fixtures for constrained motion of surgical robots (compiled core of vfix)";
  m.attr("__version__") = VFIX_VERSION;
  // Setup errors of the library (std::invalid_argument, ScenarioError) are vfix.Error with the
  // library's one-line message, the same the command-line tool prints.
  static py::exception<std::invalid_argument> error(m, "Error", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const std::invalid_argument& e) {
      error(e.what());
    }
  });
  vfix::python::bind_kinematics(m);
  vfix::python::bind_fixtures(m);
  vfix::python::bind_frames(m);
  vfix::python::bind_cycle(m);
  vfix::python::bind_control(m);
  vfix::python::bind_qp(m);
  vfix::python::bind_scenario(m);
}
