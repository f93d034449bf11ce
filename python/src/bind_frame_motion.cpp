// vfix.FrameMotion: how a moving frame moves, the `motion:` of a scenario's `frames:`
// (include/vfix/control/frame_motion.hpp, docs/scenario-format.md "frames"); SI units.
#include <string>

#include "frames_py.hpp"
#include "settings_class.hpp"

namespace vfix::python {
namespace {

/// (n, 4, 4) homogeneous matrices, one per time of a `file` motion.
std::vector<Pose> poses_of(py::handle obj) {
  const py::array_t<double> a = as_float_array(obj, "FrameMotion.poses");
  if (a.ndim() != 3 || a.shape(1) != 4 || a.shape(2) != 4)
    fail("FrameMotion.poses: expected an array of shape (n, 4, 4), got shape " + shape_text(a));
  const auto r = a.unchecked<3>();
  std::vector<Pose> out;
  for (py::ssize_t k = 0; k < a.shape(0); ++k) {
    Eigen::Matrix4d m;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) m(i, j) = r(k, i, j);
    const std::string who = "FrameMotion.poses[" + std::to_string(k) + "]";
    require_finite(m, who);
    out.push_back(homogeneous_pose(m, who));
  }
  return out;
}

py::array_t<double> matrices_of(const std::vector<Pose>& poses) {
  py::array_t<double> out({static_cast<py::ssize_t>(poses.size()), py::ssize_t(4), py::ssize_t(4)});
  auto w = out.mutable_unchecked<3>();
  for (std::size_t k = 0; k < poses.size(); ++k)
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) w(static_cast<py::ssize_t>(k), i, j) = poses[k].matrix()(i, j);
  return out;
}

}  // namespace

FrameMotion frame_motion(const FrameMotionSettings& settings, const std::string& who) {
  try {
    return FrameMotion(settings);
  } catch (const std::invalid_argument& e) {
    fail(who + ": " + e.what());
  }
}

void bind_frame_motion(py::module_& m) {
  using S = FrameMotionSettings;
  SettingsClass<S> c(m, "FrameMotion",
                     "How a moving frame moves (a scenario's frames: motion:): theta(t) = amplitude*sin(2*pi*"
                     "frequency*t + phase); the pose in the base at time t [s] is state(t); SI units");
  c.custom(
       "kind",
       [](const S& s) {
         static constexpr const char* words[] = {"fixed", "rotate", "translate", "file"};
         return std::string(words[static_cast<int>(s.kind)]);
       },
       [](S& s, py::handle v) {
         s.kind = to_choice<FrameMotionKind>(v, "FrameMotion.kind",
                                             {{"fixed", FrameMotionKind::fixed},
                                              {"rotate", FrameMotionKind::rotate},
                                              {"translate", FrameMotionKind::translate},
                                              {"file", FrameMotionKind::file}});
       },
       "'fixed', 'rotate' (about the line through center along axis), 'translate' (along axis) or 'file' "
       "(times, poses interpolated)")
      .vec3("translation", &S::translation, "fixed: the frame's origin [m]")
      .vec3("rpy", &S::rpy, "fixed: roll, pitch, yaw, R = Rz Ry Rx [rad]")
      .vec3("center", &S::center, "rotate: a point of the rotation axis [m]")
      .vec3("axis", &S::axis, "rotate: the axis; translate: the direction (normalized)")
      .real("amplitude", &S::amplitude, "rotate [rad], translate [m]")
      .real("frequency", &S::frequency, "[Hz], >= 0")
      .real("phase", &S::phase, "[rad]")
      .custom(
          "times", [](const S& s) { return s.times; },
          [](S& s, py::handle v) {
            const VecX t = to_vector(v, "FrameMotion.times");
            s.times.assign(t.data(), t.data() + t.size());
          },
          "file: strictly increasing times [s]")
      .custom(
          "poses", [](const S& s) { return matrices_of(s.poses); }, [](S& s, py::handle v) { s.poses = poses_of(v); },
          "file: the pose in the base at each time, (n, 4, 4); interpolated (rotations by slerp), held outside")
      .finish()
      .def(
          "state", [](const S& s, double t) { return frame_motion(s, "FrameMotion").at(t); }, py::arg("t"),
          "the frame's pose in the base and its twist at time t [s]");
}

}  // namespace vfix::python
