// Unit-slip warnings (scenario_checks.hpp).
#include "vfix/io/scenario_checks.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

namespace vfix {
namespace {

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

/// Collects the warnings of one scenario against the robot's bounds.
class SlipFinder {
 public:
  SlipFinder(const Scenario& s, double reach, double speed) : s_(s), reach_(reach), speed_(speed) {}

  void longer_than_reach(const std::string& key, double metres, const std::string& what) {
    if (metres > reach_)
      add(key, fmt(metres) + " m is larger than the robot's reach (about " + fmt(reach_) + " m, " + what +
                   "); probably millimetres were meant (" + fmt(metres * 1e-3) + " m)");
  }
  void faster_than_robot(const std::string& key, double speed) {
    if (speed > speed_)
      add(key, fmt(speed) + " m/s is beyond what the joints can move the tip at (about " + fmt(speed_) +
                   " m/s); probably mm/s were meant (" + fmt(speed * 1e-3) + " m/s)");
  }
  void duration(const std::string& key, double seconds) {
    if (seconds > kUnitSlipDuration)
      add(key, fmt(seconds) + " s is " + fmt(seconds / 3600.0) + " hours; probably milliseconds were meant (" +
                   fmt(seconds * 1e-3) + " s)");
  }
  void fixture(const FixtureSpec& f) {
    const bool angular = f.type == FixtureType::direction || f.type == FixtureType::spin;
    if (!angular) longer_than_reach(f.key_path + ".epsilon", f.epsilon, "a tolerance this large never binds");
    if (f.type == FixtureType::sphere) longer_than_reach(f.key_path + ".radius", f.radius, "the whole workspace");
  }
  void input(const PhaseSpec& phase) {
    const InputSettings& in = phase.input;
    const std::string key = phase.key_path + ".input";
    if (in.kind == InputKind::velocity) faster_than_robot(key + ".linear", in.linear.norm());
    if (in.kind == InputKind::toward) faster_than_robot(key + ".speed", in.speed);
    if (in.kind == InputKind::circle) {
      longer_than_reach(key + ".radius", in.radius, "the circle leaves the workspace");
      faster_than_robot(key + ".period", 2.0 * std::numbers::pi * in.radius / in.period);
    }
  }
  std::vector<std::string> take() { return std::move(warnings_); }

 private:
  void add(const std::string& key, const std::string& what) { warnings_.push_back(s_.file + ": " + key + ": " + what); }
  const Scenario& s_;
  double reach_, speed_;
  std::vector<std::string> warnings_;
};

}  // namespace

double reach_bound(const RobotModel& model, const Vec3& tip_offset) {
  double reach = tip_offset.norm();
  for (const Joint& j : model.chain()) {
    reach += j.origin.translation().norm();
    if (j.type == JointType::prismatic && std::isfinite(j.lower) && std::isfinite(j.upper))
      reach += std::max(std::abs(j.lower), std::abs(j.upper));
  }
  return reach;
}

double tip_speed_bound(const RobotModel& model, double reach, double velocity_scale) {
  double speed = 0.0;
  for (int k = 0; k < model.dof(); ++k) {
    const Joint& j = model.joint(k);
    speed += velocity_scale * j.velocity * (j.type == JointType::prismatic ? 1.0 : reach);
  }
  return speed;
}

std::vector<std::string> unit_slip_warnings(const Scenario& s, const RobotModel& model) {
  const double reach = reach_bound(model, s.robot.tip_offset);
  SlipFinder finder(s, reach, tip_speed_bound(model, reach, s.control.velocity_scale));
  for (const auto& phase : s.phases) {
    finder.duration(phase.key_path + ".duration", phase.duration);
    for (const auto& f : phase.fixtures) finder.fixture(f);
    finder.input(phase);
  }
  return finder.take();
}

}  // namespace vfix
