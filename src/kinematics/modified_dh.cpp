#include "vfix/kinematics/modified_dh.hpp"

#include <utility>

namespace vfix {

Pose modified_dh_transform(double a, double alpha, double d, double theta) noexcept {
  Pose t = Pose::Identity();
  t.rotate(Eigen::AngleAxisd(alpha, Vec3::UnitX()));
  t.translate(Vec3(a, 0.0, 0.0));
  t.rotate(Eigen::AngleAxisd(theta, Vec3::UnitZ()));
  t.translate(Vec3(0.0, 0.0, d));
  return t;
}

RobotModel make_modified_dh_model(const std::vector<ModifiedDhRow>& rows, std::string base,
                                  const std::vector<FixedFrame>& extra, std::string source) {
  std::vector<Joint> chain;
  chain.reserve(rows.size() + extra.size());
  std::string parent = std::move(base);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const ModifiedDhRow& r = rows[i];
    Joint j;
    j.name = r.joint.empty() ? "joint" + std::to_string(i + 1) : r.joint;
    j.type = r.type;
    j.parent_link = parent;
    j.child_link = r.link.empty() ? "link" + std::to_string(i + 1) : r.link;
    j.origin = modified_dh_transform(r.a, r.alpha, r.d, r.theta);
    j.axis = Vec3::UnitZ();
    j.lower = r.lower;
    j.upper = r.upper;
    j.velocity = r.velocity;
    parent = j.child_link;
    chain.push_back(std::move(j));
  }
  for (const FixedFrame& f : extra) {
    Joint j;
    j.name = f.joint;
    j.type = JointType::fixed;
    j.parent_link = parent;
    j.child_link = f.link;
    j.origin = f.offset;
    parent = j.child_link;
    chain.push_back(std::move(j));
  }
  return RobotModel(std::move(chain), std::move(source));
}

}  // namespace vfix
