// The per-joint settings of `control:` resolved on the robot: the joint metric's weights and
// the nominal posture of the null-space pull (CycleConfig::joint_weights, posture_nominal).
#include "scenario_sections.hpp"

namespace vfix {

CycleConfig make_cycle_config(const Scenario& s, const RobotModel& model) {
  const detail::Reader r(s.file);
  CycleConfig c = make_cycle_config(s);
  if (!s.control.joint_terms) c = without_joint_terms(c);
  if (!s.control.joint_weights.empty()) {
    c.joint_weights = VecX::Ones(model.dof());
    for (const auto& [name, w] : s.control.joint_weights)
      c.joint_weights[detail::moving_joint(r, model, "control.joint_weights." + name, name)] = w;
  }
  // The posture the run starts from is the one the operator set up: the null space keeps it.
  c.posture_nominal = initial_positions(s, model);
  for (const auto& [name, value] : s.control.posture_nominal)
    c.posture_nominal[detail::moving_joint(r, model, "control.posture.nominal." + name, name)] = value;
  return c;
}

}  // namespace vfix
