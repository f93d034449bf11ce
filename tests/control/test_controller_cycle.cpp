// The production path: Controller = BasicController<CycleSolver> on the retinal robot with a
// hard plane fixture, on a faulty loopback driver. Oracles: our own forward kinematics of every
// written command (the plane holds), the joint and increment limits, the allocation counter.
#include <catch2/catch.hpp>

#include <memory>
#include <random>

#include "helpers.hpp"
#include "support/alloc_counter.hpp"
#include "support/seed.hpp"
#include "vfix/control/controller.hpp"
#include "vfix/fixtures/plane.hpp"
#include "vfix/hardware/loopback_driver.hpp"
#include "vfix/kinematics/kinematics.hpp"
#include "vfix/kinematics/urdf.hpp"

using namespace vfix;

namespace {
constexpr double kDt = 1e-3;

struct Tip {
  Vec3 position;
  Vec3 axis;
};
Tip tip_of(const RobotModel& model, KinematicsWorkspace& ws, const VecX& q) {
  forward_kinematics(model, ws, q);
  const Pose& p = ws.link_pose(static_cast<int>(model.links().size()) - 1);
  return {p.translation(), p.linear() * Vec3::UnitZ()};
}
}  // namespace

TEST_CASE("controller + CycleSolver: a hard plane holds under faults and bad input") {
  const RobotModel model = load_urdf_file(std::string(VFIX_SOURCE_DIR) + "/data/urdf/retinal_robot.urdf", "tool_tip");
  KinematicsWorkspace ws(model);
  const VecX q0 = VecX::Zero(model.dof());
  const Tip start = tip_of(model, ws, q0);
  // Forbid the tip to go more than 0.3 mm deeper along the shaft than where it starts.
  const double eps = 1e-5;
  const Vec3 p0 = start.position + 0.3e-3 * start.axis;
  std::vector<std::unique_ptr<Fixture>> fixtures;
  FixtureOptions opt;
  opt.label = "stop";
  fixtures.push_back(std::make_unique<PlaneFixture>(p0, start.axis, PlaneSide::below, eps, opt));
  CycleConfig cfg;
  cfg.dt = kDt;
  CycleSolver solver(model, std::move(fixtures), cfg);

  const int n = vfix::test::count(3000);
  LoopbackSettings ls;
  ls.seed = vfix::test::seed();
  ls.drop_rate = 0.01;
  ls.faults = {{0.5, FaultKind::stall, 0.05}, {0.8 * n * kDt, FaultKind::write_error, 0.0}};
  ls.record_capacity = n;
  LoopbackDriver driver(q0, ls);
  SimulatedClock clock;
  ControllerSettings cs;
  cs.timing_capacity = n;
  cs.state_timeout_s = 0.02;
  Controller ctl(driver, clock, solver, cs);
  ctl.start();

  // The operator pushes the tool deeper at 1 mm/s; every 7th cycle the input is NaN.
  OperatorInput push;
  push.linear = start.axis * (1e-3 * kDt);
  OperatorInput broken = push;
  broken.linear.y() = std::numeric_limits<double>::quiet_NaN();
  const VecX step = model.velocity_limits() * kDt;
  int ok = 0, holds = 0, invalid = 0, faults = 0;
  double deepest = -1.0;
  vfix::test::AllocationScope scope;
  for (int k = 0; k < n; ++k) {
    const CycleTelemetry& t = ctl.cycle(k % 7 == 3 ? broken : push, ctl.next_cycle_time());
    ok += t.status == ControlStatus::ok;
    holds += t.status == ControlStatus::hold;
    invalid += t.status == ControlStatus::invalid_input;
    faults += t.status == ControlStatus::fault;
    if (t.status == ControlStatus::ok) {
      REQUIRE(t.residuals().size() == 1);
      REQUIRE(t.residuals()[0] <= cfg.verify_tolerance);
    }
  }
  const std::size_t allocations = scope.count();
  if (vfix::test::allocation_counting_enabled()) CHECK(allocations == 0);

  // Oracle: our own FK of every command the driver received.
  const LoopbackRecording& rec = driver.recording();
  REQUIRE(rec.size == n);
  for (int k = 0; k < n; ++k) {
    if (!(rec.events[static_cast<std::size_t>(k)] & LoopbackRecording::wrote)) continue;
    const VecX cmd = rec.command.col(k), meas = rec.measured.col(k);
    INFO("cycle " << k);
    REQUIRE(cmd.allFinite());
    REQUIRE(((cmd - meas).cwiseAbs() - step).maxCoeff() <= 1e-9);
    REQUIRE((cmd - model.upper_limits()).maxCoeff() <= 1e-9);
    REQUIRE((model.lower_limits() - cmd).maxCoeff() <= 1e-9);
    const Tip tip = tip_of(model, ws, cmd);
    const double depth = start.axis.dot(tip.position - p0);
    REQUIRE(depth <= eps + 1e-9);
    deepest = std::max(deepest, depth);
  }
  CHECK(deepest > -eps);  // it did reach the plane (0.3 mm in about 0.3 s)
  CHECK(ok > n / 2);
  CHECK(invalid > n / 10);
  CHECK(holds > 0);            // the stall
  CHECK(faults >= n / 5 - 1);  // the write error at 80 % of the run
  CHECK(driver.commands_received() == ctl.counters().writes + ctl.counters().write_errors);
  const TimingStats cyc = ctl.cycle_times().stats(), sol = ctl.solve_times().stats();
  WARN("retinal robot, 1 hard plane, linear mode: cycle_us median "
       << cyc.median * 1e6 << " p99 " << cyc.p99 * 1e6 << " p99.9 " << cyc.p999 * 1e6 << " max " << cyc.max * 1e6
       << "; solve_us median " << sol.median * 1e6 << " (" << cyc.count << " cycles)");
}

TEST_CASE("controller + CycleSolver: the period must equal the cycle's dt") {
  const RobotModel model = load_urdf_file(std::string(VFIX_SOURCE_DIR) + "/data/urdf/retinal_robot.urdf", "tool_tip");
  CycleConfig cfg;
  cfg.dt = 2e-3;
  CycleSolver solver(model, {}, cfg);
  LoopbackDriver driver(VecX::Zero(model.dof()));
  SimulatedClock clock;
  CHECK_THROWS_WITH(Controller(driver, clock, solver), Catch::Contains("differs from the controller period"));
  LoopbackDriver wrong(VecX::Zero(model.dof() - 1));
  cfg.dt = 1e-3;
  CycleSolver ok_solver(model, {}, cfg);
  CHECK_THROWS_AS(Controller(wrong, clock, ok_solver), std::invalid_argument);
}
