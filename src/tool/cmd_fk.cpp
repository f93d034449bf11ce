// vfix fk ROBOT.urdf --tip LINK [--base LINK] --q v1,... [--point x,y,z] [--json]:
// pose of the tip frame, position of the point, and the point's 6×n geometric Jacobian.
#include <cstdio>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "commands.hpp"
#include "vfix/kinematics/kinematics.hpp"
#include "vfix/kinematics/urdf.hpp"

namespace vfix::tool {

int cmd_fk(const ArgList& argv) {
  const Args args(argv, {"base", "tip", "q", "point"}, {"json"});
  if (args.positional().size() != 1)
    throw UsageError("expected one URDF file: vfix fk ROBOT.urdf --tip LINK [--base LINK] --q v1,v2,... "
                     "[--point x,y,z] [--json]");
  const auto tip = args.value("tip");
  if (!tip || tip->empty()) throw UsageError("--tip: required (the link whose frame the point is given in)");
  const auto q_text = args.value("q");
  if (!q_text) throw UsageError("--q: required (comma-separated joint positions, chain order)");

  const std::string& path = args.positional().front();
  const RobotModel model = load_urdf_file(path, *tip, args.value("base").value_or(""));

  const std::vector<double> qv = Args::parse_vector("q", *q_text);
  if (static_cast<int>(qv.size()) != model.dof()) {
    std::string names;
    for (int k = 0; k < model.dof(); ++k) names += (k ? ", " : "") + model.joint(k).name;
    throw UsageError("--q: expected " + std::to_string(model.dof()) + " values (" + names + "), got " +
                     std::to_string(qv.size()));
  }
  Vec3 point = Vec3::Zero();
  if (const auto p = args.value("point")) {
    const std::vector<double> pv = Args::parse_vector("point", *p);
    if (pv.size() != 3) throw UsageError("--point: expected 3 values x,y,z, got " + std::to_string(pv.size()));
    point = Vec3(pv[0], pv[1], pv[2]);
  }

  const VecX q = Eigen::Map<const VecX>(qv.data(), model.dof());
  KinematicsWorkspace ws(model);
  forward_kinematics(model, ws, q);
  const int tip_index = model.link_index(model.tip_link());
  const Pose& pose = ws.link_pose(tip_index);
  const Vec3 position = point_position(ws, tip_index, point);
  Matrix6X jac(6, model.dof());
  point_jacobian(model, ws, tip_index, point, jac);

  if (args.flag("json")) {
    nlohmann::json rot = nlohmann::json::array(), jj = nlohmann::json::array();
    for (int r = 0; r < 3; ++r) rot.push_back({pose.linear()(r, 0), pose.linear()(r, 1), pose.linear()(r, 2)});
    for (int r = 0; r < 6; ++r) {
      nlohmann::json row = nlohmann::json::array();
      for (int c = 0; c < model.dof(); ++c) row.push_back(jac(r, c));
      jj.push_back(row);
    }
    const nlohmann::json out = {{"base", model.base_link()},
                                {"tip", model.tip_link()},
                                {"q", qv},
                                {"point", {point.x(), point.y(), point.z()}},
                                {"position", {position.x(), position.y(), position.z()}},
                                {"rotation", rot},
                                {"jacobian", jj}};
    std::cout << out.dump(2) << "\n";
    return 0;
  }

  std::printf("%s: %s in %s, point (%.6g, %.6g, %.6g) m in the %s frame\n", model.source().c_str(),
              model.tip_link().c_str(), model.base_link().c_str(), point.x(), point.y(), point.z(),
              model.tip_link().c_str());
  std::printf("position [m]        %+.9f %+.9f %+.9f\n", position.x(), position.y(), position.z());
  for (int r = 0; r < 3; ++r)
    std::printf("%-19s %+.9f %+.9f %+.9f\n", r == 0 ? "rotation (rows)" : "", pose.linear()(r, 0),
                pose.linear()(r, 1), pose.linear()(r, 2));
  std::printf("jacobian (rows vx vy vz [m/unit], wx wy wz [rad/unit]; one column per joint)\n");
  std::printf("     ");
  for (int c = 0; c < model.dof(); ++c) std::printf(" %12s", model.joint(c).name.c_str());
  std::printf("\n");
  static const char* row_names[6] = {"vx", "vy", "vz", "wx", "wy", "wz"};
  for (int r = 0; r < 6; ++r) {
    std::printf("  %s ", row_names[r]);
    for (int c = 0; c < model.dof(); ++c) std::printf(" %+12.6f", jac(r, c));
    std::printf("\n");
  }
  return 0;
}

}  // namespace vfix::tool
