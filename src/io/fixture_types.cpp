// The table of fixture types (fixture_types.hpp).
#include "fixture_types.hpp"

#include <numbers>

#include "vfix/fixtures/direction.hpp"
#include "vfix/fixtures/dot.hpp"
#include "vfix/fixtures/line.hpp"
#include "vfix/fixtures/plane.hpp"
#include "vfix/fixtures/port_rcm.hpp"
#include "vfix/fixtures/rcm_cone.hpp"
#include "vfix/fixtures/sphere.hpp"
#include "vfix/fixtures/spin.hpp"

namespace vfix::detail {
namespace {

constexpr double kPi = std::numbers::pi;

Vec3 point(const Reader& r, const MapView& m, std::string_view key, const std::string& what) {
  return r.vec3(m.require(key, what), m.child(key), " [m]");
}
Vec3 direction(const Reader& r, const MapView& m, std::string_view key) {
  return r.direction(m.require(key, "a non-zero direction [x, y, z]"), m.child(key));
}
double half_pi_angle(const Reader& r, const MapView& m, std::string_view key) {
  return r.number(m.require(key, "an angle in (0, π/2] rad"), m.child(key), "an angle in (0, π/2] rad", 0.0, kPi / 2,
                  true);
}

void parse_dot(const Reader& r, const MapView& m, FixtureSpec& f) {
  f.point = point(r, m, "point", "the point [x, y, z] in metres");
}
void parse_direction(const Reader& r, const MapView& m, FixtureSpec& f) { f.direction = direction(r, m, "direction"); }
void parse_line(const Reader& r, const MapView& m, FixtureSpec& f) {
  f.point = point(r, m, "point", "a point of the line [x, y, z] in metres");
  f.direction = direction(r, m, "direction");
}
void parse_plane(const Reader& r, const MapView& m, FixtureSpec& f) {
  f.point = point(r, m, "point", "a point of the plane [x, y, z] in metres");
  f.normal = direction(r, m, "normal");
  if (m.has("side"))
    f.side = r.choice(m.get("side"), m.child("side"), {"below", "on"}) == 0 ? PlaneSide::below : PlaneSide::on;
}
void parse_sphere(const Reader& r, const MapView& m, FixtureSpec& f) {
  f.center = point(r, m, "center", "the centre [x, y, z] in metres");
  f.radius = r.positive(m.require("radius", "a positive radius [m]"), m.child("radius"), " [m]");
  if (m.has("mode"))
    f.mode =
        r.choice(m.get("mode"), m.child("mode"), {"inside", "surface"}) == 0 ? SphereMode::inside : SphereMode::surface;
  if (m.has("offset"))
    f.offset = r.number(m.get("offset"), m.child("offset"), "a depth in [0, radius) = [0, " + fmt(f.radius) + ") m",
                        0.0, f.radius, false, true);
}
void parse_rcm_cone(const Reader& r, const MapView& m, FixtureSpec& f) {
  f.apex = point(r, m, "apex", "the apex [x, y, z] in metres");
  f.axis = direction(r, m, "axis");
  f.half_angle = half_pi_angle(r, m, "half_angle");
  f.angle_epsilon = half_pi_angle(r, m, "angle_epsilon");
}
void parse_port_rcm(const Reader& r, const MapView& m, FixtureSpec& f) {
  f.point = point(r, m, "point", "the port [x, y, z] in metres");
}

std::unique_ptr<Fixture> make_dot(const FixtureSpec& f) {
  return std::make_unique<DotFixture>(f.point, f.epsilon, f.options);
}
std::unique_ptr<Fixture> make_direction(const FixtureSpec& f) {
  return std::make_unique<DirectionFixture>(f.direction, f.epsilon, f.options);
}
std::unique_ptr<Fixture> make_line(const FixtureSpec& f) {
  return std::make_unique<LineFixture>(f.point, f.direction, f.epsilon, f.options);
}
std::unique_ptr<Fixture> make_spin(const FixtureSpec& f) {
  return std::make_unique<SpinFixture>(f.direction, f.epsilon, f.options);
}
std::unique_ptr<Fixture> make_plane(const FixtureSpec& f) {
  return std::make_unique<PlaneFixture>(f.point, f.normal, f.side, f.epsilon, f.options);
}
std::unique_ptr<Fixture> make_sphere(const FixtureSpec& f) {
  return std::make_unique<SphereFixture>(
      SphereSettings{.center = f.center, .radius = f.radius, .mode = f.mode, .offset = f.offset, .epsilon = f.epsilon},
      f.options);
}
std::unique_ptr<Fixture> make_rcm_cone(const FixtureSpec& f) {
  return std::make_unique<RcmConeFixture>(RcmConeSettings{.apex = f.apex,
                                                          .axis = f.axis,
                                                          .half_angle = f.half_angle,
                                                          .epsilon = f.epsilon,
                                                          .angle_epsilon = f.angle_epsilon},
                                          f.options);
}
std::unique_ptr<Fixture> make_port_rcm(const FixtureSpec& f) {
  return std::make_unique<PortRcmFixture>(f.point, f.epsilon, f.options);
}

const std::vector<FixtureTypeInfo>& table() {
  static const std::vector<FixtureTypeInfo> types = {
      {FixtureType::dot, "dot", 3, false, kInf, false, {"point"}, parse_dot, make_dot},
      {FixtureType::direction, "direction", 2, true, kPi, true, {"direction"}, parse_direction, make_direction},
      {FixtureType::line, "line", 2, false, kInf, false, {"point", "direction"}, parse_line, make_line},
      {FixtureType::spin, "spin", 0, true, kPi / 2, false, {"direction"}, parse_direction, make_spin},
      {FixtureType::plane, "plane", 0, false, kInf, false, {"point", "normal", "side"}, parse_plane, make_plane},
      {FixtureType::sphere,
       "sphere",
       3,
       false,
       kInf,
       false,
       {"center", "radius", "mode", "offset"},
       parse_sphere,
       make_sphere},
      {FixtureType::rcm_cone,
       "rcm_cone",
       3,
       false,
       kInf,
       false,
       {"apex", "axis", "half_angle", "angle_epsilon"},
       parse_rcm_cone,
       make_rcm_cone},
      {FixtureType::port_rcm, "port_rcm", 2, false, kInf, false, {"point"}, parse_port_rcm, make_port_rcm},
  };
  return types;
}

}  // namespace

std::span<const FixtureTypeInfo> fixture_types() { return table(); }

const FixtureTypeInfo& fixture_type(FixtureType t) { return table()[static_cast<std::size_t>(t)]; }

}  // namespace vfix::detail
