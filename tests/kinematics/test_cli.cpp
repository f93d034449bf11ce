// `vfix info` and `vfix fk` (the contract in shared/spec/cli-and-scenarios.md): run the built tool,
// parse its JSON and compare with the library; bad input → exit 2 and one line naming the file.
#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "kin_helpers.hpp"
#include "vfix/kinematics/urdf.hpp"

using namespace vfix;
using namespace vfix::kin_test;

namespace {

struct Run {
  int code = -1;
  std::string out, err;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Runs the vfix tool with `args` (already shell-quoted where needed).
Run run_tool(const std::string& args) {
  const std::string base = "/tmp/vfix_kin_cli_" + std::to_string(::getpid());
  const std::string cmd = std::string("'") + VFIX_TOOL_PATH + "' " + args + " >" + base + ".out 2>" + base + ".err";
  const int status = std::system(cmd.c_str());
  Run r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(base + ".out");
  r.err = slurp(base + ".err");
  std::remove((base + ".out").c_str());
  std::remove((base + ".err").c_str());
  return r;
}

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

}  // namespace

TEST_CASE("vfix info --json matches the library") {
  if (std::string(VFIX_TOOL_PATH).empty()) {
    WARN("the vfix tool is not built: skipped");
    return;
  }
  const std::string file = shipped("retinal_robot.urdf");
  const Run r = run_tool("info '" + file + "' --json");
  INFO(r.err);
  REQUIRE(r.code == 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const RobotModel model = load_urdf_file(file, "");
  CHECK(j.at("base") == "base_link");
  CHECK(j.at("tip") == "tool_tip");
  CHECK(j.at("dof") == 6);
  REQUIRE(j.at("joints").size() == 6);
  for (int k = 0; k < 6; ++k) {
    const auto& jj = j.at("joints")[static_cast<std::size_t>(k)];
    CHECK(jj.at("name") == model.joint(k).name);
    CHECK(jj.at("type") == std::string(to_string(model.joint(k).type)));
    CHECK(jj.at("lower").get<double>() == model.lower_limits()[k]);
    CHECK(jj.at("upper").get<double>() == model.upper_limits()[k]);
    CHECK(jj.at("velocity").get<double>() == model.velocity_limits()[k]);
  }
  // --base/--tip select a sub-chain; the human table names every moving joint.
  const Run sub = run_tool("info '" + file + "' --base=scara_forearm --tip rcm_roll_link --json");
  REQUIRE(sub.code == 0);
  const nlohmann::json s = nlohmann::json::parse(sub.out);
  CHECK(s.at("dof") == 3);
  CHECK(s.at("joints")[0].at("name") == "j3");
  const Run human = run_tool("info '" + file + "'");
  REQUIRE(human.code == 0);
  for (const char* name : {"j1", "j2", "j3", "j4", "j5", "j6", "prismatic", "6 DOF"})
    CHECK_THAT(human.out, Catch::Contains(name));
}

TEST_CASE("vfix info: continuous joints have null position limits in JSON") {
  if (std::string(VFIX_TOOL_PATH).empty()) return;
  const std::string file = std::string(VFIX_SOURCE_DIR) + "/tests/data/urdf/floating_on_chain.urdf";
  const Run r = run_tool("info '" + file + "' --base mount_plate --json");
  INFO(r.err);
  REQUIRE(r.code == 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  CHECK(j.at("joints")[0].at("type") == "continuous");
  CHECK(j.at("joints")[0].at("lower").is_null());
  CHECK(j.at("joints")[0].at("velocity") == 2.0);
}

TEST_CASE("vfix fk --json matches the library") {
  if (std::string(VFIX_TOOL_PATH).empty()) return;
  const std::string file = shipped("panda.urdf");
  const RobotModel model = load_urdf_file(file, "tool_tip");
  VecX q(7);
  q << 0.1, -0.5, 0.3, -2.0, 0.4, 1.6, -0.7;
  const Vec3 point(0.01, -0.02, 0.03);
  const Run r =
      run_tool("fk '" + file + "' --tip tool_tip --q -0.1,-0.5,0.3,-2.0,0.4,1.6,-0.7 --point=0.01,-0.02,0.03 --json");
  INFO(r.err);
  REQUIRE(r.code == 0);
  q[0] = -0.1;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  KinematicsWorkspace ws(model);
  forward_kinematics(model, ws, q);
  const int tip = model.link_index("tool_tip");
  const Vec3 p = point_position(ws, tip, point);
  Matrix6X jac(6, 7);
  point_jacobian(model, ws, tip, point, jac);
  REQUIRE(j.at("position").size() == 3);
  for (int i = 0; i < 3; ++i)
    CHECK(j.at("position")[static_cast<std::size_t>(i)].get<double>() == Approx(p[i]).margin(1e-15));
  REQUIRE(j.at("rotation").size() == 3);
  for (int r2 = 0; r2 < 3; ++r2)
    for (int c = 0; c < 3; ++c)
      CHECK(j.at("rotation")[static_cast<std::size_t>(r2)][static_cast<std::size_t>(c)].get<double>() ==
            Approx(ws.link_pose(tip).linear()(r2, c)).margin(1e-15));
  REQUIRE(j.at("jacobian").size() == 6);
  for (int r2 = 0; r2 < 6; ++r2) {
    REQUIRE(j.at("jacobian")[static_cast<std::size_t>(r2)].size() == 7);
    for (int c = 0; c < 7; ++c)
      CHECK(j.at("jacobian")[static_cast<std::size_t>(r2)][static_cast<std::size_t>(c)].get<double>() ==
            Approx(jac(r2, c)).margin(1e-15));
  }
  // Human output: a table with the joint names.
  const Run human = run_tool("fk '" + file + "' --tip tool_tip --q=0,0,0,-1,0,1,0");
  REQUIRE(human.code == 0);
  CHECK_THAT(human.out, Catch::Contains("panda_joint7") && Catch::Contains("position"));
}

TEST_CASE("vfix info/fk: bad input gives exit 2 and one line naming the file and the culprit") {
  if (std::string(VFIX_TOOL_PATH).empty()) return;
  const std::string data = std::string(VFIX_SOURCE_DIR) + "/tests/data/urdf/";
  const std::string retinal = shipped("retinal_robot.urdf");
  struct Bad {
    std::string args;
    std::vector<std::string> expected;
  };
  const std::vector<Bad> bad = {
      {"info '" + data + "lower_above_upper.urdf'", {"lower_above_upper.urdf", "joint 'elbow'", "lower limit 0.2"}},
      {"info '" + data + "zero_axis.urdf' --json", {"zero_axis.urdf", "joint 'slide'", "axis"}},
      {"info '" + data + "not_xml.urdf'", {"not_xml.urdf", "not a valid URDF"}},
      {"info /nonexistent/robot.urdf", {"/nonexistent/robot.urdf", "cannot open"}},
      {"info '" + data + "floating_on_chain.urdf' --tip tool", {"floating_on_chain.urdf", "joint 'mount'", "floating"}},
      {"info '" + retinal + "' --tip nowhere", {"retinal_robot.urdf", "'nowhere'"}},
      {"info", {"expected one URDF file"}},
      {"info '" + retinal + "' --frobnicate", {"--frobnicate"}},
      {"fk '" + retinal + "' --tip tool_tip --q 0,0,0", {"--q", "expected 6 values", "got 3"}},
      {"fk '" + retinal + "' --tip tool_tip --q 0,0,x,0,0,0", {"--q"}},
      {"fk '" + retinal + "' --tip tool_tip --q 0,0,0,0,0,0 --point 1,2", {"--point", "3 values"}},
      {"fk '" + retinal + "' --q 0,0,0,0,0,0", {"--tip"}},
      {"fk '" + retinal + "' --tip tool_tip", {"--q"}},
      {"fk '" + data + "zero_axis.urdf' --tip carriage --q 0", {"zero_axis.urdf", "joint 'slide'"}},
      {"fk '" + retinal + "' --tip tool_tip --base tool_tip --q 0", {"retinal_robot.urdf", "same link"}},
  };
  for (const Bad& b : bad) {
    const Run r = run_tool(b.args);
    INFO("vfix " << b.args << "\nstderr: " << r.err << "\nstdout: " << r.out);
    CHECK(r.code == 2);
    CHECK(lines(r.err) == 1);
    CHECK(r.out.empty());
    for (const auto& s : b.expected) CHECK_THAT(r.err, Catch::Contains(s));
  }
}
