// `vfix run` on good scenarios: exit 0, the trajectory CSV's required columns, the --json
// summary's fields, and the demo's promises checked from the CSV against closed-form geometry
// (distance from the port to the shaft line, from the eye centre, from the stand-off plane),
// not against the fixtures' own residual code.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tool_runner.hpp"
#include "vfix/kinematics/kinematics.hpp"
#include "vfix/kinematics/urdf.hpp"

using vfix::Vec3;
using vfix::test::run_tool;

namespace {

std::string scenario(const std::string& name) { return std::string(VFIX_SOURCE_DIR) + "/data/scenarios/" + name; }

/// A trajectory CSV: header → column index, rows of cells.
struct Csv {
  std::vector<std::string> header;
  std::map<std::string, std::size_t> col;
  std::vector<std::vector<std::string>> rows;

  explicit Csv(const std::string& text) {
    std::size_t start = 0;
    bool first = true;
    while (start < text.size()) {
      const auto nl = text.find('\n', start);
      const std::string line = text.substr(start, nl == std::string::npos ? std::string::npos : nl - start);
      start = nl == std::string::npos ? text.size() : nl + 1;
      if (line.empty()) continue;
      auto cells = vfix::test::split_csv(line);
      if (first) {
        header = cells;
        for (std::size_t i = 0; i < cells.size(); ++i) col[cells[i]] = i;
        first = false;
      } else {
        rows.push_back(std::move(cells));
      }
    }
  }
  bool has(const std::string& c) const { return col.count(c) > 0; }
  const std::string& cell(std::size_t row, const std::string& c) const { return rows[row].at(col.at(c)); }
  double num(std::size_t row, const std::string& c) const { return std::stod(cell(row, c)); }
  Vec3 vec(std::size_t row, const std::string& prefix) const {
    return {num(row, prefix + "x"), num(row, prefix + "y"), num(row, prefix + "z")};
  }
};

/// RMS of ‖x_k − (least-squares line)_k‖: the part of a track that is not steady motion.
double detrended_rms(const std::vector<Vec3>& x) {
  const double n = static_cast<double>(x.size()), tm = 0.5 * (n - 1);
  Vec3 mean = Vec3::Zero(), sxt = Vec3::Zero();
  double stt = 0.0;
  for (const auto& v : x) mean += v;
  mean /= n;
  for (std::size_t k = 0; k < x.size(); ++k) {
    stt += (k - tm) * (k - tm);
    sxt += (k - tm) * (x[k] - mean);
  }
  double s = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) s += (x[k] - mean - sxt / stt * (k - tm)).squaredNorm();
  return std::sqrt(s / n);
}

const std::set<std::string> kStatusWords = {
    "ok",       "dead_band", "hold",    "infeasible", "verification_failed", "solver_failure", "invalid_input",
    "rejected", "fault",     "inactive"};

}  // namespace

TEST_CASE("vfix run: every shipped scenario runs, holds its hard fixtures, and --json has the fields") {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(std::string(VFIX_SOURCE_DIR) + "/data/scenarios"))
    if (e.path().extension() == ".yaml") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  REQUIRE(files.size() >= 9);  // one per primitive + the demo
  for (const auto& f : files) {
    INFO(f);
    const auto r = run_tool({"run", f, "--json"});
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(r.err.empty());  // no progress bar when stderr is not a terminal
    const auto j = nlohmann::json::parse(r.out);
    CHECK(j.at("ok").get<bool>());
    CHECK(j.at("hard_violations").get<long long>() == 0);
    long long cycles = 0;
    for (const auto& p : j.at("phases")) {
      CHECK(p.at("name").is_string());
      cycles += p.at("cycles").get<long long>();
      CHECK(p.at("max_residual").is_object());
      long long counted = 0;
      for (const auto& [status, n] : p.at("status_counts").items()) {
        CHECK(kStatusWords.count(status) == 1);
        counted += n.get<long long>();
      }
      CHECK(counted == p.at("cycles").get<long long>());
    }
    CHECK(j.at("cycles").get<long long>() == cycles);
    for (const char* t : {"solve_us", "cycle_us"})
      for (const char* k : {"median", "p99", "max"}) {
        CHECK(j.at(t).at(k).is_number());
        CHECK(j.at(t).at(k).get<double>() >= 0.0);
      }
    CHECK(j.at("solve_us").at("median").get<double>() <= j.at("solve_us").at("max").get<double>());
  }
}

TEST_CASE("vfix run: the trajectory CSV has the required columns, consistent with FK and the residuals") {
  const auto out = vfix::test::temp_dir() / "dot.csv";
  const auto r = run_tool({"run", scenario("dot.yaml"), "--out", out.string(), "--quiet"});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.empty());  // --quiet
  const Csv csv(vfix::test::read_text(out));
  const auto model = vfix::load_urdf_file(std::string(VFIX_SOURCE_DIR) + "/data/urdf/retinal_robot.urdf", "tool_tip");
  std::vector<std::string> required = {"cycle", "t",      "phase",  "status", "tip_x",    "tip_y",
                                       "tip_z", "axis_x", "axis_y", "axis_z", "solve_us", "res_target"};
  for (int k = 0; k < model.dof(); ++k) required.push_back("q_" + model.joint(k).name);
  for (const auto& c : required) {
    INFO(c);
    CHECK(csv.has(c));
  }
  REQUIRE(csv.rows.size() == 4500);  // 1.5 + 1.0 + 2.0 s at 1 kHz
  vfix::KinematicsWorkspace ws(model);
  vfix::VecX q(model.dof());
  const Vec3 target(0.122, -0.659, -0.015);
  const int tip = static_cast<int>(model.links().size()) - 1;
  for (std::size_t i = 0; i < csv.rows.size(); i += 7) {
    INFO("row " << i);
    REQUIRE(csv.rows[i].size() == csv.header.size());
    CHECK(std::stoll(csv.cell(i, "cycle")) == static_cast<long long>(i));
    CHECK(csv.num(i, "t") == Approx(1e-3 * static_cast<double>(i)).margin(1e-9));
    CHECK(kStatusWords.count(csv.cell(i, "status")) == 1);
    for (int k = 0; k < model.dof(); ++k) q[k] = csv.num(i, "q_" + model.joint(k).name);
    vfix::forward_kinematics(model, ws, q);
    const auto& pose = ws.link_pose(tip);
    CHECK((pose.translation() - csv.vec(i, "tip_")).norm() < 1e-12);
    CHECK((pose.linear().col(2) - csv.vec(i, "axis_")).norm() < 1e-12);
    // The dot's residual, in closed form: ‖tip − point‖ − ε.
    CHECK(csv.num(i, "res_target") == Approx((csv.vec(i, "tip_") - target).norm() - 1e-5).margin(1e-12));
  }
  // Phases in order, with their cycle counts.
  std::map<std::string, int> per_phase;
  for (std::size_t i = 0; i < csv.rows.size(); ++i) ++per_phase[csv.cell(i, "phase")];
  CHECK(per_phase["converge"] == 1500);
  CHECK(per_phase["push_away"] == 1000);
  CHECK(per_phase["tremor"] == 2000);
}

TEST_CASE("vfix run: the same scenario gives the same trajectory (timings aside)") {
  const auto a = vfix::test::temp_dir() / "det_a.csv", b = vfix::test::temp_dir() / "det_b.csv";
  REQUIRE(run_tool({"run", scenario("dot.yaml"), "--out", a.string(), "--quiet"}).exit_code == 0);
  REQUIRE(run_tool({"run", scenario("dot.yaml"), "--out", b.string(), "--quiet"}).exit_code == 0);
  const Csv ca(vfix::test::read_text(a)), cb(vfix::test::read_text(b));
  REQUIRE(ca.rows.size() == cb.rows.size());
  REQUIRE(ca.header == cb.header);
  for (std::size_t i = 0; i < ca.rows.size(); ++i)
    for (std::size_t c = 0; c < ca.header.size(); ++c) {
      if (ca.header[c] == "solve_us" || ca.header[c] == "cycle_us") continue;
      if (ca.rows[i][c] != cb.rows[i][c]) {
        FAIL("row " << i << " column " << ca.header[c] << ": " << ca.rows[i][c] << " vs " << cb.rows[i][c]);
      }
    }
}

TEST_CASE("vfix run: the retinal vein cannulation demo keeps port, eye and stand-off, and rejects tremor") {
  const auto out = vfix::test::temp_dir() / "demo.csv";
  const auto r = run_tool({"run", scenario("retinal_vein_cannulation.yaml"), "--out", out.string(), "--json"});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  const Csv csv(vfix::test::read_text(out));
  REQUIRE(csv.rows.size() == j.at("cycles").get<std::size_t>());

  // Geometry of the scenario file (see its comments).
  const Vec3 port(0.1262, -0.658, -0.0170), eye(0.135393, -0.658, -0.024713);
  const Vec3 standoff(0.1333435, -0.658, -0.0363342), normal(-0.173648178, 0, -0.984807753);
  const double slack = 2e-8;  // verification slack of the cycle (m)
  const std::set<std::string> with_port = {"insert", "pivot", "approach_vein", "hold", "withdraw"};
  const std::map<std::string, double> sphere_limit = {
      {"pivot", 0.011 + 1e-5}, {"approach_vein", 0.0119 + 1e-5}, {"hold", 0.0119 + 1e-5}};
  const std::set<std::string> with_plane = {"approach_vein", "hold"};
  std::map<std::string, double> worst_port, worst_sphere, worst_plane;
  std::vector<Vec3> hold_tip, hold_tremor;
  std::map<std::string, std::size_t> last_row;
  double turn_worst_port = 0.0, turn_worst_vein = 0.0, turn_worst_other = -1.0, turn_largest = 0.0;
  for (std::size_t i = 0; i < csv.rows.size(); ++i) {
    const std::string phase = csv.cell(i, "phase");
    last_row[phase] = i;
    const Vec3 tip = csv.vec(i, "tip_"), axis = csv.vec(i, "axis_");
    // The eye frame in closed form at the time the row's state is reached, t + dt: ±5° at
    // 0.25 Hz about y through the eye centre; the CSV's frame columns must say the same.
    const double theta = 0.0872664626 * std::sin(2 * std::numbers::pi * 0.25 * (csv.num(i, "t") + 1e-3) + 0.785398163);
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(theta, Vec3::UnitY()).toRotationMatrix();
    const Eigen::Quaterniond q(csv.num(i, "frame_eye_qw"), csv.num(i, "frame_eye_qx"), csv.num(i, "frame_eye_qy"),
                               csv.num(i, "frame_eye_qz"));
    REQUIRE((q.toRotationMatrix() - turn).norm() <= 1e-9);
    // The translation against the frame's own rotation: the closed-form angle differs by ~1e-11 rad
    // (t accumulated in the CSV), which the eye's 0.14 m arm would turn into ~1e-12 m.
    REQUIRE((csv.vec(i, "frame_eye_") - (eye - q.toRotationMatrix() * eye)).norm() <= 1e-12);
    if (phase == "eye_turn") {  // every fixture in the eye frame: measured against the turned eye
      const auto in_base = [&](const Vec3& x) { return eye + turn * (x - eye); };
      turn_largest = std::max(turn_largest, std::abs(theta));
      turn_worst_port = std::max(turn_worst_port, (in_base(port) - tip).cross(axis).norm());
      turn_worst_vein = std::max(turn_worst_vein, (tip - in_base(standoff)).norm());
      turn_worst_other = std::max({turn_worst_other, (tip - eye).norm() - (0.0119 + 1e-5),
                                   (turn * normal).dot(tip - in_base(standoff)) - 1e-6});
      CHECK(csv.cell(i, "status") == "ok");
      continue;
    }
    if (with_port.count(phase)) {
      const double d = (port - tip).cross(axis).norm();  // port to the shaft line
      worst_port[phase] = std::max(worst_port[phase], d);
      // The CSV's own residual agrees with the closed form.
      REQUIRE(csv.num(i, "res_port") == Approx(d - 2.5e-5).margin(1e-9));
    } else {
      CHECK(csv.cell(i, "res_port").empty());  // not active: empty cell
    }
    if (sphere_limit.count(phase))
      worst_sphere[phase] = std::max(worst_sphere[phase], (tip - eye).norm() - sphere_limit.at(phase));
    if (with_plane.count(phase)) worst_plane[phase] = std::max(worst_plane[phase], normal.dot(tip - standoff) - 1e-6);
    if (phase == "hold") {
      CHECK(csv.cell(i, "status") == "ok");
      hold_tip.push_back(tip);
      hold_tremor.push_back(csv.vec(i, "tremor_"));
    }
  }
  for (const auto& [phase, d] : worst_port) {
    INFO(phase << ": port to shaft " << d * 1e6 << " µm");
    CHECK(d <= 2.5e-5 + slack);
  }
  for (const auto& [phase, e] : worst_sphere) {
    INFO(phase << ": beyond the sphere by " << e * 1e6 << " µm");
    CHECK(e <= slack);
  }
  for (const auto& [phase, e] : worst_plane) {
    INFO(phase << ": beyond the stand-off by " << e * 1e6 << " µm");
    CHECK(e <= slack);
  }
  // The eye turned ±5° and the port, the vein hold, the sphere and the stand-off followed it.
  CHECK(turn_largest == Approx(0.0872664626).epsilon(1e-3));
  CHECK(turn_worst_port <= 2.5e-5 + slack);
  CHECK(turn_worst_vein <= 5e-6 * (1 + 1e-6) + slack);
  CHECK(turn_worst_other <= slack);
  // The workflow reached its goals: the port, the stand-off point, and back out.
  CHECK((csv.vec(last_row["approach"], "tip_") - port).norm() < 1e-4);
  // The operator pushed toward the vein on the retina: the stand-off plane stopped the tip
  // (pressed against it, within its 1 µm tolerance) and it slid to the stand-off point.
  const Vec3 at_vein = csv.vec(last_row["approach_vein"], "tip_");
  CHECK((at_vein - standoff).norm() < 2e-6);
  CHECK(normal.dot(at_vein - standoff) > 0.5e-6);
  CHECK((csv.vec(last_row["withdraw"], "tip_") - port).norm() < 1e-4);
  // Tremor: 150 µm RMS in the input, at least 20 dB less at the tip.
  REQUIRE(hold_tip.size() == 10000);
  const double in_rms = detrended_rms(hold_tremor), tip_rms = detrended_rms(hold_tip);
  INFO("tremor in " << in_rms * 1e6 << " µm RMS, tip " << tip_rms * 1e6 << " µm RMS");
  CHECK(in_rms == Approx(1.5e-4).epsilon(0.15));
  CHECK(20.0 * std::log10(in_rms / tip_rms) >= 20.0);
  for (const auto& t : hold_tip) CHECK((t - standoff).norm() <= 5e-6 * (1 + 1e-6) + slack);

  // The summary says the same.
  std::vector<std::string> names;
  for (const auto& p : j.at("phases")) names.push_back(p.at("name"));
  CHECK(names ==
        std::vector<std::string>{"approach", "insert", "pivot", "approach_vein", "hold", "eye_turn", "withdraw"});
  const auto& hold = j.at("phases").at(4);
  CHECK(hold.at("tremor").at("attenuation_db").get<double>() >= 20.0);
  CHECK(hold.at("tremor").at("input_rms").get<double>() == Approx(in_rms).epsilon(1e-6));
  CHECK(hold.at("max_residual").at("port").get<double>() <= slack);
  CHECK(hold.at("status_counts").at("ok").get<long long>() == 10000);
}

TEST_CASE("vfix run: the driver section: faults stop motion, stalls hold, drops are counted") {
  const std::string head = "vfix_scenario: 1\nrobot:\n  urdf: " + std::string(VFIX_SOURCE_DIR) +
                           "/data/urdf/retinal_robot.urdf\n  tip: tool_tip\n";
  const std::string phase =
      "phases:\n  - name: move\n    duration: 1.0\n    input: {kind: velocity, linear: [0.001, 0, 0]}\n";
  auto run = [&](const std::string& name, const std::string& driver) {
    const auto yaml = vfix::test::temp_dir() / (name + ".yaml");
    const auto out = vfix::test::temp_dir() / (name + ".csv");
    vfix::test::write_text(yaml, head + driver + phase);
    const auto r = run_tool({"run", yaml.string(), "--out", out.string(), "--json"});
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    return std::make_pair(nlohmann::json::parse(r.out), Csv(vfix::test::read_text(out)));
  };
  SECTION("write_error at 0.5 s: fault, no motion afterwards") {
    const auto [j, csv] = run("write_error", "driver:\n  faults:\n    - {at: 0.5, kind: write_error}\n");
    const auto& counts = j.at("phases").at(0).at("status_counts");
    CHECK(counts.at("fault").get<long long>() >= 499);
    CHECK(j.at("counters").at("write_errors").get<long long>() == 1);
    const Vec3 frozen = csv.vec(510, "tip_");
    for (std::size_t i = 510; i < csv.rows.size(); ++i) {
      CHECK(csv.cell(i, "status") == "fault");
      CHECK((csv.vec(i, "tip_") - frozen).norm() == 0.0);
    }
    CHECK(csv.num(400, "tip_x") < csv.num(490, "tip_x"));  // it did move before
  }
  SECTION("stall: the watchdog holds, then motion resumes") {
    const auto [j, csv] = run("stall", "driver:\n  faults:\n    - {at: 0.3, kind: stall, duration: 0.1}\n");
    const auto& counts = j.at("phases").at(0).at("status_counts");
    CHECK(counts.at("hold").get<long long>() > 0);
    CHECK(counts.at("ok").get<long long>() > 800);
    CHECK(csv.cell(csv.rows.size() - 1, "status") == "ok");
  }
  SECTION("drop: counted, the run goes on") {
    const auto [j, csv] = run("drop", "driver:\n  faults:\n    - {at: 0.2, kind: drop}\n    - {at: 0.4, kind: drop}\n");
    CHECK(j.at("counters").at("dropped_commands").get<long long>() == 2);
    CHECK(j.at("phases").at(0).at("status_counts").at("ok").get<long long>() == 1000);
  }
  SECTION("latency, lag and noise are accepted and the run completes") {
    const auto [j, csv] = run("sloppy", "driver:\n  latency_cycles: 2\n  lag_s: 0.005\n  noise: 1.0e-7\n  seed: 9\n");
    CHECK(j.at("completed").get<bool>());
    CHECK(csv.rows.size() == 1000);
  }
}

TEST_CASE("vfix run: a file input is replayed increment by increment") {
  const auto csv_in = vfix::test::temp_dir() / "increments.csv";
  std::string text = "# wanted tip increments per cycle\ndz,dy,dx,rx,ry,rz\n";  // columns in any order
  Vec3 sum = Vec3::Zero();
  for (int k = 0; k < 300; ++k) {
    const Vec3 d(1e-6 * std::sin(0.01 * k), 0.0, -0.5e-6 * std::cos(0.02 * k));
    sum += d;
    std::ostringstream row;
    row.precision(17);
    row << d.z() << "," << d.y() << "," << d.x() << ",0,0,0\n";
    text += row.str();
  }
  // Recompute the sum from the text as written (the oracle is the file).
  sum.setZero();
  {
    const Csv c(text.substr(text.find('\n') + 1));
    for (std::size_t i = 0; i < c.rows.size(); ++i) sum += Vec3(c.num(i, "dx"), c.num(i, "dy"), c.num(i, "dz"));
  }
  vfix::test::write_text(csv_in, text);
  const auto yaml = vfix::test::temp_dir() / "file_input.yaml";
  vfix::test::write_text(
      yaml, "vfix_scenario: 1\nrobot:\n  urdf: " + std::string(VFIX_SOURCE_DIR) +
                "/data/urdf/retinal_robot.urdf\n  tip: tool_tip\n  q0: {j2: 0.3}\n"
                "control:\n  solver: exact\n"
                "phases:\n  - name: replay\n    duration: 0.4\n    input: {kind: file, path: increments.csv}\n");
  const auto out = vfix::test::temp_dir() / "file_input.csv";
  const auto r = run_tool({"run", yaml.string(), "--out", out.string(), "--quiet"});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const Csv csv(vfix::test::read_text(out));
  REQUIRE(csv.rows.size() == 400);
  // Before the first cycle the tip is at the FK of q0.
  const auto model = vfix::load_urdf_file(std::string(VFIX_SOURCE_DIR) + "/data/urdf/retinal_robot.urdf", "tool_tip");
  vfix::KinematicsWorkspace ws(model);
  vfix::VecX q0 = vfix::VecX::Zero(model.dof());
  q0[1] = 0.3;
  vfix::forward_kinematics(model, ws, q0);
  const Vec3 start = ws.link_pose(static_cast<int>(model.links().size()) - 1).translation();
  // With no fixtures a 6-DOF arm follows the wanted increments (x and z: the SCARA arm and the
  // lift, away from singularities), up to the second-order terms of each cycle and the bias of
  // the damping λ² = 1e-8; the input is open loop, so they add up: allow 1e-7 m over a path of
  // 0.3 mm (a swapped column would be off by ~1e-4 m).
  double path = 0.0;
  for (std::size_t i = 1; i < 300; ++i) path += (csv.vec(i, "tip_") - csv.vec(i - 1, "tip_")).norm();
  CHECK(path > 2e-4);
  CHECK((csv.vec(299, "tip_") - start - sum).norm() < 1e-7);
  CHECK((csv.vec(399, "tip_") - csv.vec(299, "tip_")).norm() < 1e-9);  // zero after the last row
}

TEST_CASE("vfix run: default labels name the residual columns, a label shared by phases is one column") {
  const auto yaml = vfix::test::temp_dir() / "labels.yaml";
  vfix::test::write_text(yaml,
                         "vfix_scenario: 1\nrobot:\n  urdf: " + std::string(VFIX_SOURCE_DIR) +
                             "/data/urdf/retinal_robot.urdf\n  tip: tool_tip\n"
                             "phases:\n"
                             "  - name: a\n    duration: 0.005\n    fixtures:\n"
                             "      - {type: dot, point: [0, -0.699, -0.015], epsilon: 1.0e-4}\n"
                             "      - {type: dot, point: [0, -0.699, -0.0151], epsilon: 1.0e-3}\n"
                             "      - {type: line, point: [0, -0.699, 0], direction: [0, 0, 1], epsilon: 1.0e-4}\n"
                             "  - name: b\n    duration: 0.005\n    fixtures:\n"
                             "      - {type: line, point: [0, -0.699, 0], direction: [0, 0, 1], epsilon: 1.0e-4}\n");
  const auto out = vfix::test::temp_dir() / "labels.csv";
  const auto r = run_tool({"run", yaml.string(), "--out", out.string(), "--quiet"});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const Csv csv(vfix::test::read_text(out));
  CHECK(csv.has("res_dot_0"));
  CHECK(csv.has("res_dot_1"));
  CHECK(csv.has("res_line"));
  CHECK(std::count_if(csv.header.begin(), csv.header.end(),
                      [](const std::string& h) { return h.rfind("res_", 0) == 0; }) == 3);
  REQUIRE(csv.rows.size() == 10);
  CHECK(csv.cell(7, "res_dot_0").empty());  // phase b has no dots
  CHECK(!csv.cell(7, "res_line").empty());  // the line continues
  CHECK(csv.num(0, "res_dot_1") == Approx((csv.vec(0, "tip_") - Vec3(0, -0.699, -0.0151)).norm() - 1e-3).margin(1e-12));
}
