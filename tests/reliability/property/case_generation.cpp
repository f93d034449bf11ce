// The property runner's cases (case_generation.hpp).
#include "case_generation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "report_format.hpp"
#include "vfix/fixtures/fixtures.hpp"
#include "vfix/kinematics/urdf.hpp"
#include "vfix/problem/allowance.hpp"

namespace vfix::reliability {

namespace {

constexpr double kPi = std::numbers::pi;

/// The unit vector v turned by `angle` toward the unit vector w ⊥ v.
Vec3 turn(const Vec3& v, const Vec3& w, double angle) { return std::cos(angle) * v + std::sin(angle) * w; }

}  // namespace

// ---- robots ----------------------------------------------------------------------------

const char* robot_name(int k) {
  static const char* names[] = {"retinal_robot", "three_link", "panda", "random_chain"};
  return names[k];
}

RobotPool load_pool(const std::string& data_dir) {
  RobotPool pool;
  pool.shipped.push_back(load_urdf_file(data_dir + "/urdf/retinal_robot.urdf", "tool_tip"));
  pool.shipped.push_back(load_urdf_file(data_dir + "/urdf/three_link.urdf", "tip"));
  pool.shipped.push_back(load_urdf_file(data_dir + "/urdf/panda.urdf", "tool_tip"));
  return pool;
}

namespace {

Pose random_origin(Rng& rng) {
  Pose p = Pose::Identity();
  if (!rng.chance(0.2)) p.translation() = rng.unit() * rng.log_uni(1e-3, 0.4);
  if (rng.chance(0.5)) {
    Eigen::Quaterniond qr(rng.uni(-1, 1), rng.uni(-1, 1), rng.uni(-1, 1), rng.uni(-1, 1));
    if (qr.norm() < 1e-3) qr = Eigen::Quaterniond::Identity();
    p.linear() = qr.normalized().toRotationMatrix();
  }
  return p;
}

}  // namespace

/// A random serial chain: 1–8 moving joints of every type, coincident and aligned axes,
/// narrow, pinned and wide ranges, velocity limits over four decades.
RobotModel random_chain(Rng& rng) {
  const int dof = rng.pick(1, 8);
  std::vector<Joint> chain;
  int link = 0;
  auto next_joint = [&](JointType type) {
    Joint j;
    j.type = type;
    j.name = numbered("rj", static_cast<long long>(chain.size()));
    j.parent_link = numbered("rl", static_cast<long long>(link));
    j.child_link = numbered("rl", static_cast<long long>(link + 1));
    ++link;
    j.origin = random_origin(rng);
    return j;
  };
  Vec3 prev_axis = rng.unit();
  for (int k = 0; k < dof; ++k) {
    if (rng.chance(0.15)) chain.push_back(next_joint(JointType::fixed));
    const double t = rng.u01();
    const JointType type = t < 0.6 ? JointType::revolute : (t < 0.85 ? JointType::prismatic : JointType::continuous);
    Joint j = next_joint(type);
    const double a = rng.u01();
    j.axis = a < 0.25 ? prev_axis : (a < 0.4 ? Vec3::Unit(rng.pick(0, 2)) : rng.unit());
    if (rng.chance(0.25)) j.origin.linear().setIdentity();  // aligned frames: parallel axes
    prev_axis = j.axis;
    if (type == JointType::revolute) {
      const double c = rng.uni(-2.0, 2.0), w = rng.log_uni(1e-5, 3.0);
      j.lower = c - w;
      j.upper = rng.chance(0.03) ? j.lower : c + w;  // pinned joint (lower = upper)
    } else if (type == JointType::prismatic) {
      const double c = rng.uni(-0.05, 0.05), w = rng.log_uni(1e-6, 0.2);
      j.lower = c - w;
      j.upper = rng.chance(0.03) ? j.lower : c + w;
    }
    j.velocity = rng.log_uni(1e-3, 10.0);
    chain.push_back(j);
  }
  if (rng.chance(0.5)) chain.push_back(next_joint(JointType::fixed));  // a tool frame
  return RobotModel(chain, "<random chain>");
}

VecX start_state(const RobotModel& m, Rng& rng, std::string& how) {
  const int n = m.dof();
  VecX q(n);
  const double r = rng.u01();
  auto lo_of = [&](int k) { return std::isfinite(m.lower_limits()[k]) ? m.lower_limits()[k] : -kPi; };
  auto hi_of = [&](int k) { return std::isfinite(m.upper_limits()[k]) ? m.upper_limits()[k] : kPi; };
  for (int k = 0; k < n; ++k) q[k] = rng.uni(lo_of(k), hi_of(k));
  if (r < 0.6) {
    how = "inside the limits";
  } else if (r < 0.7) {
    how = "on the limits";
    for (int k = 0; k < n; ++k)
      if (rng.chance(0.6)) q[k] = rng.chance(0.5) ? lo_of(k) : hi_of(k);
  } else if (r < 0.8) {
    how = "outside the limits";
    for (int k = 0; k < n; ++k) {
      if (!rng.chance(0.5) || !std::isfinite(m.lower_limits()[k])) continue;
      const double step = m.velocity_limits()[k] * 1e-3;
      const double d = rng.chance(0.5) ? rng.log_uni(1e-3, 3.0) * step : rng.log_uni(1e-6, 1.0);
      q[k] = rng.chance(0.5) ? m.lower_limits()[k] - d : m.upper_limits()[k] + d;
    }
  } else if (r < 0.9) {
    how = "zero, clamped into the limits (stretched / aligned axes)";
    for (int k = 0; k < n; ++k) q[k] = std::clamp(0.0, lo_of(k), hi_of(k));
  } else if (r < 0.95) {
    how = "continuous joints far from zero";
    for (int k = 0; k < n; ++k)
      if (!std::isfinite(m.lower_limits()[k])) q[k] = rng.sign() * rng.log_uni(10.0, 1e4);
  } else {
    how = "zero (may be outside the limits)";
    q.setZero();
  }
  return q;
}

// ---- fixtures --------------------------------------------------------------------------

namespace {

enum class Place { inside, boundary, violated, far };
const char* place_name(Place p) {
  switch (p) {
    case Place::inside:
      return "inside";
    case Place::boundary:
      return "boundary";
    case Place::violated:
      return "violated";
    case Place::far:
      return "far";
  }
  return "?";
}

Place random_place(Rng& rng) {
  const double r = rng.u01();
  return r < 0.55 ? Place::inside : (r < 0.65 ? Place::boundary : (r < 0.85 ? Place::violated : Place::far));
}

/// A distance from the ideal set for a tolerance eps at placement p [m or rad].
double place_distance(Rng& rng, Place p, double eps, double far_scale) {
  switch (p) {
    case Place::inside:
      return rng.uni(0.0, 0.9) * eps;
    case Place::boundary:
      return eps * (1.0 + rng.uni(-1e-3, 1e-3));
    case Place::violated:
      return eps * (1.0 + rng.log_uni(1e-4, 100.0));
    case Place::far:
      return rng.log_uni(1e-3, 1.0) * far_scale;
  }
  return 0.0;
}

double random_position_eps(Rng& rng) {
  const double r = rng.u01();
  if (r < 0.85) return rng.log_uni(1e-6, 1e-2);
  if (r < 0.92) return rng.log_uni(1e-12, 1e-9);  // tiny tolerance
  return rng.log_uni(1.0, 1e3);                   // huge tolerance
}

double random_angle_eps(Rng& rng, double max) {
  const double r = rng.u01();
  if (r < 0.9) return std::min(rng.log_uni(1e-5, 0.5), max);
  if (r < 0.95) return rng.log_uni(1e-11, 1e-8);
  return max * rng.uni(0.9, 1.0);
}

FixtureOptions random_options(Rng& rng, const std::string& label, bool hard) {
  FixtureOptions o;
  o.label = label;
  o.form = rng.chance(0.7) ? FixtureForm::linear : FixtureForm::nonlinear;
  o.role = hard ? FixtureRole::hard : FixtureRole::soft;
  o.weight = hard ? 1.0 : rng.log_uni(1e-3, 1e3);
  // Facet sets cost milliseconds each to build (their coverage angle is computed
  // numerically), so large ones are drawn rarely.
  const double fr = rng.u01();
  o.facets_n = fr < 0.3 ? 12 : (fr < 0.95 ? rng.pick(4, 12) : rng.pick(13, 24));
  o.facets_m = fr < 0.3 ? 12 : (fr < 0.95 ? rng.pick(3, 12) : rng.pick(13, 24));
  o.conservative = rng.chance(0.25);
  const double r = rng.u01();
  o.recovery_step = r < 0.65 ? 0.0 : (r < 0.7 ? -1.0 : rng.log_uni(1e-8, 1e-2));
  return o;
}

}  // namespace

/// A random fixture of type `type` placed relative to the tool state s.
Built random_fixture(Rng& rng, int type, const ToolState& s, const std::string& label, bool hard) {
  const FixtureOptions o = random_options(rng, label, hard);
  const Place place = random_place(rng);
  const Vec3 x = s.tip, l = s.axis.normalized();
  std::ostringstream d;
  d << label << ": " << (hard ? "hard" : "soft") << ' ' << (o.form == FixtureForm::linear ? "linear" : "nonlinear")
    << " facets " << o.facets_n << 'x' << o.facets_m << (o.conservative ? " conservative" : "") << " recovery_step "
    << o.recovery_step << ", placed " << place_name(place) << ", ";
  Built b;
  switch (type) {
    case 0: {  // dot
      const double eps = random_position_eps(rng);
      const Vec3 p = x + rng.unit() * place_distance(rng, place, eps, 0.3);
      b.fixture = std::make_unique<DotFixture>(p, eps, o);
      d << "dot point " << fmt(p) << " eps " << eps;
      break;
    }
    case 1: {  // direction
      const double eps = random_angle_eps(rng, 3.0);
      const double angle = std::min(place_distance(rng, place, eps, kPi), kPi);
      const Vec3 dir = turn(l, rng.perp(l), angle);
      b.fixture = std::make_unique<DirectionFixture>(dir, eps, o);
      d << "direction " << fmt(dir) << " eps " << eps;
      break;
    }
    case 2: {  // line
      const double eps = random_position_eps(rng);
      const Vec3 dir = rng.unit();
      const Vec3 p = x + rng.perp(dir) * place_distance(rng, place, eps, 0.3) + dir * rng.uni(-0.1, 0.1);
      b.fixture = std::make_unique<LineFixture>(p, dir, eps, o);
      d << "line point " << fmt(p) << " direction " << fmt(dir) << " eps " << eps;
      break;
    }
    case 3: {  // spin: the axis is at angle beta out of the plane ⊥ dir
      const double eps = random_angle_eps(rng, 0.5 * kPi);
      const double beta = std::min(place_distance(rng, place, eps, 0.5 * kPi), 0.5 * kPi);
      const Vec3 dir = turn(rng.perp(l), l, beta);
      b.fixture = std::make_unique<SpinFixture>(dir, eps, o);
      d << "spin direction " << fmt(dir) << " eps " << eps;
      break;
    }
    case 4: {  // plane
      const double eps = random_position_eps(rng);
      const Vec3 nrm = rng.unit();
      const bool below = rng.chance(0.5);
      double signed_dist = 0.0;  // n·(x − p)
      if (below) {
        signed_dist = place == Place::inside ? eps - rng.uni(0.0, 3.0) * eps : place_distance(rng, place, eps, 0.3);
        if (place == Place::far && rng.chance(0.5)) signed_dist = -signed_dist;  // far on the safe side
      } else {
        signed_dist = rng.sign() * place_distance(rng, place, eps, 0.3);
      }
      const Vec3 p = x - nrm * signed_dist + rng.perp(nrm) * rng.uni(-0.1, 0.1);
      b.fixture = std::make_unique<PlaneFixture>(p, nrm, below ? PlaneSide::below : PlaneSide::on, eps, o);
      d << "plane " << (below ? "below" : "on") << " point " << fmt(p) << " normal " << fmt(nrm) << " eps " << eps;
      break;
    }
    case 5: {  // sphere
      const double eps = random_position_eps(rng);
      const double R = rng.chance(0.9) ? rng.log_uni(1e-3, 0.05) : rng.log_uni(0.05, 100.0);
      const double offset = rng.chance(0.5) ? 0.0 : rng.uni(0.0, 0.9) * R;
      const double rho = R - offset;
      const bool inside = rng.chance(0.5);
      double dist;  // ‖x − c‖
      if (inside) {
        dist = place == Place::inside ? rng.uni(0.0, 0.95) * (rho + eps) : rho + place_distance(rng, place, eps, 0.3);
      } else {
        dist = std::max(0.0, rho + rng.sign() * place_distance(rng, place, eps, 0.3));
      }
      const Vec3 c = x - rng.unit() * dist;
      const SphereMode mode = inside ? SphereMode::inside : SphereMode::surface;
      b.fixture = std::make_unique<SphereFixture>(
          SphereSettings{.center = c, .radius = R, .mode = mode, .offset = offset, .epsilon = eps}, o);
      d << "sphere " << (inside ? "inside" : "surface") << " center " << fmt(c) << " R " << R << " offset " << offset
        << " eps " << eps;
      break;
    }
    case 6: {  // rcm_cone
      const double eps = random_position_eps(rng);
      const double gamma = rng.chance(0.1) ? 0.5 * kPi : rng.uni(1e-3, 0.5 * kPi);
      const double delta = random_angle_eps(rng, 0.5 * kPi);
      const Vec3 apex = x + rng.unit() * place_distance(rng, place, eps, 0.3);
      const double off = place_distance(rng, random_place(rng), delta, kPi);
      const double phi = std::clamp(gamma + rng.sign() * off, 0.0, kPi);
      const Vec3 axis = turn(l, rng.perp(l), phi);
      b.fixture = std::make_unique<RcmConeFixture>(
          RcmConeSettings{.apex = apex, .axis = axis, .half_angle = gamma, .epsilon = eps, .angle_epsilon = delta}, o);
      d << "rcm_cone apex " << fmt(apex) << " axis " << fmt(axis) << " half_angle " << gamma << " eps " << eps
        << " angle_eps " << delta;
      break;
    }
    default: {  // port_rcm
      const double eps = random_position_eps(rng);
      const Vec3 port = x + l * rng.uni(-0.05, 0.05) + rng.perp(l) * place_distance(rng, place, eps, 0.3);
      b.fixture = std::make_unique<PortRcmFixture>(port, eps, o);
      d << "port_rcm port " << fmt(port) << " eps " << eps;
      break;
    }
  }
  b.description = d.str();
  return b;
}

/// Two or three hard fixtures that cannot hold together (plus whatever else is drawn).
void conflicting_stack(Rng& rng, const ToolState& s, std::vector<Built>& out) {
  const Vec3 x = s.tip;
  FixtureOptions o = random_options(rng, "", true);
  const double eps = rng.log_uni(1e-6, 1e-3);
  std::ostringstream d;
  switch (rng.pick(0, 2)) {
    case 0: {  // two disjoint dots, both violated
      const Vec3 e = rng.unit();
      const double D = eps * (1.5 + rng.log_uni(1e-2, 100.0));
      o.label = "conflict_dot_a";
      out.push_back({std::make_unique<DotFixture>(x + e * D, eps, o), "conflict: dot at +" + fmt(D)});
      o.label = "conflict_dot_b";
      out.push_back({std::make_unique<DotFixture>(x - e * D, eps, o), "conflict: dot at -" + fmt(D)});
      break;
    }
    case 1: {  // a dot kept at the tip, a plane 'on' far from it
      o.label = "conflict_dot";
      out.push_back({std::make_unique<DotFixture>(x, eps, o), "conflict: dot at the tip"});
      const Vec3 nrm = rng.unit();
      const double D = rng.log_uni(10.0 * eps, 0.1);
      o.label = "conflict_plane";
      out.push_back(
          {std::make_unique<PlaneFixture>(x + nrm * D, nrm, PlaneSide::on, eps, o), "conflict: plane on at " + fmt(D)});
      break;
    }
    default: {  // two parallel 'on' slabs 3ε apart
      const Vec3 nrm = rng.unit();
      o.label = "conflict_slab_a";
      out.push_back({std::make_unique<PlaneFixture>(x, nrm, PlaneSide::on, eps, o), "conflict: slab at the tip"});
      o.label = "conflict_slab_b";
      out.push_back(
          {std::make_unique<PlaneFixture>(x + nrm * 3.0 * eps, nrm, PlaneSide::on, eps, o), "conflict: slab at 3 eps"});
      break;
    }
  }
}

CycleConfig random_config(Rng& rng, const RobotModel& m, bool nonlinear) {
  CycleConfig c;
  const double r = rng.u01();
  c.dt = r < 0.6 ? 1e-3 : (r < 0.7 ? 1e-4 : (r < 0.8 ? 1e-2 : rng.log_uni(1e-5, 0.05)));
  if (nonlinear && rng.chance(0.06))
    c.mode = SolveMode::nonlinear;
  else
    c.mode = rng.chance(0.5) ? SolveMode::linear : SolveMode::exact;
  c.position_weight = rng.chance(0.7) ? 1.0 : (rng.chance(0.15) ? 0.0 : rng.log_uni(1e-3, 1e6));
  c.orientation_weight = rng.chance(0.6) ? 0.01 : (rng.chance(0.4) ? 0.0 : rng.log_uni(1e-6, 1e3));
  c.damping = rng.chance(0.5) ? 1e-8 : (rng.chance(0.3) ? 0.0 : rng.log_uni(1e-12, 1.0));
  c.velocity_scale = rng.chance(0.5) ? 1.0 : rng.uni(0.01, 1.0);
  c.step_norm_max = rng.chance(0.75) ? 0.0 : rng.log_uni(1e-7, 1e-1);
  c.dead_band = rng.chance(0.85) ? 0.0 : rng.log_uni(1e-12, 1e-4);
  const int links = static_cast<int>(m.links().size());
  c.tip_link = rng.chance(0.85) ? -1 : rng.pick(0, links - 1);
  if (rng.chance(0.5)) c.tip_point = rng.unit() * rng.log_uni(1e-4, 0.1);
  const double a = rng.u01();
  c.tool_axis = a < 0.5 ? Vec3::UnitZ() : (a < 0.95 ? rng.unit() : Vec3(rng.unit() * 1e-6));
  if (rng.chance(0.2)) c.verify_tolerance = rng.log_uni(1e-12, 1e-6);
  if (rng.chance(0.2)) c.exact_max_rounds = rng.pick(1, 5);
  c.lazy_rows = rng.chance(0.7);
  c.warm_start = rng.chance(0.8);
  if (rng.chance(0.2)) c.exact_tolerance = rng.log_uni(1e-9, 1e-2);
  if (rng.chance(0.2)) c.second_order_tolerance = rng.chance(0.5) ? 0.0 : rng.log_uni(1e-12, 1e-6);
  if (rng.chance(0.2)) c.recovery_min_progress = rng.u01();
  if (rng.chance(0.15)) c.max_rounds = rng.pick(1, 10);
  if (rng.chance(0.1)) c.qp_feasibility_tolerance = rng.log_uni(1e-15, 1e-9);
  return c;
}

/// The operator input of one cycle; `valid` false when it has a NaN or an Inf.
OperatorInput random_input(Rng& rng, bool& valid, std::string& how) {
  OperatorInput in;
  valid = true;
  const double r = rng.u01();
  auto normal = [&] {
    in.linear = rng.unit() * rng.log_uni(1e-9, 1e-2);
    in.angular = rng.chance(0.5) ? Vec3(rng.unit() * rng.log_uni(1e-9, 0.1)) : Vec3::Zero();
  };
  if (r < 0.10) {
    how = "zero";
  } else if (r < 0.60) {
    how = "ordinary";
    normal();
  } else if (r < 0.65) {
    how = "push (up to 1 m per cycle)";
    in.linear = rng.unit() * rng.log_uni(1e-3, 1.0);
  } else if (r < 0.75) {
    how = "huge";
    for (int i = 0; i < 3; ++i) {
      in.linear[i] = rng.sign() * rng.log_uni(1e3, 1e300);
      in.angular[i] = rng.chance(0.5) ? rng.sign() * rng.log_uni(1e3, 1e300) : 0.0;
    }
  } else if (r < 0.78) {
    how = "extreme (+-DBL_MAX)";
    for (int i = 0; i < 3; ++i) {
      in.linear[i] = rng.sign() * std::numeric_limits<double>::max();
      in.angular[i] = rng.sign() * std::numeric_limits<double>::max();
    }
  } else if (r < 0.83) {
    how = "tiny (subnormal)";
    for (int i = 0; i < 3; ++i) {
      in.linear[i] = rng.sign() * std::numeric_limits<double>::denorm_min() * rng.pick(1, 1000);
      in.angular[i] = rng.sign() * rng.log_uni(1e-320, 1e-300);
    }
  } else if (r < 0.88) {
    how = "one NaN";
    normal();
    (rng.chance(0.5) ? in.linear : in.angular)[rng.pick(0, 2)] = kNan;
    valid = false;
  } else if (r < 0.93) {
    how = "one Inf";
    normal();
    (rng.chance(0.5) ? in.linear : in.angular)[rng.pick(0, 2)] = rng.sign() * kInf;
    valid = false;
  } else if (r < 0.95) {
    how = "all NaN/Inf";
    for (int i = 0; i < 3; ++i) {
      in.linear[i] = rng.chance(0.5) ? kNan : rng.sign() * kInf;
      in.angular[i] = rng.chance(0.5) ? kNan : rng.sign() * kInf;
    }
    valid = false;
  } else {
    how = "ordinary, large";
    in.linear = rng.unit() * rng.log_uni(1e-3, 1e-1);
    in.angular = rng.unit() * rng.log_uni(1e-3, 1.0);
  }
  return in;
}

/// True when Δq = 0 satisfies every hard block in the form the cycle uses and q is within
/// the limits: then an `infeasible` answer would be a misclassification.
bool zero_step_feasible(const CycleSolver& solver, const ToolState& s, const VecX& q,
                        std::vector<ConstraintBlock>& blocks) {
  const RobotModel& m = solver.model();
  for (int k = 0; k < m.dof(); ++k)
    if (!(q[k] >= m.lower_limits()[k] + 1e-12 && q[k] <= m.upper_limits()[k] - 1e-12)) return false;
  const bool linear_mode = solver.config().mode == SolveMode::linear;
  for (int f = 0; f < solver.fixture_count(); ++f) {
    const Fixture& fx = solver.fixture(f);
    if (fx.options().role != FixtureRole::hard) continue;
    const int count = fx.block_count();
    fx.linearize(s, std::span<ConstraintBlock>(blocks.data(), static_cast<std::size_t>(count)));
    for (int b = 0; b < count; ++b) {
      const ConstraintBlock& blk = blocks[static_cast<std::size_t>(b)];
      const double na = blk.a.head(blk.dim).norm();
      double r = blk.radius;
      if (linear_mode && blk.facets && blk.conservative) r *= std::cos(blk.facets->coverage_angle);
      const double margin = 1e-9 * std::max(1.0, std::abs(r));
      switch (blk.shape) {
        case BlockShape::ball:
          if (na > r - margin) return false;
          break;
        case BlockShape::shell:
          if (na > r - margin || na < blk.inner + margin) return false;
          break;
        case BlockShape::halfspace:
          if (blk.a[0] > r - margin) return false;
          break;
        case BlockShape::slab:
          if (std::abs(blk.a[0]) > r - margin) return false;
          break;
      }
    }
  }
  return true;
}

}  // namespace vfix::reliability
