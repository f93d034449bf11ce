// run_scenario() in-process (vfix/io/scenario_runner.hpp): the sinks see the same rows, the
// report agrees with the trajectory, progress and pacing do what they say.
#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <fstream>

#include "tool_runner.hpp"
#include "vfix/io/run_report_json.hpp"
#include "vfix/io/scenario_checks.hpp"
#include "vfix/io/scenario_runner.hpp"
#include <nlohmann/json.hpp>

namespace {

vfix::Scenario shipped(const std::string& name) {
  return vfix::load_scenario(std::string(VFIX_SOURCE_DIR) + "/data/scenarios/" + name + ".yaml");
}

}  // namespace

TEST_CASE("run_scenario: the table and the CSV hold the same trajectory, the report matches it") {
  const vfix::Scenario s = shipped("sphere");
  vfix::TrajectoryTable table;
  vfix::TableTrajectorySink keep(table);
  const auto csv_path = vfix::test::temp_dir() / "runner_sphere.csv";
  vfix::CsvTrajectorySink csv(csv_path.string());
  vfix::RunOptions options;
  options.sinks = {&keep, &csv};
  const vfix::RunReport report = vfix::run_scenario(s, options);

  REQUIRE(report.completed);
  CHECK(report.cycles == s.total_cycles());
  REQUIRE(table.rows() == static_cast<std::size_t>(s.total_cycles()));
  CHECK(table.names.size() + 3 == report.columns.size());  // + phase, status, conflict

  std::ifstream in(csv_path);
  vfix::CsvReader reader(in);
  std::vector<std::string> header, row;
  REQUIRE(reader.next(header));
  CHECK(header == report.columns);
  for (std::size_t r = 0; reader.next(row); ++r) {
    REQUIRE(r < table.rows());
    CHECK(row[2] == table.phase[r]);
    CHECK(row[3] == table.status[r]);
    for (std::size_t c = 0, t = 0; c < header.size(); ++c) {
      if (header[c] == "phase" || header[c] == "status" || header[c] == "conflict") continue;
      const double v = table.columns[t++][r];
      if (std::isnan(v))
        CHECK(row[c].empty());
      else
        CHECK(std::stod(row[c]) == v);  // shortest round-trip text
    }
  }
  // The phase summaries from the trajectory: largest residual and status counts.
  std::size_t first = 0;
  for (const auto& phase : report.phases) {
    for (const auto& f : phase.fixtures) {
      const auto& col = table.column("res_" + f.label);
      double largest = -INFINITY;
      for (std::size_t r = first; r < first + static_cast<std::size_t>(phase.cycles); ++r)
        largest = std::max(largest, col[r]);
      CHECK(largest == f.max_residual);
      CHECK(col[first + static_cast<std::size_t>(phase.cycles) - 1] == f.final_residual);
    }
    CHECK(static_cast<std::int64_t>(std::count(table.status.begin() + static_cast<long>(first),
                                               table.status.begin() + static_cast<long>(first + phase.cycles), "ok")) ==
          phase.status_counts.at("ok"));
    first += static_cast<std::size_t>(phase.cycles);
  }
  const auto j = nlohmann::json::parse(vfix::run_report_to_json(report));
  CHECK(j.at("cycles") == report.cycles);
  CHECK(j.at("ok") == report.ok());
}

TEST_CASE("run_scenario: progress reaches the total, every N thins only the trajectory") {
  const vfix::Scenario s = shipped("dot");
  std::vector<std::int64_t> seen;
  vfix::TrajectoryTable table;
  vfix::TableTrajectorySink keep(table);
  vfix::RunOptions options;
  options.sinks = {&keep};
  options.every = 10;
  options.progress = [&](const vfix::RunProgress& p) {
    CHECK(p.total == s.total_cycles());
    seen.push_back(p.cycle);
  };
  const vfix::RunReport report = vfix::run_scenario(s, options);
  REQUIRE(!seen.empty());
  CHECK(std::is_sorted(seen.begin(), seen.end()));
  CHECK(seen.back() == s.total_cycles());
  CHECK(seen.size() >= 200);  // "200 to 400 times" (every total/200 cycles, and at the end)
  CHECK(seen.size() <= 401);
  CHECK(table.rows() == static_cast<std::size_t>((s.total_cycles() + 9) / 10));
  CHECK(table.column("cycle")[3] == 30.0);
  CHECK(report.cycles == s.total_cycles());
  options.every = 0;
  CHECK_THROWS_AS(vfix::run_scenario(s, options), std::invalid_argument);
}

TEST_CASE("run_scenario: paced on a steady clock, the run takes its simulated time") {
  vfix::Scenario s = vfix::parse_scenario("vfix_scenario: 1\nrobot: {urdf: " + std::string(VFIX_SOURCE_DIR) +
                                              "/data/urdf/retinal_robot.urdf, tip: tool_tip}\n"
                                              "phases: [{name: a, duration: 0.08, input: {kind: hold}}]\n",
                                          "paced.yaml", "/tmp");
  vfix::SteadyClock clock;
  vfix::RunOptions options;
  options.clock = &clock;
  options.paced = true;
  const auto t0 = std::chrono::steady_clock::now();
  const vfix::RunReport report = vfix::run_scenario(s, options);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  CHECK(report.completed);
  CHECK(report.phases[0].status_counts.at("ok") == 80);
  CHECK(wall >= 0.079);  // the 80th cycle starts at 79 ms
}

TEST_CASE("unit slips: the reach and speed bounds of a known robot") {
  const vfix::Scenario s = shipped("dot");
  const vfix::RobotModel model = vfix::load_robot(s);
  // Oracle: the retinal robot's joint offsets summed by hand from its URDF would be the
  // same sum; here the bound must at least cover every reachable tip, sampled at the limits.
  const double reach = vfix::reach_bound(model, vfix::Vec3::Zero());
  vfix::KinematicsWorkspace ws(model);
  for (int corner = 0; corner < (1 << model.dof()); ++corner) {
    vfix::VecX q(model.dof());
    for (int k = 0; k < model.dof(); ++k) q[k] = (corner >> k) & 1 ? model.upper_limits()[k] : model.lower_limits()[k];
    vfix::forward_kinematics(model, ws, q);
    CHECK(ws.link_pose(model.link_index(model.tip_link())).translation().norm() <= reach);
  }
  CHECK(vfix::unit_slip_warnings(s, model).empty());  // the shipped scenario is in SI units
}
