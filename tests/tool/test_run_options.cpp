// The options of `vfix run` and the command line around it: each option's exit code and
// output, the named conflicts, the failure dumps that `vfix qp` replays, unit-slip warnings.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "tool_runner.hpp"
#include "vfix/io/csv.hpp"

using vfix::test::read_text;
using vfix::test::run_tool;
using vfix::test::temp_dir;
using vfix::test::write_text;

namespace {

std::string urdf() { return std::string(VFIX_SOURCE_DIR) + "/data/urdf/retinal_robot.urdf"; }

/// A dot at the start tip and a floor 3 mm above it that must be reached: they cannot both
/// hold, so every cycle but the first ones is infeasible with the conflict vein+floor.
std::string conflict_scenario(const std::string& extra_phase_keys = "") {
  const auto path = temp_dir() / "conflict.yaml";
  write_text(path, "vfix_scenario: 1\nrobot:\n  urdf: " + urdf() +
                       "\n  tip: tool_tip\n  q0: {j1: 0.643501109, j2: -0.643501109}\nphases:\n  - name: stuck\n    "
                       "duration: 0.5\n" +
                       extra_phase_keys +
                       "    fixtures:\n"
                       "      - {type: dot, label: vein, point: [0.12, -0.659, -0.015], epsilon: 1.0e-5}\n"
                       "      - {type: plane, label: floor, point: [0.12, -0.659, -0.018], normal: [0, 0, 1], "
                       "epsilon: 1.0e-6}\n    input: {kind: hold}\n");
  return path.string();
}

std::string dot_scenario() { return std::string(VFIX_SOURCE_DIR) + "/data/scenarios/dot.yaml"; }

/// The CSV as records (RFC 4180), header first.
std::vector<std::vector<std::string>> read_csv(const std::filesystem::path& p) {
  std::vector<std::vector<std::string>> rows;
  for (const std::string& line : [&] {
         std::vector<std::string> lines;
         std::string text = read_text(p), cur;
         for (char c : text) {
           if (c == '\n')
             lines.push_back(cur), cur.clear();
           else
             cur += c;
         }
         return lines;
       }())
    rows.push_back(vfix::split_csv_record(line));
  return rows;
}

std::size_t column(const std::vector<std::string>& header, const std::string& name) {
  const auto it = std::find(header.begin(), header.end(), name);
  REQUIRE(it != header.end());
  return static_cast<std::size_t>(it - header.begin());
}

}  // namespace

TEST_CASE("vfix run: a conflict is named in the CSV, the JSON and the summary, ok and --strict") {
  const std::string s = conflict_scenario();
  const auto csv = temp_dir() / "conflict.csv";
  const auto r = run_tool({"run", s, "--out", csv.string(), "--json"});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);  // completed: holds are the safe answer
  const auto j = nlohmann::json::parse(r.out);
  const auto& phase = j.at("phases").at(0);
  const long long infeasible = phase.at("status_counts").at("infeasible");
  CHECK(infeasible > 400);
  CHECK(phase.at("conflicts") == nlohmann::json({{"vein+floor", infeasible}}));
  CHECK(j.at("held_cycles") == infeasible);
  CHECK(j.at("ok") == true);

  const auto rows = read_csv(csv);
  const std::size_t status = column(rows[0], "status"), conflict = column(rows[0], "conflict");
  long long named = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    REQUIRE(rows[i].size() == rows[0].size());
    CHECK((rows[i][conflict] == "vein+floor") == (rows[i][status] == "infeasible"));
    named += rows[i][conflict] == "vein+floor";
  }
  CHECK(named == infeasible);

  const auto text = run_tool({"run", s});
  CHECK(text.out.find("conflicts: vein+floor " + std::to_string(infeasible)) != std::string::npos);
  CHECK(text.out.find("ok: yes") != std::string::npos);

  const auto strict = run_tool({"run", s, "--strict", "--quiet"});
  CHECK(strict.exit_code == 1);
  CHECK(strict.out.empty());
  CHECK(strict.err.find("--strict: " + std::to_string(infeasible) + " cycles held") != std::string::npos);
  CHECK(run_tool({"run", dot_scenario(), "--strict", "--quiet"}).exit_code == 0);
}

TEST_CASE("vfix run --dump-failures: every failing cycle's QP, replayed by vfix qp") {
  const auto dir = temp_dir() / "dumps";
  const auto r = run_tool({"run", conflict_scenario(), "--json", "--dump-failures", dir.string()});
  REQUIRE(r.exit_code == 0);
  const long long failures = nlohmann::json::parse(r.out).at("counters").at("failures");
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files.push_back(e.path());
  CHECK(static_cast<long long>(files.size()) == failures);
  CHECK(r.err.find(std::to_string(failures) + " failing cycles written") != std::string::npos);
  REQUIRE(!files.empty());
  for (std::size_t i = 0; i < files.size(); i += files.size() / 5 + 1) {
    const auto dump = nlohmann::json::parse(read_text(files[i]));
    CHECK(dump.at("comment").at("status") == "infeasible");
    CHECK(dump.at("comment").at("conflicting") == nlohmann::json({0, 1}));
    const auto replay = run_tool({"qp", files[i].string()});
    INFO(files[i] << "\n" << replay.err);
    REQUIRE(replay.exit_code == 0);
    CHECK(nlohmann::json::parse(replay.out).at("status") == dump.at("comment").at("qp_status"));
  }
}

TEST_CASE("vfix run --every N writes cycles 0, N, 2N, ..., the summary still covers all") {
  const auto all = temp_dir() / "every1.csv", some = temp_dir() / "every7.csv";
  REQUIRE(run_tool({"run", dot_scenario(), "--out", all.string(), "--quiet"}).exit_code == 0);
  const auto r = run_tool({"run", dot_scenario(), "--out", some.string(), "--every", "7", "--json"});
  REQUIRE(r.exit_code == 0);
  CHECK(nlohmann::json::parse(r.out).at("cycles") == 4500);
  const auto a = read_csv(all), b = read_csv(some);
  REQUIRE(b.size() == 1 + (4500 + 6) / 7);
  const std::size_t cycle = column(a[0], "cycle"), tip = column(a[0], "tip_z");
  for (std::size_t i = 1; i < b.size(); ++i) {
    CHECK(b[i][cycle] == std::to_string(7 * (i - 1)));
    CHECK(b[i][tip] == a[1 + 7 * (i - 1)][tip]);
  }
  CHECK(run_tool({"run", dot_scenario(), "--every", "0"}).err ==
        "vfix run: --every: expected an integer in [1, 1000000000], got '0'\n");
}

TEST_CASE("vfix run: --quiet --json prints only the JSON, a note without --out, --progress") {
  const auto quiet = run_tool({"run", dot_scenario(), "--quiet", "--json"});
  CHECK(quiet.exit_code == 0);
  CHECK(quiet.err.empty());
  CHECK(nlohmann::json::parse(quiet.out).at("ok") == true);  // the whole stdout is one JSON object

  const auto text = run_tool({"run", dot_scenario()});
  CHECK(text.err == "vfix run: note: no --out given, the trajectory is not written\n");
  CHECK(run_tool({"run", dot_scenario(), "--quiet"}).out.empty());

  const auto progress = run_tool({"run", dot_scenario(), "--json", "--progress"});
  CHECK(progress.exit_code == 0);
  CHECK(progress.err.find("] 100%  done") != std::string::npos);
  CHECK(progress.err.find("converge") != std::string::npos);  // the first phase is named while it runs
  CHECK(nlohmann::json::parse(progress.out).at("cycles") == 4500);
}

TEST_CASE("vfix: --version, <command> --help and unknown options") {
  const auto v = run_tool({"--version"});
  CHECK(v.exit_code == 0);
  CHECK(v.out.rfind("vfix ", 0) == 0);
  for (const char* cmd : {"info", "fk", "run", "qp"}) {
    INFO(cmd);
    const auto h = run_tool({cmd, "--help"});
    CHECK(h.exit_code == 0);
    CHECK(h.out.rfind(std::string("usage: vfix ") + cmd, 0) == 0);
    CHECK(h.out.find("--help") != std::string::npos);
  }
  const auto run_help = run_tool({"run", "--help"}).out;
  for (const char* option :
       {"--out", "--html", "--json", "--quiet", "--every", "--progress", "--strict", "--dump-failures", "--realtime"})
    CHECK(run_help.find(option) != std::string::npos);
  const auto bad = run_tool({"run", dot_scenario(), "--fast"});
  CHECK(bad.exit_code == 2);
  CHECK(bad.err.rfind("vfix run: unknown option --fast (options of vfix run: --out, --html, --json", 0) == 0);
  const auto dash = run_tool({"info", "robot.urdf", "-x"});
  CHECK(dash.exit_code == 2);
  CHECK(dash.err.rfind("vfix info: unknown option -x", 0) == 0);
}

TEST_CASE("vfix run: unit slips are warned about, and are errors with --strict", "[regression]") {
  const std::string text = read_text(conflict_scenario());
  auto variant = [&](const std::string& name, const std::string& find, const std::string& replace) {
    std::string t = text;
    t.replace(t.find(find), find.size(), replace);
    const auto path = temp_dir() / name;
    write_text(path, t);
    return path.string();
  };
  const std::string eps = variant("slip_eps.yaml", "epsilon: 1.0e-5", "epsilon: 5");  // metres for millimetres
  const auto r = run_tool({"run", eps, "--quiet"});
  CHECK(r.exit_code == 0);
  CHECK(r.err == "vfix run: warning: " + eps +
                     ": phases[0].fixtures[0].epsilon: 5 m is larger than the robot's reach (about 0.7565 m, a "
                     "tolerance this large never binds); probably millimetres were meant (0.005 m)\n");
  const auto strict = run_tool({"run", eps, "--quiet", "--strict"});
  CHECK(strict.exit_code == 2);
  CHECK(strict.err.find("epsilon: 5 m is larger than the robot's reach") != std::string::npos);

  // With --strict these stop before the first cycle (the hours are never run).
  const std::string hours = variant("slip_hours.yaml", "duration: 0.5", "duration: 7200");
  const auto h = run_tool({"run", hours, "--strict"});
  CHECK(h.exit_code == 2);
  CHECK(h.err == "vfix run: " + hours +
                     ": phases[0].duration: 7200 s is 2 hours; probably milliseconds were meant (7.2 s) (unit slips "
                     "are errors in strict mode)\n");
  const std::string fast =
      variant("slip_speed.yaml", "input: {kind: hold}", "input: {kind: toward, target: [0, 0, 0], speed: 20}");
  const auto f = run_tool({"run", fast, "--strict"});
  CHECK(f.exit_code == 2);
  CHECK(f.err.find("phases[0].input.speed: 20 m/s is beyond what the joints can move the tip at") != std::string::npos);
  CHECK(f.err.find("probably mm/s were meant (0.02 m/s)") != std::string::npos);
}
