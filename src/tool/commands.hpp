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

namespace vfix {
struct Scenario;
struct TrajectoryTable;
struct RunReport;
}  // namespace vfix

namespace vfix::tool {
/// Writes the viewer page of a run (cmd_view.cpp). @param report allowances; null: computed.
void write_html_page(const std::string& path, const Scenario& s, const TrajectoryTable& t, const RunReport* report);
}  // namespace vfix::tool
