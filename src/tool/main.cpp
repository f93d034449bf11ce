// vfix: the command-line tool (its contract for users: docs/scenario-format.md and README.md).
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>

#include "cli.hpp"
#include "commands.hpp"

namespace {

constexpr const char* kUsage =
    "usage: vfix <command> [options]      (vfix <command> --help lists its options)\n"
    "  info ROBOT.urdf [--base LINK] [--tip LINK] [--json]\n"
    "  fk   ROBOT.urdf --tip LINK [--base LINK] --q v1,v2,... [--point x,y,z] [--json]\n"
    "  run  SCENARIO.yaml [--out TRAJ.csv] [--html RUN.html] [--json] [--quiet] [--every N] [--progress]\n"
    "       [--strict] [--dump-failures DIR]\n"
    "  view TRAJ.csv --scenario SCENARIO.yaml --html RUN.html\n"
    "  qp   PROBLEM.json [--solver active-set|nlopt]\n"
    "  vfix --version\n";

}  // namespace

int main(int argc, char** argv) {
  using namespace vfix::tool;
  if (argc < 2) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  const std::string command = argv[1];
  const ArgList args(argv + 2, argv + argc);
  try {
    if (command == "info") return cmd_info(args);
    if (command == "fk") return cmd_fk(args);
    if (command == "qp") return cmd_qp(args);
    if (command == "run") return cmd_run(args);
    if (command == "view") return cmd_view(args);
    if (command == "--version" || command == "-V") {
      std::printf("vfix %s\n", VFIX_VERSION);
      return 0;
    }
    if (command == "--help" || command == "-h" || command == "help") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    std::cerr << "vfix: unknown command '" << command << "'\n" << kUsage;
    return 2;
  } catch (const std::exception& e) {
    // Every bad input ends here: one line, exit 2.
    std::cerr << "vfix " << command << ": " << e.what() << "\n";
    return 2;
  }
}
