#pragma once
/// @file
/// Operator-input generators: the wanted tip motion Δx^d of Eq. (1), one OperatorInput per
/// control cycle, as a master device or the force sensor of a cooperative robot would give it.
///
/// Kinds (the `input:` section of a scenario, docs/scenario-format.md):
///   hold      Δx^d = 0
///   velocity  Δx_p^d = v·dt, Δx_r^d = ω·dt                       (open loop)
///   toward    Δx_p^d = min(speed·dt, ‖g − x_p‖) · (g − x_p)/‖g − x_p‖   (closed loop on the tip)
///   circle    Δx_p^d = c + r(cos θ_{k+1} û + sin θ_{k+1} v̂) − x_p, θ advancing 2π·dt/period
///             from the angle of the tip at the start of the phase (closed loop: the tip is
///             pulled onto the circle, as fast as the robot's limits allow)
///   file      row k of a 6×N table of increments [dx dy dz rx ry rz] (m, rad); zero after
///             the last row
/// Optional tremor (tremor.hpp) adds the increment p_k − p_{k−1} of a band-limited tremor
/// displacement to Δx_p^d of every kind. With an open-loop kind (hold, velocity, file) an
/// unconstrained tip therefore follows nominal path + p_k exactly.
///
/// Construction validates and allocates; start() and next() are real-time. next() is
/// steer(open_loop()): a wall-clock run produces open_loop() on an input thread, ahead of the
/// cycle, and steers on the control thread, which alone has the tool state of the cycle.

#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "vfix/control/tremor.hpp"
#include "vfix/fixtures/tool_state.hpp"
#include "vfix/problem/cycle_solver.hpp"

namespace vfix {

enum class InputKind { hold, velocity, toward, circle, file };

/// "hold", "velocity", "toward", "circle", "file".
constexpr std::string_view to_string(InputKind k) noexcept {
  switch (k) {
    case InputKind::hold:
      return "hold";
    case InputKind::velocity:
      return "velocity";
    case InputKind::toward:
      return "toward";
    case InputKind::circle:
      return "circle";
    case InputKind::file:
      return "file";
  }
  return "unknown";
}

/// What the operator does during one phase. Only the fields of `kind` are used.
struct InputSettings {
  InputKind kind = InputKind::hold;
  Vec3 linear = Vec3::Zero();            ///< velocity: tip velocity v [m/s], base frame
  Vec3 angular = Vec3::Zero();           ///< velocity: angular velocity ω [rad/s], base frame
  Vec3 target = Vec3::Zero();            ///< toward: goal g of the tip [m]
  double speed = 0.0;                    ///< toward: tip speed [m/s], > 0
  Vec3 center = Vec3::Zero();            ///< circle: centre c [m]
  Vec3 normal = Vec3::UnitZ();           ///< circle: normal of its plane (non-zero; normalized)
  double radius = 0.0;                   ///< circle: radius r [m], > 0
  double period = 0.0;                   ///< circle: time per turn [s], > 0
  Matrix6X increments;                   ///< file: one column per cycle, [dx dy dz rx ry rz] [m, rad]
  std::optional<TremorSettings> tremor;  ///< added tremor; none when empty
};

/// Produces the OperatorInput of every cycle of a phase.
class OperatorInputGenerator {
 public:
  /// Setup: validates the settings for their kind.
  /// @param dt control period [s], > 0.
  /// @throws std::invalid_argument naming the field that is wrong.
  OperatorInputGenerator(InputSettings settings, double dt) : settings_(std::move(settings)), dt_(dt) {
    auto fail = [](const std::string& what) { throw std::invalid_argument("input: " + what); };
    if (!(std::isfinite(dt) && dt > 0.0)) fail("the control period must be positive");
    const InputSettings& s = settings_;
    auto finite3 = [](const Vec3& v) { return v.allFinite(); };
    switch (s.kind) {
      case InputKind::hold:
        break;
      case InputKind::velocity:
        if (!finite3(s.linear)) fail("linear: expected a finite vector [m/s]");
        if (!finite3(s.angular)) fail("angular: expected a finite vector [rad/s]");
        break;
      case InputKind::toward:
        if (!finite3(s.target)) fail("target: expected a finite point [m]");
        if (!(std::isfinite(s.speed) && s.speed > 0.0)) fail("speed: expected a positive speed [m/s]");
        break;
      case InputKind::circle: {
        if (!finite3(s.center)) fail("center: expected a finite point [m]");
        const double nn = s.normal.norm();
        if (!(std::isfinite(nn) && nn > 0.0)) fail("normal: expected a non-zero finite vector");
        if (!(std::isfinite(s.radius) && s.radius > 0.0)) fail("radius: expected a positive length [m]");
        if (!(std::isfinite(s.period) && s.period > 0.0)) fail("period: expected a positive time [s]");
        settings_.normal /= nn;
        const Vec3& n = settings_.normal;
        // û: any unit vector ⊥ n̂ (the base axis least aligned with n̂), v̂ = n̂ × û.
        Eigen::Index least = 0;
        n.cwiseAbs().minCoeff(&least);
        u_ = n.cross(Vec3::Unit(least)).cross(n).normalized();
        v_ = n.cross(u_);
        break;
      }
      case InputKind::file:
        if (s.increments.cols() == 0) fail("file: expected at least one row of increments");
        if (!s.increments.allFinite()) fail("file: increments must be finite");
        break;
    }
    if (s.tremor) tremor_.emplace(*s.tremor, dt);
  }

  /// Starts the phase at tool state `s` (the circle's start angle; the file's first row).
  /// Real-time.
  void start(const ToolState& s) noexcept {
    cycle_ = 0;
    if (settings_.kind == InputKind::circle) {
      const Vec3 d = s.tip - settings_.center;
      const double x = d.dot(u_), y = d.dot(v_);
      theta_ = (x == 0.0 && y == 0.0) ? 0.0 : std::atan2(y, x);
    }
  }

  /// The wanted motion for the next cycle, the tool being at `s`. Real-time.
  OperatorInput next(const ToolState& s) noexcept { return steer(s, open_loop()); }

  /// The part of next() that does not depend on the tool (velocity, the file's row, the
  /// tremor), for an input thread that produces the inputs ahead of the control cycle;
  /// steer() adds the rest on the control thread. Advances the row and the tremor. Real-time.
  OperatorInput open_loop() noexcept {
    OperatorInput in;
    const InputSettings& p = settings_;
    switch (p.kind) {
      case InputKind::hold:
      case InputKind::toward:
      case InputKind::circle:
        break;
      case InputKind::velocity:
        in.linear = p.linear * dt_;
        in.angular = p.angular * dt_;
        break;
      case InputKind::file:
        if (cycle_ < p.increments.cols()) {
          in.linear = p.increments.col(cycle_).head<3>();
          in.angular = p.increments.col(cycle_).tail<3>();
        }
        break;
    }
    if (tremor_) {
      const Vec3 d = tremor_->increment();
      in.linear = steered() ? d : Vec3(in.linear + d);  // steer() adds the pull first, as next() does
    }
    ++cycle_;
    return in;
  }

  /// next() from open_loop()'s `open`: the closed-loop kinds (toward, circle) add their pull
  /// from the tool state `s` (the circle advances its angle); the others return `open`.
  /// Real-time.
  OperatorInput steer(const ToolState& s, OperatorInput open) noexcept {
    if (!steered()) return open;
    const InputSettings& p = settings_;
    Vec3 pull = Vec3::Zero();
    if (p.kind == InputKind::toward) {
      const Vec3 d = p.target - s.tip;
      const double dist = d.norm();
      const double step = std::min(p.speed * dt_, dist);
      if (dist > 0.0) pull = d * (step / dist);
    } else {
      theta_ += 2.0 * std::numbers::pi * dt_ / p.period;
      if (theta_ > std::numbers::pi) theta_ -= 2.0 * std::numbers::pi;
      const Vec3 goal = p.center + p.radius * (std::cos(theta_) * u_ + std::sin(theta_) * v_);
      pull = goal - s.tip;
    }
    open.linear = tremor_ ? Vec3(pull + open.linear) : pull;
    return open;
  }

  /// The kind closes the loop on the tool (toward, circle): its input needs steer().
  bool steered() const noexcept { return settings_.kind == InputKind::toward || settings_.kind == InputKind::circle; }

  /// The tremor displacement p_k of the last cycle [m] (zero without tremor).
  Vec3 tremor_position() const noexcept { return tremor_ ? tremor_->position() : Vec3::Zero(); }
  bool has_tremor() const noexcept { return tremor_.has_value(); }
  const InputSettings& settings() const noexcept { return settings_; }
  double dt() const noexcept { return dt_; }

 private:
  InputSettings settings_;
  double dt_;
  std::optional<TremorGenerator> tremor_;
  Vec3 u_ = Vec3::UnitX(), v_ = Vec3::UnitY();
  double theta_ = 0.0;
  Eigen::Index cycle_ = 0;
};

}  // namespace vfix
