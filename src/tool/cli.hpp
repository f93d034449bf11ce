#pragma once
// Small argument parsing for the vfix subcommands: `--key value`, `--key=value`, flags,
// positionals, and comma-separated vectors that may start with '-' ("--q -0.1,0.2"). Each
// command describes its options once (CommandSpec); the same description parses, names an
// unknown option and prints `vfix <command> --help`. Errors throw UsageError; main() prints
// one line and exits 2.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace vfix::tool {

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct OptionSpec {
  std::string name;   ///< without the leading "--"
  std::string value;  ///< what the value is ("FILE", "N"); empty for a flag
  std::string help;   ///< one line
};

struct CommandSpec {
  std::string name;      ///< "run"
  std::string synopsis;  ///< "SCENARIO.yaml [--out TRAJ.csv] …"
  std::string summary;   ///< one line: what the command does
  std::vector<OptionSpec> options;

  /// `vfix <name> --help`: the synopsis, the summary and one line per option.
  void print_help(std::FILE* out) const {
    std::fprintf(out, "usage: vfix %s %s\n%s\n\noptions:\n", name.c_str(), synopsis.c_str(), summary.c_str());
    for (const auto& o : options) {
      const std::string left = "--" + o.name + (o.value.empty() ? "" : " " + o.value);
      std::fprintf(out, "  %-22s %s\n", left.c_str(), o.help.c_str());
    }
    std::fprintf(out, "  %-22s %s\n", "--help", "print this help and exit");
  }
  const OptionSpec* find(const std::string& key) const {
    for (const auto& o : options)
      if (o.name == key) return &o;
    return nullptr;
  }
  std::string option_list() const {
    std::string list;
    for (const auto& o : options) list += (list.empty() ? "--" : ", --") + o.name;
    return list.empty() ? "none" : list;
  }
};

class Args {
 public:
  Args(const std::vector<std::string>& argv, const CommandSpec& spec) {
    for (std::size_t i = 0; i < argv.size(); ++i) {
      const std::string& a = argv[i];
      if (a == "--help" || a == "-h") {
        help_ = true;
        continue;
      }
      if (!looks_like_option(a)) {
        positional_.push_back(a);
        continue;
      }
      std::string key = a.substr(a.rfind("--", 0) == 0 ? 2 : 1), value;
      bool has_value = false;
      if (auto eq = key.find('='); eq != std::string::npos) {
        value = key.substr(eq + 1);
        key = key.substr(0, eq);
        has_value = true;
      }
      const OptionSpec* o = a.rfind("--", 0) == 0 ? spec.find(key) : nullptr;
      if (o == nullptr)
        throw UsageError("unknown option " + a.substr(0, a.find('=')) + " (options of vfix " + spec.name + ": " +
                         spec.option_list() + ")");
      if (!o->value.empty()) {
        if (!has_value) {
          if (i + 1 >= argv.size()) throw UsageError("--" + key + ": expected a value (" + o->value + ")");
          value = argv[++i];  // taken verbatim, so negative numbers work
        }
        values_[key] = value;
      } else {
        if (has_value) throw UsageError("--" + key + ": takes no value");
        flags_.push_back(key);
      }
    }
  }

  bool help() const { return help_; }
  const std::vector<std::string>& positional() const { return positional_; }
  bool flag(const std::string& key) const {
    for (const auto& f : flags_)
      if (f == key) return true;
    return false;
  }
  std::optional<std::string> value(const std::string& key) const {
    auto it = values_.find(key);
    if (it == values_.end()) return std::nullopt;
    return it->second;
  }

  /// A comma-separated vector of finite numbers.
  static std::vector<double> parse_vector(const std::string& key, const std::string& text) {
    std::vector<double> out;
    std::size_t start = 0;
    while (start <= text.size()) {
      const std::size_t comma = text.find(',', start);
      const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      char* end = nullptr;
      const double v = std::strtod(item.c_str(), &end);
      if (item.empty() || end != item.c_str() + item.size() || !std::isfinite(v))
        throw UsageError("--" + key + ": expected comma-separated finite numbers, got '" + text + "'");
      out.push_back(v);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    return out;
  }

  /// A whole number in [lo, hi].
  static long long parse_integer(const std::string& key, const std::string& text, long long lo, long long hi) {
    char* end = nullptr;
    const long long v = std::strtoll(text.c_str(), &end, 10);
    if (text.empty() || end != text.c_str() + text.size() || v < lo || v > hi)
      throw UsageError("--" + key + ": expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                       "], got '" + text + "'");
    return v;
  }

 private:
  /// "--x" or "-x" (a letter after the dash); "-0.1", "-" and "--" are positionals.
  static bool looks_like_option(const std::string& a) {
    if (a.size() < 2 || a[0] != '-' || a == "--") return false;
    const char c = a[1] == '-' ? (a.size() > 2 ? a[2] : '\0') : a[1];
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z');
  }
  bool help_ = false;
  std::vector<std::string> positional_;
  std::map<std::string, std::string> values_;
  std::vector<std::string> flags_;
};

}  // namespace vfix::tool
