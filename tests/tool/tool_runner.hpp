#pragma once
// Runs the vfix binary (VFIX_TOOL_PATH) on files in a per-process temporary directory and
// captures its exit code, stdout and stderr.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "vfix/io/csv.hpp"

namespace vfix::test {

struct ToolRun {
  int exit_code = -1;
  std::string out, err;
};

/// A directory for this test process, removed at exit (kept when VFIX_KEEP_TEMP is set, to
/// look at the files of a failing case).
inline std::filesystem::path temp_dir() {
  struct Dir {
    std::filesystem::path path;
    Dir() : path(std::filesystem::temp_directory_path() / ("vfix_tool_tests_" + std::to_string(::getpid()))) {
      std::filesystem::create_directories(path);
    }
    ~Dir() {
      std::error_code ec;
      if (!std::getenv("VFIX_KEEP_TEMP")) std::filesystem::remove_all(path, ec);
    }
  };
  static const Dir dir;
  return dir.path;
}

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// `vfix <args>` with stdout and stderr captured (args are shell-quoted).
inline ToolRun run_tool(std::initializer_list<std::string> args) {
  static int counter = 0;
  const auto base = temp_dir() / ("run" + std::to_string(counter++));
  std::string cmd = shell_quote(VFIX_TOOL_PATH);
  for (const auto& a : args) cmd.append(" ").append(shell_quote(a));
  cmd.append(" >").append(shell_quote(base.string() + ".out"));
  cmd.append(" 2>").append(shell_quote(base.string() + ".err"));
  const int status = std::system(cmd.c_str());
  ToolRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text(base.string() + ".out");
  r.err = read_text(base.string() + ".err");
  return r;
}

/// Splits one CSV record of vfix's output (RFC 4180: quoted fields allowed).
inline std::vector<std::string> split_csv(const std::string& line) { return vfix::split_csv_record(line); }

}  // namespace vfix::test
