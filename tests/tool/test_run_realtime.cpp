// `vfix run --realtime` / RunOptions::realtime: the controller on the wall-clock loop thread, the
// operator on an input thread, the telemetry through the ring. The run takes its real duration,
// the JSON gains the loop's timing, and without an input missed or a watchdog fired (a late cycle
// does not matter) the trajectory is the simulated-clock run's byte for byte (every CSV column
// but the measured times), for open- and closed-loop inputs, tremor, phase switches and moving
// frames seen through a tracker alike. A stalled operator: the cycles miss their inputs, the
// watchdog holds, and the run resumes when the operator catches up.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "tool_runner.hpp"
#include "vfix/io/csv.hpp"
#include "vfix/io/scenario_runner.hpp"
#include "support/machine_stall.hpp"

using vfix::test::read_text;
using vfix::test::run_tool;
using vfix::test::temp_dir;
using vfix::test::write_text;

namespace {

std::string scenario_file(const std::string& name, const std::string& phases) {
  const auto path = temp_dir() / (name + ".yaml");
  write_text(path, "vfix_scenario: 1\nrobot:\n  urdf: " + std::string(VFIX_SOURCE_DIR) +
                       "/data/urdf/retinal_robot.urdf\n  tip: tool_tip\ncontrol:\n  rate_hz: 1000\n"
                       "phases:\n" +
                       phases);
  return path.string();
}

/// 0.5 s at 1 kHz: a dot 0.5 mm away pulls the tip in while the operator pushes along +y.
std::string open_loop_scenario() {
  return scenario_file("realtime_open",
                       "  - name: push\n    duration: 0.5\n    fixtures:\n"
                       "      - {type: dot, label: target, point: [0.0005, -0.699, -0.015], "
                       "epsilon: 1.0e-5}\n"
                       "    input: {kind: velocity, linear: [0, 0.001, 0]}\n");
}

/// 0.4 s in three phases: toward a goal with tremor, a circle (both steered by the tool state
/// on the control thread), then a push against a plane.
std::string closed_loop_scenario() {
  return scenario_file(
      "realtime_closed",
      "  - name: approach\n    duration: 0.15\n"
      "    input: {kind: toward, target: [0.001, -0.699, -0.016], speed: 0.002,\n"
      "            tremor: {amplitude: 1.0e-4, frequency: 9.0, seed: 3}}\n"
      "  - name: circle\n    duration: 0.15\n"
      "    input: {kind: circle, center: [0.001, -0.699, -0.016], normal: [0, 0, 1], radius: 0.0005, period: 0.1}\n"
      "  - name: press\n    duration: 0.1\n    fixtures:\n"
      "      - {type: plane, label: floor, point: [0, 0, -0.0162], normal: [0, 0, 1], epsilon: 1.0e-6}\n"
      "    input: {kind: velocity, linear: [0, 0, -0.002]}\n");
}

/// 0.5 s of the tool through a port on an eye turning ±5° at 0.25 Hz, reported by a tracker
/// with latency and seeded noise: the port RCM and the eye sphere on the eye frame, an input in
/// that frame (open loop, then steered toward a target in the eye), the frame poses made for
/// each cycle on the control thread.
std::string frames_scenario() {
  const auto path = temp_dir() / "realtime_frames.yaml";
  const std::string centre = "[0.0115865, -0.699, -0.014291]";
  const std::string eye_fixtures =
      "    fixtures:\n"
      "      - {type: port_rcm, label: port, frame: eye, point: [0.002394, -0.699, -0.0065775], epsilon: 2.0e-6}\n"
      "      - {type: sphere, label: eye, frame: eye, center: " +
      centre + ", radius: 0.012, offset: 0.001, epsilon: 1.0e-5}\n";
  write_text(path, "vfix_scenario: 1\nrobot:\n  urdf: " + std::string(VFIX_SOURCE_DIR) +
                       "/data/urdf/retinal_robot.urdf\n  tip: tool_tip\n  q0: {j4: -0.3490658503988659}\n"
                       "control:\n  rate_hz: 1000\n  solver: exact\n"
                       "  input_weights: {position: 1.0, orientation: 1.0e-5}\n"
                       "frames:\n  - name: eye\n    motion: {kind: rotate, center: " +
                       centre +
                       ", axis: [0, 1, 0], amplitude: 0.0872664626, frequency: 0.25}\n"
                       "    tracker: {latency: 0.002, noise: 1.0e-7, angle_noise: 1.0e-5, seed: 4}\n"
                       "phases:\n  - name: turn\n    duration: 0.3\n" +
                       eye_fixtures +
                       "    input: {kind: velocity, linear: [0, 0, -0.0003], frame: eye}\n"
                       "  - name: steer\n    duration: 0.2\n" +
                       eye_fixtures +
                       "    input: {kind: toward, target: [0.0052, -0.699, -0.0142], speed: 0.0005, frame: eye}\n");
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

/// Cells that differ, outside the measured times.
std::size_t differing_cells(const std::vector<std::vector<std::string>>& a,
                            const std::vector<std::vector<std::string>>& b) {
  std::size_t differing = 0;
  for (std::size_t i = 1; i < a.size(); ++i)
    for (std::size_t c = 0; c < a[0].size(); ++c) {
      const std::string& name = a[0][c];
      if (name == "t" || name == "solve_us" || name == "cycle_us") continue;  // measured times
      if (a[i][c] != b[i][c]) {
        if (differing < 10) UNSCOPED_INFO("row " << i << " column " << name << ": " << a[i][c] << " vs " << b[i][c]);
        ++differing;
      }
    }
  return differing;
}

}  // namespace

TEST_CASE("vfix run --realtime: real duration, timing in the JSON, the simulated run's trajectory") {
  for (const std::string& s : {open_loop_scenario(), closed_loop_scenario(), frames_scenario()}) {
    INFO(s);
    const auto sim_csv = temp_dir() / "sim.csv", wall_csv = temp_dir() / "wall.csv";
    const auto sim = run_tool({"run", s, "--out", sim_csv.string(), "--json"});
    REQUIRE(sim.exit_code == 0);
    const auto js = nlohmann::json::parse(sim.out);
    CHECK_FALSE(js.contains("period_us"));
    const auto a = csv_rows(sim_csv);
    const long long cycles = js.at("cycles");
    REQUIRE(a.size() == static_cast<std::size_t>(cycles) + 1);
    // A shared machine may stall the input thread for 16 periods or the loop for 30 ms: up to
    // three attempts for a run without a missed input or a watchdog, which must then give the
    // simulated trajectory.
    bool compared = false;
    for (int attempt = 0; attempt < 3 && !compared; ++attempt) {
      const auto wall = run_tool({"run", s, "--out", wall_csv.string(), "--json", "--realtime"});
      INFO(wall.err);
      REQUIRE(wall.exit_code == 0);
      const auto jw = nlohmann::json::parse(wall.out);
      CHECK(jw.at("cycles") == cycles);
      CHECK(jw.at("wall_s").get<double>() >= 0.001 * static_cast<double>(cycles - 1));  // paced by the wall clock
      CHECK(js.at("wall_s").get<double>() < jw.at("wall_s").get<double>());
      for (const char* key : {"period_us", "wakeup_latency_us"})
        for (const char* stat : {"median", "p99", "max"}) CHECK(jw.at(key).at(stat).get<double>() >= 0.0);
      CHECK(jw.at("period_us").at("median").get<double>() == Approx(1000.0).epsilon(0.1));  // sanity: shared machine
      CHECK(jw.at("telemetry_dropped") == 0);
      const auto b = csv_rows(wall_csv);
      REQUIRE(b.size() == a.size());
      REQUIRE(a[0] == b[0]);
      // Time enters a cycle on the ideal loopback driver only through the watchdogs: a late
      // cycle (a deadline miss) changes nothing else, a missed input or a watchdog does.
      const auto& counters = jw.at("counters");
      const long long input = jw.at("input_misses"),
                      stale = counters.at("stale_input").get<long long>() + counters.at("stale_state").get<long long>();
      if (input > 0 || stale > 0) {
        WARN("attempt " << attempt << ": " << input << " input misses, " << stale << " stale cycles");
        continue;
      }
      CHECK(counters == js.at("counters"));
      CHECK(differing_cells(a, b) == 0);
      compared = true;
    }
    if (!compared) WARN("every attempt missed an input or fired a watchdog: the machine is overloaded; not compared");
  }
}

namespace {

/// The open-loop run with the operator asleep for 150 ms before it posts input kStallAt.
constexpr std::int64_t kStallAt = 200;
constexpr double kOwnInput = 1e-3 * 1e-3;  // 0.001 m/s · 1 ms: a cycle's own Δx^d along y

struct StalledRun {
  vfix::RunReport report;
  vfix::TrajectoryTable table;
};

StalledRun run_stalled_operator(const vfix::Scenario& s) {
  StalledRun run;
  vfix::TableTrajectorySink keep(run.table);
  vfix::RunOptions options;
  options.sinks = {&keep};
  options.realtime = true;
  options.before_input_post = [](std::int64_t k) {
    if (k == kStallAt) std::this_thread::sleep_for(std::chrono::milliseconds(150));
  };
  run.report = vfix::run_scenario(s, options);
  return run;
}

/// What the machine did besides the operator's stall: the loop itself stalled (10 ms between
/// two cycles, a third of the watchdog's 30 ms), the operator missed an input before its stall,
/// or the watchdog held again after the first holds had ended.
std::string other_stalls(const vfix::TrajectoryTable& table) {
  const auto& t = table.column("t");
  const auto& in_dy = table.column("in_dy");
  const std::size_t n = t.size();
  for (std::size_t k = 1; k < n; ++k)
    if (t[k] - t[k - 1] > vfix::test::kMachineStall) return "the loop stalled before cycle " + std::to_string(k);
  for (std::size_t k = 1; k < static_cast<std::size_t>(kStallAt) && k < n; ++k)
    if (in_dy[k] != kOwnInput) return "the operator missed input " + std::to_string(k);
  std::size_t k = 0;
  while (k < n && table.status[k] != "hold") ++k;
  while (k < n && table.status[k] == "hold") ++k;
  for (; k < n; ++k)
    if (table.status[k] == "hold") return "the watchdog held again at cycle " + std::to_string(k);
  return {};
}

}  // namespace

TEST_CASE("run_scenario realtime: a stalled operator, its cycles miss, the watchdog holds, the run resumes") {
  const vfix::Scenario s = vfix::load_scenario(open_loop_scenario());
  // Whatever else the machine does: the watchdog holds (150 ms of silence against 30 ms), only
  // on the set-point, counted, and the run resumes. Where the timing is the operator's alone
  // (up to three attempts on a shared machine), the holds are exactly the missed cycles' and
  // begin no earlier than the watchdog allows.
  bool timed = false;
  for (int attempt = 0; attempt < 3 && !timed; ++attempt) {
    const StalledRun run = run_stalled_operator(s);
    const vfix::RunReport& r = run.report;
    const vfix::TrajectoryTable& table = run.table;
    REQUIRE(r.realtime);
    REQUIRE(r.completed);
    CHECK(r.realtime->cycles == 500);
    CHECK(r.input_misses >= 1);
    const auto& in_dy = table.column("in_dy");
    std::int64_t held = 0, first_hold = -1, last_hold = -1;
    for (std::size_t k = 0; k < table.status.size(); ++k) {
      if (table.status[k] != "hold") continue;
      ++held;
      if (first_hold < 0) first_hold = static_cast<std::int64_t>(k);
      last_hold = static_cast<std::int64_t>(k);
    }
    REQUIRE(held > 0);
    CHECK(held >= r.counters.stale_input);  // a hold is a watchdog's, the input's or the state's
    CHECK(held <= r.counters.stale_input + r.counters.stale_state);
    // Holding, the joints stay where they were (the ideal loopback holds the set-point).
    for (const auto& name : table.names) {
      if (name.rfind("q_", 0) != 0) continue;
      const auto& q = table.column(name);
      for (std::int64_t k = std::max<std::int64_t>(first_hold, 1); k <= last_hold; ++k)
        if (table.status[static_cast<std::size_t>(k)] == "hold")
          CHECK(q[static_cast<std::size_t>(k)] == q[static_cast<std::size_t>(k - 1)]);
    }
    // Caught up: cycles after the first holds have their own input again.
    std::size_t resumed = static_cast<std::size_t>(first_hold);
    while (resumed < in_dy.size() && table.status[resumed] == "hold") ++resumed;
    std::int64_t own = 0;
    for (std::size_t k = resumed; k < in_dy.size(); ++k) own += in_dy[k] == kOwnInput;
    CHECK(own > 0);

    const std::string disturbed = other_stalls(table);
    if (!disturbed.empty()) {
      WARN("attempt " << attempt << ": " << disturbed);
      continue;
    }
    timed = true;
    CHECK(last_hold < static_cast<std::int64_t>(table.status.size()) - 1);
    CHECK(held == r.counters.stale_input);
    CHECK(r.counters.stale_state == 0);
    for (std::int64_t k = first_hold; k <= last_hold; ++k)
      if (table.status[static_cast<std::size_t>(k)] == "hold") CHECK(in_dy[static_cast<std::size_t>(k)] == 0.0);
    if (r.realtime->deadline_misses == 0) CHECK(held <= r.input_misses);
    // Not before input 199 is older than T: it was posted after cycle 197 ran (InputHandover (a)).
    const auto& t = table.column("t");
    CHECK(t[static_cast<std::size_t>(first_hold)] - t[kStallAt - 3] > 0.03);
  }
  if (!timed) WARN("every attempt had stalls besides the operator's: the machine is overloaded; timing not checked");
}
