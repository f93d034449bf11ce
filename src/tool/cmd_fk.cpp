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
namespace {

const CommandSpec kFkSpec{
    "fk",
    "ROBOT.urdf --tip LINK [--base LINK] --q v1,v2,... [--point x,y,z] [--json]",
    "Forward kinematics and the geometric Jacobian of a point of the tip frame, in the base frame.",
    {{"tip", "LINK", "the link whose frame the point is given in (required)"},
     {"base", "LINK", "base link of the chain (default: the URDF root)"},
     {"q", "v1,v2,...", "joint positions in chain order [m or rad] (required)"},
     {"point", "x,y,z", "the point in the tip frame [m] (default: its origin)"},
     {"json", "", "print one JSON object: position, rotation (rows), jacobian (6 rows)"}}};

/// One warning line on stderr per joint value outside its limits (FK is still computed: a
/// user may want to see where such a pose would be).
void warn_outside_limits(const RobotModel& model, const std::vector<double>& q) {
  for (int k = 0; k < model.dof(); ++k) {
    const double v = q[static_cast<std::size_t>(k)], lo = model.lower_limits()[k], hi = model.upper_limits()[k];
    if (v >= lo && v <= hi) continue;
    std::fprintf(stderr, "vfix fk: warning: --q: joint '%s' = %.9g is outside its limits [%.9g, %.9g]\n",
                 model.joint(k).name.c_str(), v, lo, hi);
  }
}

/// The tip frame's pose, the point's position and its Jacobian at q.
struct FkResult {
  Pose pose = Pose::Identity();
  Vec3 point = Vec3::Zero(), position = Vec3::Zero();
  Matrix6X jacobian;
};

FkResult compute_fk(const RobotModel& model, const std::vector<double>& qv, const Vec3& point) {
  const VecX q = Eigen::Map<const VecX>(qv.data(), model.dof());
  KinematicsWorkspace ws(model);
  forward_kinematics(model, ws, q);
  const int tip_index = model.link_index(model.tip_link());
  FkResult r;
  r.pose = ws.link_pose(tip_index);
  r.point = point;
  r.position = point_position(ws, tip_index, point);
  r.jacobian.resize(6, model.dof());
  point_jacobian(model, ws, tip_index, point, r.jacobian);
  return r;
}

void print_fk_json(const RobotModel& model, const std::vector<double>& qv, const FkResult& fk) {
  nlohmann::json rot = nlohmann::json::array(), jj = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rot.push_back({fk.pose.linear()(r, 0), fk.pose.linear()(r, 1), fk.pose.linear()(r, 2)});
  for (int r = 0; r < 6; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < model.dof(); ++c) row.push_back(fk.jacobian(r, c));
    jj.push_back(row);
  }
  const nlohmann::json out = {{"base", model.base_link()},
                              {"tip", model.tip_link()},
                              {"q", qv},
                              {"point", {fk.point.x(), fk.point.y(), fk.point.z()}},
                              {"position", {fk.position.x(), fk.position.y(), fk.position.z()}},
                              {"rotation", rot},
                              {"jacobian", jj}};
  std::cout << out.dump(2) << "\n";
}

void print_fk_text(const RobotModel& model, const FkResult& fk) {
  const Vec3& p = fk.point;
  std::printf("%s: %s in %s, point (%.6g, %.6g, %.6g) m in the %s frame\n", model.source().c_str(),
              model.tip_link().c_str(), model.base_link().c_str(), p.x(), p.y(), p.z(), model.tip_link().c_str());
  std::printf("position [m]        %+.9f %+.9f %+.9f\n", fk.position.x(), fk.position.y(), fk.position.z());
  for (int r = 0; r < 3; ++r)
    std::printf("%-19s %+.9f %+.9f %+.9f\n", r == 0 ? "rotation (rows)" : "", fk.pose.linear()(r, 0),
                fk.pose.linear()(r, 1), fk.pose.linear()(r, 2));
  std::printf("jacobian (rows vx vy vz [m/unit], wx wy wz [rad/unit]; one column per joint)\n");
  std::printf("     ");
  for (int c = 0; c < model.dof(); ++c) std::printf(" %12s", model.joint(c).name.c_str());
  std::printf("\n");
  static const char* row_names[6] = {"vx", "vy", "vz", "wx", "wy", "wz"};
  for (int r = 0; r < 6; ++r) {
    std::printf("  %s ", row_names[r]);
    for (int c = 0; c < model.dof(); ++c) std::printf(" %+12.6f", fk.jacobian(r, c));
    std::printf("\n");
  }
}

}  // namespace

int cmd_fk(const ArgList& argv) {
  const Args args(argv, kFkSpec);
  if (args.help()) {
    kFkSpec.print_help(stdout);
    return 0;
  }
  if (args.positional().size() != 1) throw UsageError("expected one URDF file: vfix fk " + kFkSpec.synopsis);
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
  warn_outside_limits(model, qv);
  Vec3 point = Vec3::Zero();
  if (const auto p = args.value("point")) {
    const std::vector<double> pv = Args::parse_vector("point", *p);
    if (pv.size() != 3) throw UsageError("--point: expected 3 values x,y,z, got " + std::to_string(pv.size()));
    point = Vec3(pv[0], pv[1], pv[2]);
  }

  const FkResult fk = compute_fk(model, qv, point);
  if (args.flag("json"))
    print_fk_json(model, qv, fk);
  else
    print_fk_text(model, fk);
  return 0;
}

}  // namespace vfix::tool
