// The viewer page writer: trajectory CSVs read back (RFC 4180 quoting), base64 against the
// RFC 4648 vectors, the kept cycles and their worst values, and the page data: names with
// markup never reach the page as markup, and the packed columns decode to the run's values.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../../src/viewer/decimate.hpp"
#include "vfix/viewer/trajectory_csv.hpp"
#include "vfix/viewer/viewer.hpp"

using namespace vfix;

namespace {

/// Independent base64 decoder (the test's oracle for the packed columns).
std::vector<unsigned char> unbase64(const std::string& s) {
  const std::string a = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<unsigned char> out;
  unsigned bits = 0, value = 0;
  for (char c : s) {
    if (c == '=') break;
    value = (value << 6) | static_cast<unsigned>(a.find(c));
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<unsigned char>((value >> bits) & 0xffu));
    }
  }
  return out;
}

std::vector<float> floats(const std::string& b64) {
  const auto bytes = unbase64(b64);
  std::vector<float> v(bytes.size() / 4);
  std::memcpy(v.data(), bytes.data(), v.size() * 4);  // the page reads little-endian, as x86 and ARM store
  return v;
}

const std::string hostile = "elbow</script><img src=x onerror=alert(1)> ä &amp;";

RobotModel two_joint_robot() {
  Joint a{"j1", JointType::revolute, "base", "l1", Pose::Identity(), Vec3::UnitZ(), -3, 3, 1};
  Joint b{hostile, JointType::prismatic, "l1", "tip", Pose::Identity(), Vec3::UnitX(), -1, 1, 1};
  b.origin.translation() = Vec3(0.3, 0, 0);
  return RobotModel({a, b});
}

TrajectoryTable table(std::size_t n) {
  TrajectoryTable t;
  t.names = {"cycle",    "tip_x",         "tip_y", "tip_z", "axis_x", "axis_y", "axis_z",    "solve_us",
             "cycle_us", "qp_iterations", "in_dx", "in_dy", "in_dz",  "q_j1",   "res_guide", "q_" + hostile};
  t.columns.assign(t.names.size(), std::vector<double>(n, 0.0));
  for (std::size_t k = 0; k < n; ++k) {
    t.columns[0][k] = static_cast<double>(k);
    t.columns[1][k] = 0.7 + 1e-6 * static_cast<double>(k);  // tip_x: µm steps at 0.7 m
    t.columns[14][k] = k == 37 ? 5e-6 : -1e-6;              // one violated cycle
    t.phase.push_back("p");
    t.status.push_back(k >= 50 && k < 60 ? "infeasible" : "ok");
  }
  return t;
}

}  // namespace

TEST_CASE("trajectory CSV read back: quoted names, empty residuals, bad cells named") {
  const std::string path = "viewer_test_trajectory.csv";
  {
    std::ofstream f(path);
    f << "cycle,t,phase,status,\"q_el,bow\",res_a,conflict\n0,0,p,ok,0.5,,\n1,0.001,p,infeasible,-inf,1e-6,a+b\n";
  }
  const TrajectoryTable t = load_trajectory_csv(path);
  CHECK(t.rows() == 2);
  CHECK(t.column("q_el,bow")[0] == 0.5);
  CHECK(std::isinf(t.column("q_el,bow")[1]));
  CHECK(std::isnan(t.column("res_a")[0]));
  CHECK(t.conflict[1] == "a+b");
  {
    std::ofstream f(path);
    f << "cycle,phase,status\n0,p,ok\nx,p,ok\n";
  }
  CHECK_THROWS_WITH(load_trajectory_csv(path), Catch::Contains("line 3: column 'cycle': expected a number, got 'x'"));
  {
    std::ofstream f(path);
    f << "cycle,phase\n0,p\n";
  }
  CHECK_THROWS_WITH(load_trajectory_csv(path), Catch::Contains("no 'status' column"));
  std::remove(path.c_str());
}

TEST_CASE("base64: the RFC 4648 test vectors") {
  const std::pair<const char*, const char*> vectors[] = {{"", ""},
                                                         {"f", "Zg=="},
                                                         {"fo", "Zm8="},
                                                         {"foo", "Zm9v"},
                                                         {"foob", "Zm9vYg=="},
                                                         {"fooba", "Zm9vYmE="},
                                                         {"foobar", "Zm9vYmFy"}};
  for (const auto& [in, out] : vectors) CHECK(viewer_detail::base64(in) == out);
}

TEST_CASE("kept cycles: every stride-th, each status change, the last, worst values kept") {
  const TrajectoryTable t = table(100);
  const auto kept = viewer_detail::kept_rows(t, 40);
  CHECK(kept == std::vector<std::size_t>{0, 40, 50, 60, 80, 99});
  const auto worst = viewer_detail::decimate(t.column("res_guide"), kept, true);
  CHECK(worst[0] == 5e-6);  // cycle 37 lies in the row of cycle 0 (0 … 39)
  CHECK(worst[1] == -1e-6);
  const auto sample = viewer_detail::decimate(t.column("tip_x"), kept, false);
  CHECK(sample[2] == t.column("tip_x")[50]);
  const std::vector<double> gaps = {std::nan(""), std::nan(""), 1.0};
  const auto g = viewer_detail::decimate(gaps, {0, 2}, true);
  CHECK(std::isnan(g[0]));
  CHECK(g[1] == 1.0);
  const auto runs = viewer_detail::status_runs(t.status, t.column("cycle"), 100, {"ok", "infeasible"});
  REQUIRE(runs.size() == 1);
  CHECK(runs[0].first == 50);
  CHECK(runs[0].count == 10);
  // Rows that skip cycles (--every 5): a run covers the cycles up to the next row's.
  const std::vector<double> sparse = {0, 5, 10, 15};
  const auto r5 = viewer_detail::status_runs({"ok", "hold", "hold", "ok"}, sparse, 20, {"ok", "hold"});
  REQUIRE(r5.size() == 1);
  CHECK(r5[0].first == 5);
  CHECK(r5[0].count == 10);
}

TEST_CASE("page data: markup in names is escaped and read back exactly") {
  const RobotModel robot = two_joint_robot();
  const TrajectoryTable t = table(100);
  ViewerData d;
  d.title = hostile;
  d.robot = &robot;
  d.trajectory = &t;
  d.max_rows = 40;
  FixtureSpec line;
  line.type = FixtureType::line;
  line.options.label = "guide";
  line.epsilon = 1e-5;
  d.phases = {{"p", 0, 100, {{line, 2e-7}}}};
  const std::string text = viewer_json(d);
  CHECK(text.find('<') == std::string::npos);
  CHECK(text.find('>') == std::string::npos);
  CHECK(text.find('&') == std::string::npos);
  const auto j = nlohmann::json::parse(text);
  CHECK(j["title"] == hostile);
  CHECK(j["robot"]["joints"][1]["name"] == hostile);
  CHECK(j["robot"]["joints"][1]["column"] == "q_" + hostile);
  CHECK(j["stride"] == 3);  // ceil(100 / 40)
  CHECK(j["runs"] == nlohmann::json::array({nlohmann::json::array({50, 10, 1})}));

  std::ostringstream page;
  write_viewer_html(page, d);
  CHECK(page.str().find(hostile) == std::string::npos);
  CHECK(page.str().find("/*VFIX_DATA*/") == std::string::npos);
}

TEST_CASE("page data: packed columns decode to the kept cycles' values") {
  const RobotModel robot = two_joint_robot();
  const TrajectoryTable t = table(100);
  ViewerData d;
  d.robot = &robot;
  d.trajectory = &t;
  d.max_rows = 40;
  const auto j = nlohmann::json::parse(viewer_json(d));
  const auto kept = viewer_detail::kept_rows(t, 3);
  REQUIRE(j["rows"] == kept.size());
  for (const auto& c : j["columns"]) {
    if (c["name"] != "tip_x" && c["name"] != "cycle") continue;
    const auto v = floats(c["data"].get<std::string>());
    REQUIRE(v.size() == kept.size());
    for (std::size_t i = 0; i < kept.size(); ++i) {
      const double want = t.column(c["name"].get<std::string>())[kept[i]];
      CHECK(std::abs(v[i] + c["offset"].get<double>() - want) <= 1e-11);  // float32 of offsets below 1e-4: about 6e-12
    }
  }
}

TEST_CASE("page data: a missing column or a short column is refused") {
  const RobotModel robot = two_joint_robot();
  TrajectoryTable t = table(10);
  ViewerData d;
  d.robot = &robot;
  d.trajectory = &t;
  t.columns.back().pop_back();
  CHECK_THROWS_WITH(viewer_json(d), Catch::Contains("has 9 values, expected 10"));
  t.columns.pop_back();
  t.names.pop_back();
  CHECK_THROWS_WITH(viewer_json(d), Catch::Contains("no column 'q_elbow"));
}
