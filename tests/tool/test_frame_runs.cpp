// Runs on a turning eye: the tracking figures of an input given in the eye frame compare it
// with the tip's motion relative to the eye, and the summary of a run whose eye is seen through
// a late tracker says which fixture went how far past its bound and that the residuals are
// measured against the true eye; the frames a real-time run makes on its control thread cost no
// allocation. Oracle: the tip and frame columns of the trajectory, turned
// into the eye's coordinates here, not the runner's frame code.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "../../src/io/frame_track.hpp"
#include "support/alloc_counter.hpp"
#include "tool_runner.hpp"
#include "vfix/io/scenario_runner.hpp"

using vfix::Vec3;
using vfix::test::run_tool;
using vfix::test::temp_dir;
using vfix::test::write_text;

namespace {

constexpr const char* kCentre = "[0.0115865, -0.699, -0.014291]";  // 12 mm from the port, 30° off the shaft
constexpr const char* kTip0 = "[0.005130302149901016, -0.6990000000000001, -0.014095389311782808]";  // FK at q0

/// The retinal robot through a port on an eye turning ±5° at 0.25 Hz about y through its centre
/// (`tracker` a tracker: line or empty); one phase of `seconds` with `fixtures` and `input`.
std::string eye_scenario(const std::string& name, const std::string& tracker, double seconds,
                         const std::string& fixtures, const std::string& input) {
  const auto path = temp_dir() / (name + ".yaml");
  write_text(path, "vfix_scenario: 1\nrobot:\n  urdf: " + std::string(VFIX_SOURCE_DIR) +
                       "/data/urdf/retinal_robot.urdf\n  tip: tool_tip\n  q0: {j4: -0.3490658503988659}\n"
                       "control:\n  rate_hz: 1000\n  solver: exact\n"
                       "  input_weights: {position: 1.0, orientation: 1.0e-8}\n"
                       "frames:\n  - name: eye\n    motion: {kind: rotate, center: " +
                       std::string(kCentre) + ", axis: [0, 1, 0], amplitude: 0.0872664626, frequency: 0.25}\n" +
                       tracker + "phases:\n  - name: turn\n    duration: " + std::to_string(seconds) +
                       "\n    fixtures:\n" + fixtures + "    input: " + input + "\n");
  return path.string();
}

/// The tip of trajectory row k in the eye's coordinates, from the row's tip and frame columns.
Vec3 tip_in_eye(const vfix::TrajectoryTable& t, std::size_t k) {
  const auto c = [&](const char* name) { return t.column(name)[k]; };
  const Eigen::Quaterniond q(c("frame_eye_qw"), c("frame_eye_qx"), c("frame_eye_qy"), c("frame_eye_qz"));
  const Vec3 origin(c("frame_eye_x"), c("frame_eye_y"), c("frame_eye_z")), tip(c("tip_x"), c("tip_y"), c("tip_z"));
  return q.toRotationMatrix().transpose() * (tip - origin);
}

Vec3 row_vec(const vfix::TrajectoryTable& t, const std::string& prefix, std::size_t k) {
  return {t.column(prefix + "x")[k], t.column(prefix + "y")[k], t.column(prefix + "z")[k]};
}

}  // namespace

TEST_CASE("an input in a turning eye's frame is tracked in that frame") {
  const std::string fixtures =
      "      - {type: port_rcm, label: port, frame: eye, point: [0.002394, -0.699, -0.0065775], epsilon: 2.0e-6}\n"
      "      - {type: sphere, label: eye, frame: eye, center: " +
      std::string(kCentre) + ", radius: 0.012, offset: 0.001, epsilon: 1.0e-5}\n";
  const vfix::Scenario s = vfix::load_scenario(
      // 0.3 mm/s across the shaft in the plane the eye turns in (shaft × y), in the eye's coordinates
      eye_scenario("eye_tracking", "", 1.0, fixtures,
                   "{kind: velocity, linear: [0.00028190779, 0, 0.00010260604], frame: eye}"));
  vfix::TrajectoryTable t;
  vfix::TableTrajectorySink keep(t);
  vfix::RunOptions options;
  options.sinks = {&keep};
  const vfix::RunReport r = vfix::run_scenario(s, options);
  REQUIRE(r.ok());
  const vfix::TrackingReport& tracking = r.phases.at(0).tracking;
  INFO("ratio " << tracking.ratio());
  CHECK(tracking.ratio() >= 0.95);
  CHECK(tracking.ratio() <= 1.05);

  // The oracle: the tip's motion relative to the eye, along the asked motion, from the rows.
  double asked = 0.0, in_eye = 0.0, in_base = 0.0;
  for (std::size_t k = 1; k < t.column("cycle").size(); ++k) {
    const Vec3 in = row_vec(t, "in_d", k), moved = tip_in_eye(t, k) - tip_in_eye(t, k - 1);
    REQUIRE((row_vec(t, "achieved_d", k) - moved).norm() <= 1e-12);  // the CSV's achieved: in the eye too
    asked += in.norm();
    in_eye += moved.dot(in) / in.norm();
    in_base += (row_vec(t, "tip_", k) - row_vec(t, "tip_", k - 1)).dot(in) / in.norm();
  }
  CHECK(in_eye / asked == Approx(tracking.ratio()).epsilon(0.01));
  // In the base the eye's own turn dominates: the ratio of a base comparison is far off.
  INFO("base ratio " << in_base / asked);
  CHECK(std::abs(in_base / asked - 1.0) > 0.3);
}

TEST_CASE("the summary of a run through a late tracker names the fixture, its excess and the tracker") {
  const std::string hold =
      "      - {type: dot, label: hold, frame: eye, point: " + std::string(kTip0) + ", epsilon: 5.0e-6}\n";
  const std::string late = "    tracker: {latency: 0.02, noise: 1.0e-7, seed: 2}\n";
  const std::string path = eye_scenario("eye_late", late, 1.0, hold, "{kind: hold, frame: eye}");
  const auto csv = temp_dir() / "eye_late.csv";
  const auto text = run_tool({"run", path, "--out", csv.string()});
  const auto json = run_tool({"run", path, "--json"});
  REQUIRE(text.exit_code == 0);
  REQUIRE(json.exit_code == 0);
  const auto j = nlohmann::json::parse(json.out);
  CHECK_FALSE(j.at("ok").get<bool>());
  const auto& phase = j.at("phases").at(0);
  const long long violations = phase.at("violations").at("hold");
  CHECK(violations > 0);
  CHECK(violations == phase.at("hard_violations").get<long long>());
  const auto& frame = j.at("frames").at(0);
  CHECK(frame.at("name") == "eye");
  CHECK(frame.at("tracked").get<bool>());
  CHECK(frame.at("tracker").at("latency").get<double>() == 0.02);

  // The largest excess from the rows, against the true eye: |tip in eye − point| − ε.
  const vfix::Scenario s = vfix::load_scenario(path);
  vfix::TrajectoryTable t;
  vfix::TableTrajectorySink keep(t);
  vfix::RunOptions options;
  options.sinks = {&keep};
  vfix::run_scenario(s, options);
  const Vec3 point(0.005130302149901016, -0.6990000000000001, -0.014095389311782808);
  double worst = -1.0;
  for (std::size_t k = 0; k < t.column("cycle").size(); ++k)
    worst = std::max(worst, (tip_in_eye(t, k) - point).norm() - 5e-6);
  const double reported = phase.at("max_residual").at("hold");
  CHECK(reported == Approx(worst).margin(1e-12));
  CHECK(worst > 5e-6);  // the 20 ms lag leaves the tip well past the hold

  char excess[64];
  std::snprintf(excess, sizeof excess, "%.4g µm", reported * 1e6);
  INFO(text.out);
  CHECK(text.out.find("  turn: hold (dot, in frame eye) up to " + std::string(excess) + " past its ε of 5 µm,") !=
        std::string::npos);
  CHECK(text.out.find("worse than before in " + std::to_string(violations) + " cycles") != std::string::npos);
  CHECK(text.out.find("frame eye: the cycle was given a tracker's pose (latency 20 ms") != std::string::npos);
  CHECK(text.out.find("their residuals are measured against the true frame") != std::string::npos);
  CHECK(text.out.find("ok: no (a hard fixture went past its allowance and got worse in " + std::to_string(violations) +
                      " cycles (hold in turn)") != std::string::npos);

  // Without the tracker the same hold keeps: the excess was the tracker's.
  const auto ideal = run_tool({"run", eye_scenario("eye_ideal", "", 1.0, hold, "{kind: hold, frame: eye}"), "--json"});
  REQUIRE(ideal.exit_code == 0);
  const auto ji = nlohmann::json::parse(ideal.out);
  CHECK(ji.at("ok").get<bool>());
  CHECK_FALSE(ji.at("frames").at(0).at("tracked").get<bool>());
  CHECK(ji.at("phases").at(0).at("violations").at("hold") == 0);
}

TEST_CASE(
    "the frames of a cycle, tracker included, are made without an allocation (the real-time run's control thread)") {
  if (!vfix::test::allocation_counting_enabled()) return;
  const std::string hold =
      "      - {type: dot, label: hold, frame: eye, point: " + std::string(kTip0) + ", epsilon: 5.0e-6}\n";
  const vfix::Scenario s = vfix::load_scenario(
      eye_scenario("eye_alloc", "    tracker: {latency: 0.005, noise: 1.0e-6, angle_noise: 1.0e-4, seed: 3}\n", 1.0,
                   hold, "{kind: hold, frame: eye}"));
  const vfix::RobotModel robot = vfix::load_robot(s);
  vfix::ToolState tool(robot.dof());
  tool.tip = Vec3(0.005, -0.699, -0.014);
  vfix::detail::FrameTrack track(s, robot.dof());
  vfix::CycleSolver solver(robot, vfix::make_fixtures(s, s.phases[0]), vfix::make_cycle_config(s, robot),
                           vfix::make_frame_setup(s, s.phases[0]));
  vfix::test::AllocationScope scope;
  double moved = 0.0;
  for (int k = 0; k < 1000; ++k) {
    track.advance((k + 1) * 1e-3);
    solver.set_frames(track.reported());
    moved += track.now_in(0, tool).tip.norm() + track.after_in(0, tool).tip.norm();
  }
  CHECK(scope.count() == 0);
  CHECK(moved > 0.0);
}
