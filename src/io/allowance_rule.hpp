#pragma once
// The runner's copy of the allowance rule and the tool probe, until the problem layer
// publishes them.

#include <algorithm>
#include <cmath>
#include <vector>

#include "vfix/fixtures/fixture.hpp"
#include "vfix/kinematics/kinematics.hpp"
#include "vfix/problem/cycle_solver.hpp"

namespace vfix::detail {

/// How far past its tolerance a hard fixture's true residual may go by design of the form in
/// use: in linear mode the polyhedron of a ball reaches r/cos θ (θ the facets' coverage angle)
/// unless conservative; in exact mode the cutting planes stop at r·(1 + exact_tolerance).
inline double form_allowance(const Fixture& f, const ToolState& s, const CycleConfig& cfg, int dof) {
  std::vector<ConstraintBlock> blocks(static_cast<std::size_t>(f.block_count()), ConstraintBlock(dof));
  f.linearize(s, blocks);
  double allow = 0.0;
  for (const auto& b : blocks) {
    if (b.shape != BlockShape::ball && b.shape != BlockShape::shell) continue;
    const double r = std::max(b.radius, 0.0);
    if (cfg.mode == SolveMode::linear && b.facets != nullptr && !b.conservative)
      allow = std::max(allow, r * (1.0 / std::cos(b.facets->coverage_angle) - 1.0));
    else if (cfg.mode == SolveMode::exact)
      allow = std::max(allow, r * cfg.exact_tolerance);
  }
  return allow;
}

/// Tool state (tip, axis, rotation, Jacobian) at q, as the cycle computes it.
class ToolStateProbe {
 public:
  ToolStateProbe(const RobotModel& model, const CycleConfig& cfg)
      : model_(model), ws_(model), state_(model.dof()),
        link_(cfg.tip_link >= 0 ? cfg.tip_link : static_cast<int>(model.links().size()) - 1),
        point_(cfg.tip_point), axis_(cfg.tool_axis.normalized()) {}
  const ToolState& at(const VecX& q) {
    forward_kinematics(model_, ws_, q);
    const Pose& pose = ws_.link_pose(link_);
    state_.tip = pose * point_;
    state_.rotation = pose.linear();
    state_.axis = (pose.linear() * axis_).normalized();
    point_jacobian(model_, ws_, link_, point_, state_.jacobian);
    return state_;
  }

 private:
  const RobotModel& model_;
  KinematicsWorkspace ws_;
  ToolState state_;
  int link_;
  Vec3 point_, axis_;
};

}  // namespace vfix::detail
