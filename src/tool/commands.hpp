#pragma once
// The vfix subcommands. Each takes the arguments after its name and returns the exit code:
// 0 success, 2 bad input (one line on stderr naming the file and the culprit).
#include <string>
#include <vector>

namespace vfix::tool {
using ArgList = std::vector<std::string>;
int cmd_info(const ArgList& args);  // cmd_info.cpp
int cmd_fk(const ArgList& args);    // cmd_fk.cpp
int cmd_qp(const ArgList& args);    // cmd_qp.cpp
int cmd_run(const ArgList& args);   // cmd_run.cpp
int cmd_view(const ArgList& args);  // cmd_view.cpp
}  // namespace vfix::tool
