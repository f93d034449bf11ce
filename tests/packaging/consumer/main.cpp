// Loads a URDF with an installed vfix and prints the tip position at q = 0.
#include <cstdio>
#include <exception>

#include <vfix/vfix.hpp>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: vfix_consumer ROBOT.urdf TIP\n");
    return 2;
  }
  try {
    const vfix::RobotModel model = vfix::load_urdf_file(argv[1], argv[2]);
    vfix::KinematicsWorkspace ws(model);
    vfix::forward_kinematics(model, ws, vfix::VecX::Zero(model.dof()));
    const vfix::Vec3 p = ws.link_pose(model.link_index(argv[2])).translation();
    std::printf("%d DOF, %s position %.4f %.4f %.4f\n", model.dof(), argv[2], p.x() + 0.0, p.y() + 0.0, p.z() + 0.0);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vfix_consumer: %s\n", e.what());
    return 2;
  }
  return 0;
}
