#pragma once
// Shared helpers of the reliability tests: shipped robots, running an executable with its
// output captured, a table-driven "this call must throw std::invalid_argument naming X" check.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <sstream>
#include <string>
#include <vector>

#include "support/numbered.hpp"
#include "vfix/kinematics/urdf.hpp"

namespace vfix::rel_test {

using test::numbered;

inline std::string source_path(const std::string& rel) { return std::string(VFIX_SOURCE_DIR) + "/" + rel; }

inline RobotModel retinal() { return load_urdf_file(source_path("data/urdf/retinal_robot.urdf"), "tool_tip"); }
inline RobotModel three_link() { return load_urdf_file(source_path("data/urdf/three_link.urdf"), "tip"); }
inline RobotModel panda() { return load_urdf_file(source_path("data/urdf/panda.urdf"), "tool_tip"); }

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::filesystem::path temp_dir() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("vfix_reliability_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

struct Run {
  int exit_code = -1;
  std::string out, err;
};

/// `program args...` with stdout and stderr captured.
inline Run run(const std::string& program, std::initializer_list<std::string> args) {
  static int counter = 0;
  const auto base = temp_dir() / ("run" + std::to_string(counter++));
  std::string cmd = shell_quote(program);
  for (const auto& a : args) cmd.append(" ").append(shell_quote(a));
  cmd.append(" >").append(shell_quote(base.string() + ".out"));
  cmd.append(" 2>").append(shell_quote(base.string() + ".err"));
  const int status = std::system(cmd.c_str());
  Run r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text(base.string() + ".out");
  r.err = read_text(base.string() + ".err");
  return r;
}

/// One row of a bad-input table: a call that must throw std::invalid_argument whose message
/// contains every one of `expected` (the culprit's name and what was expected).
struct BadCall {
  std::string name;
  std::function<void()> call;
  std::vector<std::string> expected;
};

}  // namespace vfix::rel_test
