#pragma once
// The scenario's moving frames over a run: each cycle their true poses at t + dt (for the
// residuals and the CSV) and what the tracker reports (for the cycle), and the tool expressed
// in them. Private to the compiled library. Setup allocates; advance() and the tool in a frame
// do not (a real-time run advances its frames on the control thread).
#include <span>
#include <vector>

#include "vfix/io/scenario.hpp"

namespace vfix::detail {

class FrameTrack {
 public:
  FrameTrack(const Scenario& s, int dof);
  bool empty() const noexcept { return motions_.empty(); }
  /// Moves every frame on to the time `t_next` the coming step is reached; the frames at the
  /// last such time become the frames now.
  void advance(double t_next) noexcept;
  /// What the cycle is given: the tracker's poses at t + dt.
  std::span<const FrameState> reported() const noexcept { return reported_; }
  /// The true poses at t + dt.
  const Pose& truth(int i) const noexcept { return truth_[static_cast<std::size_t>(i)].pose; }
  int count() const noexcept { return static_cast<int>(motions_.size()); }
  /// `s` in frame i's coordinates at t + dt (truth); `s` itself for kBaseFrame.
  const ToolState& after_in(int i, const ToolState& s) noexcept;
  /// `s` in frame i's coordinates as the cycle knows it now (reported, at t).
  const ToolState& now_in(int i, const ToolState& s) noexcept;

 private:
  std::vector<FrameMotion> motions_;
  std::vector<FrameState> truth_, reported_;
  std::vector<Pose> reported_now_;
  std::vector<ToolState> buffer_;
};

}  // namespace vfix::detail
