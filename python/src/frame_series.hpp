#pragma once
// The moving frames of a run from numpy or from motions (CycleSolver.run and Controller.run
// `frame_poses=`, `frame_twists=`, `motions=`): checked and copied at the call, so that the loop
// without the GIL reads a buffer and allocates nothing.
#include <span>
#include <vector>

#include "convert.hpp"
#include "vfix/control/frame_motion.hpp"
#include "vfix/problem/frames.hpp"

namespace vfix::python {

/// The frame arguments of a run as given (None where absent).
struct FrameArgs {
  py::handle poses, twists, motions;
};

/// Every frame's state for each cycle of a run, cycle-major.
class FrameSeries {
 public:
  /// `poses` (cycles, frames, 4, 4): each frame's pose in the base at t_k + dt, when step k is
  /// reached. `twists` (cycles, frames, 6): linear [m/s] then angular [rad/s] velocity; None:
  /// by differences of consecutive poses over dt (twist_between), cycle 0 taking that of
  /// cycles 0 → 1 (zero for a single cycle). Or `motions`, one vfix.FrameMotion per frame, each
  /// cycle's state at the time its step is reached (at()). All None: no series (the run uses
  /// the frames of set_frames). The rotations are the cycle's to judge (invalid_input).
  /// @throws vfix.Error naming the argument on a wrong shape, a non-finite entry, a bottom row
  ///         other than [0, 0, 0, 1], a motion FrameMotion refuses, twists without poses, or
  ///         both poses and motions.
  FrameSeries(const FrameArgs& args, Eigen::Index cycles, int frames, double dt);

  bool given() const noexcept { return given_; }
  /// The states of cycle k (frames entries), whose step is reached at `t_reached` [s] (the
  /// motions' time; poses given as arrays do not depend on it). Real-time.
  std::span<const FrameState> at(Eigen::Index k, double t_reached) noexcept;
  /// Adds "frame_poses" (cycles, frames, 4, 4) and "frame_twists" (cycles, frames, 6), the
  /// states the run was given, to a run's result dict; nothing without a series.
  void report(py::dict& out) const;

 private:
  void read_poses(const py::array_t<double>& poses);
  void read_twists(const py::array_t<double>& twists);
  void estimate_twists(double dt) noexcept;
  void read_motions(py::handle motions);

  Eigen::Index cycles_ = 0;
  Eigen::Index frames_ = 0;
  bool given_ = false;
  std::vector<FrameState> states_;
  std::vector<FrameMotion> motions_;  // empty: the states are given
};

}  // namespace vfix::python
