// The page's data: robot, phases with their fixtures, and the decimated, packed columns.
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "decimate.hpp"
#include "vfix/viewer/viewer.hpp"

namespace vfix {
namespace {

using nlohmann::json;
using namespace viewer_detail;

json vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

json robot_json(const ViewerData& d) {
  json joints = json::array();
  for (const Joint& j : d.robot->chain()) {
    const Eigen::Matrix4d m = j.origin.matrix();
    json origin = json::array();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) origin.push_back(m(r, c));
    joints.push_back({{"name", j.name},
                      {"type", to_string(j.type)},
                      {"parent", j.parent_link},
                      {"child", j.child_link},
                      {"origin", origin},
                      {"axis", vec(j.axis)},
                      {"column", j.moves() ? json("q_" + j.name) : json(nullptr)}});
  }
  return {{"joints", joints},
          {"links", d.robot->links()},
          {"shaft_length", d.shaft_length},
          {"shaft_radius", d.shaft_radius}};
}

json fixture_json(const ViewerFixture& vf, double slack) {
  const FixtureSpec& f = vf.spec;
  return {{"type", to_string(f.type)},
          {"label", f.options.label},
          {"column", "res_" + f.options.label},
          {"epsilon", f.epsilon},
          {"angle_epsilon", f.angle_epsilon},
          {"allowance", vf.allowance},
          {"slack", slack},
          {"point", vec(f.point)},
          {"direction", vec(f.direction)},
          {"normal", vec(f.normal)},
          {"side", f.side == PlaneSide::on ? "on" : "below"},
          {"center", vec(f.center)},
          {"radius", f.radius},
          {"mode", f.mode == SphereMode::surface ? "surface" : "inside"},
          {"offset", f.offset},
          {"apex", vec(f.apex)},
          {"axis", vec(f.axis)},
          {"half_angle", f.half_angle}};
}

/// Residuals, times and iterations keep the worst of the cycles a row stands for.
bool keeps_worst(const std::string& name) {
  return name.rfind("res_", 0) == 0 || name == "solve_us" || name == "cycle_us" || name == "qp_iterations";
}

double first_finite(const std::vector<double>& v) {
  for (double x : v)
    if (std::isfinite(x)) return x;
  return 0.0;
}

bool has_column(const TrajectoryTable& t, const std::string& name) {
  return std::find(t.names.begin(), t.names.end(), name) != t.names.end();
}

void check(const ViewerData& d) {
  if (!d.robot || !d.trajectory) throw std::invalid_argument("viewer: no robot or no trajectory");
  const TrajectoryTable& t = *d.trajectory;
  if (t.rows() == 0) throw std::invalid_argument("viewer: the trajectory has no rows");
  if (t.status.size() != t.rows() || t.columns.size() != t.names.size())
    throw std::invalid_argument("viewer: the trajectory's phase, status and column counts differ");
  std::vector<std::string> need = {"cycle",    "tip_x",    "tip_y",         "tip_z", "axis_x", "axis_y", "axis_z",
                                   "solve_us", "cycle_us", "qp_iterations", "in_dx", "in_dy",  "in_dz"};
  for (const Joint& j : d.robot->chain())
    if (j.moves()) need.push_back("q_" + j.name);
  for (const auto& p : d.phases)
    for (const auto& f : p.fixtures) need.push_back("res_" + f.spec.options.label);
  for (const auto& n : need)
    if (!has_column(t, n)) throw std::invalid_argument("viewer: the trajectory has no column '" + n + "'");
  for (std::size_t c = 0; c < t.names.size(); ++c)
    if (t.columns[c].size() != t.rows())
      throw std::invalid_argument("viewer: column '" + t.names[c] + "' has " + std::to_string(t.columns[c].size()) +
                                  " values, expected " + std::to_string(t.rows()));
}

/// `<`, `>` and `&` as \u escapes: the JSON can then never end its <script> element or open
/// a comment, whatever a name holds.
std::string escape_markup(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    if (c == '<')
      out += "\\u003c";
    else if (c == '>')
      out += "\\u003e";
    else if (c == '&')
      out += "\\u0026";
    else
      out.push_back(c);
  }
  return out;
}

}  // namespace

std::string viewer_json(const ViewerData& d) {
  check(d);
  const TrajectoryTable& t = *d.trajectory;
  const std::size_t max_rows = std::max<std::size_t>(d.max_rows, 1);
  const std::size_t stride = std::max<std::size_t>(1, (t.rows() + max_rows - 1) / max_rows);
  const std::vector<std::size_t> kept = kept_rows(t, stride);
  const auto total = static_cast<std::int64_t>(t.column("cycle").back()) + 1;

  std::vector<std::string> names = {"ok"};
  for (const auto& s : t.status)
    if (std::find(names.begin(), names.end(), s) == names.end()) names.push_back(s);
  if (names.size() > 255) throw std::invalid_argument("viewer: more than 255 distinct status words");
  std::string status_bytes;
  for (std::size_t k : kept)
    status_bytes.push_back(static_cast<char>(std::find(names.begin(), names.end(), t.status[k]) - names.begin()));

  json columns = json::array(), labels = json::array();
  for (std::size_t c = 0; c < t.names.size(); ++c) {
    const std::string& name = t.names[c];
    const bool worst = keeps_worst(name);
    const std::vector<double> v = decimate(t.columns[c], kept, worst);
    const double offset = worst ? 0.0 : first_finite(v);
    columns.push_back({{"name", name}, {"offset", offset}, {"data", pack_float32(v, offset)}});
    if (name.rfind("res_", 0) == 0) labels.push_back(name.substr(4));
  }
  json runs = json::array();
  for (const auto& r : status_runs(t.status, t.column("cycle"), total, names))
    runs.push_back({r.first, r.count, r.status});
  json phases = json::array();
  for (const auto& p : d.phases) {
    json fx = json::array();
    for (const auto& f : p.fixtures) fx.push_back(fixture_json(f, d.slack));
    phases.push_back({{"name", p.name}, {"first", p.first_cycle}, {"count", p.cycles}, {"fixtures", fx}});
  }
  const json page = {
      {"title", d.title},      {"rate_hz", d.rate_hz},           {"cycles", total},  {"rows", kept.size()},
      {"stride", stride},      {"robot", robot_json(d)},         {"phases", phases}, {"labels", labels},
      {"status_names", names}, {"status", base64(status_bytes)}, {"runs", runs},     {"columns", columns}};
  return escape_markup(page.dump(-1, ' ', false, json::error_handler_t::replace));
}

}  // namespace vfix
