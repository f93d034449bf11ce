// Placeholder until its issue lands; replaced by the real subcommand.
#include <iostream>
#include "commands.hpp"
namespace vfix::tool {
int cmd_qp(const ArgList&) {
  std::cerr << "vfix qp: not implemented yet\n";
  return 2;
}
}  // namespace vfix::tool
