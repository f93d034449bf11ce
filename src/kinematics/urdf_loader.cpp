// URDF → RobotModel: parse with urdfdom (its console output captured), extract the chain
// base → tip, validate what urdfdom lets through, convert to vfix::Joint.
#include "vfix/kinematics/urdf.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <console_bridge/console.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>
#include <cstdio>

namespace vfix {
namespace {

/// Error messages are one line: names taken from the file may hold control characters
/// (a newline in a link name), which are shown escaped.
std::string escape_controls(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (u < 0x20 || u == 0x7f) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", u);
      out += hex;
    } else {
      out.push_back(c);
    }
  }
  return out;
}

[[noreturn]] void fail(const std::string& source, const std::string& what) {
  throw std::invalid_argument(escape_controls(source + ": " + what));
}

std::string in_quotes(std::string_view s) {
  std::string out(1, '\'');
  out.append(s);
  out.push_back('\'');
  return out;
}

/// Collects what urdfdom prints through console_bridge, so that it reaches the user once, inside
/// the exception message, instead of on the console.
class CaptureHandler final : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level < console_bridge::CONSOLE_BRIDGE_LOG_WARN) return;
    std::string line;
    for (char c : text) line += (c == '\n' || c == '\r') ? ' ' : c;
    while (!line.empty() && line.back() == ' ') line.pop_back();
    if (line.empty()) return;
    for (const auto& m : messages_)
      if (m == line) return;
    messages_.push_back(std::move(line));
  }
  std::string summary() const {
    std::string out;
    for (const auto& m : messages_) out += (out.empty() ? "" : "; ") + m;
    return out.empty() ? "urdfdom gave no reason" : out;
  }

 private:
  std::vector<std::string> messages_;
};

urdf::ModelInterfaceSharedPtr parse(const std::string& xml, const std::string& source) {
  // console_bridge's handler is process-global: one parse at a time swaps it.
  static std::mutex mutex;
  const std::lock_guard<std::mutex> lock(mutex);
  CaptureHandler capture;
  console_bridge::useOutputHandler(&capture);
  urdf::ModelInterfaceSharedPtr model;
  std::string exception_text;
  try {
    // TinyXML 1 (under urdfdom) compares entity names with strncmp past the end of a text
    // that ends inside an entity ("...&am"): an out-of-bounds read found by fuzzing. Trailing
    // spaces, which XML ignores after the root element, keep that read inside the buffer.
    model = urdf::parseURDF(xml + std::string(16, ' '));
  } catch (const std::exception& e) {
    exception_text = e.what();
  } catch (...) {
    exception_text = "unknown exception from urdfdom";
  }
  console_bridge::restorePreviousOutputHandler();
  if (!model) {
    std::string why = capture.summary();
    if (!exception_text.empty()) why = exception_text + "; " + why;
    fail(source, "not a valid URDF: " + why);
  }
  return model;
}

std::string list_names(const std::vector<std::string>& names, std::size_t max_shown = 12) {
  std::string out;
  for (std::size_t i = 0; i < names.size() && i < max_shown; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > max_shown) out += ", ... (" + std::to_string(names.size()) + " in all)";
  return out;
}

std::vector<std::string> all_link_names(const urdf::ModelInterface& model) {
  std::vector<std::string> names;
  for (const auto& [name, link] : model.links_) names.push_back(name);
  return names;
}

/// Leaf links in the subtree below `base` (base itself excluded), depth first.
void collect_leaves(const urdf::Link& link, std::vector<std::string>& leaves, bool is_base) {
  if (link.child_links.empty()) {
    if (!is_base) leaves.push_back(link.name);
    return;
  }
  for (const auto& child : link.child_links)
    if (child) collect_leaves(*child, leaves, false);
}

std::string joint_ref(const urdf::Joint& j) { return "joint " + in_quotes(j.name); }

std::string type_name(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE: return "revolute";
    case urdf::Joint::CONTINUOUS: return "continuous";
    case urdf::Joint::PRISMATIC: return "prismatic";
    case urdf::Joint::FIXED: return "fixed";
    case urdf::Joint::FLOATING: return "floating";
    case urdf::Joint::PLANAR: return "planar";
    default: return "unknown";
  }
}

/// Shortest text that reads back as v, independent of the locale ("0.2", not "0,2000…01").
std::string number(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

Joint convert(const urdf::Joint& uj, const std::string& source) {
  const std::string ref = joint_ref(uj);
  Joint j;
  j.name = uj.name;
  j.parent_link = uj.parent_link_name;
  j.child_link = uj.child_link_name;
  switch (uj.type) {
    case urdf::Joint::REVOLUTE: j.type = JointType::revolute; break;
    case urdf::Joint::CONTINUOUS: j.type = JointType::continuous; break;
    case urdf::Joint::PRISMATIC: j.type = JointType::prismatic; break;
    case urdf::Joint::FIXED: j.type = JointType::fixed; break;
    default:
      fail(source, ref + ": type " + type_name(uj.type) +
                       " is not supported on the chain (expected revolute, continuous, prismatic or fixed)");
  }

  const urdf::Pose& o = uj.parent_to_joint_origin_transform;
  const Vec3 xyz(o.position.x, o.position.y, o.position.z);
  if (!xyz.allFinite()) fail(source, ref + ": origin xyz is not finite");
  const Eigen::Quaterniond quat(o.rotation.w, o.rotation.x, o.rotation.y, o.rotation.z);
  if (!quat.coeffs().allFinite() || quat.norm() < 0.5) fail(source, ref + ": origin rpy is not finite");
  j.origin = Pose::Identity();
  j.origin.translation() = xyz;
  j.origin.linear() = quat.normalized().toRotationMatrix();

  if (!j.moves()) return j;

  if (uj.mimic)
    fail(source, ref + ": mimics joint " + in_quotes(uj.mimic->joint_name) +
                     "; mimic joints on the chain are not supported (every moving joint is independent)");

  const Vec3 axis(uj.axis.x, uj.axis.y, uj.axis.z);
  if (!axis.allFinite()) fail(source, ref + ": axis is not finite");
  if (axis.norm() < 1e-9)
    fail(source, ref + ": axis (" + number(axis.x()) + " " + number(axis.y()) + " " + number(axis.z()) +
                     ") has zero length (expected a non-zero direction)");
  j.axis = axis.normalized();

  if (!uj.limits)
    fail(source, ref + ": no <limit> element (a " + type_name(uj.type) +
                     " joint needs at least a velocity limit, <limit velocity=\"...\"/>)");
  const urdf::JointLimits& lim = *uj.limits;
  if (!std::isfinite(lim.velocity) || lim.velocity <= 0.0)
    fail(source, ref + ": velocity limit must be a positive finite number, got " + number(lim.velocity));
  j.velocity = lim.velocity;
  if (j.type == JointType::continuous) return j;  // position limits: ±inf (RobotModel sets them)

  if (!std::isfinite(lim.lower) || !std::isfinite(lim.upper))
    fail(source, ref + ": position limits must be finite, got lower " + number(lim.lower) + ", upper " +
                     number(lim.upper));
  if (lim.lower > lim.upper)
    fail(source, ref + ": lower limit " + number(lim.lower) + " is above upper limit " + number(lim.upper));
  if (lim.lower == lim.upper)
    fail(source, ref + ": lower limit equals upper limit (" + number(lim.lower) +
                     "): the range is empty (missing lower/upper attributes default to 0; declare a locked joint 'fixed')");
  j.lower = lim.lower;
  j.upper = lim.upper;
  return j;
}

RobotModel build(const urdf::ModelInterface& model, std::string_view tip, std::string_view base,
                 const std::string& source) {
  const urdf::LinkConstSharedPtr root = model.getRoot();
  if (!root) fail(source, "the URDF has no root link");

  urdf::LinkConstSharedPtr base_link = root;
  if (!base.empty()) {
    base_link = model.getLink(std::string(base));
    if (!base_link)
      fail(source, "base link " + in_quotes(base) + " does not exist (links: " + list_names(all_link_names(model)) + ")");
  }

  std::string tip_name(tip);
  if (tip_name.empty()) {
    std::vector<std::string> leaves;
    collect_leaves(*base_link, leaves, true);
    if (leaves.empty()) fail(source, "no tip link given and base link " + in_quotes(base_link->name) + " has no links below it");
    if (leaves.size() > 1)
      fail(source, "no tip link given and the links below " + in_quotes(base_link->name) +
                       " have several leaves; name one as the tip: " + list_names(leaves));
    tip_name = leaves.front();
  }
  const urdf::LinkConstSharedPtr tip_link = model.getLink(tip_name);
  if (!tip_link)
    fail(source, "tip link " + in_quotes(tip_name) + " does not exist (links: " + list_names(all_link_names(model)) + ")");
  if (tip_link->name == base_link->name)
    fail(source, "tip link and base link are the same link " + in_quotes(tip_name) + " (the chain has no joints)");

  // Walk up from the tip to the base.
  std::vector<const urdf::Joint*> reversed;
  std::vector<std::string> path{tip_link->name};
  for (urdf::LinkConstSharedPtr link = tip_link; link->name != base_link->name;) {
    const urdf::JointConstSharedPtr pj = link->parent_joint;
    const urdf::LinkConstSharedPtr parent = link->getParent();
    if (!pj || !parent) {
      std::string chain;
      for (auto it = path.rbegin(); it != path.rend(); ++it) chain += (chain.empty() ? "" : " -> ") + *it;
      fail(source, "tip link " + in_quotes(tip_name) + " is not downstream of base link " + in_quotes(base_link->name) +
                       " (its chain from the root is " + chain + ")");
    }
    reversed.push_back(pj.get());
    path.push_back(parent->name);
    link = parent;
  }

  std::vector<Joint> chain;
  chain.reserve(reversed.size());
  for (auto it = reversed.rbegin(); it != reversed.rend(); ++it) chain.push_back(convert(**it, source));
  return RobotModel(std::move(chain), source);
}

}  // namespace

RobotModel load_urdf_string(const std::string& xml, std::string_view tip, std::string_view base,
                            std::string source) {
  if (xml.find_first_not_of(" \t\r\n") == std::string::npos) fail(source, "the URDF text is empty");
  const urdf::ModelInterfaceSharedPtr model = parse(xml, source);
  try {
    return build(*model, tip, base, source);
  } catch (const std::invalid_argument& e) {
    // RobotModel's own checks quote names from the file too: keep the message one line.
    throw std::invalid_argument(escape_controls(e.what()));
  }
}

RobotModel load_urdf_file(const std::string& path, std::string_view tip, std::string_view base) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) fail(path, "cannot open the URDF file: it is a directory");
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    fail(path, std::string("cannot open the URDF file: ") + (err ? std::strerror(err) : "unknown error"));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail(path, "cannot read the URDF file");
  return load_urdf_string(text.str(), tip, base, path);
}

}  // namespace vfix
