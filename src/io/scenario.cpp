// Scenario YAML → plain structs, with every value validated and every error naming the file,
// the key path and what was expected (../../docs/scenario-format.md is the reference).
#include "vfix/io/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <string_view>

#include "vfix/fixtures/direction.hpp"
#include "vfix/fixtures/dot.hpp"
#include "vfix/fixtures/line.hpp"
#include "vfix/fixtures/port_rcm.hpp"
#include "vfix/fixtures/rcm_cone.hpp"
#include "vfix/fixtures/spin.hpp"
#include "vfix/kinematics/urdf.hpp"

namespace vfix {

std::string_view to_string(FixtureType t) noexcept {
  switch (t) {
    case FixtureType::dot: return "dot";
    case FixtureType::direction: return "direction";
    case FixtureType::line: return "line";
    case FixtureType::spin: return "spin";
    case FixtureType::plane: return "plane";
    case FixtureType::sphere: return "sphere";
    case FixtureType::rcm_cone: return "rcm_cone";
    case FixtureType::port_rcm: return "port_rcm";
  }
  return "unknown";
}

std::int64_t Scenario::total_cycles() const noexcept {
  std::int64_t n = 0;
  for (const auto& p : phases) n += p.cycles;
  return n;
}

double Scenario::total_duration() const noexcept {
  return static_cast<double>(total_cycles()) / control.rate_hz;
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = std::numbers::pi;
/// Upper bound on the cycles of a whole scenario (guards against absurd durations).
constexpr std::int64_t kMaxCycles = 100'000'000;
/// Upper bound on facet resolutions (rows of the linear form).
constexpr int kMaxFacets = FixtureOptions::max_facets;

std::string join_path(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}
std::string index_path(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(12);
  os << v;
  return os.str();
}

/// What a node is, for "got …": the text of a plain scalar as written, a quoted string in
/// quotes, or the kind of node.
std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsMap()) return "a map";
  if (n.IsSequence()) return "a list";
  std::string s = n.Scalar();
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  if (n.Tag() == "!") return "the string \"" + s + "\"";
  return s;
}

bool is_plain_scalar(const YAML::Node& n) { return n.IsScalar() && n.Tag() != "!"; }

std::optional<double> parse_double(std::string_view s) {
  if (s == ".inf" || s == ".Inf" || s == ".INF" || s == "+.inf" || s == "+.Inf" || s == "+.INF")
    return kInf;
  if (s == "-.inf" || s == "-.Inf" || s == "-.INF") return -kInf;
  if (s == ".nan" || s == ".NaN" || s == ".NAN") return std::numeric_limits<double>::quiet_NaN();
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return std::nullopt;
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

/// Messages are one line: control characters (from keys or values) are escaped.
std::string one_line(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    if (c == '\n') out += "\\n";
    else if (c == '\r') out += "\\r";
    else if (c == '\t') out += "\\t";
    else if (static_cast<unsigned char>(c) < 0x20) out += '?';
    else out += c;
  }
  return out;
}

/// The error context: the file name and the failure function.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}
  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    if (path.empty()) throw ScenarioError(one_line(file_ + ": " + what));
    throw ScenarioError(one_line(file_ + ": " + path + ": " + what));
  }
  const std::string& file() const { return file_; }

  // ---- scalars ----

  /// A finite number within [lo, hi] (open ends as flagged); `expect` says what is wanted.
  double number(const YAML::Node& n, const std::string& path, const std::string& expect,
                double lo = -kInf, double hi = kInf, bool lo_open = false, bool hi_open = false) const {
    if (!is_plain_scalar(n)) fail(path, "expected " + expect + ", got " + describe(n));
    const auto v = parse_double(n.Scalar());
    if (!v || !std::isfinite(*v)) fail(path, "expected " + expect + ", got " + describe(n));
    const bool below = lo_open ? !(*v > lo) : !(*v >= lo);
    const bool above = hi_open ? !(*v < hi) : !(*v <= hi);
    if (below || above) fail(path, "expected " + expect + ", got " + describe(n));
    return *v;
  }
  double positive(const YAML::Node& n, const std::string& path, const std::string& unit) const {
    (void)unit;  // units are in docs/scenario-format.md; the message stays "expected a positive number, got …"
    return number(n, path, "a positive number", 0.0, kInf, true);
  }
  double non_negative(const YAML::Node& n, const std::string& path, const std::string& unit) const {
    (void)unit;
    return number(n, path, "a non-negative number", 0.0);
  }

  long long integer(const YAML::Node& n, const std::string& path, const std::string& expect,
                    long long lo, long long hi) const {
    if (!is_plain_scalar(n)) fail(path, "expected " + expect + ", got " + describe(n));
    std::string_view s = n.Scalar();
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    long long v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || ec != std::errc() || end != s.data() + s.size() || v < lo || v > hi)
      fail(path, "expected " + expect + ", got " + describe(n));
    return v;
  }

  std::uint64_t seed(const YAML::Node& n, const std::string& path) const {
    const std::string expect = "a non-negative integer seed";
    if (!is_plain_scalar(n)) fail(path, "expected " + expect + ", got " + describe(n));
    const std::string& s = n.Scalar();
    std::uint64_t v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || ec != std::errc() || end != s.data() + s.size())
      fail(path, "expected " + expect + ", got " + describe(n));
    return v;
  }

  bool boolean(const YAML::Node& n, const std::string& path) const {
    if (is_plain_scalar(n)) {
      const std::string& s = n.Scalar();
      if (s == "true" || s == "True" || s == "TRUE") return true;
      if (s == "false" || s == "False" || s == "FALSE") return false;
    }
    fail(path, "expected true or false, got " + describe(n));
  }

  /// Any non-empty string (link and joint names, paths).
  std::string text(const YAML::Node& n, const std::string& path, const std::string& expect) const {
    if (!n.IsScalar() || n.Scalar().empty()) fail(path, "expected " + expect + ", got " + describe(n));
    return n.Scalar();
  }

  /// A name usable as a CSV column / word: letters, digits, '_' (and `extra` characters).
  std::string name(const YAML::Node& n, const std::string& path, std::string_view extra = {}) const {
    std::string expect = "a name of letters, digits and '_'";
    for (char c : extra) expect += std::string(", '") + c + "'";
    const std::string s = text(n, path, expect);
    for (char c : s) {
      const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '_' || extra.find(c) != std::string_view::npos;
      if (!ok) fail(path, "expected " + expect + ", got " + describe(n));
    }
    return s;
  }

  /// One of `choices`; returns its index.
  int choice(const YAML::Node& n, const std::string& path, std::initializer_list<std::string_view> choices) const {
    std::string list;
    int i = 0;
    for (auto c : choices) {
      if (n.IsScalar() && n.Scalar() == c) return i;
      list += (i++ ? " | " : "") + std::string(c);
    }
    fail(path, "expected one of " + list + ", got " + describe(n));
  }

  Vec3 vec3(const YAML::Node& n, const std::string& path, const std::string& unit) const {
    if (!n.IsSequence() || n.size() != 3)
      fail(path, "expected a list of 3 numbers" + unit + ", got " +
                     (n.IsSequence() ? "a list of " + std::to_string(n.size()) : describe(n)));
    Vec3 v;
    for (std::size_t i = 0; i < 3; ++i) v[static_cast<Eigen::Index>(i)] = number(n[i], index_path(path, i), "a finite number");
    return v;
  }
  /// A non-zero vector, returned normalized.
  Vec3 direction(const YAML::Node& n, const std::string& path) const {
    const Vec3 v = vec3(n, path, "");
    const double len = v.norm();
    if (!(len > 1e-12))
      fail(path, "expected a non-zero direction, got [" + fmt(v.x()) + ", " + fmt(v.y()) + ", " + fmt(v.z()) + "]");
    return v / len;
  }

 private:
  std::string file_;
};

/// A YAML map with its key path: type checked, duplicate keys refused, unknown keys refused
/// (allow()), values looked up by key.
class MapView {
 public:
  MapView(const Reader& r, const YAML::Node& node, std::string path) : r_(r), node_(node), path_(std::move(path)) {
    if (!node.IsMap()) r.fail(path_, "expected a map, got " + describe(node));
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (!it->first.IsScalar()) r.fail(path_, "expected plain key names, got a key that is " + describe(it->first));
      const std::string key = it->first.Scalar();
      if (std::find(keys_.begin(), keys_.end(), key) != keys_.end()) r.fail(child(key), "duplicate key");
      keys_.push_back(key);
    }
  }

  /// Every key present must be one of `allowed` (listed in the message otherwise).
  void allow(const std::vector<std::string_view>& allowed) const {
    for (const auto& key : keys_) {
      if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
      std::string list;
      for (std::size_t i = 0; i < allowed.size(); ++i) list += (i ? ", " : "") + std::string(allowed[i]);
      r_.fail(child(key), "unknown key (expected one of: " + list + ")");
    }
  }
  bool has(std::string_view key) const { return std::find(keys_.begin(), keys_.end(), key) != keys_.end(); }
  YAML::Node get(std::string_view key) const {
    for (auto it = node_.begin(); it != node_.end(); ++it)
      if (it->first.Scalar() == key) return it->second;
    return YAML::Node(YAML::NodeType::Undefined);
  }
  /// The value of a required key. `expect` completes "missing required key; expected …".
  YAML::Node require(std::string_view key, const std::string& expect) const {
    if (!has(key)) r_.fail(child(key), "missing required key (expected " + expect + ")");
    return get(key);
  }
  std::string child(std::string_view key) const { return join_path(path_, key); }
  const std::string& path() const { return path_; }
  const std::vector<std::string>& keys() const { return keys_; }

 private:
  const Reader& r_;
  YAML::Node node_;
  std::string path_;
  std::vector<std::string> keys_;
};

std::string resolve(const std::string& directory, const std::string& p) {
  std::filesystem::path path(p);
  if (path.is_relative() && !directory.empty()) path = std::filesystem::path(directory) / path;
  return path.lexically_normal().string();
}

// ---- sections ----

void parse_robot(const Reader& r, const YAML::Node& node, const std::string& dir, RobotSpec& out) {
  MapView m(r, node, "robot");
  m.allow({"urdf", "base", "tip", "tool_axis", "tip_offset", "q0"});
  out.urdf = resolve(dir, r.text(m.require("urdf", "the path of a URDF file"), m.child("urdf"), "the path of a URDF file"));
  std::error_code ec;
  if (!std::filesystem::is_regular_file(out.urdf, ec)) r.fail(m.child("urdf"), "file not found: " + out.urdf);
  if (m.has("base")) out.base = r.text(m.get("base"), m.child("base"), "a link name");
  out.tip = r.text(m.require("tip", "the tool-tip link name"), m.child("tip"), "a link name");
  if (m.has("tool_axis")) out.tool_axis = r.direction(m.get("tool_axis"), m.child("tool_axis"));
  if (m.has("tip_offset")) out.tip_offset = r.vec3(m.get("tip_offset"), m.child("tip_offset"), " [m]");
  if (m.has("q0")) {
    MapView q(r, m.get("q0"), m.child("q0"));
    for (const auto& key : q.keys())
      out.q0.emplace_back(key, r.number(q.get(key), q.child(key), "a joint position [m or rad]"));
  }
}

void parse_control(const Reader& r, const YAML::Node& node, ControlSpec& out) {
  MapView m(r, node, "control");
  m.allow({"rate_hz", "solver", "input_weights", "damping", "velocity_scale", "step_norm_max",
           "dead_band", "input_timeout_s", "state_timeout_s"});
  if (m.has("rate_hz")) out.rate_hz = r.number(m.get("rate_hz"), m.child("rate_hz"), "a rate in [1, 100000] Hz", 1.0, 1e5);
  if (m.has("solver")) {
    static constexpr SolveMode modes[] = {SolveMode::linear, SolveMode::nonlinear, SolveMode::exact};
    out.solver = modes[r.choice(m.get("solver"), m.child("solver"), {"qp", "nlopt", "exact"})];
  }
  if (m.has("input_weights")) {
    MapView w(r, m.get("input_weights"), m.child("input_weights"));
    w.allow({"position", "orientation"});
    if (w.has("position")) out.position_weight = r.non_negative(w.get("position"), w.child("position"), " [1/m²]");
    if (w.has("orientation"))
      out.orientation_weight = r.non_negative(w.get("orientation"), w.child("orientation"), " [1/rad²]");
  }
  if (m.has("damping")) out.damping = r.non_negative(m.get("damping"), m.child("damping"), "");
  if (m.has("velocity_scale"))
    out.velocity_scale = r.number(m.get("velocity_scale"), m.child("velocity_scale"), "a fraction in (0, 1]", 0.0, 1.0, true);
  if (m.has("step_norm_max"))
    out.step_norm_max = r.non_negative(m.get("step_norm_max"), m.child("step_norm_max"), " (0: no bound)");
  if (m.has("dead_band")) out.dead_band = r.non_negative(m.get("dead_band"), m.child("dead_band"), "");
  if (m.has("input_timeout_s"))
    out.input_timeout_s = r.positive(m.get("input_timeout_s"), m.child("input_timeout_s"), " [s]");
  if (m.has("state_timeout_s"))
    out.state_timeout_s = r.positive(m.get("state_timeout_s"), m.child("state_timeout_s"), " [s]");
}

void parse_driver(const Reader& r, const YAML::Node& node, DriverSpec& out) {
  MapView m(r, node, "driver");
  m.allow({"kind", "latency_cycles", "lag_s", "noise", "quantization", "seed", "faults",
           "read_error_rate", "write_error_rate", "drop_rate", "stall_rate", "stall_duration_s"});
  LoopbackSettings& s = out.loopback;
  if (m.has("kind")) r.choice(m.get("kind"), m.child("kind"), {"loopback"});
  if (m.has("latency_cycles"))
    s.latency_cycles = static_cast<int>(r.integer(m.get("latency_cycles"), m.child("latency_cycles"),
                                                  "an integer in [0, 1000] cycles", 0, 1000));
  if (m.has("lag_s")) s.lag_s = r.non_negative(m.get("lag_s"), m.child("lag_s"), " [s]");
  if (m.has("noise")) s.noise = r.non_negative(m.get("noise"), m.child("noise"), " [m or rad]");
  if (m.has("quantization")) s.quantization = r.non_negative(m.get("quantization"), m.child("quantization"), " [m or rad]");
  if (m.has("seed")) s.seed = r.seed(m.get("seed"), m.child("seed"));
  for (const char* key : {"read_error_rate", "write_error_rate", "drop_rate", "stall_rate"}) {
    if (!m.has(key)) continue;
    const double v = r.number(m.get(key), m.child(key), "a probability in [0, 1]", 0.0, 1.0);
    if (key == std::string_view("read_error_rate")) s.read_error_rate = v;
    else if (key == std::string_view("write_error_rate")) s.write_error_rate = v;
    else if (key == std::string_view("drop_rate")) s.drop_rate = v;
    else s.stall_rate = v;
  }
  if (m.has("stall_duration_s"))
    s.stall_duration_s = r.positive(m.get("stall_duration_s"), m.child("stall_duration_s"), " [s]");
  if (m.has("faults")) {
    const YAML::Node list = m.get("faults");
    if (!list.IsSequence()) r.fail(m.child("faults"), "expected a list of faults, got " + describe(list));
    for (std::size_t i = 0; i < list.size(); ++i) {
      MapView f(r, list[i], index_path(m.child("faults"), i));
      f.allow({"at", "kind", "duration"});
      FaultEvent e;
      e.at = r.non_negative(f.require("at", "a time [s]"), f.child("at"), " [s]");
      static constexpr FaultKind kinds[] = {FaultKind::read_error, FaultKind::write_error, FaultKind::drop,
                                            FaultKind::stall};
      e.kind = kinds[r.choice(f.require("kind", "read_error | write_error | drop | stall"), f.child("kind"),
                              {"read_error", "write_error", "drop", "stall"})];
      if (e.kind == FaultKind::stall) {
        e.duration = r.positive(f.require("duration", "a positive time [s] for a stall"), f.child("duration"), " [s]");
      } else if (f.has("duration")) {
        r.fail(f.child("duration"), "only a stall takes a duration (this fault is " +
                                        std::string(to_string(e.kind)) + ")");
      }
      s.faults.push_back(e);
    }
  }
}

std::string unit_of(FixtureType t) {
  return (t == FixtureType::direction || t == FixtureType::spin) ? " [rad]" : " [m]";
}

/// 3: [n, m] facets of a ball in R³; 2: [n] of a disc; 0: no facets (already linear).
int facet_dim(FixtureType t) {
  switch (t) {
    case FixtureType::dot:
    case FixtureType::sphere:
    case FixtureType::rcm_cone: return 3;
    case FixtureType::direction:
    case FixtureType::line:
    case FixtureType::port_rcm: return 2;
    case FixtureType::plane:
    case FixtureType::spin: return 0;
  }
  return 0;
}

FixtureSpec parse_fixture(const Reader& r, const YAML::Node& node, const std::string& path) {
  MapView m(r, node, path);
  FixtureSpec f;
  f.key_path = path;
  static constexpr FixtureType types[] = {FixtureType::dot,   FixtureType::direction, FixtureType::line,
                                          FixtureType::spin,  FixtureType::plane,     FixtureType::sphere,
                                          FixtureType::rcm_cone, FixtureType::port_rcm};
  f.type = types[r.choice(m.require("type", "dot | direction | line | spin | plane | sphere | rcm_cone | port_rcm"),
                          m.child("type"),
                          {"dot", "direction", "line", "spin", "plane", "sphere", "rcm_cone", "port_rcm"})];
  const std::string type_name(to_string(f.type));
  const int fdim = facet_dim(f.type);
  if (fdim == 0 && m.has("facets"))
    r.fail(m.child("facets"), "not used by a " + type_name + " fixture (its constraint is linear already)");

  std::vector<std::string_view> allowed = {"type", "label", "epsilon", "form", "role", "weight",
                                           "conservative", "recovery_step"};
  if (fdim != 0) allowed.push_back("facets");
  switch (f.type) {
    case FixtureType::dot: allowed.push_back("point"); break;
    case FixtureType::direction: allowed.push_back("direction"); break;
    case FixtureType::line: allowed.insert(allowed.end(), {"point", "direction"}); break;
    case FixtureType::spin: allowed.push_back("direction"); break;
    case FixtureType::plane: allowed.insert(allowed.end(), {"point", "normal", "side"}); break;
    case FixtureType::sphere: allowed.insert(allowed.end(), {"center", "radius", "mode", "offset"}); break;
    case FixtureType::rcm_cone: allowed.insert(allowed.end(), {"apex", "axis", "half_angle", "angle_epsilon"}); break;
    case FixtureType::port_rcm: allowed.push_back("point"); break;
  }
  m.allow(allowed);

  if (m.has("label")) f.options.label = r.name(m.get("label"), m.child("label"));
  auto point = [&](std::string_view key, const std::string& what) {
    return r.vec3(m.require(key, what), m.child(key), " [m]");
  };
  auto dir = [&](std::string_view key) { return r.direction(m.require(key, "a non-zero direction [x, y, z]"), m.child(key)); };

  // Tolerance: metres for points, radians for angles (the fixtures' own ranges).
  const YAML::Node eps = m.require("epsilon", "a positive tolerance" + unit_of(f.type));
  switch (f.type) {
    case FixtureType::direction:
      f.epsilon = r.number(eps, m.child("epsilon"), "an angle in (0, π) rad", 0.0, kPi, true, true);
      break;
    case FixtureType::spin:
      f.epsilon = r.number(eps, m.child("epsilon"), "an angle in (0, π/2] rad", 0.0, kPi / 2, true);
      break;
    default: f.epsilon = r.positive(eps, m.child("epsilon"), " [m]"); break;
  }

  switch (f.type) {
    case FixtureType::dot: f.point = point("point", "the point [x, y, z] in metres"); break;
    case FixtureType::direction: f.direction = dir("direction"); break;
    case FixtureType::line:
      f.point = point("point", "a point of the line [x, y, z] in metres");
      f.direction = dir("direction");
      break;
    case FixtureType::spin: f.direction = dir("direction"); break;
    case FixtureType::plane:
      f.point = point("point", "a point of the plane [x, y, z] in metres");
      f.normal = dir("normal");
      if (m.has("side"))
        f.side = r.choice(m.get("side"), m.child("side"), {"below", "on"}) == 0 ? PlaneSide::below : PlaneSide::on;
      break;
    case FixtureType::sphere:
      f.center = point("center", "the centre [x, y, z] in metres");
      f.radius = r.positive(m.require("radius", "a positive radius [m]"), m.child("radius"), " [m]");
      if (m.has("mode"))
        f.mode = r.choice(m.get("mode"), m.child("mode"), {"inside", "surface"}) == 0 ? SphereMode::inside
                                                                                      : SphereMode::surface;
      if (m.has("offset"))
        f.offset = r.number(m.get("offset"), m.child("offset"),
                            "a depth in [0, radius) = [0, " + fmt(f.radius) + ") m", 0.0, f.radius, false, true);
      break;
    case FixtureType::rcm_cone:
      f.apex = point("apex", "the apex [x, y, z] in metres");
      f.axis = dir("axis");
      f.half_angle = r.number(m.require("half_angle", "an angle in (0, π/2] rad"), m.child("half_angle"),
                              "an angle in (0, π/2] rad", 0.0, kPi / 2, true);
      f.angle_epsilon = r.number(m.require("angle_epsilon", "an angle in (0, π/2] rad"), m.child("angle_epsilon"),
                                 "an angle in (0, π/2] rad", 0.0, kPi / 2, true);
      break;
    case FixtureType::port_rcm: f.point = point("point", "the port [x, y, z] in metres"); break;
  }

  if (m.has("form"))
    f.options.form = r.choice(m.get("form"), m.child("form"), {"linear", "nonlinear"}) == 0 ? FixtureForm::linear
                                                                                          : FixtureForm::nonlinear;
  if (m.has("role"))
    f.options.role = r.choice(m.get("role"), m.child("role"), {"hard", "soft"}) == 0 ? FixtureRole::hard
                                                                                    : FixtureRole::soft;
  if (m.has("weight")) f.options.weight = r.positive(m.get("weight"), m.child("weight"), "");
  if (m.has("conservative")) f.options.conservative = r.boolean(m.get("conservative"), m.child("conservative"));
  if (m.has("recovery_step"))
    f.options.recovery_step = r.non_negative(m.get("recovery_step"), m.child("recovery_step"), " per cycle (0: fastest)");
  if (m.has("facets")) {
    const YAML::Node fn = m.get("facets");
    const std::string fp = m.child("facets");
    const long long lo = fdim == 3 ? 3 : 4;
    const std::string expect = fdim == 3 ? "[n, m]: two integers in [3, " + std::to_string(kMaxFacets) + "]"
                                         : "[n]: one integer in [4, " + std::to_string(kMaxFacets) + "]";
    const std::size_t count = fdim == 3 ? 2 : 1;
    if (!fn.IsSequence() || fn.size() != count)
      r.fail(fp, "expected " + expect + ", got " + (fn.IsSequence() ? "a list of " + std::to_string(fn.size()) : describe(fn)));
    f.options.facets_n = static_cast<int>(r.integer(fn[0], index_path(fp, 0), "an integer in [" + std::to_string(lo) + ", " +
                                                                                   std::to_string(kMaxFacets) + "]", lo, kMaxFacets));
    if (count == 2)
      f.options.facets_m = static_cast<int>(r.integer(fn[1], index_path(fp, 1), "an integer in [3, " +
                                                                                    std::to_string(kMaxFacets) + "]", 3, kMaxFacets));
  }
  return f;
}

void parse_tremor(const Reader& r, const YAML::Node& node, const std::string& path, double rate_hz,
                  TremorSettings& t) {
  MapView m(r, node, path);
  m.allow({"amplitude", "frequency", "bandwidth", "seed"});
  t.amplitude = r.non_negative(m.require("amplitude", "an RMS displacement [m]"), m.child("amplitude"), " [m RMS]");
  const double nyquist = rate_hz / 2.0;
  t.frequency = r.number(m.require("frequency", "a frequency [Hz]"), m.child("frequency"),
                         "a frequency in (0, " + fmt(nyquist) + ") Hz (below half of control.rate_hz)", 0.0, nyquist,
                         true, true);
  if (m.has("bandwidth"))
    t.bandwidth = r.number(m.get("bandwidth"), m.child("bandwidth"),
                           "a bandwidth in (0, " + fmt(2.0 * t.frequency) + "] Hz (at most twice the frequency)", 0.0,
                           2.0 * t.frequency, true);
  if (m.has("seed")) t.seed = r.seed(m.get("seed"), m.child("seed"));
}

void parse_input(const Reader& r, const YAML::Node& node, const std::string& path, const std::string& dir,
                 double rate_hz, PhaseSpec& phase) {
  MapView m(r, node, path);
  InputSettings& in = phase.input;
  static constexpr InputKind kinds[] = {InputKind::hold, InputKind::velocity, InputKind::toward, InputKind::circle,
                                        InputKind::file};
  in.kind = kinds[r.choice(m.require("kind", "hold | velocity | toward | circle | file"), m.child("kind"),
                           {"hold", "velocity", "toward", "circle", "file"})];
  std::vector<std::string_view> allowed = {"kind", "tremor"};
  switch (in.kind) {
    case InputKind::hold: break;
    case InputKind::velocity: allowed.insert(allowed.end(), {"linear", "angular"}); break;
    case InputKind::toward: allowed.insert(allowed.end(), {"target", "speed"}); break;
    case InputKind::circle: allowed.insert(allowed.end(), {"center", "normal", "radius", "period"}); break;
    case InputKind::file: allowed.push_back("path"); break;
  }
  m.allow(allowed);
  switch (in.kind) {
    case InputKind::hold: break;
    case InputKind::velocity:
      if (m.has("linear")) in.linear = r.vec3(m.get("linear"), m.child("linear"), " [m/s]");
      if (m.has("angular")) in.angular = r.vec3(m.get("angular"), m.child("angular"), " [rad/s]");
      break;
    case InputKind::toward:
      in.target = r.vec3(m.require("target", "the goal [x, y, z] in metres"), m.child("target"), " [m]");
      in.speed = r.positive(m.require("speed", "a positive speed [m/s]"), m.child("speed"), " [m/s]");
      break;
    case InputKind::circle:
      in.center = r.vec3(m.require("center", "the centre [x, y, z] in metres"), m.child("center"), " [m]");
      in.normal = r.direction(m.require("normal", "a non-zero direction [x, y, z]"), m.child("normal"));
      in.radius = r.positive(m.require("radius", "a positive radius [m]"), m.child("radius"), " [m]");
      in.period = r.positive(m.require("period", "a positive time per turn [s]"), m.child("period"), " [s]");
      break;
    case InputKind::file: {
      const std::string key = m.child("path");
      phase.input_path = resolve(dir, r.text(m.require("path", "the path of a CSV file"), key, "the path of a CSV file"));
      try {
        in.increments = load_increments_csv(phase.input_path);
      } catch (const std::invalid_argument& e) {
        r.fail(key, e.what());
      }
      break;
    }
  }
  if (m.has("tremor")) {
    TremorSettings t;
    parse_tremor(r, m.get("tremor"), m.child("tremor"), rate_hz, t);
    in.tremor = t;
  }
}

/// Labels: given ones must be unique in the phase; the others become the type name, or
/// <type>_<index> when the phase has several fixtures of that type.
void assign_labels(const Reader& r, PhaseSpec& phase, const std::vector<bool>& given) {
  auto& fx = phase.fixtures;
  for (std::size_t i = 0; i < fx.size(); ++i) {
    if (!given[i]) continue;
    for (std::size_t j = 0; j < i; ++j)
      if (given[j] && fx[j].options.label == fx[i].options.label)
        r.fail(fx[i].key_path + ".label", "duplicate label '" + fx[i].options.label + "' in this phase (also " +
                                              fx[j].key_path + ")");
  }
  for (std::size_t i = 0; i < fx.size(); ++i) {
    if (given[i]) continue;
    const std::string type(to_string(fx[i].type));
    const auto same = std::count_if(fx.begin(), fx.end(), [&](const FixtureSpec& f) { return f.type == fx[i].type; });
    std::string label = same > 1 ? type + "_" + std::to_string(i) : type;
    for (std::size_t j = 0; j < fx.size(); ++j)
      if (given[j] && fx[j].options.label == label)
        r.fail(fx[i].key_path, "its default label '" + label + "' is taken by " + fx[j].key_path +
                                   "; give this fixture a label");
    fx[i].options.label = label;
  }
}

void parse_phases(const Reader& r, const YAML::Node& node, const std::string& dir, Scenario& s) {
  if (!node.IsSequence() || node.size() == 0)
    r.fail("phases", "expected a non-empty list of phases, got " + (node.IsSequence() ? std::string("an empty list") : describe(node)));
  std::int64_t total = 0;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string path = index_path("phases", i);
    MapView m(r, node[i], path);
    m.allow({"name", "duration", "fixtures", "input"});
    PhaseSpec p;
    p.key_path = path;
    p.name = r.name(m.require("name", "a phase name"), m.child("name"), "-.");
    for (const auto& other : s.phases)
      if (other.name == p.name) r.fail(m.child("name"), "duplicate phase name '" + p.name + "' (also " + other.key_path + ")");
    const YAML::Node dn = m.require("duration", "a positive time [s]");
    p.duration = r.positive(dn, m.child("duration"), " [s]");
    const double cycles = std::round(p.duration * s.control.rate_hz);
    if (cycles < 1.0)
      r.fail(m.child("duration"), "expected at least one control cycle (" + fmt(1.0 / s.control.rate_hz) +
                                      " s at control.rate_hz), got " + describe(dn));
    if (cycles > static_cast<double>(kMaxCycles - total))
      r.fail(m.child("duration"), "expected at most " + std::to_string(kMaxCycles) +
                                      " control cycles in the whole scenario, got " + describe(dn) + " s");
    p.cycles = static_cast<std::int64_t>(cycles);
    total += p.cycles;
    if (m.has("fixtures")) {
      const YAML::Node list = m.get("fixtures");
      const std::string fpath = m.child("fixtures");
      if (!list.IsSequence() && !list.IsNull()) r.fail(fpath, "expected a list of fixtures, got " + describe(list));
      std::vector<bool> given;
      for (std::size_t j = 0; list.IsSequence() && j < list.size(); ++j) {
        p.fixtures.push_back(parse_fixture(r, list[j], index_path(fpath, j)));
        given.push_back(!p.fixtures.back().options.label.empty());
      }
      assign_labels(r, p, given);
    }
    if (m.has("input")) parse_input(r, m.get("input"), m.child("input"), dir, s.control.rate_hz, p);
    s.phases.push_back(std::move(p));
  }
}

Scenario parse_root(const Reader& r, const YAML::Node& root, const std::string& file, const std::string& dir) {
  if (!root.IsMap()) r.fail("", "expected a scenario (a map with vfix_scenario, robot, phases, …) at the top level, got " + describe(root));
  MapView top(r, root, "");
  top.allow({"vfix_scenario", "robot", "control", "driver", "phases"});
  Scenario s;
  s.file = file;
  s.directory = dir;
  s.version = static_cast<int>(r.integer(top.require("vfix_scenario", "the format version 1"), "vfix_scenario",
                                         "the format version 1", 1, 1));
  if (top.has("control")) parse_control(r, top.get("control"), s.control);
  parse_robot(r, top.require("robot", "a map with urdf and tip"), dir, s.robot);
  if (top.has("driver")) parse_driver(r, top.get("driver"), s.driver);
  parse_phases(r, top.require("phases", "a non-empty list of phases"), dir, s);
  // Faults must fall inside the run, or they are a mistake.
  const double end = s.total_duration();
  for (std::size_t i = 0; i < s.driver.loopback.faults.size(); ++i) {
    const double at = s.driver.loopback.faults[i].at;
    if (at >= end)
      r.fail(index_path("driver.faults", i) + ".at",
             "expected a time within the run [0, " + fmt(end) + ") s, got " + fmt(at));
  }
  return s;
}

std::string directory_of(const std::string& path) {
  const auto parent = std::filesystem::path(path).parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

}  // namespace

Scenario parse_scenario(const std::string& yaml, const std::string& file, const std::string& directory) {
  const Reader r(file);
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::ParserException& e) {
    r.fail("", "invalid YAML at line " + std::to_string(e.mark.line + 1) + ", column " +
                   std::to_string(e.mark.column + 1) + ": " + e.msg);
  } catch (const YAML::Exception& e) {
    r.fail("", std::string("invalid YAML: ") + e.what());
  }
  try {
    return parse_root(r, root, file, directory);
  } catch (const ScenarioError&) {
    throw;
  } catch (const YAML::Exception& e) {  // not expected: every access is checked first
    r.fail("", std::string("invalid YAML: ") + e.what());
  }
}

Scenario load_scenario(const std::string& path) {
  const Reader r(path);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) r.fail("", "cannot read the file (not found or not a regular file)");
  std::ifstream in(path, std::ios::binary);
  if (!in) r.fail("", "cannot open the file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_scenario(text.str(), path, directory_of(path));
}

RobotModel load_robot(const Scenario& s) {
  const Reader r(s.file);
  std::optional<RobotModel> model;
  try {
    model.emplace(load_urdf_file(s.robot.urdf, s.robot.tip, s.robot.base));
  } catch (const std::invalid_argument& e) {
    r.fail("robot", e.what());
  }
  for (const auto& [name, value] : s.robot.q0) {
    const int k = model->find_joint(name);
    const std::string path = "robot.q0." + name;
    if (k < 0) {
      std::string names;
      for (int j = 0; j < model->dof(); ++j) names += (j ? ", " : "") + model->joint(j).name;
      r.fail(path, "no moving joint of that name on the chain " + model->base_link() + " → " + model->tip_link() +
                       " (moving joints: " + names + ")");
    }
    const double lo = model->lower_limits()[k], hi = model->upper_limits()[k];
    if (value < lo || value > hi)
      r.fail(path, "expected a value within the joint limits [" + fmt(lo) + ", " + fmt(hi) + "], got " + fmt(value));
  }
  return std::move(*model);
}

VecX initial_positions(const Scenario& s, const RobotModel& model) {
  VecX q = VecX::Zero(model.dof());
  for (const auto& [name, value] : s.robot.q0) {
    const int k = model.find_joint(name);
    if (k >= 0) q[k] = value;
  }
  return q;
}

std::unique_ptr<Fixture> make_fixture(const Scenario& s, const FixtureSpec& f) {
  try {
    switch (f.type) {
      case FixtureType::dot: return std::make_unique<DotFixture>(f.point, f.epsilon, f.options);
      case FixtureType::direction: return std::make_unique<DirectionFixture>(f.direction, f.epsilon, f.options);
      case FixtureType::line: return std::make_unique<LineFixture>(f.point, f.direction, f.epsilon, f.options);
      case FixtureType::spin: return std::make_unique<SpinFixture>(f.direction, f.epsilon, f.options);
      case FixtureType::plane: return std::make_unique<PlaneFixture>(f.point, f.normal, f.side, f.epsilon, f.options);
      case FixtureType::sphere:
        return std::make_unique<SphereFixture>(f.center, f.radius, f.mode, f.offset, f.epsilon, f.options);
      case FixtureType::rcm_cone:
        return std::make_unique<RcmConeFixture>(f.apex, f.axis, f.half_angle, f.epsilon, f.angle_epsilon, f.options);
      case FixtureType::port_rcm: return std::make_unique<PortRcmFixture>(f.point, f.epsilon, f.options);
    }
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(s.file + ": " + f.key_path + ": " + e.what());
  }
  throw ScenarioError(s.file + ": " + f.key_path + ": unknown fixture type");
}

std::vector<std::unique_ptr<Fixture>> make_fixtures(const Scenario& s, const PhaseSpec& phase) {
  std::vector<std::unique_ptr<Fixture>> out;
  out.reserve(phase.fixtures.size());
  for (const auto& f : phase.fixtures) out.push_back(make_fixture(s, f));
  return out;
}

CycleConfig make_cycle_config(const Scenario& s) {
  CycleConfig c;
  c.dt = s.dt();
  c.mode = s.control.solver;
  c.position_weight = s.control.position_weight;
  c.orientation_weight = s.control.orientation_weight;
  c.damping = s.control.damping;
  c.velocity_scale = s.control.velocity_scale;
  c.step_norm_max = s.control.step_norm_max;
  c.dead_band = s.control.dead_band;
  c.tip_link = -1;
  c.tip_point = s.robot.tip_offset;
  c.tool_axis = s.robot.tool_axis;
  return c;
}

ControllerSettings make_controller_settings(const Scenario& s) {
  ControllerSettings c;
  c.period_s = s.dt();
  c.input_timeout_s = s.control.input_timeout_s;
  c.state_timeout_s = s.control.state_timeout_s;
  c.velocity_scale = s.control.velocity_scale;
  return c;
}

Matrix6X load_increments_csv(const std::string& path) {
  auto fail = [&](const std::string& what) { throw std::invalid_argument(path + ": " + what); };
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) fail("file not found");
  std::ifstream in(path);
  if (!in) fail("cannot open the file");
  static constexpr std::string_view names[6] = {"dx", "dy", "dz", "rx", "ry", "rz"};
  auto split = [](const std::string& line) {
    std::vector<std::string> cells;
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = line.find(',', start);
      std::string cell = line.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      const auto b = cell.find_first_not_of(" \t\r");
      const auto e = cell.find_last_not_of(" \t\r");
      cells.push_back(b == std::string::npos ? std::string() : cell.substr(b, e - b + 1));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    return cells;
  };
  std::string line;
  int line_no = 0;
  std::vector<int> column_of;  // CSV column → row of the 6-vector
  std::vector<Vec6> rows;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[line.find_first_not_of(" \t\r")] == '#') continue;
    const auto cells = split(line);
    if (column_of.empty()) {
      std::vector<bool> seen(6, false);
      for (const auto& c : cells) {
        const auto it = std::find(std::begin(names), std::end(names), c);
        if (it == std::end(names))
          fail("line " + std::to_string(line_no) + ": expected a header row of the columns dx, dy, dz, rx, ry, rz, got '" + c + "'");
        const int k = static_cast<int>(it - std::begin(names));
        if (seen[static_cast<std::size_t>(k)]) fail("line " + std::to_string(line_no) + ": column '" + c + "' appears twice");
        seen[static_cast<std::size_t>(k)] = true;
        column_of.push_back(k);
      }
      for (int k = 0; k < 6; ++k)
        if (!seen[static_cast<std::size_t>(k)])
          fail("line " + std::to_string(line_no) + ": the header has no column '" + std::string(names[k]) + "'");
      continue;
    }
    if (cells.size() != column_of.size())
      fail("line " + std::to_string(line_no) + ": expected " + std::to_string(column_of.size()) + " values, got " +
           std::to_string(cells.size()));
    Vec6 v;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const auto x = parse_double(cells[c]);
      if (!x || !std::isfinite(*x))
        fail("line " + std::to_string(line_no) + ", column '" + std::string(names[column_of[c]]) +
             "': expected a finite number, got '" + cells[c] + "'");
      v[column_of[c]] = *x;
    }
    rows.push_back(v);
  }
  if (column_of.empty()) fail("expected a header row dx, dy, dz, rx, ry, rz, got an empty file");
  if (rows.empty()) fail("expected at least one row of increments after the header");
  Matrix6X out(6, static_cast<Eigen::Index>(rows.size()));
  for (std::size_t k = 0; k < rows.size(); ++k) out.col(static_cast<Eigen::Index>(k)) = rows[k];
  return out;
}

}  // namespace vfix
