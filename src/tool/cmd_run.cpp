// Placeholder until its issue lands; replaced by the real subcommand.
#include <iostream>
#include "commands.hpp"
namespace vfix::tool {
int cmd_run(const ArgList&) {
  std::cerr << "vfix run: not implemented yet\n";
  return 2;
}
}  // namespace vfix::tool
