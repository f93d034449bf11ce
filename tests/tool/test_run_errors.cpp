// `vfix run` on broken scenarios: every one exits 2 with ONE line on stderr that names the
// file, the key path and what was expected (the CLI contract). A table of mutations of one
// good scenario; the good scenario itself must run (so a case cannot pass by accident).
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "tool_runner.hpp"

using vfix::test::run_tool;

namespace {

std::string urdf() { return std::string(VFIX_SOURCE_DIR) + "/data/urdf/retinal_robot.urdf"; }

std::string base_scenario() {
  return R"(vfix_scenario: 1
robot:
  urdf: )" +
         urdf() + R"(
  tip: tool_tip
  q0: {j1: 0.643501109, j2: -0.643501109, j4: -0.1}
control:
  rate_hz: 1000
  solver: qp
driver:
  kind: loopback
  seed: 3
phases:
  - name: first
    duration: 0.01
    fixtures:
      - type: dot
        label: d
        point: [0.12, -0.659, -0.015]
        epsilon: 1.0e-4
    input:
      kind: hold
  - name: second
    duration: 0.01
    fixtures:
      - type: line
        point: [0.12, -0.659, -0.015]
        direction: [0, 0, 1]
        epsilon: 2.0e-5
    input:
      kind: velocity
      linear: [0, 0, -0.001]
)";
}

struct Case {
  std::string find;     ///< text of the base scenario (must occur exactly once) …
  std::string replace;  ///< … replaced by this
  std::string message;  ///< expected after "<file>: "
};

// Anchors in the base scenario.
const std::string kQ0 = "  q0: {j1: 0.643501109, j2: -0.643501109, j4: -0.1}\n";  // bent: not the stretched q = 0
const std::string kDotEps = "        epsilon: 1.0e-4\n";
const std::string kLineEps = "        epsilon: 2.0e-5\n";
const std::string kLineDir = "        direction: [0, 0, 1]\n";
const std::string kHold = "      kind: hold\n";
const std::string kVelocity = "      kind: velocity\n      linear: [0, 0, -0.001]\n";
const std::string kDriver = "  seed: 3\n";
const std::string kControl = "  solver: qp\n";
const std::string kSecondPhase = "  - name: second\n    duration: 0.01\n";

std::vector<Case> cases() {
  return {
      // the contract's own example
      {kLineEps, "        epsilon: -1\n", "phases[1].fixtures[0].epsilon: expected a positive number, got -1"},
      // wrong types
      {kLineEps, "        epsilon: abc\n", "phases[1].fixtures[0].epsilon: expected a positive number, got abc"},
      {kLineEps, "        epsilon: \"2e-5\"\n",
       "phases[1].fixtures[0].epsilon: expected a positive number, got the string \"2e-5\""},
      {kLineEps, "        epsilon: [1]\n", "phases[1].fixtures[0].epsilon: expected a positive number, got a list"},
      {kLineEps, "        epsilon:\n", "phases[1].fixtures[0].epsilon: expected a positive number, got nothing"},
      {kLineDir, "        direction: [0, 1]\n",
       "phases[1].fixtures[0].direction: expected a list of 3 numbers, got a list of 2"},
      {kLineDir, "        direction: {x: 1}\n",
       "phases[1].fixtures[0].direction: expected a list of 3 numbers, got a map"},
      {kQ0, "  q0: [0, 0]\n", "robot.q0: expected a map, got a list"},
      // NaN / Inf
      {kLineEps, "        epsilon: .nan\n", "phases[1].fixtures[0].epsilon: expected a positive number, got .nan"},
      {kLineEps, "        epsilon: .inf\n", "phases[1].fixtures[0].epsilon: expected a positive number, got .inf"},
      {"        point: [0.12, -0.659, -0.015]\n        direction",
       "        point: [0.12, .nan, -0.015]\n        direction",
       "phases[1].fixtures[0].point[1]: expected a finite number, got .nan"},
      {kVelocity, "      kind: velocity\n      linear: [0, -.inf, 0]\n",
       "phases[1].input.linear[1]: expected a finite number, got -.inf"},
      {kQ0, "  q0: {j1: 0.643501109, j2: -0.643501109, j4: .nan}\n",
       "robot.q0.j4: expected a joint position [m or rad], got .nan"},
      // unknown keys
      {kLineEps, "        epsilonn: 2.0e-5\n", "phases[1].fixtures[0].epsilonn: unknown key (expected one of:"},
      {kDriver, "  seed: 3\n  latency: 2\n", "driver.latency: unknown key"},
      {kControl, "  solver: qp\n  rate: 500\n", "control.rate: unknown key"},
      {"vfix_scenario: 1\n", "vfix_scenario: 1\nextra: 1\n", "extra: unknown key"},
      {kHold, "      kind: hold\n      linear: [0, 0, 1]\n", "phases[0].input.linear: unknown key"},
      {kDotEps, kDotEps + "        direction: [0, 0, 1]\n", "phases[0].fixtures[0].direction: unknown key"},
      {kLineEps, kLineEps + "        facets: [12, 12]\n",
       "phases[1].fixtures[0].facets: expected [n]: one integer in [4, 360], got a list of 2"},
      {kSecondPhase, kSecondPhase + "    fixturez: []\n", "phases[1].fixturez: unknown key"},
      // duplicate keys
      {kLineEps, kLineEps + kLineEps, "phases[1].fixtures[0].epsilon: duplicate key"},
      // missing required keys
      {kLineEps, "", "phases[1].fixtures[0].epsilon: missing required key"},
      {kLineDir, "", "phases[1].fixtures[0].direction: missing required key"},
      {"  tip: tool_tip\n", "", "robot.tip: missing required key"},
      {"vfix_scenario: 1\n", "", "vfix_scenario: missing required key"},
      {"    duration: 0.01\n    fixtures:\n      - type: dot", "    fixtures:\n      - type: dot",
       "phases[0].duration: missing required key"},
      {"      - type: line\n", "      - label: l\n", "phases[1].fixtures[0].type: missing required key"},
      {kHold, "      linear: [0, 0, 1]\n", "phases[0].input.kind: missing required key"},
      {kHold, "      kind: toward\n      target: [0, 0, 0]\n", "phases[0].input.speed: missing required key"},
      // out of range
      {kControl, "  solver: qp\n  velocity_scale: 1.5\n",
       "control.velocity_scale: expected a fraction in (0, 1], got 1.5"},
      {"  rate_hz: 1000\n", "  rate_hz: 0\n", "control.rate_hz: expected a rate in [1, 100000] Hz, got 0"},
      {kDriver, "  seed: 3\n  latency_cycles: -1\n",
       "driver.latency_cycles: expected an integer in [0, 1000] cycles, got -1"},
      {kDriver, "  seed: 3\n  latency_cycles: 1.5\n",
       "driver.latency_cycles: expected an integer in [0, 1000] cycles, got 1.5"},
      {kDriver, "  seed: -3\n", "driver.seed: expected a non-negative integer seed, got -3"},
      {kDriver, "  seed: 3\n  noise: -0.1\n", "driver.noise: expected a non-negative number, got -0.1"},
      {kDriver, "  seed: 3\n  drop_rate: 2\n", "driver.drop_rate: expected a probability in [0, 1], got 2"},
      {kDotEps, kDotEps + "        facets: [2, 12]\n",
       "phases[0].fixtures[0].facets[0]: expected an integer in [3, 360], got 2"},
      {kDotEps, kDotEps + "        facets: [12]\n",
       "phases[0].fixtures[0].facets: expected [n, m]: two integers in [3, 360]"},
      {kDotEps, kDotEps + "        weight: 0\n", "phases[0].fixtures[0].weight: expected a positive number, got 0"},
      {kVelocity, "      kind: hold\n      tremor: {amplitude: 1.5e-4, frequency: 600}\n",
       "phases[1].input.tremor.frequency: expected a frequency in (0, 500) Hz (below half of control.rate_hz), got "
       "600"},
      {kVelocity, "      kind: hold\n      tremor: {amplitude: -1, frequency: 10}\n",
       "phases[1].input.tremor.amplitude: expected a non-negative number, got -1"},
      {kVelocity, "      kind: hold\n      tremor: {frequency: 10}\n",
       "phases[1].input.tremor.amplitude: missing required key"},
      {"  - name: second\n    duration: 0.01\n", "  - name: second\n    duration: 0\n",
       "phases[1].duration: expected a positive number, got 0"},
      {"  - name: second\n    duration: 0.01\n", "  - name: second\n    duration: 0.0001\n",
       "phases[1].duration: expected at least one control cycle"},
      {"vfix_scenario: 1\n", "vfix_scenario: 2\n", "vfix_scenario: expected the format version 1, got 2"},
      {kQ0, "  q0: {j4: 1.0}\n", "robot.q0.j4: expected a value within the joint limits [-0.52, 0.52], got 1"},
      {kQ0, "  q0: {j9: 0.0}\n", "robot.q0.j9: no moving joint of that name on the chain"},
      {kDriver, "  seed: 3\n  faults:\n    - {at: 5.0, kind: drop}\n",
       "driver.faults[0].at: expected a time within the run [0, 0.02) s, got 5"},
      {kDriver, "  seed: 3\n  faults:\n    - {at: 0.005, kind: stall}\n",
       "driver.faults[0].duration: missing required key"},
      {kDriver, "  seed: 3\n  faults:\n    - {at: 0.005, kind: drop, duration: 1}\n",
       "driver.faults[0].duration: only a stall takes a duration"},
      {kDriver, "  seed: 3\n  faults:\n    - {at: 0.005, kind: explode}\n",
       "driver.faults[0].kind: expected one of read_error | write_error | drop | stall, got explode"},
      // wrong choices, names and booleans
      {kControl, "  solver: magic\n",
       "control.solver: expected one of linear | nonlinear | exact | qp | nlopt, got magic"},
      {"      - type: line\n", "      - type: lines\n",
       "phases[1].fixtures[0].type: expected one of dot | direction | line | spin | plane | sphere | rcm_cone | "
       "port_rcm, got lines"},
      {kHold, "      kind: wiggle\n",
       "phases[0].input.kind: expected one of hold | velocity | toward | circle | file, got wiggle"},
      {kDotEps, kDotEps + "        role: medium\n",
       "phases[0].fixtures[0].role: expected one of hard | soft, got medium"},
      {kDotEps, kDotEps + "        form: quadratic\n",
       "phases[0].fixtures[0].form: expected one of linear | nonlinear, got quadratic"},
      {kDotEps, kDotEps + "        conservative: maybe\n",
       "phases[0].fixtures[0].conservative: expected true or false, got maybe"},
      {"        label: d\n", "        label: my dot\n",
       "phases[0].fixtures[0].label: expected a name of letters, digits and '_'"},
      {"  - name: second\n", "  - name: first\n", "phases[1].name: duplicate phase name 'first' (also phases[0])"},
      {"      - type: line\n",
       "      - type: dot\n        label: d\n        point: [0, 0, 0]\n        epsilon: 1.0e-3\n"
       "      - type: dot\n        label: d\n        point: [0, 0, 0]\n        epsilon: 1.0e-3\n      - type: line\n",
       "phases[1].fixtures[1].label: duplicate label 'd' in this phase (also phases[1].fixtures[0])"},
      {"driver:\n  kind: loopback\n", "driver:\n  kind: ethercat\n",
       "driver.kind: expected one of loopback, got ethercat"},
      // fixture-specific ranges
      {"      - type: line\n",
       "      - type: plane\n        point: [0, 0, 0]\n        normal: [0, 0, 1]\n        side: above\n        "
       "epsilon: 1.0e-5\n      - type: line\n",
       "phases[1].fixtures[0].side: expected one of below | on, got above"},
      {"      - type: line\n",
       "      - type: plane\n        point: [0, 0, 0]\n        normal: [0, 0, 1]\n        facets: [12]\n        "
       "epsilon: 1.0e-5\n      - type: line\n",
       "phases[1].fixtures[0].facets: not used by a plane fixture"},
      {"      - type: line\n",
       "      - type: spin\n        direction: [1, 0, 0]\n        epsilon: 2.0\n      - type: line\n",
       "phases[1].fixtures[0].epsilon: expected an angle in (0, π/2] rad, got 2"},
      {"      - type: line\n",
       "      - type: sphere\n        center: [0, 0, 0]\n        radius: 0.012\n        offset: 0.02\n        epsilon: "
       "1.0e-5\n      - type: line\n",
       "phases[1].fixtures[0].offset: expected a depth in [0, radius) = [0, 0.012) m, got 0.02"},
      {"      - type: line\n",
       "      - type: rcm_cone\n        apex: [0, 0, 0]\n        axis: [0, 0, 1]\n        half_angle: 0\n        "
       "angle_epsilon: 0.01\n        epsilon: 1.0e-5\n      - type: line\n",
       "phases[1].fixtures[0].half_angle: expected an angle in (0, π/2] rad, got 0"},
      {kLineDir, "        direction: [0, 0, 0]\n",
       "phases[1].fixtures[0].direction: expected a non-zero direction, got [0, 0, 0]"},
      {kHold,
       "      kind: circle\n      center: [0, 0, 0]\n      normal: [0, 0, 0]\n      radius: 0.001\n      period: 1\n",
       "phases[0].input.normal: expected a non-zero direction, got [0, 0, 0]"},
      // files
      {"  urdf: " + urdf() + "\n", "  urdf: no_such_robot.urdf\n",
       "robot.urdf: file not found: 'no_such_robot.urdf' (resolved against the scenario's folder: '" +
           vfix::test::temp_dir().string() + "/no_such_robot.urdf')"},
      {"  tip: tool_tip\n", "  tip: no_such_link\n", "robot: "},
      {kHold, "      kind: file\n      path: ../no_such_input.csv\n",
       "phases[0].input.path: file not found: '../no_such_input.csv' (resolved against the scenario's folder: '" +
           vfix::test::temp_dir().parent_path().string() + "/no_such_input.csv')"},
      {kHold, "      kind: file\n      path: /no/such_input.csv\n",
       "phases[0].input.path: file not found: '/no/such_input.csv'"},
      // a model that fails validation names the joint
      {"  urdf: " + urdf() + "\n  tip: tool_tip\n" + kQ0,
       "  urdf: " + std::string(VFIX_SOURCE_DIR) + "/tests/data/urdf/lower_above_upper.urdf\n  tip: forearm\n",
       "robot: " + std::string(VFIX_SOURCE_DIR) +
           "/tests/data/urdf/lower_above_upper.urdf: joint 'elbow': lower limit"},
      // YAML itself
      {"    fixtures:\n      - type: dot\n", "    fixtures:\n      - type: dot\n     - ]\n", "invalid YAML at line"},
  };
}

}  // namespace

TEST_CASE("vfix run: the base scenario of the error table runs") {
  const auto path = vfix::test::temp_dir() / "base.yaml";
  vfix::test::write_text(path, base_scenario());
  const auto r = run_tool({"run", path.string(), "--quiet"});
  INFO(r.err);
  CHECK(r.exit_code == 0);
  CHECK(r.err.empty());
}

TEST_CASE("vfix run: every broken scenario gives exit 2 and one line naming file, key and expectation") {
  const auto all = cases();
  int index = 0;
  for (const auto& c : all) {
    std::string text = base_scenario();
    const auto at = text.find(c.find);
    INFO("case " << index << ": replace '" << c.find << "'");
    REQUIRE(at != std::string::npos);
    REQUIRE(text.find(c.find, at + 1) == std::string::npos);  // the anchor is unique
    text.replace(at, c.find.size(), c.replace);
    const auto path = vfix::test::temp_dir() / ("broken_" + std::to_string(index++) + ".yaml");
    vfix::test::write_text(path, text);
    const auto r = run_tool({"run", path.string(), "--quiet"});
    INFO("stderr: " << r.err);
    CHECK(r.exit_code == 2);
    CHECK(r.out.empty());
    const std::string expected = "vfix run: " + path.string() + ": " + c.message;
    CHECK(r.err.rfind(expected, 0) == 0);
    // exactly one line
    CHECK(!r.err.empty());
    CHECK(r.err.find('\n') == r.err.size() - 1);
  }
}

TEST_CASE("vfix run: bad files and arguments") {
  SECTION("missing scenario file") {
    const auto r = run_tool({"run", "/no/such/scenario.yaml"});
    CHECK(r.exit_code == 2);
    CHECK(r.err.rfind("vfix run: /no/such/scenario.yaml: cannot read the file", 0) == 0);
  }
  SECTION("top level is not a map") {
    const auto path = vfix::test::temp_dir() / "list.yaml";
    vfix::test::write_text(path, "- 1\n- 2\n");
    const auto r = run_tool({"run", path.string()});
    CHECK(r.exit_code == 2);
    CHECK(r.err.find(path.string() + ": expected a scenario") != std::string::npos);
  }
  SECTION("empty file") {
    const auto path = vfix::test::temp_dir() / "empty.yaml";
    vfix::test::write_text(path, "");
    const auto r = run_tool({"run", path.string()});
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("got nothing") != std::string::npos);
  }
  SECTION("bad increments CSV names the CSV line and column") {
    const auto csv = vfix::test::temp_dir() / "bad_input.csv";
    vfix::test::write_text(csv, "dx,dy,dz,rx,ry,rz\n0,0,0,0,0,0\n0,0,x,0,0,0\n");
    std::string text = base_scenario();
    const auto at = text.find(kHold);
    text.replace(at, kHold.size(), "      kind: file\n      path: bad_input.csv\n");
    const auto path = vfix::test::temp_dir() / "bad_csv.yaml";
    vfix::test::write_text(path, text);
    const auto r = run_tool({"run", path.string()});
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("phases[0].input.path: " + csv.string() +
                     ": line 3, column 'dz': expected a finite number, got 'x'") != std::string::npos);
  }
  SECTION("no phases") {
    std::string text = base_scenario();
    text = text.substr(0, text.find("phases:")) + "phases: []\n";
    const auto path = vfix::test::temp_dir() / "no_phases.yaml";
    vfix::test::write_text(path, text);
    const auto r = run_tool({"run", path.string()});
    CHECK(r.exit_code == 2);
    CHECK(r.err == "vfix run: " + path.string() + ": phases: expected a non-empty list of phases, got an empty list\n");
  }
  SECTION("unwritable --out") {
    const auto path = vfix::test::temp_dir() / "base_for_out.yaml";
    vfix::test::write_text(path, base_scenario());
    const auto r = run_tool({"run", path.string(), "--out", "/no/such/dir/traj.csv"});
    CHECK(r.exit_code == 2);
    CHECK(r.err == "vfix run: --out: cannot write '/no/such/dir/traj.csv'\n");
  }
  SECTION("no scenario, two scenarios, unknown option") {
    CHECK(run_tool({"run"}).exit_code == 2);
    CHECK(run_tool({"run", "a.yaml", "b.yaml"}).exit_code == 2);
    CHECK(run_tool({"run", "a.yaml", "--fast"}).exit_code == 2);
  }
}
