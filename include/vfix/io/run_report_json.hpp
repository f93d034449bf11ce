#pragma once
/// @file
/// The RunReport of run_scenario() as the JSON object of `vfix run --json` (every key is in
/// docs/scenario-format.md, "Summary"). Not real-time.

#include <string>

#include "vfix/io/scenario_runner.hpp"

namespace vfix {

/// One JSON object; indent < 0: one line. Non-finite residuals and an attenuation with no tip
/// motion are written as null.
std::string run_report_to_json(const RunReport& report, int indent = -1);

}  // namespace vfix
