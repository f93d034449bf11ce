// Scenario YAML → plain structs: the top level and the robot, control, driver and phases
// sections, every value validated and every error naming the file, the key path and what was
// expected (../../docs/scenario-format.md is the reference).
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "scenario_sections.hpp"
#include "vfix/io/scenario.hpp"
#include "yaml_reader.hpp"

namespace vfix {
namespace detail {
namespace {

/// Upper bound on the cycles of a whole scenario (guards against absurd durations).
constexpr std::int64_t kMaxCycles = 100'000'000;

void parse_robot(const Reader& r, const YAML::Node& node, const std::string& dir, RobotSpec& out) {
  MapView m(r, node, "robot");
  m.allow({"urdf", "base", "tip", "tool_axis", "tip_offset", "q0"});
  const std::string key = m.child("urdf");
  out.urdf =
      existing_file(r, key, r.text(m.require("urdf", "the path of a URDF file"), key, "the path of a URDF file"), dir);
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

/// control.posture and control.joint_weights (joint names are checked against the robot later).
void parse_redundancy(const Reader& r, const MapView& m, ControlSpec& out) {
  if (m.has("joint_terms")) out.joint_terms = r.boolean(m.get("joint_terms"), m.child("joint_terms"));
  if (m.has("posture")) {
    MapView p(r, m.get("posture"), m.child("posture"));
    p.allow({"weight", "nominal"});
    if (p.has("weight"))
      out.posture_weight = r.number(p.get("weight"), p.child("weight"), "a rate in [0, rate_hz] [1/s]", 0.0, 1e5);
    if (p.has("nominal")) {
      MapView q(r, p.get("nominal"), p.child("nominal"));
      for (const auto& key : q.keys())
        out.posture_nominal.emplace_back(key, r.number(q.get(key), q.child(key), "a joint position [m or rad]"));
    }
  }
  if (m.has("joint_weights")) {
    MapView w(r, m.get("joint_weights"), m.child("joint_weights"));
    for (const auto& key : w.keys())
      out.joint_weights.emplace_back(key, r.positive(w.get(key), w.child(key), " (joint metric weight)"));
  }
}

void parse_control(const Reader& r, const YAML::Node& node, ControlSpec& out) {
  MapView m(r, node, "control");
  m.allow({"rate_hz", "solver", "input_weights", "damping", "velocity_scale", "step_norm_max", "dead_band",
           "input_timeout_s", "state_timeout_s", "joint_terms", "posture", "joint_weights"});
  if (m.has("rate_hz"))
    out.rate_hz = r.number(m.get("rate_hz"), m.child("rate_hz"), "a rate in [1, 100000] Hz", 1.0, 1e5);
  if (m.has("solver")) {
    // The C++ names, and the first spellings of the format (qp, nlopt) as aliases.
    static constexpr SolveMode modes[] = {SolveMode::linear, SolveMode::nonlinear, SolveMode::exact, SolveMode::linear,
                                          SolveMode::nonlinear};
    out.solver = modes[r.choice(m.get("solver"), m.child("solver"), {"linear", "nonlinear", "exact", "qp", "nlopt"})];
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
    out.velocity_scale =
        r.number(m.get("velocity_scale"), m.child("velocity_scale"), "a fraction in (0, 1]", 0.0, 1.0, true);
  if (m.has("step_norm_max"))
    out.step_norm_max = r.non_negative(m.get("step_norm_max"), m.child("step_norm_max"), " (0: no bound)");
  if (m.has("dead_band")) out.dead_band = r.non_negative(m.get("dead_band"), m.child("dead_band"), "");
  if (m.has("input_timeout_s"))
    out.input_timeout_s = r.positive(m.get("input_timeout_s"), m.child("input_timeout_s"), " [s]");
  if (m.has("state_timeout_s"))
    out.state_timeout_s = r.positive(m.get("state_timeout_s"), m.child("state_timeout_s"), " [s]");
  parse_redundancy(r, m, out);
}

void parse_driver(const Reader& r, const YAML::Node& node, DriverSpec& out) {
  MapView m(r, node, "driver");
  m.allow({"kind", "latency_cycles", "lag_s", "noise", "quantization", "seed", "faults", "read_error_rate",
           "write_error_rate", "drop_rate", "stall_rate", "stall_duration_s"});
  LoopbackSettings& s = out.loopback;
  if (m.has("kind")) r.choice(m.get("kind"), m.child("kind"), {"loopback"});
  if (m.has("latency_cycles"))
    s.latency_cycles = static_cast<int>(
        r.integer(m.get("latency_cycles"), m.child("latency_cycles"), "an integer in [0, 1000] cycles", 0, 1000));
  if (m.has("lag_s")) s.lag_s = r.non_negative(m.get("lag_s"), m.child("lag_s"), " [s]");
  if (m.has("noise")) s.noise = r.non_negative(m.get("noise"), m.child("noise"), " [m or rad]");
  if (m.has("quantization"))
    s.quantization = r.non_negative(m.get("quantization"), m.child("quantization"), " [m or rad]");
  if (m.has("seed")) s.seed = r.seed(m.get("seed"), m.child("seed"));
  for (const char* key : {"read_error_rate", "write_error_rate", "drop_rate", "stall_rate"}) {
    if (!m.has(key)) continue;
    const double v = r.number(m.get(key), m.child(key), "a probability in [0, 1]", 0.0, 1.0);
    if (key == std::string_view("read_error_rate"))
      s.read_error_rate = v;
    else if (key == std::string_view("write_error_rate"))
      s.write_error_rate = v;
    else if (key == std::string_view("drop_rate"))
      s.drop_rate = v;
    else
      s.stall_rate = v;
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
        r.fail(f.child("duration"),
               "only a stall takes a duration (this fault is " + std::string(to_string(e.kind)) + ")");
      }
      s.faults.push_back(e);
    }
  }
}

void parse_phases(const Reader& r, const YAML::Node& node, const std::string& dir, Scenario& s) {
  if (!node.IsSequence() || node.size() == 0)
    r.fail("phases", "expected a non-empty list of phases, got " +
                         (node.IsSequence() ? std::string("an empty list") : describe(node)));
  std::int64_t total = 0;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string path = index_path("phases", i);
    MapView m(r, node[i], path);
    m.allow({"name", "duration", "fixtures", "input"});
    PhaseSpec p;
    p.key_path = path;
    p.name = r.name(m.require("name", "a phase name"), m.child("name"), "-.");
    for (const auto& other : s.phases)
      if (other.name == p.name)
        r.fail(m.child("name"), "duplicate phase name '" + p.name + "' (also " + other.key_path + ")");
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
  if (!root.IsMap())
    r.fail("",
           "expected a scenario (a map with vfix_scenario, robot, phases, …) at the top level, got " + describe(root));
  MapView top(r, root, "");
  top.allow({"vfix_scenario", "robot", "control", "driver", "frames", "phases"});
  Scenario s;
  s.file = file;
  s.directory = dir;
  s.version = static_cast<int>(
      r.integer(top.require("vfix_scenario", "the format version 1"), "vfix_scenario", "the format version 1", 1, 1));
  if (top.has("control")) parse_control(r, top.get("control"), s.control);
  parse_robot(r, top.require("robot", "a map with urdf and tip"), dir, s.robot);
  if (top.has("driver")) parse_driver(r, top.get("driver"), s.driver);
  if (top.has("frames")) parse_frames(r, top.get("frames"), dir, s);
  parse_phases(r, top.require("phases", "a non-empty list of phases"), dir, s);
  check_frame_names(r, s);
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
}  // namespace detail

using detail::Reader;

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
    return detail::parse_root(r, root, file, directory);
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
  return parse_scenario(text.str(), path, detail::directory_of(path));
}

}  // namespace vfix
