#pragma once
// Small argument parsing for the vfix subcommands: `--key value`, `--key=value`, flags,
// positionals, and comma-separated vectors that may start with '-' ("--q -0.1,0.2").
// Errors throw UsageError; main() prints one line and exits 2.

#include <cmath>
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

class Args {
 public:
  /// @param value_options options that take a value; every other "--x" is a flag.
  Args(const std::vector<std::string>& argv, const std::vector<std::string>& value_options,
       const std::vector<std::string>& flags) {
    for (std::size_t i = 0; i < argv.size(); ++i) {
      const std::string& a = argv[i];
      if (a.rfind("--", 0) != 0 || a.size() == 2) {
        positional_.push_back(a);
        continue;
      }
      std::string key = a.substr(2), value;
      bool has_value = false;
      if (auto eq = key.find('='); eq != std::string::npos) {
        value = key.substr(eq + 1);
        key = key.substr(0, eq);
        has_value = true;
      }
      if (contains(value_options, key)) {
        if (!has_value) {
          if (i + 1 >= argv.size()) throw UsageError("--" + key + ": expected a value");
          value = argv[++i];  // taken verbatim, so negative numbers work
        }
        values_[key] = value;
      } else if (contains(flags, key)) {
        if (has_value) throw UsageError("--" + key + ": takes no value");
        flags_.push_back(key);
      } else {
        throw UsageError("unknown option --" + key);
      }
    }
  }

  const std::vector<std::string>& positional() const { return positional_; }
  bool flag(const std::string& key) const { return contains(flags_, key); }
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

 private:
  static bool contains(const std::vector<std::string>& v, const std::string& k) {
    for (const auto& x : v)
      if (x == k) return true;
    return false;
  }
  std::vector<std::string> positional_;
  std::map<std::string, std::string> values_;
  std::vector<std::string> flags_;
};

}  // namespace vfix::tool
