#pragma once
// The moving frames of a run from numpy (CycleSolver.run and Controller.run `frame_poses=`,
// `frame_twists=`): checked and copied at the call, so that the loop without the GIL reads a
// buffer and allocates nothing.
#include <span>
#include <vector>

#include "convert.hpp"
#include "vfix/problem/frames.hpp"

namespace vfix::python {

/// Every frame's state for each cycle of a run, cycle-major.
class FrameSeries {
 public:
  /// `poses` (cycles, frames, 4, 4): each frame's pose in the base at t_k + dt, when step k is
  /// reached; None: no series (the run uses the frames of set_frames). `twists` (cycles,
  /// frames, 6): linear [m/s] then angular [rad/s] velocity; None: by differences of
  /// consecutive poses over dt (twist_between), cycle 0 taking that of cycles 0 → 1 (zero for
  /// a single cycle). The rotations are the cycle's to judge (invalid_input), as step()'s.
  /// @throws vfix.Error naming the argument on a wrong shape, a non-finite entry, a bottom row
  ///         other than [0, 0, 0, 1], or twists without poses.
  FrameSeries(py::handle poses, py::handle twists, Eigen::Index cycles, int frames, double dt);

  bool given() const noexcept { return given_; }
  /// The states of cycle k (frames() entries). Real-time.
  std::span<const FrameState> at(Eigen::Index k) const noexcept {
    return {states_.data() + k * frames_, static_cast<std::size_t>(frames_)};
  }
  /// Adds "frame_poses" (cycles, frames, 4, 4) and "frame_twists" (cycles, frames, 6), the
  /// states the run was given, to a run's result dict; nothing without a series.
  void report(py::dict& out) const;

 private:
  void read_poses(const py::array_t<double>& poses);
  void read_twists(const py::array_t<double>& twists);
  void estimate_twists(double dt) noexcept;

  Eigen::Index cycles_ = 0;
  Eigen::Index frames_ = 0;
  bool given_ = false;
  std::vector<FrameState> states_;
};

}  // namespace vfix::python
