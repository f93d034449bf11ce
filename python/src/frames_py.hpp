#pragma once
// Moving frames from Python (include/vfix/problem/frames.hpp): the frame states a step is given
// and the input's frame, checked for shape (the cycle itself judges the values).
#include <string>
#include <string_view>
#include <vector>

#include "convert.hpp"
#include "vfix/control/frame_motion.hpp"
#include "vfix/problem/frames.hpp"

namespace vfix::python {

/// `frames` (a sequence of vfix.FrameState, one per moving frame) into `buffer`.
/// @throws vfix.Error when it is not such a sequence of `count` entries.
void frame_states(py::handle frames, int count, std::vector<FrameState>& buffer);

/// The pose of a 4×4 [R p; 0 0 0 1]; the bottom row must be exactly that (the rotation is the
/// cycle's to judge). @throws vfix.Error naming `who` otherwise.
Pose homogeneous_pose(const Eigen::Matrix4d& m, std::string_view who);

/// The motion of `settings`. @throws vfix.Error prefixed by `who` when FrameMotion refuses it.
FrameMotion frame_motion(const FrameMotionSettings& settings, const std::string& who);

/// vfix.FrameMotion (bind_frame_motion.cpp); called by bind_frames.
void bind_frame_motion(py::module_& m);

/// The input's frame: None is the base (kBaseFrame), else a frame index. An index out of range
/// passes through: the cycle answers invalid_input.
int input_frame(py::handle frame);

}  // namespace vfix::python
