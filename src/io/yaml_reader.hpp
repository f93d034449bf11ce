#pragma once
// Reading checked values from YAML for the scenario parser: every accessor names the file
// and the key path in its error ("scenario.yaml: phases[1].fixtures[0].epsilon: expected a
// positive number, got -1"). Private to the compiled library (yaml-cpp stays out of the
// public headers).

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "vfix/core/one_line.hpp"
#include "vfix/core/types.hpp"
#include "vfix/io/scenario.hpp"

namespace vfix::detail {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kPi = std::numbers::pi;

inline std::string join_path(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}
inline std::string index_path(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

inline std::string fmt(double v) {
  std::ostringstream os;
  os.precision(12);
  os << v;
  return os.str();
}

/// What a node is, for "got …": the text of a plain scalar as written, a quoted string in
/// quotes, or the kind of node.
inline std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsMap()) return "a map";
  if (n.IsSequence()) return "a list";
  std::string s = n.Scalar();
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  if (n.Tag() == "!") return "the string \"" + s + "\"";
  return s;
}

inline bool is_plain_scalar(const YAML::Node& n) { return n.IsScalar() && n.Tag() != "!"; }

inline std::optional<double> parse_double(std::string_view s) {
  if (s == ".inf" || s == ".Inf" || s == ".INF" || s == "+.inf" || s == "+.Inf" || s == "+.INF") return kInf;
  if (s == "-.inf" || s == "-.Inf" || s == "-.INF") return -kInf;
  if (s == ".nan" || s == ".NaN" || s == ".NAN") return std::numeric_limits<double>::quiet_NaN();
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return std::nullopt;
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

/// The error context: the file name and the failure function.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}
  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    if (path.empty()) throw ScenarioError(one_line(file_ + ": " + what));
    throw ScenarioError(one_line(file_ + ": " + path + ": " + what));
  }
  const std::string& file() const { return file_; }

  // ---- scalars ----

  /// A finite number within [lo, hi] (open ends as flagged); `expect` says what is wanted.
  double number(const YAML::Node& n, const std::string& path, const std::string& expect, double lo = -kInf,
                double hi = kInf, bool lo_open = false, bool hi_open = false) const {
    if (!is_plain_scalar(n)) fail(path, "expected " + expect + ", got " + describe(n));
    const auto v = parse_double(n.Scalar());
    if (!v || !std::isfinite(*v)) fail(path, "expected " + expect + ", got " + describe(n));
    const bool below = lo_open ? !(*v > lo) : !(*v >= lo);
    const bool above = hi_open ? !(*v < hi) : !(*v <= hi);
    if (below || above) fail(path, "expected " + expect + ", got " + describe(n));
    return *v;
  }
  double positive(const YAML::Node& n, const std::string& path, const std::string& unit) const {
    (void)unit;  // units are in docs/scenario-format.md; the message stays "expected a positive number, got …"
    return number(n, path, "a positive number", 0.0, kInf, true);
  }
  double non_negative(const YAML::Node& n, const std::string& path, const std::string& unit) const {
    (void)unit;
    return number(n, path, "a non-negative number", 0.0);
  }

  long long integer(const YAML::Node& n, const std::string& path, const std::string& expect, long long lo,
                    long long hi) const {
    if (!is_plain_scalar(n)) fail(path, "expected " + expect + ", got " + describe(n));
    std::string_view s = n.Scalar();
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    long long v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || ec != std::errc() || end != s.data() + s.size() || v < lo || v > hi)
      fail(path, "expected " + expect + ", got " + describe(n));
    return v;
  }

  std::uint64_t seed(const YAML::Node& n, const std::string& path) const {
    const std::string expect = "a non-negative integer seed";
    if (!is_plain_scalar(n)) fail(path, "expected " + expect + ", got " + describe(n));
    const std::string& s = n.Scalar();
    std::uint64_t v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || ec != std::errc() || end != s.data() + s.size())
      fail(path, "expected " + expect + ", got " + describe(n));
    return v;
  }

  bool boolean(const YAML::Node& n, const std::string& path) const {
    if (is_plain_scalar(n)) {
      const std::string& s = n.Scalar();
      if (s == "true" || s == "True" || s == "TRUE") return true;
      if (s == "false" || s == "False" || s == "FALSE") return false;
    }
    fail(path, "expected true or false, got " + describe(n));
  }

  /// Any non-empty string (link and joint names, paths).
  std::string text(const YAML::Node& n, const std::string& path, const std::string& expect) const {
    if (!n.IsScalar() || n.Scalar().empty()) fail(path, "expected " + expect + ", got " + describe(n));
    return n.Scalar();
  }

  /// A name usable as a CSV column / word: letters, digits, '_' (and `extra` characters).
  std::string name(const YAML::Node& n, const std::string& path, std::string_view extra = {}) const {
    std::string expect = "a name of letters, digits and '_'";
    for (char c : extra) expect += std::string(", '") + c + "'";
    const std::string s = text(n, path, expect);
    for (char c : s) {
      const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                      extra.find(c) != std::string_view::npos;
      if (!ok) fail(path, "expected " + expect + ", got " + describe(n));
    }
    return s;
  }

  /// One of `choices`; returns its index.
  int choice(const YAML::Node& n, const std::string& path, std::initializer_list<std::string_view> choices) const {
    std::string list;
    int i = 0;
    for (auto c : choices) {
      if (n.IsScalar() && n.Scalar() == c) return i;
      list += (i++ ? " | " : "") + std::string(c);
    }
    fail(path, "expected one of " + list + ", got " + describe(n));
  }

  Vec3 vec3(const YAML::Node& n, const std::string& path, const std::string& unit) const {
    if (!n.IsSequence() || n.size() != 3)
      fail(path, "expected a list of 3 numbers" + unit + ", got " +
                     (n.IsSequence() ? "a list of " + std::to_string(n.size()) : describe(n)));
    Vec3 v;
    for (std::size_t i = 0; i < 3; ++i)
      v[static_cast<Eigen::Index>(i)] = number(n[i], index_path(path, i), "a finite number");
    return v;
  }
  /// A non-zero vector, returned normalized.
  Vec3 direction(const YAML::Node& n, const std::string& path) const {
    const Vec3 v = vec3(n, path, "");
    const double len = v.norm();
    if (!(len > 1e-12))
      fail(path, "expected a non-zero direction, got [" + fmt(v.x()) + ", " + fmt(v.y()) + ", " + fmt(v.z()) + "]");
    return v / len;
  }

 private:
  std::string file_;
};

/// A YAML map with its key path: type checked, duplicate keys refused, unknown keys refused
/// (allow()), values looked up by key.
class MapView {
 public:
  MapView(const Reader& r, const YAML::Node& node, std::string path) : r_(r), node_(node), path_(std::move(path)) {
    if (!node.IsMap()) r.fail(path_, "expected a map, got " + describe(node));
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (!it->first.IsScalar()) r.fail(path_, "expected plain key names, got a key that is " + describe(it->first));
      const std::string key = it->first.Scalar();
      if (std::find(keys_.begin(), keys_.end(), key) != keys_.end()) r.fail(child(key), "duplicate key");
      keys_.push_back(key);
    }
  }

  /// Every key present must be one of `allowed` (listed in the message otherwise).
  void allow(const std::vector<std::string_view>& allowed) const {
    for (const auto& key : keys_) {
      if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
      std::string list;
      for (std::size_t i = 0; i < allowed.size(); ++i) list += (i ? ", " : "") + std::string(allowed[i]);
      r_.fail(child(key), "unknown key (expected one of: " + list + ")");
    }
  }
  bool has(std::string_view key) const { return std::find(keys_.begin(), keys_.end(), key) != keys_.end(); }
  YAML::Node get(std::string_view key) const {
    for (auto it = node_.begin(); it != node_.end(); ++it)
      if (it->first.Scalar() == key) return it->second;
    return YAML::Node(YAML::NodeType::Undefined);
  }
  /// The value of a required key. `expect` completes "missing required key; expected …".
  YAML::Node require(std::string_view key, const std::string& expect) const {
    if (!has(key)) r_.fail(child(key), "missing required key (expected " + expect + ")");
    return get(key);
  }
  std::string child(std::string_view key) const { return join_path(path_, key); }
  const std::string& path() const { return path_; }
  const std::vector<std::string>& keys() const { return keys_; }

 private:
  const Reader& r_;
  YAML::Node node_;
  std::string path_;
  std::vector<std::string> keys_;
};

inline std::string resolve(const std::string& directory, const std::string& p) {
  std::filesystem::path path(p);
  if (path.is_relative() && !directory.empty()) path = std::filesystem::path(directory) / path;
  return path.lexically_normal().string();
}

}  // namespace vfix::detail
