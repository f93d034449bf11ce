#pragma once
/// @file
/// Unit slips: values that are valid but almost surely in the wrong unit (a tolerance in
/// millimetres written as metres, a duration in milliseconds written as seconds). Each
/// would run with a fixture effectively off or a robot that never gets anywhere, so the
/// runner reports them before the first cycle. Not real-time.

#include <string>
#include <vector>

#include "vfix/io/scenario.hpp"
#include "vfix/kinematics/robot_model.hpp"

namespace vfix {

/// A phase longer than this is reported [s] (an hour: milliseconds were probably meant).
inline constexpr double kUnitSlipDuration = 3600.0;

/// An upper bound on the distance from the base to the tool tip over the joint ranges [m]:
/// the sum of the joint offsets, the prismatic strokes and the tip offset.
double reach_bound(const RobotModel& model, const Vec3& tip_offset);
/// An upper bound on the tip speed at the joints' velocity limits [m/s]: each revolute joint
/// swings the tip at most at its rate times the reach, each prismatic joint adds its rate.
double tip_speed_bound(const RobotModel& model, double reach, double velocity_scale);

/// One line per suspicious value: "<file>: <key path>: <value and unit> is <why>; probably
/// <unit> was meant (<the value in that unit>)". Checked: metre tolerances and sphere radii
/// larger than the reach, phase durations over kUnitSlipDuration, input speeds and circle
/// radii beyond what the robot can do.
std::vector<std::string> unit_slip_warnings(const Scenario& scenario, const RobotModel& model);

}  // namespace vfix
