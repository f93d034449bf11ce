#pragma once
// `vfix run --realtime`: the wall-clock timing of the run, added to the JSON summary and to the
// summary table.
#include <cstdio>
#include <string>

#include "vfix/io/scenario_runner.hpp"

namespace vfix::tool {

/// The JSON summary of run_report_to_json() with period_us and wakeup_latency_us
/// ({median, p99, max}), deadline_misses, input_misses and telemetry_dropped
/// (RunReport::realtime, which must be set).
std::string with_realtime_json(const std::string& report_json, const RunReport& report);
/// Two lines: the period and the wake-up latency, and the misses (RunReport::realtime set).
void print_realtime_summary(std::FILE* out, const RunReport& report);

}  // namespace vfix::tool
