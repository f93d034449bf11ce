// FK at q into the ToolState the fixtures read.
#include "vfix/problem/tool_probe.hpp"

#include <cstring>
#include <stdexcept>
#include <string>

namespace vfix {

namespace {

int resolve_tip_link(const RobotModel& model, int tip_link) {
  const int links = static_cast<int>(model.links().size());
  if (tip_link < -1 || tip_link >= links)
    throw std::invalid_argument("CycleConfig.tip_link: expected a link index in [0, " + std::to_string(links - 1) +
                                "] or -1, got " + std::to_string(tip_link));
  return tip_link < 0 ? links - 1 : tip_link;
}

Vec3 unit_axis(const Vec3& axis) {
  // The largest entry, not the norm: ‖(1e200, 1e200, 0)‖ overflows, and normalized() of it is 0.
  if (!axis.allFinite() || !(axis.cwiseAbs().maxCoeff() > 0.0))
    throw std::invalid_argument("CycleConfig.tool_axis: expected a finite non-zero direction");
  Vec3 unit = axis / axis.cwiseAbs().maxCoeff();  // no overflow, no underflow
  unit.normalize();
  return unit;
}

}  // namespace

ToolProbe::ToolProbe(const RobotModel& model, const CycleConfig& config)
    : model_(&model),
      ws_(model),
      tip_link_(resolve_tip_link(model, config.tip_link)),
      tip_point_(config.tip_point),
      tool_axis_(unit_axis(config.tool_axis)),
      state_(model.dof()) {
  for (Remembered& r : remembered_) {
    r.q = VecX::Zero(model.dof());
    r.state = ToolState(model.dof());
  }
}

void ToolProbe::probe(const Eigen::Ref<const VecX>& q, ToolState& out) noexcept {
  // Bits, not values: −0 and 0, or two NaNs, need not give the same state's bits.
  const std::size_t bytes = static_cast<std::size_t>(q.size()) * sizeof(double);
  for (const Remembered& r : remembered_)
    if (r.valid && r.q.size() == q.size() && std::memcmp(r.q.data(), q.data(), bytes) == 0) {
      out = r.state;  // same sizes: no allocation
      return;
    }
  compute(q, out);
  newest_ = 1 - newest_;
  Remembered& slot = remembered_[newest_];
  slot.q = q;
  slot.state = out;
  slot.valid = true;
}

void ToolProbe::compute(const Eigen::Ref<const VecX>& q, ToolState& out) noexcept {
  forward_kinematics(*model_, ws_, q);
  const Pose& pose = ws_.link_pose(tip_link_);
  out.tip = pose * tip_point_;
  out.rotation = pose.linear();
  out.axis = out.rotation * tool_axis_;
  point_jacobian(*model_, ws_, tip_link_, tip_point_, out.jacobian);
}

const ToolState& ToolProbe::at(const Eigen::Ref<const VecX>& q) noexcept {
  probe(q, state_);
  return state_;
}

}  // namespace vfix
