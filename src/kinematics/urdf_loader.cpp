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

#include "urdf_tree.hpp"
#include "vfix/kinematics/names.hpp"

namespace vfix {
namespace {

using urdf_detail::fail;
using urdf_detail::in_quotes;
using urdf_detail::list_names;

/// Deepest element nesting accepted. TinyXML parses (and frees) nested elements recursively, so
/// a file of 10^5 nested elements overflows the stack; a URDF needs about 5 levels
/// (robot/link/visual/geometry/mesh), generated ones with plugin blocks a few more.
constexpr int kMaxXmlDepth = 100;

/// Position of the '>' closing the markup that starts at `from`, skipping quoted attribute values.
std::size_t markup_end(const std::string& xml, std::size_t from) {
  char quote = 0;
  for (std::size_t i = from; i < xml.size(); ++i) {
    if (quote) {
      if (xml[i] == quote) quote = 0;
    } else if (xml[i] == '"' || xml[i] == '\'') {
      quote = xml[i];
    } else if (xml[i] == '>') {
      return i;
    }
  }
  return std::string::npos;
}

/// Refuses elements nested deeper than kMaxXmlDepth before TinyXML sees them. Comments, CDATA,
/// processing instructions and declarations (<!DOCTYPE ...>) do not nest; text holds no '<'.
void check_xml_depth(const std::string& xml, const std::string& source) {
  int depth = 0;
  for (std::size_t i = xml.find('<'); i != std::string::npos; i = xml.find('<', i)) {
    const auto skip_to = [&](std::string_view end) {
      const std::size_t e = xml.find(end, i);
      return e == std::string::npos ? e : e + end.size();
    };
    const std::string_view at = std::string_view(xml).substr(i);
    std::size_t next = 0;
    if (at.starts_with("<!--")) {
      next = skip_to("-->");
    } else if (at.starts_with("<![CDATA[")) {
      next = skip_to("]]>");
    } else if (at.starts_with("<?")) {
      next = skip_to("?>");
    } else {
      const std::size_t end = markup_end(xml, i + 1);
      if (end == std::string::npos) return;  // unterminated: TinyXML reports it
      if (at.starts_with("</")) {
        --depth;
      } else if (!at.starts_with("<!") && xml[end - 1] != '/' && ++depth > kMaxXmlDepth) {
        fail(source, "not a valid URDF: XML elements are nested more than " + std::to_string(kMaxXmlDepth) +
                         " deep (at byte " + std::to_string(i) + ")");
      }
      next = end + 1;
    }
    if (next == std::string::npos) return;
    i = next;
  }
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

/// urdfdom's model, whose links own their children (shared_ptr): a cycle in the file would leak
/// and a long chain would be freed by a recursion as deep as the chain. Dropping the child
/// lists first frees every link on its own.
class ParsedUrdf {
 public:
  explicit ParsedUrdf(urdf::ModelInterfaceSharedPtr model) : model_(std::move(model)) {}
  ParsedUrdf(const ParsedUrdf&) = delete;
  ParsedUrdf& operator=(const ParsedUrdf&) = delete;
  ~ParsedUrdf() {
    for (auto& [name, link] : model_->links_) link->child_links.clear();
  }
  const urdf::ModelInterface& operator*() const noexcept { return *model_; }

 private:
  urdf::ModelInterfaceSharedPtr model_;
};

/// What one urdfdom parse gave: the model, or why there is none.
struct UrdfParse {
  urdf::ModelInterfaceSharedPtr model;
  std::string why;
};

/// One urdfdom parse. `capture`: its messages are collected for `why`; otherwise console_bridge
/// is silenced, so that no message is formatted at all.
UrdfParse parse_once(const std::string& text, bool capture) {
  CaptureHandler handler;
  console_bridge::useOutputHandler(&handler);
  const console_bridge::LogLevel level = console_bridge::getLogLevel();
  if (!capture) console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);
  UrdfParse out;
  std::string exception_text;
  try {
    out.model = urdf::parseURDF(text);
  } catch (const std::exception& e) {
    exception_text = e.what();
  } catch (...) {
    exception_text = "unknown exception from urdfdom";
  }
  console_bridge::setLogLevel(level);
  console_bridge::restorePreviousOutputHandler();
  out.why = handler.summary();
  if (!exception_text.empty()) out.why = exception_text + "; " + out.why;
  return out;
}

/// The text with every '%' read as '?' and every character reference ("&#37;" is a '%' too)
/// left undecoded as "?#...": nothing in it can become a printf directive.
std::string without_format_directives(std::string text) {
  for (std::size_t i = 0; i < text.size(); ++i)
    if (text[i] == '%' || (text[i] == '&' && i + 1 < text.size() && text[i + 1] == '#')) text[i] = '?';
  return text;
}

urdf::ModelInterfaceSharedPtr parse(const std::string& xml, const std::string& source) {
  // console_bridge's handler and level are process-global: one parse at a time swaps them.
  static std::mutex mutex;
  const std::lock_guard<std::mutex> lock(mutex);
  // TinyXML 1 (under urdfdom) compares entity names with strncmp past the end of a text that
  // ends inside an entity ("...&am"): an out-of-bounds read found by fuzzing. Trailing spaces,
  // which XML ignores after the root element, keep that read inside the buffer. Without a
  // byte-order mark or an encoding declaration TinyXML decodes character references as single
  // bytes ("&#xE4;" -> 0xE4, "&#x20AC;" -> 0xAC): the mark makes it read the text as UTF-8,
  // which is what names must be (names.hpp).
  const std::string_view bom = "\xEF\xBB\xBF";
  const std::string text = (xml.starts_with(bom) ? std::string() : std::string(bom)) + xml + std::string(16, ' ');
  // urdfdom passes some values to printf as the format itself (a mass of "%s%s..." reads
  // arguments that were never passed: a crash found by fuzzing). So the model comes from a
  // silent parse, and the reasons for a failure from a copy in which no value can be a format.
  UrdfParse parsed = parse_once(text, false);
  if (!parsed.model) {
    const std::string safe = without_format_directives(text);
    std::string why = parse_once(safe, true).why;
    if (safe != text) why += " (read with '%' and '&#' as '?')";
    fail(source, "not a valid URDF: " + why);
  }
  return parsed.model;
}

std::vector<std::string> all_link_names(const urdf::ModelInterface& model) {
  std::vector<std::string> names;
  for (const auto& [name, link] : model.links_) names.push_back(name);
  return names;
}

std::string joint_ref(const urdf::Joint& j) { return "joint " + in_quotes(j.name); }

std::string type_name(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE:
      return "revolute";
    case urdf::Joint::CONTINUOUS:
      return "continuous";
    case urdf::Joint::PRISMATIC:
      return "prismatic";
    case urdf::Joint::FIXED:
      return "fixed";
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    default:
      return "unknown";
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
    case urdf::Joint::REVOLUTE:
      j.type = JointType::revolute;
      break;
    case urdf::Joint::CONTINUOUS:
      j.type = JointType::continuous;
      break;
    case urdf::Joint::PRISMATIC:
      j.type = JointType::prismatic;
      break;
    case urdf::Joint::FIXED:
      j.type = JointType::fixed;
      break;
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
    fail(source,
         ref + ": position limits must be finite, got lower " + number(lim.lower) + ", upper " + number(lim.upper));
  if (lim.lower > lim.upper)
    fail(source, ref + ": lower limit " + number(lim.lower) + " is above upper limit " + number(lim.upper));
  if (lim.lower == lim.upper)
    fail(source,
         ref + ": lower limit equals upper limit (" + number(lim.lower) +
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
      fail(source,
           "base link " + in_quotes(base) + " does not exist (links: " + list_names(all_link_names(model)) + ")");
  }

  std::string tip_name(tip);
  if (tip_name.empty()) {
    const std::vector<std::string> leaves = urdf_detail::leaf_links(*base_link);
    if (leaves.empty())
      fail(source, "no tip link given and base link " + in_quotes(base_link->name) + " has no links below it");
    if (leaves.size() > 1)
      fail(source, "no tip link given and the links below " + in_quotes(base_link->name) +
                       " have several leaves; name one as the tip: " + list_names(leaves));
    tip_name = leaves.front();
  }
  const urdf::LinkConstSharedPtr tip_link = model.getLink(tip_name);
  if (!tip_link)
    fail(source,
         "tip link " + in_quotes(tip_name) + " does not exist (links: " + list_names(all_link_names(model)) + ")");
  if (tip_link->name == base_link->name)
    fail(source, "tip link and base link are the same link " + in_quotes(tip_name) + " (the chain has no joints)");

  // Walk up from the tip to the base.
  std::vector<const urdf::Joint*> reversed;
  std::vector<std::string> path{tip_link->name};
  for (urdf::LinkConstSharedPtr link = tip_link; link->name != base_link->name;) {
    const urdf::JointConstSharedPtr pj = link->parent_joint;
    const urdf::LinkConstSharedPtr parent = link->getParent();
    if (!pj || !parent) {
      constexpr std::size_t kShown = 12;  // the end of a long chain: the root, "...", the tip's ancestors
      std::string chain = path.size() > kShown ? path.back() + " -> ..." : "";
      for (auto it = path.rbegin() + static_cast<std::ptrdiff_t>(path.size() > kShown ? path.size() - kShown + 1 : 0);
           it != path.rend(); ++it)
        chain += (chain.empty() ? "" : " -> ") + *it;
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

RobotModel load_urdf_string(const std::string& xml, std::string_view tip, std::string_view base, std::string source) {
  if (xml.find_first_not_of(" \t\r\n") == std::string::npos) fail(source, "the URDF text is empty");
  check_xml_depth(xml, source);
  const ParsedUrdf model(parse(xml, source));
  urdf_detail::check_names(*model, source);
  urdf_detail::check_tree(*model, source);
  return build(*model, tip, base, source);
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
