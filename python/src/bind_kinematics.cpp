// vfix.RobotModel, vfix.load_urdf, vfix.load_urdf_string: the kinematic chain, forward
// kinematics and the geometric Jacobian (include/vfix/kinematics/).
#include <memory>
#include <string>

#include "bindings.hpp"
#include "convert.hpp"
#include "vfix/kinematics/kinematics.hpp"
#include "vfix/kinematics/urdf.hpp"

namespace vfix::python {
namespace {

std::string optional_name(py::handle obj, std::string_view what) {
  return obj.is_none() ? std::string() : to_string_arg(obj, what);
}

/// Link index of `link` (None: the chain's tip).
int link_of(const RobotModel& model, py::handle link) {
  if (link.is_none()) return static_cast<int>(model.links().size()) - 1;
  return model.link_index(to_string_arg(link, "link"));
}

/// FK at q: the base-frame position of `point` (in the link's frame) and the link's rotation.
py::tuple fk(const RobotModel& model, py::handle q, py::handle point, py::handle link) {
  const VecX qv = to_vector(q, "q", model.dof());
  const Vec3 p = point.is_none() ? Vec3::Zero() : to_vec3(point, "point");
  const int index = link_of(model, link);
  KinematicsWorkspace ws(model);
  forward_kinematics(model, ws, qv);
  const Vec3 x = point_position(ws, index, p);
  const Mat3 r = ws.link_pose(index).linear();
  return py::make_tuple(py::cast(x), py::cast(r));
}

Matrix6X jacobian(const RobotModel& model, py::handle q, py::handle point, py::handle link) {
  const VecX qv = to_vector(q, "q", model.dof());
  const Vec3 p = point.is_none() ? Vec3::Zero() : to_vec3(point, "point");
  const int index = link_of(model, link);
  KinematicsWorkspace ws(model);
  forward_kinematics(model, ws, qv);
  Matrix6X j(6, model.dof());
  point_jacobian(model, ws, index, p, j);
  return j;
}

py::list joint_names(const RobotModel& model) {
  py::list names;
  for (int k = 0; k < model.dof(); ++k) names.append(name_str(model.joint(k).name));
  return names;
}

py::list link_names(const RobotModel& model) {
  py::list names;
  for (const std::string& l : model.links()) names.append(name_str(l));
  return names;
}

py::list joint_types(const RobotModel& model) {
  py::list types;
  for (int k = 0; k < model.dof(); ++k) types.append(py::str(std::string(to_string(model.joint(k).type))));
  return types;
}

}  // namespace

void bind_kinematics(py::module_& m) {
  py::class_<RobotModel, std::shared_ptr<RobotModel>>(
      m, "RobotModel", "A serial chain base -> tip, immutable (load it with vfix.load_urdf). SI units.")
      .def_property_readonly("dof", &RobotModel::dof, "number of moving joints")
      .def_property_readonly("joint_names", &joint_names, "moving joints, base to tip")
      .def_property_readonly("joint_types", &joint_types, "'revolute', 'continuous' or 'prismatic' per joint")
      .def_property_readonly("links", &link_names, "links of the chain, base first")
      .def_property_readonly("base", [](const RobotModel& r) { return name_str(r.base_link()); })
      .def_property_readonly("tip", [](const RobotModel& r) { return name_str(r.tip_link()); })
      .def_property_readonly("source", [](const RobotModel& r) { return name_str(r.source()); })
      .def_property_readonly(
          "lower", [](const RobotModel& r) { return VecX(r.lower_limits()); },
          "lower position limits [m or rad] (-inf for continuous joints)")
      .def_property_readonly(
          "upper", [](const RobotModel& r) { return VecX(r.upper_limits()); },
          "upper position limits [m or rad] (+inf for continuous joints)")
      .def_property_readonly(
          "velocity", [](const RobotModel& r) { return VecX(r.velocity_limits()); }, "velocity limits [m/s or rad/s]")
      .def("fk", &fk, py::arg("q"), py::arg("point") = py::none(), py::arg("link") = py::none(),
           "(x, R): base-frame position [m] of `point` (in the link's frame, default the origin) "
           "and the link's rotation, at joint positions q (shape (dof,)); link default: the tip")
      .def("jacobian", &jacobian, py::arg("q"), py::arg("point") = py::none(), py::arg("link") = py::none(),
           "6 x dof geometric Jacobian of `point` (linear rows first), base frame, at q")
      .def("__repr__", [](const RobotModel& r) {
        return "<vfix.RobotModel " + r.base_link() + " -> " + r.tip_link() + ", dof " + std::to_string(r.dof()) +
               ", from " + r.source() + ">";
      });

  m.def(
      "load_urdf",
      [](py::handle path, py::handle tip, py::handle base) {
        return std::make_shared<RobotModel>(
            load_urdf_file(to_string_arg(path, "path"), optional_name(tip, "tip"), optional_name(base, "base")));
      },
      py::arg("path"), py::kw_only(), py::arg("tip") = py::none(), py::arg("base") = py::none(),
      "Loads the chain base -> tip of a URDF file (tip None: the unique leaf; base None: the root)");
  m.def(
      "load_urdf_string",
      [](py::handle xml, py::handle tip, py::handle base, py::handle source) {
        return std::make_shared<RobotModel>(load_urdf_string(to_string_arg(xml, "xml"), optional_name(tip, "tip"),
                                                             optional_name(base, "base"),
                                                             to_string_arg(source, "source")));
      },
      py::arg("xml"), py::kw_only(), py::arg("tip") = py::none(), py::arg("base") = py::none(),
      py::arg("source") = "<string>", "Loads the chain base -> tip from URDF text");
}

}  // namespace vfix::python
