// Parsing of a phase's fixtures and operator input (scenario_sections.hpp).
#include <numbers>

#include "fixture_types.hpp"
#include "scenario_sections.hpp"

namespace vfix::detail {
namespace {

/// Upper bound on facet resolutions (rows of the linear form).
constexpr int kMaxFacets = FixtureOptions::max_facets;

const FixtureTypeInfo& parse_type(const Reader& r, const MapView& m) {
  std::vector<std::string_view> names;
  std::string list;
  for (const auto& t : fixture_types()) {
    names.push_back(t.name);
    list += (list.empty() ? "" : " | ") + std::string(t.name);
  }
  const YAML::Node node = m.require("type", list);
  for (const auto& t : fixture_types())
    if (node.IsScalar() && node.Scalar() == t.name) return t;
  r.fail(m.child("type"), "expected one of " + list + ", got " + describe(node));
}

/// ε: metres for points, radians up to the type's bound for angles (the fixtures' ranges).
double parse_epsilon(const Reader& r, const MapView& m, const FixtureTypeInfo& t) {
  const YAML::Node eps = m.require("epsilon", std::string("a positive tolerance") + (t.angular ? " [rad]" : " [m]"));
  if (!t.angular) return r.positive(eps, m.child("epsilon"), " [m]");
  const std::string bound = t.epsilon_max_open ? "π)" : "π/2]";
  const std::string expect = "an angle in (0, " + bound + " rad";
  return r.number(eps, m.child("epsilon"), expect, 0.0, t.epsilon_max, true, t.epsilon_max_open);
}

void parse_facets(const Reader& r, const MapView& m, int facet_dim, FixtureOptions& options) {
  const YAML::Node fn = m.get("facets");
  const std::string fp = m.child("facets");
  const long long lo = facet_dim == 3 ? 3 : 4;
  const std::string max = std::to_string(kMaxFacets);
  const std::string expect =
      facet_dim == 3 ? "[n, m]: two integers in [3, " + max + "]" : "[n]: one integer in [4, " + max + "]";
  const std::size_t count = facet_dim == 3 ? 2 : 1;
  if (!fn.IsSequence() || fn.size() != count)
    r.fail(fp, "expected " + expect + ", got " +
                   (fn.IsSequence() ? "a list of " + std::to_string(fn.size()) : describe(fn)));
  options.facets_n = static_cast<int>(
      r.integer(fn[0], index_path(fp, 0), "an integer in [" + std::to_string(lo) + ", " + max + "]", lo, kMaxFacets));
  if (count == 2)
    options.facets_m =
        static_cast<int>(r.integer(fn[1], index_path(fp, 1), "an integer in [3, " + max + "]", 3, kMaxFacets));
}

/// The keys every type shares (label and epsilon aside): form, role, weight, conservative,
/// recovery_step, facets.
void parse_options(const Reader& r, const MapView& m, int facet_dim, FixtureOptions& o) {
  if (m.has("form"))
    o.form = r.choice(m.get("form"), m.child("form"), {"linear", "nonlinear"}) == 0 ? FixtureForm::linear
                                                                                    : FixtureForm::nonlinear;
  if (m.has("role"))
    o.role = r.choice(m.get("role"), m.child("role"), {"hard", "soft"}) == 0 ? FixtureRole::hard : FixtureRole::soft;
  if (m.has("weight")) o.weight = r.positive(m.get("weight"), m.child("weight"), "");
  if (m.has("conservative")) o.conservative = r.boolean(m.get("conservative"), m.child("conservative"));
  if (m.has("recovery_step"))
    o.recovery_step = r.non_negative(m.get("recovery_step"), m.child("recovery_step"), " per cycle (0: fastest)");
  if (m.has("facets")) parse_facets(r, m, facet_dim, o);
}

void parse_tremor(const Reader& r, const YAML::Node& node, const std::string& path, double rate_hz, TremorSettings& t) {
  MapView m(r, node, path);
  m.allow({"amplitude", "frequency", "bandwidth", "seed"});
  t.amplitude = r.non_negative(m.require("amplitude", "an RMS displacement [m]"), m.child("amplitude"), " [m RMS]");
  const double nyquist = rate_hz / 2.0;
  t.frequency =
      r.number(m.require("frequency", "a frequency [Hz]"), m.child("frequency"),
               "a frequency in (0, " + fmt(nyquist) + ") Hz (below half of control.rate_hz)", 0.0, nyquist, true, true);
  if (m.has("bandwidth"))
    t.bandwidth = r.number(m.get("bandwidth"), m.child("bandwidth"),
                           "a bandwidth in (0, " + fmt(2.0 * t.frequency) + "] Hz (at most twice the frequency)", 0.0,
                           2.0 * t.frequency, true);
  if (m.has("seed")) t.seed = r.seed(m.get("seed"), m.child("seed"));
}

void parse_motion(const Reader& r, const MapView& m, const std::string& dir, double rate_hz, PhaseSpec& phase) {
  InputSettings& in = phase.input;
  switch (in.kind) {
    case InputKind::hold:
      break;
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
      const std::string given = r.text(m.require("path", "the path of a CSV file"), key, "the path of a CSV file");
      phase.input_path = existing_file(r, key, given, dir);
      try {
        in.increments = load_input_csv(phase.input_path, 1.0 / rate_hz);
      } catch (const std::invalid_argument& e) {
        r.fail(key, e.what());
      }
      break;
    }
  }
}

}  // namespace

FixtureSpec parse_fixture(const Reader& r, const YAML::Node& node, const std::string& path) {
  MapView m(r, node, path);
  FixtureSpec f;
  f.key_path = path;
  const FixtureTypeInfo& t = parse_type(r, m);
  f.type = t.type;
  if (t.facet_dim == 0 && m.has("facets"))
    r.fail(m.child("facets"), "not used by a " + std::string(t.name) + " fixture (its constraint is linear already)");
  std::vector<std::string_view> allowed = {"type",   "label",        "epsilon",       "form", "role",
                                           "weight", "conservative", "recovery_step", "frame"};
  if (t.facet_dim != 0) allowed.push_back("facets");
  allowed.insert(allowed.end(), t.keys.begin(), t.keys.end());
  m.allow(allowed);
  if (m.has("label")) f.options.label = r.name(m.get("label"), m.child("label"));
  if (m.has("frame")) f.frame = r.name(m.get("frame"), m.child("frame"));
  f.epsilon = parse_epsilon(r, m, t);
  t.parse(r, m, f);
  parse_options(r, m, t.facet_dim, f.options);
  return f;
}

void parse_input(const Reader& r, const YAML::Node& node, const std::string& path, const std::string& dir,
                 double rate_hz, PhaseSpec& phase) {
  MapView m(r, node, path);
  InputSettings& in = phase.input;
  static constexpr InputKind kinds[] = {InputKind::hold, InputKind::velocity, InputKind::toward, InputKind::circle,
                                        InputKind::file};
  in.kind = kinds[r.choice(m.require("kind", "hold | velocity | toward | circle | file"), m.child("kind"),
                           {"hold", "velocity", "toward", "circle", "file"})];
  std::vector<std::string_view> allowed = {"kind", "tremor", "frame"};
  switch (in.kind) {
    case InputKind::hold:
      break;
    case InputKind::velocity:
      allowed.insert(allowed.end(), {"linear", "angular"});
      break;
    case InputKind::toward:
      allowed.insert(allowed.end(), {"target", "speed"});
      break;
    case InputKind::circle:
      allowed.insert(allowed.end(), {"center", "normal", "radius", "period"});
      break;
    case InputKind::file:
      allowed.push_back("path");
      break;
  }
  m.allow(allowed);
  if (m.has("frame")) phase.input_frame = r.name(m.get("frame"), m.child("frame"));
  parse_motion(r, m, dir, rate_hz, phase);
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
        r.fail(fx[i].key_path + ".label",
               "duplicate label '" + fx[i].options.label + "' in this phase (also " + fx[j].key_path + ")");
  }
  for (std::size_t i = 0; i < fx.size(); ++i) {
    if (given[i]) continue;
    const std::string type(to_string(fx[i].type));
    const auto same = std::count_if(fx.begin(), fx.end(), [&](const FixtureSpec& f) { return f.type == fx[i].type; });
    std::string label = same > 1 ? type + "_" + std::to_string(i) : type;
    for (std::size_t j = 0; j < fx.size(); ++j)
      if (given[j] && fx[j].options.label == label)
        r.fail(fx[i].key_path,
               "its default label '" + label + "' is taken by " + fx[j].key_path + "; give this fixture a label");
    fx[i].options.label = label;
  }
}

std::string existing_file(const Reader& r, const std::string& key, const std::string& given, const std::string& dir) {
  const std::string resolved = resolve(dir, given);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(resolved, ec)) {
    const bool same = std::filesystem::path(given).is_absolute() || resolved == given;
    r.fail(key, "file not found: '" + given + "'" +
                    (same ? std::string() : " (resolved against the scenario's folder: '" + resolved + "')"));
  }
  return resolved;
}

}  // namespace vfix::detail
