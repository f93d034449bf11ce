// The scenario parser in-process: values land where they belong, and mutated files (a seeded
// byte-level fuzz) are either parsed or refused with a ScenarioError, never anything else.
#include <catch2/catch.hpp>

#include <numbers>
#include <random>
#include <string>

#include "support/seed.hpp"
#include "tool_runner.hpp"
#include "vfix/io/scenario.hpp"

namespace {

std::string urdf() { return std::string(VFIX_SOURCE_DIR) + "/data/urdf/retinal_robot.urdf"; }

std::string full_scenario() {
  return R"(vfix_scenario: 1
robot:
  urdf: )" +
         urdf() + R"(
  base: base_link
  tip: tool_tip
  tool_axis: [0, 0, 2]
  tip_offset: [0, 0, 0.001]
  q0: {j3: 0.01, j4: -0.2}
control:
  rate_hz: 500
  solver: exact
  input_weights: {position: 2.0, orientation: 0.5}
  damping: 1.0e-6
  velocity_scale: 0.5
  step_norm_max: 0.01
  dead_band: 1.0e-9
  input_timeout_s: 0.05
  state_timeout_s: 0.04
driver:
  kind: loopback
  latency_cycles: 3
  lag_s: 0.002
  noise: 1.0e-6
  quantization: 1.0e-7
  seed: 42
  drop_rate: 0.01
  faults:
    - {at: 0.5, kind: stall, duration: 0.1}
    - {at: 0.7, kind: read_error}
phases:
  - name: one
    duration: 0.5031
    fixtures:
      - {type: dot, label: p, point: [1, 2, 3], epsilon: 1.0e-5, facets: [8, 10], form: nonlinear,
         role: soft, weight: 3, conservative: true, recovery_step: 1.0e-6}
      - {type: plane, point: [0, 0, 1], normal: [0, 0, -5], side: on, epsilon: 2.0e-6}
      - {type: sphere, center: [0, 0, 0], radius: 0.012, mode: surface, offset: 0.001, epsilon: 1.0e-5}
      - {type: rcm_cone, apex: [0, 0, 0], axis: [0, 3, 0], half_angle: 0.3, epsilon: 1.0e-5, angle_epsilon: 0.01}
    input:
      kind: circle
      center: [0, 0, 0.01]
      normal: [0, 0, -1]
      radius: 0.002
      period: 4
      tremor: {amplitude: 1.0e-4, frequency: 9, bandwidth: 3, seed: 5}
  - name: two
    duration: 0.5
    fixtures:
      - {type: spin, direction: [1, 1, 0], epsilon: 0.01}
      - {type: direction, direction: [0, 0, -1], epsilon: 0.02, facets: [16]}
      - {type: line, point: [0, 0, 0], direction: [1, 0, 0], epsilon: 1.0e-5}
      - {type: port_rcm, point: [0, 0, 0.01], epsilon: 2.0e-5}
    input: {kind: toward, target: [0.001, 0, 0], speed: 0.002}
)";
}

}  // namespace

TEST_CASE("scenario parser: every value lands in its field") {
  const vfix::Scenario s = vfix::parse_scenario(full_scenario(), "full.yaml", "/tmp");
  CHECK(s.robot.urdf == urdf());
  CHECK(s.robot.base == "base_link");
  CHECK(s.robot.tool_axis.isApprox(vfix::Vec3::UnitZ()));
  CHECK(s.robot.tip_offset.z() == 0.001);
  REQUIRE(s.robot.q0.size() == 2);
  CHECK(s.robot.q0[1].first == "j4");
  CHECK(s.robot.q0[1].second == -0.2);
  CHECK(s.control.rate_hz == 500);
  CHECK(s.control.solver == vfix::SolveMode::exact);
  CHECK(s.control.position_weight == 2.0);
  CHECK(s.control.orientation_weight == 0.5);
  CHECK(s.control.damping == 1e-6);
  CHECK(s.control.velocity_scale == 0.5);
  CHECK(s.control.step_norm_max == 0.01);
  CHECK(s.control.dead_band == 1e-9);
  CHECK(s.control.input_timeout_s == 0.05);
  CHECK(s.control.state_timeout_s == 0.04);
  const auto& d = s.driver.loopback;
  CHECK(d.latency_cycles == 3);
  CHECK(d.lag_s == 0.002);
  CHECK(d.noise == 1e-6);
  CHECK(d.quantization == 1e-7);
  CHECK(d.seed == 42);
  CHECK(d.drop_rate == 0.01);
  REQUIRE(d.faults.size() == 2);
  CHECK(d.faults[0].kind == vfix::FaultKind::stall);
  CHECK(d.faults[0].duration == 0.1);
  CHECK(d.faults[1].kind == vfix::FaultKind::read_error);
  CHECK(d.faults[1].at == 0.7);

  REQUIRE(s.phases.size() == 2);
  const auto& p = s.phases[0];
  CHECK(p.cycles == 252);  // round(0.5031 s · 500 Hz)
  CHECK(s.total_cycles() == 502);
  REQUIRE(p.fixtures.size() == 4);
  const auto& dot = p.fixtures[0];
  CHECK(dot.options.label == "p");
  CHECK(dot.point == vfix::Vec3(1, 2, 3));
  CHECK(dot.options.facets_n == 8);
  CHECK(dot.options.facets_m == 10);
  CHECK(dot.options.form == vfix::FixtureForm::nonlinear);
  CHECK(dot.options.role == vfix::FixtureRole::soft);
  CHECK(dot.options.weight == 3.0);
  CHECK(dot.options.conservative);
  CHECK(dot.options.recovery_step == 1e-6);
  const auto& plane = p.fixtures[1];
  CHECK(plane.options.label == "plane");
  CHECK(plane.side == vfix::PlaneSide::on);
  CHECK(plane.normal.isApprox(-vfix::Vec3::UnitZ()));
  const auto& sphere = p.fixtures[2];
  CHECK(sphere.mode == vfix::SphereMode::surface);
  CHECK(sphere.offset == 0.001);
  CHECK(sphere.radius == 0.012);
  const auto& cone = p.fixtures[3];
  CHECK(cone.axis.isApprox(vfix::Vec3::UnitY()));
  CHECK(cone.half_angle == 0.3);
  CHECK(cone.angle_epsilon == 0.01);
  CHECK(p.input.kind == vfix::InputKind::circle);
  CHECK(p.input.radius == 0.002);
  CHECK(p.input.period == 4.0);
  CHECK(p.input.normal.isApprox(-vfix::Vec3::UnitZ()));
  REQUIRE(p.input.tremor.has_value());
  CHECK(p.input.tremor->amplitude == 1e-4);
  CHECK(p.input.tremor->frequency == 9.0);
  CHECK(p.input.tremor->bandwidth == 3.0);
  CHECK(p.input.tremor->seed == 5);

  const auto& q = s.phases[1];
  CHECK(q.fixtures[0].type == vfix::FixtureType::spin);
  CHECK(q.fixtures[0].direction.isApprox(vfix::Vec3(1, 1, 0).normalized()));
  CHECK(q.fixtures[1].options.facets_n == 16);
  CHECK(q.fixtures[3].type == vfix::FixtureType::port_rcm);
  CHECK(q.input.kind == vfix::InputKind::toward);
  CHECK(q.input.speed == 0.002);
  CHECK(!q.input.tremor.has_value());

  // Defaults where keys are absent.
  const vfix::Scenario m = vfix::parse_scenario(
      "vfix_scenario: 1\nrobot: {urdf: " + urdf() + ", tip: tool_tip}\nphases: [{name: a, duration: 1}]\n", "min.yaml",
      "/tmp");
  CHECK(m.control.rate_hz == 1000);
  CHECK(m.control.solver == vfix::SolveMode::linear);
  CHECK(m.control.orientation_weight == 0.01);
  CHECK(m.driver.loopback.latency_cycles == 0);
  CHECK(m.driver.loopback.faults.empty());
  CHECK(m.phases[0].input.kind == vfix::InputKind::hold);
  CHECK(m.phases[0].fixtures.empty());
  CHECK(m.phases[0].cycles == 1000);

  // Every spec builds its fixture, and the run's configuration follows the file.
  for (const auto& ph : s.phases)
    for (const auto& f : ph.fixtures) {
      const auto fx = vfix::make_fixture(s, f);
      CHECK(fx->type_name() == vfix::to_string(f.type));
      CHECK(fx->label() == f.options.label);
    }
  const auto cfg = vfix::make_cycle_config(s);
  CHECK(cfg.dt == Approx(0.002));
  CHECK(cfg.mode == vfix::SolveMode::exact);
  CHECK(cfg.tip_point.z() == 0.001);
  const auto cs = vfix::make_controller_settings(s);
  CHECK(cs.period_s == Approx(0.002));
  CHECK(cs.state_timeout_s == 0.04);
}

TEST_CASE("scenario parser: seeded mutations are parsed or refused with a ScenarioError") {
  const std::string base = full_scenario();
  std::mt19937_64 rng(vfix::test::seed());
  const int n = vfix::test::count(400);
  const std::string alphabet = " \n:-[]{},.#'\"0123456789eE+naifNI\t&*!|>%@`";
  int refused = 0, parsed = 0;
  for (int i = 0; i < n; ++i) {
    std::string text = base;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = rng() % text.size();
      switch (rng() % 3) {
        case 0:
          text[at] = alphabet[rng() % alphabet.size()];
          break;  // replace
        case 1:
          text.erase(at, 1 + rng() % 8);
          break;  // delete
        default:
          text.insert(at, 1, alphabet[rng() % alphabet.size()]);
          break;  // insert
      }
    }
    try {
      (void)vfix::parse_scenario(text, "fuzz.yaml", "/tmp");
      ++parsed;
    } catch (const vfix::ScenarioError& e) {
      const std::string msg = e.what();
      INFO(msg);
      CHECK(msg.rfind("fuzz.yaml: ", 0) == 0);
      CHECK(msg.find('\n') == std::string::npos);
      ++refused;
    }
    // Any other exception escapes and fails the test.
  }
  CHECK(refused > n / 4);  // the mutations do break files
  CHECK(parsed + refused == n);
}

TEST_CASE("scenario: control.solver takes the C++ names and the first spellings as aliases") {
  const std::pair<const char*, vfix::SolveMode> names[] = {{"linear", vfix::SolveMode::linear},
                                                           {"qp", vfix::SolveMode::linear},
                                                           {"nonlinear", vfix::SolveMode::nonlinear},
                                                           {"nlopt", vfix::SolveMode::nonlinear},
                                                           {"exact", vfix::SolveMode::exact}};
  for (const auto& [name, mode] : names) {
    INFO(name);
    const vfix::Scenario s = vfix::parse_scenario("vfix_scenario: 1\nrobot: {urdf: " + urdf() +
                                                      ", tip: tool_tip}\ncontrol: {solver: " + name +
                                                      "}\nphases: [{name: a, duration: 1}]\n",
                                                  "s.yaml", "/tmp");
    CHECK(s.control.solver == mode);
  }
}

TEST_CASE("scenario: frames: each kind lands in its fields, frame: names a defined frame") {
  const auto poses = vfix::test::temp_dir() / "eye_poses.csv";
  vfix::test::write_text(poses, "t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n1,0.001,0,0,0,0,0,1.5\n");
  const std::string head = "vfix_scenario: 1\nrobot: {urdf: " + urdf() + ", tip: tool_tip}\n";
  const std::string frames =
      "frames:\n"
      "  - {name: eye, motion: {kind: rotate, center: [1, 2, 3], axis: [0, 2, 0], amplitude: 0.087, frequency: 0.25},\n"
      "     tracker: {latency: 0.01, noise: 2.0e-6, seed: 3}}\n"
      "  - {name: lung, motion: {kind: translate, direction: [0, 0, 1], amplitude: 0.002, frequency: 0.2, phase: 1}}\n"
      "  - {name: table, motion: {kind: fixed, translation: [0.1, 0, 0], rpy: [0, 0, 0.5]}}\n"
      "  - {name: rec, motion: {kind: file, path: " +
      poses.string() + "}}\n";
  const std::string phases =
      "phases:\n  - name: a\n    duration: 1\n"
      "    fixtures: [{type: dot, frame: eye, point: [0, 0, 0], epsilon: 1.0e-5}, {type: plane, point: [0, 0, 0],"
      " normal: [0, 0, 1], epsilon: 1.0e-6}]\n"
      "    input: {kind: hold, frame: lung}\n";
  const vfix::Scenario s = vfix::parse_scenario(head + frames + phases, "s.yaml", "/tmp");
  REQUIRE(s.frames.size() == 4);
  CHECK(s.frames[0].motion.kind == vfix::FrameMotionKind::rotate);
  CHECK(s.frames[0].motion.center == vfix::Vec3(1, 2, 3));
  CHECK(s.frames[0].motion.axis == vfix::Vec3(0, 1, 0));
  CHECK(s.frames[0].tracker.latency_s == 0.01);
  CHECK(s.frames[0].tracker.seed == 3);
  CHECK(s.frames[1].motion.phase == 1.0);
  CHECK(s.frames[2].motion.rpy == vfix::Vec3(0, 0, 0.5));
  REQUIRE(s.frames[3].motion.poses.size() == 2);
  CHECK(s.frames[3].motion.poses[1].linear().isApprox(
      Eigen::AngleAxisd(std::numbers::pi, vfix::Vec3::UnitZ()).toRotationMatrix()));  // qz = 1.5: normalized
  CHECK(s.phases[0].fixtures[0].frame == "eye");
  CHECK(s.phases[0].fixtures[1].frame.empty());
  CHECK(s.phases[0].input_frame == "lung");
  CHECK(vfix::make_frame_setup(s, s.phases[0]).fixture_frames == std::vector<int>{0, vfix::kBaseFrame});

  auto refused = [&](const std::string& yaml) {
    try {
      vfix::parse_scenario(yaml, "s.yaml", "/tmp");
    } catch (const vfix::ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  CHECK(refused(head + frames +
                "phases:\n  - {name: a, duration: 1, fixtures: [{type: dot, frame: iris, point: [0, 0, 0],"
                " epsilon: 1.0e-5}]}\n") ==
        "s.yaml: phases[0].fixtures[0].frame: expected a frame of frames: (eye, lung, table, rec), got 'iris'");
  CHECK(refused(head + "phases:\n  - {name: a, duration: 1, input: {kind: hold, frame: eye}}\n") ==
        "s.yaml: phases[0].input.frame: expected a frame of frames: (none defined), got 'eye'");
  CHECK(refused(head +
                "frames:\n  - {name: eye, motion: {kind: rotate, axis: [0, 0, 1], amplitude: 1, frequency: 1}}\n" +
                phases)
            .find("frames[0].motion.center") != std::string::npos);
  CHECK(refused(head + "frames:\n  - {name: eye, motion: {kind: fixed}}\n  - {name: eye, motion: {kind: fixed}}\n" +
                phases)
            .find("duplicate frame name 'eye'") != std::string::npos);
}
