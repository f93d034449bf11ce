// `vfix run --realtime`: the run takes its real duration, the JSON gains the wall-clock timing,
// and the trajectory is the simulated-clock run's, cycle for cycle: on the ideal loopback driver
// time enters a cycle only through the watchdogs, so unless one fired, every column but the
// times is equal to the last digit.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "tool_runner.hpp"
#include "vfix/io/csv.hpp"

using vfix::test::read_text;
using vfix::test::run_tool;
using vfix::test::temp_dir;
using vfix::test::write_text;

namespace {

/// 0.5 s at 1 kHz: a dot 0.5 mm away pulls the tip in while the operator pushes along +y.
std::string short_scenario() {
  const auto path = temp_dir() / "realtime_short.yaml";
  write_text(path, "vfix_scenario: 1\nrobot:\n  urdf: " + std::string(VFIX_SOURCE_DIR) +
                       "/data/urdf/retinal_robot.urdf\n  tip: tool_tip\ncontrol:\n  rate_hz: 1000\n"
                       "phases:\n  - name: push\n    duration: 0.5\n    fixtures:\n"
                       "      - {type: dot, label: target, point: [0.0005, -0.699, -0.015], epsilon: 1.0e-5}\n"
                       "    input: {kind: velocity, linear: [0, 0.001, 0]}\n");
  return path.string();
}

std::vector<std::vector<std::string>> csv_rows(const std::filesystem::path& p) {
  std::vector<std::vector<std::string>> rows;
  std::string line;
  for (char c : read_text(p)) {
    if (c != '\n') {
      line += c;
      continue;
    }
    rows.push_back(vfix::split_csv_record(line));
    line.clear();
  }
  return rows;
}

}  // namespace

TEST_CASE("vfix run --realtime: real duration, timing in the JSON, the simulated run's trajectory") {
  const std::string s = short_scenario();
  const auto sim_csv = temp_dir() / "sim.csv", wall_csv = temp_dir() / "wall.csv";
  const auto sim = run_tool({"run", s, "--out", sim_csv.string(), "--json"});
  const auto wall = run_tool({"run", s, "--out", wall_csv.string(), "--json", "--realtime"});
  INFO(sim.err << wall.err);
  REQUIRE(sim.exit_code == 0);
  REQUIRE(wall.exit_code == 0);
  const auto js = nlohmann::json::parse(sim.out), jw = nlohmann::json::parse(wall.out);
  CHECK(jw.at("cycles") == 500);
  CHECK(jw.at("wall_s").get<double>() >= 0.499);  // 500 periods of 1 ms, paced by the wall clock
  CHECK(js.at("wall_s").get<double>() < jw.at("wall_s").get<double>());
  for (const char* key : {"period_us", "wakeup_latency_us"})
    for (const char* stat : {"median", "p99", "max"}) CHECK(jw.at(key).at(stat).get<double>() >= 0.0);
  CHECK(jw.at("period_us").at("median").get<double>() == Approx(1000.0).epsilon(0.1));  // sanity: shared machine
  CHECK(jw.at("deadline_misses").get<long long>() >= 0);
  CHECK_FALSE(js.contains("period_us"));

  const auto a = csv_rows(sim_csv), b = csv_rows(wall_csv);
  REQUIRE(a.size() == 501);
  REQUIRE(b.size() == a.size());
  REQUIRE(a[0] == b[0]);
  const auto& counters = jw.at("counters");
  if (counters.at("stale_input") != 0 || counters.at("stale_state") != 0) {
    WARN("a watchdog fired in the wall-clock run (a stall of the machine): trajectories not compared");
    return;
  }
  std::size_t differing = 0;
  for (std::size_t i = 1; i < a.size(); ++i)
    for (std::size_t c = 0; c < a[0].size(); ++c) {
      const std::string& name = a[0][c];
      if (name == "t" || name == "solve_us" || name == "cycle_us") continue;  // measured times
      if (a[i][c] != b[i][c]) {
        UNSCOPED_INFO("row " << i << " column " << name << ": " << a[i][c] << " vs " << b[i][c]);
        ++differing;
      }
    }
  CHECK(differing == 0);
}
