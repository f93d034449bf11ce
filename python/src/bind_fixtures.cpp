// The eight fixture classes (vfix.Dot … vfix.PortRcm) with the keyword names of the scenario
// format (docs/scenario-format.md, phases[i].fixtures[j]); the fixtures' own constructors
// validate the geometry and throw the message the scenario runner would show.
#include <memory>
#include <string>

#include "bindings.hpp"
#include "convert.hpp"
#include "fixture_clone.hpp"
#include "vfix/fixtures/fixtures.hpp"

namespace vfix::python {
namespace {

/// Keyword arguments shared by every fixture type, in the scenario's spelling.
#define VFIX_OPTION_ARGS                                                                                        \
  py::arg("label") = py::none(), py::arg("form") = "linear", py::arg("role") = "hard", py::arg("weight") = 1.0, \
  py::arg("facets") = py::none(), py::arg("conservative") = false, py::arg("recovery_step") = 0.0
#define VFIX_COMMON_ARGS py::arg("epsilon"), py::kw_only(), VFIX_OPTION_ARGS

/// facets = [n, m] (facet_dim 3), [n] (facet_dim 2), refused for the linear types (0).
void read_facets(FixtureOptions& o, const std::string& type, int facet_dim, py::handle facets) {
  if (facets.is_none()) return;
  const std::string who = type + ": facets";
  if (facet_dim == 0) fail(who + ": not used by a " + type + " fixture (its constraint is linear already)");
  const std::string expect = facet_dim == 3 ? "[n, m]" : "[n]";
  if (!py::isinstance<py::sequence>(facets) || py::isinstance<py::str>(facets) ||
      py::len(facets) != static_cast<std::size_t>(facet_dim == 3 ? 2 : 1))
    fail(who + ": expected " + expect + ", got " + describe(facets));
  const py::sequence s = facets.cast<py::sequence>();
  o.facets_n = to_int(s[0], who + "[0]");
  if (facet_dim == 3) o.facets_m = to_int(s[1], who + "[1]");
}

FixtureOptions options(const std::string& type, int facet_dim, py::handle label, py::handle form, py::handle role,
                       py::handle weight, py::handle facets, py::handle conservative, py::handle recovery_step) {
  FixtureOptions o;
  o.label = label.is_none() ? type : to_string_arg(label, type + ": label");
  o.form = to_choice<FixtureForm>(form, type + ": form",
                                  {{"linear", FixtureForm::linear}, {"nonlinear", FixtureForm::nonlinear}});
  o.role = to_choice<FixtureRole>(role, type + ": role", {{"hard", FixtureRole::hard}, {"soft", FixtureRole::soft}});
  o.weight = to_double(weight, type + ": weight");
  read_facets(o, type, facet_dim, facets);
  o.conservative = to_bool(conservative, type + ": conservative");
  o.recovery_step = to_double(recovery_step, type + ": recovery_step");
  return o;
}

/// The options of a fixture, back in the scenario's spelling.
py::list facets_of(const Fixture& f, int facet_dim) {
  py::list l;
  if (facet_dim >= 2) l.append(f.options().facets_n);
  if (facet_dim == 3) l.append(f.options().facets_m);
  return l;
}

template <class F>
using FixtureClass = py::class_<F, Fixture, std::shared_ptr<F>>;

template <class F>
FixtureClass<F> fixture_class(py::module_& m, const char* name, int facet_dim, const char* doc) {
  FixtureClass<F> c(m, name, doc);
  c.def_property_readonly("epsilon", &F::epsilon);
  if constexpr (requires(const F& f) { f.facets(); }) {
    c.def_property_readonly("facets", [facet_dim](const F& f) { return facets_of(f, facet_dim); });
    c.def_property_readonly(
        "coverage_angle", [](const F& f) { return f.facets().coverage_angle; },
        "largest angle between a direction and its nearest facet normal [rad]: the linear "
        "form admits up to epsilon / cos(coverage_angle)");
  }
  return c;
}

void bind_base(py::module_& m) {
  py::class_<Fixture, std::shared_ptr<Fixture>>(m, "Fixture", "Base class of the virtual fixtures")
      .def_property_readonly("type", [](const Fixture& f) { return std::string(f.type_name()); })
      .def_property_readonly("label", [](const Fixture& f) { return name_str(f.label()); })
      .def_property_readonly(
          "form", [](const Fixture& f) { return f.options().form == FixtureForm::linear ? "linear" : "nonlinear"; })
      .def_property_readonly("role",
                             [](const Fixture& f) { return f.options().role == FixtureRole::hard ? "hard" : "soft"; })
      .def_property_readonly("weight", [](const Fixture& f) { return f.options().weight; })
      .def_property_readonly("conservative", [](const Fixture& f) { return f.options().conservative; })
      .def_property_readonly("recovery_step", [](const Fixture& f) { return f.options().recovery_step; })
      .def("__repr__",
           [](const Fixture& f) { return "<vfix fixture " + std::string(f.type_name()) + " '" + f.label() + "'>"; });
}

/// The tip-position primitives: dot, line, plane, sphere.
void bind_position_fixtures(py::module_& m) {
  fixture_class<DotFixture>(m, "Dot", 3, "Dot VF (Eqs. 2-4): the tip within epsilon [m] of `point`")
      .def(py::init([](py::handle point, py::handle eps, py::handle label, py::handle form, py::handle role,
                       py::handle weight, py::handle facets, py::handle cons, py::handle rec) {
             const FixtureOptions o = options("dot", 3, label, form, role, weight, facets, cons, rec);
             return std::make_shared<DotFixture>(to_vec3(point, "dot: point"), to_double(eps, "dot: epsilon"), o);
           }),
           py::arg("point"), VFIX_COMMON_ARGS)
      .def_property_readonly("point", [](const DotFixture& f) { return Vec3(f.point()); });

  fixture_class<LineFixture>(m, "Line", 2, "Line VF (Eqs. 7-10): the tip within epsilon [m] of a line")
      .def(py::init([](py::handle point, py::handle dir, py::handle eps, py::handle label, py::handle form,
                       py::handle role, py::handle weight, py::handle facets, py::handle cons, py::handle rec) {
             const FixtureOptions o = options("line", 2, label, form, role, weight, facets, cons, rec);
             return std::make_shared<LineFixture>(to_vec3(point, "line: point"), to_vec3(dir, "line: direction"),
                                                  to_double(eps, "line: epsilon"), o);
           }),
           py::arg("point"), py::arg("direction"), VFIX_COMMON_ARGS)
      .def_property_readonly("point", [](const LineFixture& f) { return Vec3(f.point()); })
      .def_property_readonly("direction", [](const LineFixture& f) { return Vec3(f.direction()); });

  fixture_class<PlaneFixture>(m, "Plane", 0,
                              "Plane VF (Eq. 13): side 'below' (normal points to the forbidden side) or 'on'")
      .def(py::init([](py::handle point, py::handle normal, py::handle eps, py::handle side, py::handle label,
                       py::handle form, py::handle role, py::handle weight, py::handle facets, py::handle cons,
                       py::handle rec) {
             const FixtureOptions o = options("plane", 0, label, form, role, weight, facets, cons, rec);
             const PlaneSide s =
                 to_choice<PlaneSide>(side, "plane: side", {{"below", PlaneSide::below}, {"on", PlaneSide::on}});
             return std::make_shared<PlaneFixture>(to_vec3(point, "plane: point"), to_vec3(normal, "plane: normal"), s,
                                                   to_double(eps, "plane: epsilon"), o);
           }),
           py::arg("point"), py::arg("normal"), py::arg("epsilon"), py::kw_only(), py::arg("side") = "below",
           VFIX_OPTION_ARGS)
      .def_property_readonly("point", [](const PlaneFixture& f) { return Vec3(f.point()); })
      .def_property_readonly("normal", [](const PlaneFixture& f) { return Vec3(f.normal()); })
      .def_property_readonly("side",
                             [](const PlaneFixture& f) { return f.side() == PlaneSide::below ? "below" : "on"; });

  fixture_class<SphereFixture>(m, "Sphere", 3,
                               "Sphere VF (Eqs. 14-15): mode 'inside' the ball of radius - offset, or on its 'surface'")
      .def(py::init([](py::handle center, py::handle radius, py::handle eps, py::handle mode, py::handle offset,
                       py::handle label, py::handle form, py::handle role, py::handle weight, py::handle facets,
                       py::handle cons, py::handle rec) {
             const FixtureOptions o = options("sphere", 3, label, form, role, weight, facets, cons, rec);
             const SphereMode md = to_choice<SphereMode>(
                 mode, "sphere: mode", {{"inside", SphereMode::inside}, {"surface", SphereMode::surface}});
             return std::make_shared<SphereFixture>(SphereSettings{.center = to_vec3(center, "sphere: center"),
                                                                   .radius = to_double(radius, "sphere: radius"),
                                                                   .mode = md,
                                                                   .offset = to_double(offset, "sphere: offset"),
                                                                   .epsilon = to_double(eps, "sphere: epsilon")},
                                                    o);
           }),
           py::arg("center"), py::arg("radius"), py::arg("epsilon"), py::kw_only(), py::arg("mode") = "inside",
           py::arg("offset") = 0.0, VFIX_OPTION_ARGS)
      .def_property_readonly("center", [](const SphereFixture& f) { return Vec3(f.center()); })
      .def_property_readonly("radius", &SphereFixture::radius)
      .def_property_readonly("offset", &SphereFixture::offset)
      .def_property_readonly(
          "mode", [](const SphereFixture& f) { return f.mode() == SphereMode::inside ? "inside" : "surface"; });
}

/// The tool-axis primitives and the composites: direction, spin, RCM cone, port RCM.
void bind_axis_fixtures(py::module_& m) {
  fixture_class<DirectionFixture>(m, "Direction", 2,
                                  "Direction VF (Eqs. 5-6): the tool axis within epsilon [rad] of `direction`")
      .def(py::init([](py::handle dir, py::handle eps, py::handle label, py::handle form, py::handle role,
                       py::handle weight, py::handle facets, py::handle cons, py::handle rec) {
             const FixtureOptions o = options("direction", 2, label, form, role, weight, facets, cons, rec);
             return std::make_shared<DirectionFixture>(to_vec3(dir, "direction: direction"),
                                                       to_double(eps, "direction: epsilon"), o);
           }),
           py::arg("direction"), VFIX_COMMON_ARGS)
      .def_property_readonly("direction", [](const DirectionFixture& f) { return Vec3(f.direction()); });

  fixture_class<SpinFixture>(
      m, "Spin", 0, "Spin VF (Eqs. 11-12): the tool axis within epsilon [rad] of the plane normal to `direction`")
      .def(py::init([](py::handle dir, py::handle eps, py::handle label, py::handle form, py::handle role,
                       py::handle weight, py::handle facets, py::handle cons, py::handle rec) {
             const FixtureOptions o = options("spin", 0, label, form, role, weight, facets, cons, rec);
             return std::make_shared<SpinFixture>(to_vec3(dir, "spin: direction"), to_double(eps, "spin: epsilon"), o);
           }),
           py::arg("direction"), VFIX_COMMON_ARGS)
      .def_property_readonly("direction", [](const SpinFixture& f) { return Vec3(f.direction()); });

  fixture_class<RcmConeFixture>(m, "RcmCone", 3,
                                "RCM VF (Eq. 16): the tip within epsilon [m] of `apex`, the axis at half_angle "
                                "(within angle_epsilon) [rad] of `axis`")
      .def(py::init([](py::handle apex, py::handle axis, py::handle half, py::handle angle_eps, py::handle eps,
                       py::handle label, py::handle form, py::handle role, py::handle weight, py::handle facets,
                       py::handle cons, py::handle rec) {
             const FixtureOptions o = options("rcm_cone", 3, label, form, role, weight, facets, cons, rec);
             return std::make_shared<RcmConeFixture>(
                 RcmConeSettings{.apex = to_vec3(apex, "rcm_cone: apex"),
                                 .axis = to_vec3(axis, "rcm_cone: axis"),
                                 .half_angle = to_double(half, "rcm_cone: half_angle"),
                                 .epsilon = to_double(eps, "rcm_cone: epsilon"),
                                 .angle_epsilon = to_double(angle_eps, "rcm_cone: angle_epsilon")},
                 o);
           }),
           py::arg("apex"), py::arg("axis"), py::arg("half_angle"), py::arg("angle_epsilon"), VFIX_COMMON_ARGS)
      .def_property_readonly("apex", [](const RcmConeFixture& f) { return Vec3(f.apex()); })
      .def_property_readonly("axis", [](const RcmConeFixture& f) { return Vec3(f.axis()); })
      .def_property_readonly("half_angle", &RcmConeFixture::half_angle)
      .def_property_readonly("angle_epsilon", &RcmConeFixture::angle_epsilon);

  fixture_class<PortRcmFixture>(m, "PortRcm", 2, "Port RCM VF: the tool shaft within epsilon [m] of the port `point`")
      .def(py::init([](py::handle point, py::handle eps, py::handle label, py::handle form, py::handle role,
                       py::handle weight, py::handle facets, py::handle cons, py::handle rec) {
             const FixtureOptions o = options("port_rcm", 2, label, form, role, weight, facets, cons, rec);
             return std::make_shared<PortRcmFixture>(to_vec3(point, "port_rcm: point"),
                                                     to_double(eps, "port_rcm: epsilon"), o);
           }),
           py::arg("point"), VFIX_COMMON_ARGS)
      .def_property_readonly("point", [](const PortRcmFixture& f) { return Vec3(f.port()); });
}

}  // namespace

void bind_fixtures(py::module_& m) {
  bind_base(m);
  bind_position_fixtures(m);
  bind_axis_fixtures(m);
}

std::unique_ptr<Fixture> clone_fixture(const Fixture& f) {
  if (auto p = dynamic_cast<const DotFixture*>(&f)) return std::make_unique<DotFixture>(*p);
  if (auto p = dynamic_cast<const DirectionFixture*>(&f)) return std::make_unique<DirectionFixture>(*p);
  if (auto p = dynamic_cast<const LineFixture*>(&f)) return std::make_unique<LineFixture>(*p);
  if (auto p = dynamic_cast<const SpinFixture*>(&f)) return std::make_unique<SpinFixture>(*p);
  if (auto p = dynamic_cast<const PlaneFixture*>(&f)) return std::make_unique<PlaneFixture>(*p);
  if (auto p = dynamic_cast<const SphereFixture*>(&f)) return std::make_unique<SphereFixture>(*p);
  if (auto p = dynamic_cast<const RcmConeFixture*>(&f)) return std::make_unique<RcmConeFixture>(*p);
  if (auto p = dynamic_cast<const PortRcmFixture*>(&f)) return std::make_unique<PortRcmFixture>(*p);
  fail("fixture of unknown type '" + std::string(f.type_name()) + "'");
}

}  // namespace vfix::python
