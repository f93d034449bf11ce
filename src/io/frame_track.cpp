// The scenario's moving frames over a run (frame_track.hpp), and the frame setup of a phase.
#include "frame_track.hpp"

namespace vfix {

int frame_index(const Scenario& s, const std::string& name) {
  for (std::size_t i = 0; i < s.frames.size(); ++i)
    if (s.frames[i].name == name) return static_cast<int>(i);
  return kBaseFrame;
}

FrameSetup make_frame_setup(const Scenario& s, const PhaseSpec& phase) {
  FrameSetup setup;
  setup.frames = static_cast<int>(s.frames.size());
  for (const auto& f : phase.fixtures) setup.fixture_frames.push_back(frame_index(s, f.frame));
  return setup;
}

namespace detail {

FrameTrack::FrameTrack(const Scenario& s, int dof) {
  for (const auto& f : s.frames) {
    try {
      motions_.emplace_back(f.motion, f.tracker);
    } catch (const std::invalid_argument& e) {
      throw ScenarioError(s.file + ": " + f.key_path + ": " + e.what());
    }
  }
  truth_.resize(motions_.size());
  reported_.resize(motions_.size());
  reported_now_.assign(motions_.size(), Pose::Identity());
  buffer_.assign(motions_.size(), ToolState(dof));
  advance(0.0);
}

void FrameTrack::advance(double t_next) noexcept {
  for (std::size_t i = 0; i < motions_.size(); ++i) {
    reported_now_[i] = reported_[i].pose;
    truth_[i] = motions_[i].at(t_next);
    reported_[i] = motions_[i].tracked(t_next);
  }
}

const ToolState& FrameTrack::after_in(int i, const ToolState& s) noexcept {
  if (i == kBaseFrame) return s;
  express_in(truth(i), s, true, buffer_[static_cast<std::size_t>(i)]);
  return buffer_[static_cast<std::size_t>(i)];
}

const ToolState& FrameTrack::now_in(int i, const ToolState& s) noexcept {
  if (i == kBaseFrame) return s;
  express_in(reported_now_[static_cast<std::size_t>(i)], s, true, buffer_[static_cast<std::size_t>(i)]);
  return buffer_[static_cast<std::size_t>(i)];
}

}  // namespace detail
}  // namespace vfix
