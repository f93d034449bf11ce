// Placeholder until its issue lands; replaced by the real subcommand.
#include <iostream>
#include "commands.hpp"
namespace vfix::tool {
int cmd_info(const ArgList&) {
  std::cerr << "vfix info: not implemented yet\n";
  return 2;
}
}  // namespace vfix::tool
