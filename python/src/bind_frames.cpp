// vfix.FrameSetup and vfix.FrameState: fixtures on moving frames and the frames' motion per
// cycle (include/vfix/problem/frames.hpp, docs/cycle.md "Moving frames"); SI units.
#include <string>

#include "bindings.hpp"
#include "frames_py.hpp"
#include "settings_class.hpp"

namespace vfix::python {
namespace {

/// The homogeneous 4×4 matrix of a pose.
Eigen::Matrix4d matrix_of(const Pose& p) { return p.matrix(); }

/// FrameState.pose from a 4×4 matrix.
Pose pose_of(py::handle obj) {
  return homogeneous_pose(to_matrix(obj, "FrameState.pose", 4, 4, false), "FrameState.pose");
}

void bind_frame_setup(py::module_& m) {
  SettingsClass<FrameSetup> c(m, "FrameSetup",
                              "Which fixtures ride on which moving frame (CycleSolver(..., frames=)); SI units");
  c.integer("frames", &FrameSetup::frames, "number of moving frames; step(frames=) takes as many FrameStates")
      .custom(
          "fixture_frames",
          [](const FrameSetup& s) {
            py::list l;
            for (int f : s.fixture_frames) l.append(f == kBaseFrame ? py::object(py::none()) : py::int_(f));
            return l;
          },
          [](FrameSetup& s, py::handle v) {
            if (!py::isinstance<py::sequence>(v) || py::isinstance<py::str>(v))
              fail("FrameSetup.fixture_frames: expected a list (per fixture a frame index or None), got " +
                   describe(v));
            s.fixture_frames.clear();
            for (const py::handle f : v)
              s.fixture_frames.push_back(f.is_none() ? kBaseFrame : to_int(f, "FrameSetup.fixture_frames"));
          },
          "per fixture its frame index in [0, frames), or None for the base (empty: every fixture in the base)")
      .real("jump_distance", &FrameSetup::jump_distance,
            "a frame whose pose moves more than this at the tip beyond its twist has jumped [m]")
      .real("jump_angle", &FrameSetup::jump_angle, "the same for its rotation [rad]")
      .finish();
}

void bind_frame_state(py::module_& m) {
  SettingsClass<FrameState> c(m, "FrameState",
                              "A moving frame over one cycle: its pose in the base at t + dt (when the step is "
                              "reached) and its twist; default the identity at rest");
  c.custom(
       "translation", [](const FrameState& f) { return Vec3(f.pose.translation()); },
       [](FrameState& f, py::handle v) { f.pose.translation() = to_vector(v, "FrameState.translation", 3, false); },
       "the frame's origin in the base at t + dt [m]")
      .custom(
          "rotation", [](const FrameState& f) { return Mat3(f.pose.linear()); },
          [](FrameState& f, py::handle v) { f.pose.linear() = to_matrix(v, "FrameState.rotation", 3, 3, false); },
          "the frame's orientation in the base at t + dt (3x3, orthonormal)")
      .custom(
          "pose", [](const FrameState& f) { return matrix_of(f.pose); },
          [](FrameState& f, py::handle v) { f.pose = pose_of(v); }, "translation and rotation as a 4x4 matrix")
      .custom(
          "linear", [](const FrameState& f) { return Vec3(f.linear); },
          [](FrameState& f, py::handle v) { f.linear = to_vector(v, "FrameState.linear", 3, false); },
          "velocity of the frame's origin [m/s]")
      .custom(
          "angular", [](const FrameState& f) { return Vec3(f.angular); },
          [](FrameState& f, py::handle v) { f.angular = to_vector(v, "FrameState.angular", 3, false); },
          "angular velocity [rad/s]")
      .finish();
}

}  // namespace

void frame_states(py::handle frames, int count, std::vector<FrameState>& buffer) {
  if (!py::isinstance<py::sequence>(frames) || py::isinstance<py::str>(frames))
    fail("frames: expected a list of vfix.FrameState (one per moving frame), got " + describe(frames));
  const auto seq = py::reinterpret_borrow<py::sequence>(frames);
  if (static_cast<int>(seq.size()) != count)
    fail("frames: expected " + std::to_string(count) +
         " vfix.FrameState (one per moving frame of the FrameSetup), got " + std::to_string(seq.size()));
  buffer.resize(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    const py::handle f = seq[static_cast<std::size_t>(i)];
    if (!py::isinstance<FrameState>(f))
      fail("frames[" + std::to_string(i) + "]: expected a vfix.FrameState, got " + describe(f));
    buffer[static_cast<std::size_t>(i)] = f.cast<const FrameState&>();
  }
}

Pose homogeneous_pose(const Eigen::Matrix4d& m, std::string_view who) {
  if (!(m.row(3).head<3>().isZero(0.0) && m(3, 3) == 1.0))
    fail(std::string(who) + ": expected a homogeneous 4x4 matrix with the bottom row [0, 0, 0, 1]");
  Pose p = Pose::Identity();
  p.linear() = m.topLeftCorner<3, 3>();
  p.translation() = m.topRightCorner<3, 1>();
  return p;
}

int input_frame(py::handle frame) { return frame.is_none() ? kBaseFrame : to_int(frame, "frame"); }

void bind_frames(py::module_& m) {
  bind_frame_setup(m);
  bind_frame_state(m);
  bind_frame_motion(m);
}

}  // namespace vfix::python
