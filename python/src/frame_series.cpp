// The moving frames of a run from numpy arrays or from motions (frame_series.hpp).
#include "frame_series.hpp"

#include <string>

#include "frames_py.hpp"

namespace vfix::python {
namespace {

std::string shape_wanted(Eigen::Index cycles, Eigen::Index frames, const char* tail) {
  return "(cycles, frame_count" + std::string(tail) + ") = (" + std::to_string(cycles) + ", " + std::to_string(frames) +
         tail + ")";
}

/// `obj` as a float64 array of shape (cycles, frames, tail...). @throws naming `name`.
py::array_t<double> series_array(py::handle obj, const char* name, Eigen::Index cycles, Eigen::Index frames,
                                 std::initializer_list<py::ssize_t> tail, const char* tail_text) {
  const py::array_t<double> a = as_float_array(obj, name);
  bool ok = a.ndim() == static_cast<py::ssize_t>(2 + tail.size()) && a.shape(0) == cycles && a.shape(1) == frames;
  py::ssize_t d = 2;
  for (const py::ssize_t t : tail) ok = ok && a.shape(d++) == t;
  if (!ok)
    fail(std::string(name) + ": expected an array of shape " + shape_wanted(cycles, frames, tail_text) +
         ", got shape " + shape_text(a));
  return a;
}

[[noreturn]] void not_finite(const char* name, Eigen::Index k, Eigen::Index i, const std::string& at, double v) {
  fail(std::string(name) + "[" + std::to_string(k) + ", " + std::to_string(i) + at +
       "]: expected a finite number, got " + std::to_string(v));
}

}  // namespace

FrameSeries::FrameSeries(const FrameArgs& args, Eigen::Index cycles, int frames, double dt)
    : cycles_(cycles), frames_(frames) {
  if (!args.motions.is_none() && !args.poses.is_none())
    fail("motions: give frame_poses or motions, not both (the motions give the poses)");
  if (!args.twists.is_none() && args.poses.is_none())
    fail("frame_twists: given without frame_poses (the twists go with the poses)");
  if (args.poses.is_none() && args.motions.is_none()) return;
  given_ = true;
  states_.resize(static_cast<std::size_t>(cycles_ * frames_));
  if (!args.motions.is_none()) {
    read_motions(args.motions);
    return;
  }
  read_poses(series_array(args.poses, "frame_poses", cycles_, frames_, {4, 4}, ", 4, 4"));
  if (args.twists.is_none())
    estimate_twists(dt);
  else
    read_twists(series_array(args.twists, "frame_twists", cycles_, frames_, {6}, ", 6"));
}

void FrameSeries::read_motions(py::handle motions) {
  if (!py::isinstance<py::sequence>(motions) || py::isinstance<py::str>(motions))
    fail("motions: expected a list of vfix.FrameMotion (one per moving frame), got " + describe(motions));
  const auto seq = py::reinterpret_borrow<py::sequence>(motions);
  if (static_cast<Eigen::Index>(seq.size()) != frames_)
    fail("motions: expected " + std::to_string(frames_) + " vfix.FrameMotion (one per moving frame), got " +
         std::to_string(seq.size()));
  for (std::size_t i = 0; i < seq.size(); ++i) {
    const std::string who = "motions[" + std::to_string(i) + "]";
    if (!py::isinstance<FrameMotionSettings>(seq[i]))
      fail(who + ": expected a vfix.FrameMotion, got " + describe(seq[i]));
    motions_.push_back(frame_motion(seq[i].cast<const FrameMotionSettings&>(), who));
  }
}

std::span<const FrameState> FrameSeries::at(Eigen::Index k, double t_reached) noexcept {
  FrameState* states = states_.data() + k * frames_;
  for (std::size_t i = 0; i < motions_.size(); ++i) states[i] = motions_[i].at(t_reached);
  return {states, static_cast<std::size_t>(frames_)};
}

void FrameSeries::read_poses(const py::array_t<double>& poses) {
  const auto a = poses.unchecked<4>();
  Eigen::Matrix4d m;
  for (Eigen::Index k = 0; k < cycles_; ++k)
    for (Eigen::Index i = 0; i < frames_; ++i) {
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) {
          m(r, c) = a(k, i, r, c);
          if (!std::isfinite(m(r, c)))
            not_finite("frame_poses", k, i, ", " + std::to_string(r) + ", " + std::to_string(c), m(r, c));
        }
      const std::string who = "frame_poses[" + std::to_string(k) + ", " + std::to_string(i) + "]";
      states_[static_cast<std::size_t>(k * frames_ + i)].pose = homogeneous_pose(m, who);
    }
}

void FrameSeries::read_twists(const py::array_t<double>& twists) {
  const auto a = twists.unchecked<3>();
  for (Eigen::Index k = 0; k < cycles_; ++k)
    for (Eigen::Index i = 0; i < frames_; ++i) {
      FrameState& s = states_[static_cast<std::size_t>(k * frames_ + i)];
      for (int c = 0; c < 6; ++c) {
        const double v = a(k, i, c);
        if (!std::isfinite(v)) not_finite("frame_twists", k, i, ", " + std::to_string(c), v);
        (c < 3 ? s.linear[c] : s.angular[c - 3]) = v;
      }
    }
}

void FrameSeries::estimate_twists(double dt) noexcept {
  if (cycles_ < 2) return;  // one cycle: at rest
  for (Eigen::Index k = 0; k < cycles_; ++k)
    for (Eigen::Index i = 0; i < frames_; ++i) {
      const Eigen::Index from = k == 0 ? 0 : k - 1;
      FrameState& s = states_[static_cast<std::size_t>(k * frames_ + i)];
      twist_between(states_[static_cast<std::size_t>(from * frames_ + i)].pose,
                    states_[static_cast<std::size_t>((from + 1) * frames_ + i)].pose, dt, s);
    }
}

void FrameSeries::report(py::dict& out) const {
  if (!given_) return;
  py::array_t<double> poses({cycles_, frames_, Eigen::Index(4), Eigen::Index(4)});
  py::array_t<double> twists({cycles_, frames_, Eigen::Index(6)});
  auto p = poses.mutable_unchecked<4>();
  auto w = twists.mutable_unchecked<3>();
  for (Eigen::Index k = 0; k < cycles_; ++k)
    for (Eigen::Index i = 0; i < frames_; ++i) {
      const FrameState& s = states_[static_cast<std::size_t>(k * frames_ + i)];
      const Eigen::Matrix4d m = s.pose.matrix();
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) p(k, i, r, c) = m(r, c);
      for (int c = 0; c < 3; ++c) {
        w(k, i, c) = s.linear[c];
        w(k, i, c + 3) = s.angular[c];
      }
    }
  out["frame_poses"] = poses;
  out["frame_twists"] = twists;
}

}  // namespace vfix::python
