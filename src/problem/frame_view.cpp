// The tool expressed in the fixtures' moving frames (docs/cycle.md, "Moving frames").
#include "frame_view.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace vfix {

Pose pose_before(const FrameState& frame, double dt) noexcept {
  const Vec3 turn = -frame.angular * dt;
  const double angle = turn.norm();
  Pose out = frame.pose;
  if (angle > 0.0) out.linear() = Eigen::AngleAxisd(angle, turn / angle).toRotationMatrix() * frame.pose.linear();
  out.translation() = frame.pose.translation() - frame.linear * dt;
  return out;
}

void twist_between(const Pose& a, const Pose& b, double dt, FrameState& out) noexcept {
  const Eigen::AngleAxisd turn(b.linear() * a.linear().transpose());
  out.angular = turn.axis() * (turn.angle() / dt);
  out.linear = (b.translation() - a.translation()) / dt;
}

void express_in(const Pose& frame, const ToolState& s, bool with_jacobian, ToolState& out) noexcept {
  const Mat3 rt = frame.linear().transpose();
  out.tip.noalias() = rt * (s.tip - frame.translation());
  out.rotation.noalias() = rt * s.rotation;
  out.axis.noalias() = rt * s.axis;
  if (!with_jacobian) return;
  out.jacobian.topRows<3>().noalias() = rt * s.jacobian.topRows<3>();
  out.jacobian.bottomRows<3>().noalias() = rt * s.jacobian.bottomRows<3>();
}

namespace detail {

namespace {

/// How far `a` is from `b` where the tool is: the displacement of the tip by a b⁻¹, and its
/// angle, compared by its cosine (tr(R_a R_bᵀ) − 1)/2 = cos θ: no inverse, no axis–angle.
bool within(const Pose& a, const Pose& b, const Vec3& tip, double distance, double cos_angle) noexcept {
  const Mat3 turn = a.linear() * b.linear().transpose();
  const Vec3 moved = turn * (tip - b.translation()) + a.translation() - tip;
  return moved.norm() <= distance && 0.5 * (turn.trace() - 1.0) >= cos_angle;
}

bool orthonormal(const Mat3& r) noexcept {
  constexpr double kTolerance = 1e-9;
  return (r.transpose() * r - Mat3::Identity()).cwiseAbs().maxCoeff() <= kTolerance && r.determinant() > 0.0;
}

}  // namespace

FrameView::FrameView(const FrameSetup& setup, int fixtures, int dof)
    : fixture_frames_(setup.fixture_frames), jump_distance_(setup.jump_distance) {
  if (setup.frames < 0)
    throw std::invalid_argument("FrameSetup.frames: expected a count >= 0, got " + std::to_string(setup.frames));
  if (!fixture_frames_.empty() && static_cast<int>(fixture_frames_.size()) != fixtures)
    throw std::invalid_argument("FrameSetup.fixture_frames: expected one entry per fixture (" +
                                std::to_string(fixtures) + "), got " + std::to_string(fixture_frames_.size()));
  for (std::size_t f = 0; f < fixture_frames_.size(); ++f)
    if (fixture_frames_[f] < kBaseFrame || fixture_frames_[f] >= setup.frames)
      throw std::invalid_argument("FrameSetup.fixture_frames[" + std::to_string(f) + "]: expected a frame in [0, " +
                                  std::to_string(setup.frames) + ") or kBaseFrame, got " +
                                  std::to_string(fixture_frames_[f]));
  if (!(setup.jump_distance > 0.0) || !std::isfinite(setup.jump_distance))
    throw std::invalid_argument("FrameSetup.jump_distance: expected a finite number > 0 [m]");
  if (!(setup.jump_angle > 0.0) || !std::isfinite(setup.jump_angle))
    throw std::invalid_argument("FrameSetup.jump_angle: expected a finite number > 0 [rad]");
  // From π on every turn is within the bound: a cosine below any turn's.
  cos_jump_angle_ = setup.jump_angle >= std::numbers::pi ? -2.0 : std::cos(setup.jump_angle);
  const auto n = static_cast<std::size_t>(setup.frames);
  next_.assign(n, FrameState{});
  now_.assign(n, Pose::Identity());
  last_next_.assign(n, Pose::Identity());
  registry_.assign(n, FrameState{});
  before_.assign(n, ToolState(dof));
  after_.assign(n, ToolState(dof));
  now_state_.assign(n, ToolState(dof));
}

bool FrameView::take(std::span<const FrameState> frames) noexcept {
  if (static_cast<int>(frames.size()) != count()) return false;
  for (const FrameState& s : frames)
    if (!s.pose.matrix().allFinite() || !s.linear.allFinite() || !s.angular.allFinite() ||
        !orthonormal(s.pose.linear()))
      return false;
  for (std::size_t i = 0; i < frames.size(); ++i) next_[i] = frames[i];
  return true;
}

void FrameView::set_registry(std::span<const FrameState> frames) noexcept {
  if (frames.size() != registry_.size()) return;
  for (std::size_t i = 0; i < frames.size(); ++i) registry_[i] = frames[i];
}

void FrameView::sense(const ToolState& before, double dt) noexcept {
  for (std::size_t i = 0; i < next_.size(); ++i) {
    const Pose moved_back = pose_before(next_[i], dt);
    const bool steady = have_last_ && within(last_next_[i], moved_back, before.tip, jump_distance_, cos_jump_angle_);
    now_[i] = steady ? last_next_[i] : moved_back;
    last_next_[i] = next_[i].pose;
    express_in(next_[i].pose, before, true, before_[i]);
    express_in(now_[i], before, false, now_state_[i]);
  }
  have_last_ = true;
}

void FrameView::express_after(const ToolState& after) noexcept {
  for (std::size_t i = 0; i < next_.size(); ++i) express_in(next_[i].pose, after, false, after_[i]);
}

void FrameView::express_after_jacobian(const ToolState& after) noexcept {
  for (std::size_t i = 0; i < next_.size(); ++i) express_in(next_[i].pose, after, true, after_[i]);
}

const ToolState& FrameView::next(int f, const ToolState& base, Slot slot) const noexcept {
  const int i = frame_of(f);
  if (i == kBaseFrame) return base;
  return slot == Slot::before ? before_[std::size_t(i)] : after_[std::size_t(i)];
}

const ToolState& FrameView::now(int f, const ToolState& base) const noexcept {
  const int i = frame_of(f);
  return i == kBaseFrame ? base : now_state_[std::size_t(i)];
}

OperatorInput FrameView::in_base(const OperatorInput& in, const Vec3& tip) const noexcept {
  if (in.frame == kBaseFrame) return in;
  const auto i = static_cast<std::size_t>(in.frame);
  const Pose& to = next_[i].pose;
  const Pose carry = to * now_[i].inverse(Eigen::Isometry);  // the frame's motion over the cycle
  const Eigen::AngleAxisd turn(carry.linear());
  OperatorInput out;
  out.linear = carry * tip - tip + to.linear() * in.linear;
  out.angular = turn.axis() * turn.angle() + to.linear() * in.angular;
  return out;
}

}  // namespace detail

}  // namespace vfix
