// The README's tutorial: the retinal robot pivots about the scleral port inside the eye while
// the operator draws a small circle, with the port RCM and the eye sphere as hard fixtures.
// VFIX_DATA_DIR is the folder of the shipped robots: `vfix_DATA_DIR` of find_package(vfix).
//
//   build/release/examples/vfix_example_00_quickstart
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include <vfix/vfix.hpp>

int main() {
  using namespace vfix;
  // 1. The robot, from the shipped URDF (base_link → tool_tip, 6 DOF).
  const RobotModel robot = load_urdf_file(VFIX_DATA_DIR "/urdf/retinal_robot.urdf", "tool_tip");
  VecX q = VecX::Zero(robot.dof());
  q[0] = 0.6435, q[1] = -0.6435;  // the elbow bent: q = 0 is singular (docs/kinematics.md)
  q[3] = -20.0 * M_PI / 180.0;    // RCM pitch −20°

  // Where the tool is: the port 8 mm behind the tip on the shaft, the eye centre beyond it.
  KinematicsWorkspace ws(robot);
  forward_kinematics(robot, ws, q);
  const Pose& tip = ws.link_pose(robot.link_index("tool_tip"));
  const Vec3 shaft = tip.linear() * Vec3::UnitZ();
  const Vec3 port = tip.translation() - 0.008 * shaft;
  const Vec3 eye_center = port + 0.012 * shaft;

  // 2. The fixtures: the shaft passes within 25 µm of the port; the tip stays 1 mm inside
  //    the 12 mm eye.
  std::vector<std::unique_ptr<Fixture>> fixtures;
  fixtures.push_back(std::make_unique<PortRcmFixture>(port, 25e-6, FixtureOptions{.label = "port"}));
  fixtures.push_back(std::make_unique<SphereFixture>(
      SphereSettings{
          .center = eye_center, .radius = 0.012, .mode = SphereMode::inside, .offset = 0.001, .epsilon = 1e-5},
      FixtureOptions{.label = "eye"}));

  // 3. The cycle of Eq. (1) at 1 kHz, in exact mode (nonlinear accuracy at QP speed).
  CycleConfig config;
  config.dt = 1e-3;
  config.mode = SolveMode::exact;
  CycleSolver cycle(robot, std::move(fixtures), config);

  // 4. Run it: the operator asks for a 2 mm circle in 4 s, in the plane across the shaft.
  const Vec3 u = shaft.unitOrthogonal(), v = shaft.cross(u), start = tip.translation();
  Vec3 tip_now = start;
  double worst_port = -1.0;
  for (int k = 1; k <= 4000; ++k) {
    const double a = 2.0 * M_PI * k / 4000.0;
    const Vec3 target = start + 0.002 * ((std::cos(a) - 1.0) * u + std::sin(a) * v);
    const CycleResult& r = cycle.step(q, OperatorInput{.linear = target - tip_now});
    if (r.status != CycleStatus::ok) {
      std::printf("cycle %d: hold (%s)\n", k, std::string(to_string(r.status)).c_str());
      continue;
    }
    q += r.dq;  // on a robot: send q + dq to the driver (see vfix/control/controller.hpp)
    tip_now = r.after.tip;
    worst_port = std::max(worst_port, r.residuals[0]);
  }
  std::printf("tip moved %.3f mm from its start; worst port residual %.3g µm (<= 0: satisfied)\n",
              (tip_now - start).norm() * 1e3, worst_port * 1e6);
  return worst_port <= 1e-9 ? 0 : 1;
}
