// Failing cycles written as JSON: the file reads back (read_qp_json) to the captured QP, and
// for a real infeasible cycle a second solve of the dumped QP is infeasible again.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include <nlohmann/json.hpp>

#include "helpers.hpp"
#include "vfix/control/failure_dump.hpp"
#include "vfix/fixtures/plane.hpp"
#include "vfix/hardware/loopback_driver.hpp"
#include "vfix/kinematics/kinematics.hpp"
#include "vfix/kinematics/urdf.hpp"
#include "vfix/solvers/active_set_qp.hpp"
#include "vfix/solvers/qp_json.hpp"

using namespace vfix;

namespace {
std::filesystem::path temp_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("vfix_control_" + name);
  std::filesystem::create_directories(d);
  return d;
}
nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}
}  // namespace

TEST_CASE("failure dump: a captured QP is written as JSON that reads back unchanged") {
  const RobotModel model = vfix::test::make_chain(3);
  LoopbackDriver driver(VecX::Zero(3));
  SimulatedClock clock;
  vfix::test::MockCycle cycle(model, 1e-3, vfix::test::MockCycle::Mode::fixed);
  cycle.status = CycleStatus::verification_failed;
  ControllerSettings cs;
  cs.dump_capacity = 3;
  BasicController<vfix::test::MockCycle> ctl(driver, clock, cycle, cs);
  ctl.start();
  OperatorInput in;
  in.linear = Vec3(1e-6, std::nan(""), -std::numeric_limits<double>::infinity());
  for (int k = 0; k < 4; ++k) ctl.cycle(in, ctl.next_cycle_time());
  REQUIRE(ctl.failure_dumps().size() == 3);

  const auto dir = temp_dir("mock");
  const auto paths = write_failure_dumps((dir / "fail_").string(), ctl.failure_dumps());
  REQUIRE(paths.size() == 3);
  CHECK(paths[1] == (dir / "fail_1.json").string());
  const QpProblem back = read_qp_json(paths[0]);
  const QpProblem& want = cycle.last_problem();
  REQUIRE(back.n == want.n);
  REQUIRE(back.m == want.m);
  CHECK(back.H.topLeftCorner(3, 3) == want.H.topLeftCorner(3, 3));
  CHECK(back.g.head(3) == want.g.head(3));
  CHECK(back.A.topLeftCorner(2, 3) == want.A.topLeftCorner(2, 3));
  CHECK(back.b.head(2) == want.b.head(2));
  const nlohmann::json j = read_json(paths[2]);
  CHECK(j["comment"]["cycle"] == 2);
  CHECK(j["comment"]["status"] == "verification_failed");
  CHECK(j["comment"]["input"]["linear"][1] == "nan");
  CHECK(j["comment"]["input"]["linear"][2] == "-inf");
  CHECK(j["comment"]["q"].size() == 3);
  CHECK_THROWS_AS(write_failure_dump((dir / "no/such/dir/x.json").string(), ctl.failure_dumps()[0]),
                  std::invalid_argument);
  std::filesystem::remove_all(dir);
}

TEST_CASE("failure dump: an infeasible CycleSolver cycle is captured and stays infeasible") {
  const RobotModel model = load_urdf_file(std::string(VFIX_SOURCE_DIR) + "/data/urdf/retinal_robot.urdf", "tool_tip");
  KinematicsWorkspace ws(model);
  const VecX q0 = VecX::Zero(model.dof());
  forward_kinematics(model, ws, q0);
  const Pose& tip = ws.link_pose(static_cast<int>(model.links().size()) - 1);
  const Vec3 x0 = tip.translation(), axis = tip.linear() * Vec3::UnitZ();
  // A satisfied hard plane forbids going deeper; a violated one demands 1 mm deeper: the
  // violated one cannot recover while the other holds, a conflict.
  std::vector<std::unique_ptr<Fixture>> fixtures;
  FixtureOptions a, b;
  a.label = "floor";
  b.label = "demand";
  fixtures.push_back(std::make_unique<PlaneFixture>(x0, axis, PlaneSide::below, 1e-6, a));
  fixtures.push_back(std::make_unique<PlaneFixture>(x0 + 1e-3 * axis, -axis, PlaneSide::below, 1e-6, b));
  CycleConfig cfg;
  CycleSolver solver(model, std::move(fixtures), cfg);
  LoopbackDriver driver(q0);
  SimulatedClock clock;
  Controller ctl(driver, clock, solver);
  ctl.start();
  // The first cycles may use the floor's ε of slack; then the conflict shows.
  int k = 0;
  for (; k < 20; ++k) {
    const VecX before = ctl.last_command();
    const CycleTelemetry& t = ctl.cycle(OperatorInput{}, ctl.next_cycle_time());
    INFO("cycle " << k << ": status " << to_string(t.status));
    REQUIRE((t.status == ControlStatus::ok || t.status == ControlStatus::infeasible));
    if (t.status == ControlStatus::infeasible) {
      CHECK(t.wrote);
      if (k > 0) CHECK(t.command == before);  // hold at the last set-point
      break;
    }
  }
  REQUIRE(k < 20);
  REQUIRE(ctl.failure_dumps().size() == 1);
  const FailureDump& d = ctl.failure_dumps()[0];
  CHECK(d.complete);
  CHECK(d.status == CycleStatus::infeasible);

  const auto dir = temp_dir("cycle");
  const std::string path = (dir / "infeasible.json").string();
  write_failure_dump(path, d);
  // The file holds exactly the cycle's last QP: a second solve of the read-back problem and
  // of the original give the same outcome and the same x.
  const QpProblem back = read_qp_json(path);
  const QpProblem& orig = solver.last_problem();
  REQUIRE(back.n == orig.n);
  REQUIRE(back.m == orig.m);
  REQUIRE(back.p == orig.p);
  ActiveSetQp qa(orig.max_vars(), orig.max_rows(), std::max(orig.max_eq(), 1));
  ActiveSetQp qb(orig.max_vars(), orig.max_rows(), std::max(orig.max_eq(), 1));
  const QpResult& ra = qa.solve(orig);
  const QpResult& rb = qb.solve(back);
  CHECK(ra.status == rb.status);
  CHECK(rb.status == d.qp_status);
  if (ra.status == QpStatus::solved) CHECK((ra.x.head(orig.n) - rb.x.head(orig.n)).norm() == 0.0);
  // The conflict names both planes.
  std::vector<int> named = d.conflicting;
  std::sort(named.begin(), named.end());
  CHECK(named == std::vector<int>{0, 1});
  const nlohmann::json j = read_json(path);
  CHECK(j["comment"]["status"] == "infeasible");
  CHECK(j["comment"]["conflicting"].size() == d.conflicting.size());
  std::filesystem::remove_all(dir);
}
