#pragma once
// The tool as each fixture sees it: in the base, or in its moving frame at t (the state now)
// and at t + dt (where the step must land). Sized at setup; private to the problem layer.
#include <span>
#include <vector>

#include "vfix/fixtures/tool_state.hpp"
#include "vfix/problem/cycle_solver.hpp"
#include "vfix/problem/frames.hpp"

namespace vfix::detail {

class FrameView {
 public:
  /// Which tool state a fixture is asked about.
  enum class Slot { before, after };

  FrameView() = default;
  /// @throws std::invalid_argument naming the field on a bad setup.
  FrameView(const FrameSetup& setup, int fixtures, int dof);

  int count() const noexcept { return static_cast<int>(next_.size()); }
  /// Some fixture or the input is expressed in a frame this cycle.
  bool active() const noexcept { return count() > 0; }

  /// This cycle's frame states (size count(), finite, rotations orthonormal); false otherwise.
  bool take(std::span<const FrameState> frames) noexcept;
  /// The registry of the two-argument CycleSolver::step (CycleSolver::set_frames).
  std::span<const FrameState> registry() const noexcept { return registry_; }
  void set_registry(std::span<const FrameState> frames) noexcept;

  /// After the tool at q is known: each frame's pose at t (last cycle's pose at t + dt, or
  /// after a jump this one's moved back by its twist), and the tool in every frame at t and
  /// at t + dt.
  void sense(const ToolState& before, double dt) noexcept;
  /// The tool after the step in every frame at t + dt: tip, rotation and axis (what the
  /// residuals read).
  void express_after(const ToolState& after) noexcept;
  /// The same with the Jacobian, for a fixture linearized again after the step.
  void express_after_jacobian(const ToolState& after) noexcept;

  /// Fixture f's view of `base` in `slot`, against the frame at t + dt (base itself for a
  /// fixture on the base). Slot::after has its Jacobian only after express_after_jacobian.
  const ToolState& next(int f, const ToolState& base, Slot slot) const noexcept;
  /// Fixture f's view of the tool at q against the frame at t (tip, rotation and axis only).
  const ToolState& now(int f, const ToolState& base) const noexcept;
  /// The frame fixture f rides on, or kBaseFrame.
  int frame_of(int f) const noexcept { return fixture_frames_.empty() ? kBaseFrame : fixture_frames_[std::size_t(f)]; }

  /// The input in the base: in frame `in.frame`, the wanted motion (frame coordinates) turned
  /// into the base plus the frame's own motion of the tip over the cycle.
  OperatorInput in_base(const OperatorInput& in, const Vec3& tip) const noexcept;
  /// Frame i's pose at t + dt and at t, this cycle.
  const Pose& pose_next(int i) const noexcept { return next_[std::size_t(i)].pose; }
  const Pose& pose_now(int i) const noexcept { return now_[std::size_t(i)]; }

 private:
  std::vector<int> fixture_frames_;
  double jump_distance_ = 0.0, cos_jump_angle_ = 1.0;
  std::vector<FrameState> next_;      // this cycle's input
  std::vector<Pose> now_;             // the frames at t
  std::vector<Pose> last_next_;       // last cycle's pose at t + dt
  std::vector<FrameState> registry_;  // CycleSolver::set_frames
  bool have_last_ = false;
  std::vector<ToolState> before_, after_, now_state_;  // per frame
};

}  // namespace vfix::detail
