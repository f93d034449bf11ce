#pragma once
// How well the tip followed the operator over one phase (TrackingReport): path asked and
// achieved along it, the worst angle between them, cycles at a joint limit, the conditioning
// seen, and the warning for a phase that starts near a singularity. Private to the compiled
// library.
#include <string>

#include "vfix/io/scenario_runner.hpp"
#include "vfix/kinematics/robot_model.hpp"

namespace vfix::detail {

class TrackingRecorder {
 public:
  /// @param start the tool before the phase's first cycle, in the coordinates of the input's
  ///        frame (the base, or a moving frame's true pose then)
  TrackingRecorder(const RobotModel& model, const ToolState& start);
  /// After a cycle: `in` the operator's wanted increment (in its frame), `q` the joints after
  /// it and `after` the tool then, in the input's frame at that time, so that an input in a
  /// moving frame is compared with the motion relative to the frame. Returns the tip's
  /// displacement this cycle in that frame [m].
  Vec3 record(const OperatorInput& in, const CycleTelemetry& tel, const Eigen::Ref<const VecX>& q,
              const ToolState& after);
  TrackingReport finish() const { return report_; }

 private:
  bool at_limit(const Eigen::Ref<const VecX>& q) const noexcept;

  const RobotModel& model_;
  TrackingReport report_;
  Vec3 tip_;  // the tip before the next cycle
  bool first_ = true;
};

/// The warning for a phase that started near a singularity; empty when it did not.
std::string singular_start_warning(const std::string& phase, const TrackingReport& tracking);

}  // namespace vfix::detail
