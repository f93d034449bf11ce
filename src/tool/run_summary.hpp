#pragma once
// The human summary of `vfix run` (the table of docs/scenario-format.md, "Summary table").
#include <cstdio>

#include "vfix/io/scenario_runner.hpp"

namespace vfix::tool {

/// Prints the summary table of a run to `out`.
void print_run_summary(std::FILE* out, const RunReport& report);

}  // namespace vfix::tool
