#pragma once
// `vfix run --realtime`: the wall-clock timing of the run, added to the JSON summary and to the
// summary table.
#include <cstdio>
#include <string>

#include "vfix/control/loop_timing.hpp"
#include "vfix/io/scenario_runner.hpp"

namespace vfix::tool {

/// The JSON summary of run_report_to_json() with period_us and wakeup_latency_us
/// ({median, p99, max}) and deadline_misses.
std::string with_realtime_json(const std::string& report_json, const LoopTiming& timing, const RunReport& report);
/// Two lines: the period and the wake-up latency, and the deadline misses.
void print_realtime_summary(std::FILE* out, const LoopTiming& timing, const RunReport& report);

}  // namespace vfix::tool
