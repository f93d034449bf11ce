#pragma once
/// @file
/// Building a RobotModel from a URDF description (file or string). The parser (urdfdom) is an
/// implementation detail: no urdfdom type appears here.
///
/// What is read: the serial chain of joints from the base link down to the tip link. Joints off
/// that chain are ignored (they may be of any type). On the chain, each joint must be revolute,
/// continuous, prismatic or fixed; its `<origin xyz rpy>` becomes Joint::origin (URDF
/// convention: translation, then the fixed-axis roll-pitch-yaw rotation Rz(y)·Ry(p)·Rx(r)), its
/// `<axis>` is normalized, and `<limit lower upper velocity>` gives the position and velocity
/// limits (the position limits of a continuous joint are ignored: they are ±inf).
///
/// Validation beyond urdfdom (which accepts semantically wrong models) — every model is
/// rejected at load time with std::invalid_argument naming the source, the joint or link and
/// what is wrong, when on the chain:
/// - a joint of type floating or planar (or unknown);
/// - a moving joint that mimics another joint (vfix treats every moving joint as independent);
/// - a moving joint whose axis is zero or not finite;
/// - a revolute or prismatic joint with lower > upper, or lower = upper (an empty range:
///   usually missing `lower`/`upper` attributes, which URDF defaults to 0; lock a joint by
///   declaring it `fixed`);
/// - a moving joint without a `<limit>` element or with a velocity limit that is not a
///   positive finite number (a continuous joint needs `<limit velocity=...>` too);
/// - a non-finite origin xyz or rpy, a non-finite limit;
/// anywhere in the file:
/// - a graph that is not a tree: a joint whose parent is its child, a link that is the child
///   of two joints, a cycle the root does not reach (urdfdom accepts all three);
/// - a link or joint name that name_problem() refuses (names.hpp: empty, control characters,
///   not UTF-8); names are shown escaped (escape_for_message()), messages are one line;
/// - XML elements nested more than 100 deep;
/// plus: a file that does not exist or cannot be read, XML that does not parse or a model that
/// urdfdom rejects (its message is included), a base or tip link that does not exist, a tip
/// that is not downstream of the base, base = tip. urdfdom's console output during parsing is
/// captured (into the exception message), never printed. The text is read as UTF-8. No walk
/// of the graph recurses: a 100 000-link chain loads, a 100 000-link cycle is named.

#include <string>
#include <string_view>

#include "vfix/kinematics/robot_model.hpp"

namespace vfix {

/// Loads the chain base → tip from a URDF file. Not real-time (parses, allocates).
/// @param path URDF file; it also names the model in error messages (RobotModel::source()).
/// @param tip  tip link; empty: the unique leaf link below the base (an error listing the
///             leaves if there are several).
/// @param base base link; empty: the URDF's root link. Need not be the root.
/// @throws std::invalid_argument naming the file and what is wrong (see the file comment).
RobotModel load_urdf_file(const std::string& path, std::string_view tip, std::string_view base = {});

/// Loads the chain base → tip from URDF XML text. Not real-time.
/// @param source names the model in error messages, e.g. "<string>" or the file it came from.
/// @throws std::invalid_argument as load_urdf_file.
RobotModel load_urdf_string(const std::string& xml, std::string_view tip, std::string_view base = {},
                            std::string source = "<string>");

}  // namespace vfix
