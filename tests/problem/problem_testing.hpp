#pragma once
// Helpers of the problem-layer tests: the robots, random joint positions, fixtures of every
// primitive built around a tool state so that they hold there, and the oracle for the
// residual the form of a fixture may leave (its linearization allowance).
#include <cmath>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "vfix/fixtures/fixtures.hpp"
#include "vfix/kinematics/kinematics.hpp"
#include "vfix/kinematics/urdf.hpp"
#include "vfix/problem/allowance.hpp"
#include "vfix/problem/cycle_solver.hpp"
#include "vfix/problem/tool_probe.hpp"

namespace vfix::ptest {

inline double uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

inline Vec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Vec3 v;
  do {
    v = Vec3(g(rng), g(rng), g(rng));
  } while (v.norm() < 1e-6);
  return v.normalized();
}

/// A unit vector perpendicular to the unit vector `n`, random.
inline Vec3 random_perpendicular(std::mt19937_64& rng, const Vec3& n) {
  Vec3 p;
  do {
    p = random_unit(rng);
    p -= n.dot(p) * n;
  } while (p.norm() < 1e-3);
  return p.normalized();
}

/// A unit vector at angle `angle` from the unit vector `from`, in a random plane.
inline Vec3 at_angle(std::mt19937_64& rng, const Vec3& from, double angle) {
  return std::cos(angle) * from + std::sin(angle) * random_perpendicular(rng, from);
}

inline RobotModel retinal_robot() {
  return load_urdf_file(std::string(VFIX_SOURCE_DIR) + "/data/urdf/retinal_robot.urdf", "tool_tip", "base_link");
}
inline RobotModel panda_robot() {
  return load_urdf_file(std::string(VFIX_SOURCE_DIR) + "/data/urdf/panda.urdf", "tool_tip", "");
}
inline RobotModel three_link_arm() {
  return load_urdf_file(std::string(VFIX_SOURCE_DIR) + "/data/urdf/three_link.urdf", "tip", "base_link");
}

/// Cartesian 6-DOF tool (x, y, z prismatic, then yaw, pitch, roll at the tip), optionally
/// behind a fixed base transform (for the change-of-base-frame tests).
inline RobotModel cartesian_tool(double speed = 0.01, double turn = 0.5, const Pose& base = Pose::Identity()) {
  std::vector<Joint> chain;
  if (!base.isApprox(Pose::Identity())) {
    Joint f;
    f.name = "mount";
    f.type = JointType::fixed;
    f.parent_link = "world";
    f.child_link = "mount_link";
    f.origin = base;
    chain.push_back(f);
  }
  const char* names[6] = {"x", "y", "z", "yaw", "pitch", "roll"};
  const Vec3 axes[6] = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ(), Vec3::UnitZ(), Vec3::UnitY(), Vec3::UnitX()};
  std::string parent = chain.empty() ? "world" : "mount_link";
  for (int i = 0; i < 6; ++i) {
    Joint j;
    j.name = names[i];
    j.type = i < 3 ? JointType::prismatic : JointType::revolute;
    j.parent_link = parent;
    j.child_link = std::string(names[i]) + "_link";
    j.axis = axes[i];
    j.lower = i < 3 ? -0.5 : -6.0;
    j.upper = i < 3 ? 0.5 : 6.0;
    j.velocity = i < 3 ? speed : turn;
    chain.push_back(j);
    parent = j.child_link;
  }
  return RobotModel(std::move(chain), "<cartesian tool>");
}

/// A robot model with a fixed base transform in front of its chain: the same robot seen from
/// another base frame.
inline RobotModel with_base(const RobotModel& m, const Pose& base) {
  std::vector<Joint> chain;
  Joint f;
  f.name = "mount";
  f.type = JointType::fixed;
  f.parent_link = "new_base";
  f.child_link = m.base_link();
  f.origin = base;
  chain.push_back(f);
  for (const Joint& j : m.chain()) chain.push_back(j);
  return RobotModel(std::move(chain), "<rebased>");
}

/// Joint positions uniformly inside the limits, `margin` (fraction of the range) away from them.
inline VecX random_q(std::mt19937_64& rng, const RobotModel& m, double margin = 0.1) {
  VecX q(m.dof());
  for (int k = 0; k < m.dof(); ++k) {
    double lo = m.lower_limits()[k], hi = m.upper_limits()[k];
    if (!std::isfinite(lo) || !std::isfinite(hi)) {
      lo = -std::numbers::pi;
      hi = std::numbers::pi;
    }
    const double w = hi - lo;
    q[k] = uniform(rng, lo + margin * w, hi - margin * w);
  }
  return q;
}

/// Tool state at q for the chain's tip link (tip point at its origin, axis = its z), by the
/// cycle's own probe.
inline ToolState state_at(const RobotModel& m, const VecX& q) {
  ToolProbe probe(m, CycleConfig{});
  return probe.at(q);
}

enum class Prim {
  dot,
  direction,
  line,
  spin,
  plane_below,
  plane_on,
  sphere_inside,
  sphere_surface,
  rcm_cone,
  port_rcm
};
inline constexpr Prim kAllPrims[] = {Prim::dot,         Prim::direction, Prim::line,          Prim::spin,
                                     Prim::plane_below, Prim::plane_on,  Prim::sphere_inside, Prim::sphere_surface,
                                     Prim::rcm_cone,    Prim::port_rcm};

inline const char* name(Prim p) {
  switch (p) {
    case Prim::dot:
      return "dot";
    case Prim::direction:
      return "direction";
    case Prim::line:
      return "line";
    case Prim::spin:
      return "spin";
    case Prim::plane_below:
      return "plane_below";
    case Prim::plane_on:
      return "plane_on";
    case Prim::sphere_inside:
      return "sphere_inside";
    case Prim::sphere_surface:
      return "sphere_surface";
    case Prim::rcm_cone:
      return "rcm_cone";
    case Prim::port_rcm:
      return "port_rcm";
  }
  return "?";
}

/// Geometry of a fixture, in a base frame (so that it can be moved to another one).
struct Geometry {
  Prim prim = Prim::dot;
  Vec3 point = Vec3::Zero();  // dot point, line point, plane point, sphere centre, apex, port
  Vec3 dir = Vec3::UnitZ();   // direction, line direction, spin line, plane normal, cone axis
  double eps = 1e-4;          // ε [m or rad]
  double radius = 0.0;        // sphere R
  double half_angle = 0.0;    // cone γ
  double angle_eps = 0.0;     // cone δ

  /// The same geometry seen from a frame in which the old base is at `T`.
  Geometry moved(const Pose& T) const {
    Geometry g = *this;
    g.point = T * point;
    g.dir = T.linear() * dir;
    return g;
  }
};

/// Random geometry of primitive p that the tool state s satisfies (strictly inside the
/// tolerance: `depth` ∈ [0, 1) of it used). Tolerances: 20–200 µm and 2–20 mrad, × eps_scale.
inline Geometry satisfied_geometry(std::mt19937_64& rng, Prim p, const ToolState& s, double eps_scale = 1.0) {
  Geometry g;
  g.prim = p;
  const double eps_m = eps_scale * uniform(rng, 2e-5, 2e-4);
  const double eps_r = eps_scale * uniform(rng, 2e-3, 2e-2);
  const double depth = uniform(rng, 0.0, 0.9);
  switch (p) {
    case Prim::dot:
      g.eps = eps_m;
      g.point = s.tip + depth * eps_m * random_unit(rng);
      break;
    case Prim::direction:
      g.eps = eps_r;
      g.dir = at_angle(rng, s.axis, depth * eps_r);
      break;
    case Prim::line:
      g.eps = eps_m;
      g.dir = random_unit(rng);
      g.point = s.tip + depth * eps_m * random_perpendicular(rng, g.dir) + uniform(rng, -0.01, 0.01) * g.dir;
      break;
    case Prim::spin: {
      g.eps = eps_r;
      const Vec3 w = random_perpendicular(rng, s.axis);
      const double beta = depth * eps_r * (rng() % 2 ? 1.0 : -1.0);
      g.dir = std::cos(beta) * w + std::sin(beta) * s.axis;
      break;
    }
    case Prim::plane_below:
      g.eps = eps_m;
      g.dir = random_unit(rng);
      g.point = s.tip + uniform(rng, -0.9 * eps_m, 2e-3) * g.dir;
      break;
    case Prim::plane_on:
      g.eps = eps_m;
      g.dir = random_unit(rng);
      g.point = s.tip + uniform(rng, -0.9, 0.9) * eps_m * g.dir;
      break;
    case Prim::sphere_inside:
      g.eps = eps_m;
      g.radius = uniform(rng, 5e-3, 1.5e-2);
      g.point = s.tip + uniform(rng, 0.0, 1.0) * g.radius * random_unit(rng);
      break;
    case Prim::sphere_surface:
      g.eps = eps_m;
      g.radius = uniform(rng, 5e-3, 1.5e-2);
      g.point = s.tip - (g.radius + uniform(rng, -0.9, 0.9) * eps_m) * random_unit(rng);
      break;
    case Prim::rcm_cone:
      g.eps = eps_m;
      g.half_angle = uniform(rng, 0.15, 0.7);
      g.angle_eps = eps_r;
      g.point = s.tip + depth * eps_m * random_unit(rng);
      g.dir = at_angle(rng, s.axis, g.half_angle + uniform(rng, -0.9, 0.9) * eps_r);
      break;
    case Prim::port_rcm:
      g.eps = eps_m;
      g.point = s.tip - uniform(rng, 5e-3, 2e-2) * s.axis + depth * eps_m * random_perpendicular(rng, s.axis);
      break;
  }
  return g;
}

inline std::unique_ptr<Fixture> make_fixture(const Geometry& g, FixtureOptions o = {}) {
  if (o.label.empty()) o.label = name(g.prim);
  switch (g.prim) {
    case Prim::dot:
      return std::make_unique<DotFixture>(g.point, g.eps, o);
    case Prim::direction:
      return std::make_unique<DirectionFixture>(g.dir, g.eps, o);
    case Prim::line:
      return std::make_unique<LineFixture>(g.point, g.dir, g.eps, o);
    case Prim::spin:
      return std::make_unique<SpinFixture>(g.dir, g.eps, o);
    case Prim::plane_below:
      return std::make_unique<PlaneFixture>(g.point, g.dir, PlaneSide::below, g.eps, o);
    case Prim::plane_on:
      return std::make_unique<PlaneFixture>(g.point, g.dir, PlaneSide::on, g.eps, o);
    case Prim::sphere_inside:
      return std::make_unique<SphereFixture>(SphereSettings{.center = g.point, .radius = g.radius, .epsilon = g.eps},
                                             o);
    case Prim::sphere_surface:
      return std::make_unique<SphereFixture>(
          SphereSettings{.center = g.point, .radius = g.radius, .mode = SphereMode::surface, .epsilon = g.eps}, o);
    case Prim::rcm_cone:
      return std::make_unique<RcmConeFixture>(RcmConeSettings{.apex = g.point,
                                                              .axis = g.dir,
                                                              .half_angle = g.half_angle,
                                                              .epsilon = g.eps,
                                                              .angle_epsilon = g.angle_eps},
                                              o);
    case Prim::port_rcm:
      return std::make_unique<PortRcmFixture>(g.point, g.eps, o);
  }
  return nullptr;
}

/// Oracle: how much the true residual of a satisfied fixture may exceed 0 after one step in
/// `mode` — the stated linearization error of the polyhedral form (ε/cos θ − ε on the radius
/// of the ball that is polyhedral, θ the facet set's coverage angle), or the cutting planes'
/// relative tolerance; plus the verification slack (verify + second-order tolerances).
inline double allowance(const Geometry& g, const Fixture& f, SolveMode mode, const CycleConfig& c) {
  // The rule is the library's (vfix/problem/allowance.hpp); the radius it is applied to comes
  // from the test's own geometry, not from the fixture's blocks, so a fixture that states the
  // wrong radius is caught.
  auto poly = [&](double r, const FacetSet& fs) {
    if (mode != SolveMode::linear || f.options().form != FixtureForm::linear) return cut_allowance(r, c);
    return facet_allowance(r, fs.coverage_angle, f.options().conservative);
  };
  double form = 0.0;
  switch (g.prim) {
    case Prim::dot:
      form = poly(g.eps, static_cast<const DotFixture&>(f).facets());
      break;
    case Prim::direction:
      form = poly(g.eps, static_cast<const DirectionFixture&>(f).facets());
      break;
    case Prim::line:
      form = poly(g.eps, static_cast<const LineFixture&>(f).facets());
      break;
    case Prim::port_rcm:
      form = poly(g.eps, static_cast<const PortRcmFixture&>(f).facets());
      break;
    case Prim::sphere_inside:
      form = poly(g.radius + g.eps, static_cast<const SphereFixture&>(f).facets());
      break;
    case Prim::sphere_surface:  // linear form in linear mode: the tangent band (shell_band), exact to 2nd order
      if (!(mode == SolveMode::linear && c.shell_band && f.options().form == FixtureForm::linear))
        form = poly(g.radius + g.eps, static_cast<const SphereFixture&>(f).facets());
      break;
    case Prim::rcm_cone:
      form = poly(g.eps, static_cast<const RcmConeFixture&>(f).facets());
      break;
    case Prim::spin:
    case Prim::plane_below:
    case Prim::plane_on:
      break;
  }
  return acceptance_threshold(form + solver_slack(mode), c);
}

inline std::vector<std::unique_ptr<Fixture>> list(std::unique_ptr<Fixture> a) {
  std::vector<std::unique_ptr<Fixture>> v;
  v.push_back(std::move(a));
  return v;
}
inline std::vector<std::unique_ptr<Fixture>> list(std::unique_ptr<Fixture> a, std::unique_ptr<Fixture> b) {
  std::vector<std::unique_ptr<Fixture>> v;
  v.push_back(std::move(a));
  v.push_back(std::move(b));
  return v;
}

/// The hold of the exact-mode tests: a dot of radius `dot` at the tool's tip and a port RCM
/// of radius `port` 1 cm up its shaft, solved with `cfg`.
inline CycleSolver dot_and_port_solver(const RobotModel& robot, const ToolState& s, const CycleConfig& cfg, double dot,
                                       double port) {
  return CycleSolver(
      robot,
      list(std::make_unique<DotFixture>(s.tip, dot), std::make_unique<PortRcmFixture>(s.tip - 0.01 * s.axis, port)),
      cfg);
}

}  // namespace vfix::ptest
