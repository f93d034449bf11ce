#pragma once
// The parts of the vfix Python module, one function per layer (module.cpp calls them in order:
// later layers use the classes of earlier ones).

#include <pybind11/pybind11.h>

namespace vfix::python {

void bind_kinematics(pybind11::module_& m);
void bind_fixtures(pybind11::module_& m);
void bind_frames(pybind11::module_& m);
void bind_cycle(pybind11::module_& m);
void bind_control(pybind11::module_& m);
void bind_qp(pybind11::module_& m);
void bind_scenario(pybind11::module_& m);

}  // namespace vfix::python
