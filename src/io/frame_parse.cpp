// `frames:` of a scenario: named frames and their motion (docs/scenario-format.md, "frames"),
// and the check that every `frame:` of the phases names one of them.
#include <yaml-cpp/yaml.h>

#include "scenario_sections.hpp"
#include "vfix/io/scenario.hpp"
#include "yaml_reader.hpp"

namespace vfix::detail {

namespace {

void parse_sine(const Reader& r, const MapView& m, const char* unit, FrameMotionSettings& out) {
  out.amplitude = r.number(m.require("amplitude", std::string("a number ") + unit), m.child("amplitude"),
                           std::string("a number ") + unit);
  out.frequency = r.non_negative(m.require("frequency", "a frequency >= 0 [Hz]"), m.child("frequency"), " [Hz]");
  if (m.has("phase")) out.phase = r.number(m.get("phase"), m.child("phase"), "a phase [rad]");
}

void parse_motion_kind(const Reader& r, const YAML::Node& node, const std::string& path, const std::string& dir,
                       FrameMotionSettings& out) {
  MapView m(r, node, path);
  static constexpr FrameMotionKind kinds[] = {FrameMotionKind::fixed, FrameMotionKind::rotate,
                                              FrameMotionKind::translate, FrameMotionKind::file};
  out.kind = kinds[r.choice(m.require("kind", "fixed | rotate | translate | file"), m.child("kind"),
                            {"fixed", "rotate", "translate", "file"})];
  switch (out.kind) {
    case FrameMotionKind::fixed:
      m.allow({"kind", "translation", "rpy"});
      if (m.has("translation")) out.translation = r.vec3(m.get("translation"), m.child("translation"), " [m]");
      if (m.has("rpy")) out.rpy = r.vec3(m.get("rpy"), m.child("rpy"), " [rad]");
      break;
    case FrameMotionKind::rotate:
      m.allow({"kind", "center", "axis", "amplitude", "frequency", "phase"});
      out.center = r.vec3(m.require("center", "a point [x, y, z] [m]"), m.child("center"), " [m]");
      out.axis = r.direction(m.require("axis", "a direction [x, y, z]"), m.child("axis"));
      parse_sine(r, m, "[rad]", out);
      break;
    case FrameMotionKind::translate:
      m.allow({"kind", "direction", "amplitude", "frequency", "phase"});
      out.axis = r.direction(m.require("direction", "a direction [x, y, z]"), m.child("direction"));
      parse_sine(r, m, "[m]", out);
      break;
    case FrameMotionKind::file: {
      m.allow({"kind", "path"});
      const std::string key = m.child("path");
      const std::string file = existing_file(r, key, r.text(m.require("path", "a CSV file"), key, "a CSV file"), dir);
      try {
        load_frame_poses_csv(file, out.times, out.poses);
      } catch (const std::invalid_argument& e) {
        r.fail(key, e.what());
      }
      break;
    }
  }
}

void parse_tracker(const Reader& r, const YAML::Node& node, const std::string& path, TrackerSettings& out) {
  MapView m(r, node, path);
  m.allow({"latency", "noise", "angle_noise", "seed"});
  if (m.has("latency")) out.latency_s = r.non_negative(m.get("latency"), m.child("latency"), " [s]");
  if (m.has("noise")) out.position_noise = r.non_negative(m.get("noise"), m.child("noise"), " [m]");
  if (m.has("angle_noise")) out.angle_noise = r.non_negative(m.get("angle_noise"), m.child("angle_noise"), " [rad]");
  if (m.has("seed")) out.seed = r.seed(m.get("seed"), m.child("seed"));
}

std::string frame_list(const Scenario& s) {
  std::string names;
  for (const auto& f : s.frames) names += (names.empty() ? "" : ", ") + f.name;
  return names.empty() ? "none defined" : names;
}

void check_name(const Reader& r, const Scenario& s, const std::string& name, const std::string& key) {
  if (name.empty() || frame_index(s, name) != kBaseFrame) return;
  r.fail(key, "expected a frame of frames: (" + frame_list(s) + "), got '" + name + "'");
}

}  // namespace

void parse_frames(const Reader& r, const YAML::Node& node, const std::string& dir, Scenario& s) {
  if (!node.IsSequence()) r.fail("frames", "expected a list of frames, got " + describe(node));
  for (std::size_t i = 0; i < node.size(); ++i) {
    FrameSpec f;
    f.key_path = index_path("frames", i);
    MapView m(r, node[i], f.key_path);
    m.allow({"name", "motion", "tracker"});
    f.name = r.name(m.require("name", "a frame name"), m.child("name"));
    if (frame_index(s, f.name) != kBaseFrame) r.fail(m.child("name"), "duplicate frame name '" + f.name + "'");
    parse_motion_kind(r, m.require("motion", "a map with kind"), m.child("motion"), dir, f.motion);
    if (m.has("tracker")) parse_tracker(r, m.get("tracker"), m.child("tracker"), f.tracker);
    s.frames.push_back(std::move(f));
  }
}

void check_frame_names(const Reader& r, const Scenario& s) {
  for (const auto& phase : s.phases) {
    for (const auto& f : phase.fixtures) check_name(r, s, f.frame, f.key_path + ".frame");
    check_name(r, s, phase.input_frame, phase.key_path + ".input.frame");
  }
}

}  // namespace vfix::detail
