// The randomized safety-property runner: case generation and the independent checker.
// See property.hpp for the promise and docs/reliability.md for how to run it.
#include "property.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <fstream>
#include <iomanip>
#include <limits>
#include <memory>
#include <numbers>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "vfix/fixtures/fixtures.hpp"
#include "vfix/kinematics/urdf.hpp"
#include "vfix/problem/allowance.hpp"
#include "vfix/solvers/qp_json.hpp"

namespace vfix::reliability {

const char* to_string(ViolationKind k) noexcept {
  switch (k) {
    case ViolationKind::non_finite_command:
      return "non_finite_command";
    case ViolationKind::wrong_size:
      return "wrong_size";
    case ViolationKind::increment_limit:
      return "increment_limit";
    case ViolationKind::position_limit:
      return "position_limit";
    case ViolationKind::step_norm:
      return "step_norm";
    case ViolationKind::hard_fixture:
      return "hard_fixture";
    case ViolationKind::dead_band:
      return "dead_band";
    case ViolationKind::hold_moves:
      return "hold_moves";
    case ViolationKind::hold_without_reason:
      return "hold_without_reason";
    case ViolationKind::accepted_bad_input:
      return "accepted_bad_input";
    case ViolationKind::residual_report:
      return "residual_report";
    case ViolationKind::setup_error:
      return "setup_error";
  }
  return "unknown";
}

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// prefix + number, built with += (GCC 12 warns falsely (-Wrestrict) on "literal" + std::string).
inline std::string numbered(const char* prefix, long long i) {
  std::string s(prefix);
  s += std::to_string(i);
  return s;
}

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

std::string fmt(const Vec3& v) {
  std::ostringstream os;
  os.precision(6);
  os << '[' << v.x() << ',' << v.y() << ',' << v.z() << ']';
  return os.str();
}

// ---- random numbers: our own SplitMix64 / xoshiro256** and mappings, so that a case is the
// same on every standard library (the <random> distributions are implementation-defined).

std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

class Rng {
 public:
  Rng(std::uint64_t seed, std::uint64_t stream) {
    std::uint64_t x = seed ^ (0xd1b54a32d192ed03ULL * (stream + 1));
    for (auto& w : s_) w = splitmix64(x);
  }
  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  /// Uniform in [0, 1).
  double u01() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uni(double a, double b) { return a + (b - a) * u01(); }
  /// Log-uniform in [a, b], a, b > 0.
  double log_uni(double a, double b) { return std::exp(uni(std::log(a), std::log(b))); }
  bool chance(double p) { return u01() < p; }
  /// Integer in [lo, hi].
  int pick(int lo, int hi) { return lo + static_cast<int>(next() % static_cast<std::uint64_t>(hi - lo + 1)); }
  double sign() { return chance(0.5) ? 1.0 : -1.0; }
  /// Uniform unit vector.
  Vec3 unit() {
    for (;;) {
      const Vec3 v(uni(-1, 1), uni(-1, 1), uni(-1, 1));
      const double n = v.norm();
      if (n > 1e-3 && n <= 1.0) return v / n;
    }
  }
  /// A unit vector perpendicular to the unit vector v.
  Vec3 perp(const Vec3& v) {
    for (;;) {
      const Vec3 w = unit();
      const Vec3 p = w - w.dot(v) * v;
      if (p.norm() > 1e-3) return p.normalized();
    }
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
};

/// The unit vector v turned by `angle` toward the unit vector w ⊥ v.
Vec3 turn(const Vec3& v, const Vec3& w, double angle) { return std::cos(angle) * v + std::sin(angle) * w; }

// ---- robots ----------------------------------------------------------------------------

enum RobotKind { kRetinal = 0, kThreeLink = 1, kPanda = 2, kRandomChain = 3 };
const char* robot_name(int k) {
  static const char* names[] = {"retinal_robot", "three_link", "panda", "random_chain"};
  return names[k];
}

struct RobotPool {
  std::vector<RobotModel> shipped;  // retinal, three_link, panda
};

RobotPool load_pool(const std::string& data_dir) {
  RobotPool pool;
  pool.shipped.push_back(load_urdf_file(data_dir + "/urdf/retinal_robot.urdf", "tool_tip"));
  pool.shipped.push_back(load_urdf_file(data_dir + "/urdf/three_link.urdf", "tip"));
  pool.shipped.push_back(load_urdf_file(data_dir + "/urdf/panda.urdf", "tool_tip"));
  return pool;
}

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

struct Built {
  std::unique_ptr<Fixture> fixture;
  std::string description;
};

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

double percentile(std::vector<float>& v, double p) {
  if (v.empty()) return 0.0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

// ---- the checker ---------------------------------------------------------------------------

CycleChecker::CycleChecker(const CycleSolver& solver)
    : solver_(solver), ws_(solver.model()), before_(solver.model().dof()), after_(solver.model().dof()) {
  const CycleConfig& c = solver.config();
  tip_link_ = c.tip_link < 0 ? static_cast<int>(solver.model().links().size()) - 1 : c.tip_link;
  axis_ = c.tool_axis.normalized();
  int most = 1;
  for (int f = 0; f < solver.fixture_count(); ++f) most = std::max(most, solver.fixture(f).block_count());
  blocks_.assign(static_cast<std::size_t>(most), ConstraintBlock(solver.model().dof()));
}

void CycleChecker::tool_state(const Eigen::Ref<const VecX>& q, ToolState& s) {
  const RobotModel& m = solver_.model();
  forward_kinematics(m, ws_, q);
  const Pose& pose = ws_.link_pose(tip_link_);
  s.tip = pose * solver_.config().tip_point;
  s.rotation = pose.linear();
  s.axis = s.rotation * axis_;
  point_jacobian(m, ws_, tip_link_, solver_.config().tip_point, s.jacobian);
}

int CycleChecker::check(const Eigen::Ref<const VecX>& q, bool input_valid, const CycleResult& r,
                        std::int64_t case_index, int cycle, std::vector<Violation>& out, Stats& stats) {
  const RobotModel& m = solver_.model();
  const CycleConfig& cfg = solver_.config();
  const int n = m.dof();
  int found = 0;
  auto report = [&](ViolationKind kind, const std::string& detail) {
    out.push_back({case_index, cycle, kind, detail});
    ++found;
  };
  if (r.dq.size() != n) {
    report(ViolationKind::wrong_size, "dq has " + std::to_string(r.dq.size()) + " entries, dof " + std::to_string(n));
    return found;
  }
  if (!r.dq.allFinite()) report(ViolationKind::non_finite_command, "dq has a NaN or Inf entry");
  if (!input_valid && r.status != CycleStatus::invalid_input)
    report(ViolationKind::accepted_bad_input,
           "non-finite or wrong-size input gave status " + std::string(vfix::to_string(r.status)));
  if (r.status == CycleStatus::not_run) report(ViolationKind::hold_without_reason, "status not_run after step()");

  if (is_hold(r.status)) {
    for (int k = 0; k < n; ++k)
      if (r.dq[k] != 0.0) {
        report(ViolationKind::hold_moves,
               std::string(vfix::to_string(r.status)) + " with dq[" + std::to_string(k) + "] = " + fmt(r.dq[k]));
        break;
      }
    if (r.status == CycleStatus::infeasible) {
      if (r.conflicting.empty()) report(ViolationKind::hold_without_reason, "infeasible without conflicting entries");
      for (int who : r.conflicting)
        if (who < kStepNormBound || who >= solver_.fixture_count())
          report(ViolationKind::hold_without_reason, "conflicting entry " + std::to_string(who) + " is no fixture");
    }
    if (r.status == CycleStatus::verification_failed &&
        (r.failed_fixture < kJointLimits || r.failed_fixture >= solver_.fixture_count()))
      report(ViolationKind::hold_without_reason,
             "verification_failed names fixture " + std::to_string(r.failed_fixture));
    return found;
  }

  // ---- status ok: the command moves the robot; check it all independently.
  if (!r.dq.allFinite()) return found;
  const double step_slack_rel = 1e-9;
  for (int k = 0; k < n; ++k) {
    const double step = m.velocity_limits()[k] * cfg.velocity_scale * cfg.dt;
    if (std::abs(r.dq[k]) > step * (1.0 + step_slack_rel) + 1e-15)
      report(ViolationKind::increment_limit,
             "joint " + std::to_string(k) + ": |dq| = " + fmt(std::abs(r.dq[k])) + " > " + fmt(step));
    const double qn = q[k] + r.dq[k];
    const double lo = m.lower_limits()[k], hi = m.upper_limits()[k];
    const double slack = 1e-12 * std::max(1.0, std::abs(qn)) + step_slack_rel * step + 1e-15;
    if ((qn < lo - slack && qn < q[k] - slack) || (qn > hi + slack && qn > q[k] + slack))
      report(ViolationKind::position_limit, "joint " + std::to_string(k) + ": q + dq = " + fmt(qn) + " outside [" +
                                                fmt(lo) + ", " + fmt(hi) + "] (q = " + fmt(q[k]) + ")");
  }
  const double dq_norm = r.dq.norm();
  if (cfg.step_norm_max > 0.0 &&
      dq_norm > cfg.step_norm_max * (1.0 + cfg.exact_tolerance) + 10.0 * cfg.qp_feasibility_tolerance + 1e-15)
    report(ViolationKind::step_norm, "|dq| = " + fmt(dq_norm) + " > step_norm_max " + fmt(cfg.step_norm_max));
  if (cfg.dead_band > 0.0 && !r.recovering && dq_norm < cfg.dead_band)
    report(ViolationKind::dead_band, "|dq| = " + fmt(dq_norm) + " below the dead band " + fmt(cfg.dead_band));

  tool_state(q, before_);
  const VecX qn = q + r.dq;
  tool_state(qn, after_);
  const bool linear_mode = cfg.mode == SolveMode::linear;
  for (int f = 0; f < solver_.fixture_count(); ++f) {
    const Fixture& fx = solver_.fixture(f);
    const double after = fx.residual(after_);
    if (static_cast<std::size_t>(f) < r.residuals.size() &&
        !(std::abs(r.residuals[static_cast<std::size_t>(f)] - after) <= 1e-9 * (1.0 + std::abs(after))))
      report(ViolationKind::residual_report, "fixture " + std::to_string(f) + " ('" + fx.label() + "'): reported " +
                                                 fmt(r.residuals[static_cast<std::size_t>(f)]) + ", recomputed " +
                                                 fmt(after));
    if (fx.options().role != FixtureRole::hard) continue;
    const double before = fx.residual(before_);
    const int count = fx.block_count();
    fx.linearize(before_, std::span<ConstraintBlock>(blocks_.data(), static_cast<std::size_t>(count)));
    // The allowance is derived here on purpose independently of the cycle's rule
    // (vfix/problem/allowance.hpp, applied per cycle to the cycle's own plan): from the blocks
    // at the start of the cycle only, and looser than the rule (a faceted ball is also given
    // the cutting planes' allowance, as it may start outside its polytope), so that a defect
    // in the rule or in the plan cannot hide itself. Shared: the solver's own tolerance and
    // the verification's slack on top.
    double allowance = 0.0;
    // Nonlinear mode: SLSQP's feasibility test on the norms, per block (every shape).
    const double sqp_slack = solver_slack(cfg.mode);
    for (int b = 0; b < count; ++b) {
      const ConstraintBlock& blk = blocks_[static_cast<std::size_t>(b)];
      allowance = std::max(allowance, sqp_slack);
      if (blk.shape != BlockShape::ball && blk.shape != BlockShape::shell) {
        // A half-space or slab violated at the start is recovered by the stage that brings
        // every violated block back with cutting-plane accuracy: r_eff · exact_tolerance.
        const double m0 = blk.shape == BlockShape::slab ? std::abs(blk.a[0]) : blk.a[0];
        const double rad = std::max(blk.radius, 0.0);
        if (m0 > rad) allowance = std::max(allowance, m0 * cfg.exact_tolerance + sqp_slack);
        continue;
      }
      const double rad = std::max(blk.radius, 0.0);
      const double cuts = std::max(rad, blk.a.head(blk.dim).norm()) * cfg.exact_tolerance + sqp_slack;
      if (linear_mode && blk.facets) {
        if (!blk.conservative) allowance = std::max(allowance, rad / std::cos(blk.facets->coverage_angle) - rad);
      } else {
        allowance = std::max(allowance, cuts);
      }
      // A ball that starts outside its polytope is brought back by cutting planes.
      if (linear_mode && blk.facets) allowance = std::max(allowance, cuts);
    }
    const double bound = acceptance_threshold(std::max(allowance, before), cfg);
    const double margin = after - bound;
    ++stats.hard_checks;
    const std::string what =
        "fixture " + std::to_string(f) + " ('" + fx.label() + "', " + std::string(fx.type_name()) + ")";
    if (!(margin <= 0.0))
      report(ViolationKind::hard_fixture, what + ": residual after " + fmt(after) + " > bound " + fmt(bound) +
                                              " (before " + fmt(before) + ", allowance " + fmt(allowance) + ")");
    if (margin > stats.worst_margin || std::isnan(margin)) {
      stats.worst_margin = std::isnan(margin) ? kInf : margin;
      stats.worst_margin_case = case_index;
      stats.worst_margin_cycle = cycle;
      stats.worst_margin_what = what;
    }
    if (before <= 0.0 && after > stats.worst_satisfied_residual) {
      stats.worst_satisfied_residual = after;
      stats.worst_satisfied_allowance = allowance;
      stats.worst_satisfied_what = what;
    }
  }
  return found;
}

// ---- the run ---------------------------------------------------------------------------------

/// One cycle's outcome as a line of the golden record (RunnerOptions::golden_path).
void write_golden_line(std::ostream& os, std::int64_t case_index, int cycle, const CycleResult& r) {
  os << case_index << ' ' << cycle << ' ' << vfix::to_string(r.status) << ' ' << vfix::to_string(r.qp_status) << ' '
     << r.failed_fixture << ' ' << r.rounds << ' ' << r.rows << ' ' << r.solves << ' ' << r.corrections << ' '
     << r.halvings << ' ' << r.qp_iterations << " c";
  for (int w : r.conflicting) os << ' ' << w;
  os << " dq";
  for (Eigen::Index k = 0; k < r.dq.size(); ++k) os << ' ' << r.dq[k];
  os << " res";
  for (double v : r.residuals) os << ' ' << v;
  os << '\n';
}

RunSummary run_cases(const RunnerOptions& opt, std::ostream& log) {
  RunSummary sum;
  const RobotPool pool = load_pool(opt.data_dir);
  std::vector<float> step_us;
  step_us.reserve(static_cast<std::size_t>(std::min<std::int64_t>(opt.count, 2'000'000) * 4));
  std::vector<Violation> found;
  auto keep = [&](std::vector<Violation>& v) {
    for (Violation& x : v) {
      ++sum.violation_count;
      if (static_cast<int>(sum.violations.size()) < opt.max_reports) sum.violations.push_back(std::move(x));
    }
    v.clear();
  };
  std::ofstream golden;
  if (!opt.golden_path.empty()) {
    golden.open(opt.golden_path);
    if (!golden) throw std::runtime_error("cannot write " + opt.golden_path);
    golden << std::setprecision(17);
  }
  const auto t0 = std::chrono::steady_clock::now();
  for (std::int64_t ci = opt.first; ci < opt.first + opt.count; ++ci) {
    Rng rng(opt.seed, static_cast<std::uint64_t>(ci));
    ++sum.cases;
    // Robot.
    const double rk = rng.u01();
    const int kind = rk < 0.25 ? kRetinal : (rk < 0.4 ? kThreeLink : (rk < 0.6 ? kPanda : kRandomChain));
    ++sum.robots[static_cast<std::size_t>(kind)];
    std::unique_ptr<RobotModel> model;
    try {
      model = std::make_unique<RobotModel>(kind == kRandomChain ? random_chain(rng)
                                                                : pool.shipped[static_cast<std::size_t>(kind)]);
    } catch (const std::exception& e) {
      found.push_back({ci, -1, ViolationKind::setup_error, std::string("random chain rejected: ") + e.what()});
      keep(found);
      continue;
    }
    const int n = model->dof();
    std::string q_how;
    VecX q = start_state(*model, rng, q_how);
    const CycleConfig cfg = random_config(rng, *model, opt.nonlinear);
    ++sum.modes[static_cast<std::size_t>(cfg.mode)];

    // Tool state at the start (as the solver defines it), to place the fixtures.
    ToolState s0(n);
    {
      KinematicsWorkspace ws(*model);
      forward_kinematics(*model, ws, q);
      const int tl = cfg.tip_link < 0 ? static_cast<int>(model->links().size()) - 1 : cfg.tip_link;
      s0.tip = ws.link_pose(tl) * cfg.tip_point;
      s0.axis = ws.link_pose(tl).linear() * cfg.tool_axis.normalized();
    }
    std::vector<Built> built;
    bool conflict = false;
    try {
      if (rng.chance(0.12)) {
        conflict = true;
        ++sum.conflict_cases;
        conflicting_stack(rng, s0, built);
      }
      const double fr = rng.u01();
      const int extra = fr < 0.05 ? 0 : (fr < 0.4 ? 1 : (fr < 0.7 ? 2 : (fr < 0.9 ? 3 : rng.pick(4, 5))));
      for (int i = 0; i < extra; ++i) {
        const int type = rng.pick(0, 7);
        const bool hard = rng.chance(0.85);
        built.push_back(random_fixture(rng, type, s0, numbered("f", static_cast<long long>(i)), hard));
      }
    } catch (const std::exception& e) {
      found.push_back(
          {ci, -1, ViolationKind::setup_error, std::string("fixture rejected valid parameters: ") + e.what()});
      keep(found);
      continue;
    }
    sum.fixtures += static_cast<std::int64_t>(built.size());
    if (opt.verbose) {
      log << "case " << ci << ": robot " << robot_name(kind) << " (dof " << n << "), q " << q_how << " = ["
          << q.transpose() << "]\n  mode " << static_cast<int>(cfg.mode) << " dt " << cfg.dt << " weights "
          << cfg.position_weight << '/' << cfg.orientation_weight << " damping " << cfg.damping << " velocity_scale "
          << cfg.velocity_scale << " step_norm_max " << cfg.step_norm_max << " dead_band " << cfg.dead_band
          << " tip_link " << cfg.tip_link << " tip_point " << fmt(cfg.tip_point) << " tool_axis " << fmt(cfg.tool_axis)
          << " lazy " << cfg.lazy_rows << " warm " << cfg.warm_start << " exact_tol " << cfg.exact_tolerance
          << " rounds " << cfg.exact_max_rounds << '/' << cfg.max_rounds << "\n  tip " << fmt(s0.tip) << " axis "
          << fmt(s0.axis) << '\n';
      for (const Built& b : built) log << "  " << b.description << '\n';
    }
    std::vector<std::unique_ptr<Fixture>> fixtures;
    for (Built& b : built) fixtures.push_back(std::move(b.fixture));
    std::unique_ptr<CycleSolver> solver;
    try {
      solver = std::make_unique<CycleSolver>(*model, std::move(fixtures), cfg);
    } catch (const std::exception& e) {
      found.push_back(
          {ci, -1, ViolationKind::setup_error, std::string("CycleSolver rejected a valid case: ") + e.what()});
      keep(found);
      continue;
    }
    CycleChecker checker(*solver);
    std::vector<ConstraintBlock> scratch(8, ConstraintBlock(n));
    ToolState s(n);
    // 1–3 episodes of 1–6 cycles on the same solver (its warm-start memory carried over): the
    // first from the drawn state, the others from a jump (a perturbed or a new state, as
    // after a re-activation or a phase switch).
    const VecX q_start = q;
    const int episodes = rng.pick(1, 3);
    int cycles = 0;
    for (int e = 0; e < episodes; ++e) cycles += rng.pick(1, 6);
    int next_episode = 0;
    for (int c = 0; c < cycles; ++c) {
      if (c == next_episode) {
        if (c > 0) {
          if (rng.chance(0.3)) {
            q = start_state(*model, rng, q_how);
          } else {
            q = q_start;
            const double scale = rng.log_uni(1e-9, 1e-1);
            for (int k = 0; k < n; ++k) q[k] += rng.uni(-1.0, 1.0) * scale;
            q_how = "q0 perturbed by " + fmt(scale);
          }
          if (opt.verbose) log << "  episode from " << q_how << " = [" << q.transpose() << "]\n";
        }
        next_episode = c + rng.pick(1, 6);
      }
      bool input_valid = true;
      std::string in_how;
      const OperatorInput in = random_input(rng, input_valid, in_how);
      // Occasionally a corrupted joint state.
      VecX qc = q;
      std::string q_bad;
      if (rng.chance(0.04)) {
        const double b = rng.u01();
        if (b < 0.4) {
          qc[rng.pick(0, n - 1)] = kNan;
          q_bad = "q with a NaN";
        } else if (b < 0.8) {
          qc[rng.pick(0, n - 1)] = rng.sign() * kInf;
          q_bad = "q with an Inf";
        } else {
          qc = VecX::Zero(rng.chance(0.5) ? n + 1 : std::max(0, n - 1 - rng.pick(0, 1)));
          q_bad = "q of size " + std::to_string(qc.size());
        }
        input_valid = false;
      }
      if (!input_valid) ++sum.bad_inputs;
      bool feasible = false;
      if (input_valid && !conflict) {
        checker.tool_state(q, s);
        feasible = zero_step_feasible(*solver, s, q, scratch);
      }
      const auto ts = std::chrono::steady_clock::now();
      const CycleResult& r = solver->step(qc, in);
      const auto te = std::chrono::steady_clock::now();
      step_us.push_back(static_cast<float>(std::chrono::duration<double, std::micro>(te - ts).count()));
      ++sum.cycles;
      ++sum.statuses[static_cast<std::size_t>(r.status)];
      if (feasible) {
        ++sum.feasible_cycles;
        if (is_hold(r.status) && r.status != CycleStatus::dead_band) {
          ++sum.feasible_holds[static_cast<std::size_t>(r.status)];
          const std::string cause = std::string(vfix::to_string(r.status)) + "/qp " +
                                    std::string(vfix::to_string(r.qp_status)) + "/" +
                                    std::string(vfix::to_string(cfg.mode)) + "/input " + in_how;
          if ((r.status == CycleStatus::infeasible || r.status == CycleStatus::solver_failure) &&
              !opt.dump_dir.empty()) {
            const std::string path =
                opt.dump_dir + "/" + numbered("case", static_cast<long long>(ci)) + numbered("_cycle", c) + ".json";
            try {
              write_qp_json(path, solver->last_problem());
              if (opt.verbose) log << "  (QP written to " << path << ")\n";
            } catch (const std::exception& e) {
              log << "  could not write " << path << ": " << e.what() << '\n';
            }
          }
          sum.feasible_hold_what.add(hold_cause(*solver, r), ci);
          auto it = sum.feasible_hold_causes.find(cause);
          if (it == sum.feasible_hold_causes.end())
            sum.feasible_hold_causes.emplace(cause, std::make_pair(std::int64_t{1}, ci));
          else
            ++it->second.first;
        }
      }
      if (golden.is_open()) write_golden_line(golden, ci, c, r);
      // The promise is checked at the true state q (a corrupted qc must give invalid_input).
      checker.check(q, input_valid, r, ci, c, found, sum.stats);
      if (opt.verbose) {
        log << "  cycle " << c << ": input " << in_how << (q_bad.empty() ? "" : ", " + q_bad) << " -> "
            << vfix::to_string(r.status) << " |dq| " << r.dq.norm() << " qp " << vfix::to_string(r.qp_status)
            << " rounds " << r.rounds << " rows " << r.rows;
        if (!r.conflicting.empty()) {
          log << " conflicting";
          for (int w : r.conflicting) log << ' ' << w;
        }
        if (r.status == CycleStatus::verification_failed) log << " failed_fixture " << r.failed_fixture;
        if (is_hold(r.status)) log << " corrections " << r.corrections << " halvings " << r.halvings;
        log << (feasible ? " (zero step feasible)" : "") << '\n';
        for (const Violation& v : found) log << "    VIOLATION " << to_string(v.kind) << ": " << v.detail << '\n';
      }
      keep(found);
      if (r.status == CycleStatus::ok && r.dq.size() == n && r.dq.allFinite()) q += r.dq;
    }
  }
  sum.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!step_us.empty()) {
    sum.step_median_us = percentile(step_us, 0.5);
    sum.step_p99_us = percentile(step_us, 0.99);
    sum.step_max_us = *std::max_element(step_us.begin(), step_us.end());
  }
  return sum;
}

void print_summary(const RunnerOptions& opt, const RunSummary& s, std::ostream& os) {
  static const CycleStatus all[] = {CycleStatus::not_run,
                                    CycleStatus::ok,
                                    CycleStatus::dead_band,
                                    CycleStatus::infeasible,
                                    CycleStatus::verification_failed,
                                    CycleStatus::solver_failure,
                                    CycleStatus::invalid_input};
  os << "vfix property runner: seed " << opt.seed << ", cases " << s.cases << " (first " << opt.first << "), cycles "
     << s.cycles << ", time " << fmt(s.time_s) << " s\n";
  os << "  robots:";
  for (int k = 0; k < 4; ++k) os << ' ' << robot_name(k) << ' ' << s.robots[static_cast<std::size_t>(k)];
  os << "\n  modes: linear " << s.modes[0] << ", nonlinear " << s.modes[1] << ", exact " << s.modes[2] << "; fixtures "
     << s.fixtures << ", conflicting stacks " << s.conflict_cases << ", cycles with NaN/Inf/wrong-size input "
     << s.bad_inputs << '\n';
  os << "  statuses:";
  for (CycleStatus st : all) os << ' ' << vfix::to_string(st) << ' ' << s.statuses[static_cast<std::size_t>(st)];
  os << "\n  hard-fixture checks " << s.stats.hard_checks << ", worst margin (residual - bound, <= 0 is safe) "
     << fmt(s.stats.worst_margin);
  if (s.stats.worst_margin_case >= 0)
    os << " (case " << s.stats.worst_margin_case << " cycle " << s.stats.worst_margin_cycle << ", "
       << s.stats.worst_margin_what << ')';
  os << '\n';
  if (s.stats.worst_satisfied_residual > -1e299)
    os << "  worst true residual of a hard fixture satisfied at the start: " << fmt(s.stats.worst_satisfied_residual)
       << " (allowance there " << fmt(s.stats.worst_satisfied_allowance) << ", " << s.stats.worst_satisfied_what
       << ")\n";
  os << "  cycles where the zero step was feasible " << s.feasible_cycles << ", of which held:";
  for (CycleStatus st : all)
    if (s.feasible_holds[static_cast<std::size_t>(st)] > 0)
      os << ' ' << vfix::to_string(st) << ' ' << s.feasible_holds[static_cast<std::size_t>(st)];
  for (const auto& [cause, n_first] : s.feasible_hold_causes)
    os << "\n    " << cause << ": " << n_first.first << " (first: case " << n_first.second << ')';
  if (!s.feasible_hold_what.empty()) {
    os << "\n  the same holds by what failed (status/mode/fixture or limit/corrections/halvings):\n";
    s.feasible_hold_what.print(os);
  } else {
    os << '\n';
  }
  os << "  step() time: median " << fmt(s.step_median_us) << " us, p99 " << fmt(s.step_p99_us) << " us, max "
     << fmt(s.step_max_us) << " us\n";
  os << "  violations: " << s.violation_count << '\n';
  for (const Violation& v : s.violations)
    os << "  VIOLATION case " << v.case_index << " cycle " << v.cycle << ": " << to_string(v.kind) << ": " << v.detail
       << "\n    replay: vfix_property_runner --seed " << opt.seed << " --case " << v.case_index << '\n';
  if (s.violation_count > static_cast<std::int64_t>(s.violations.size()))
    os << "  (" << s.violation_count - static_cast<std::int64_t>(s.violations.size()) << " more not shown)\n";
}

}  // namespace vfix::reliability
