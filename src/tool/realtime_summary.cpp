#include "realtime_summary.hpp"

#include <nlohmann/json.hpp>

namespace vfix::tool {
namespace {

nlohmann::json microseconds(const TimingStats& s, double max_s) {
  return {{"median", s.median * 1e6}, {"p99", s.p99 * 1e6}, {"max", max_s * 1e6}};
}

}  // namespace

std::string with_realtime_json(const std::string& report_json, const LoopTiming& timing, const RunReport& report) {
  nlohmann::json j = nlohmann::json::parse(report_json);
  const TimingStats period = timing.periods().stats();
  j["period_us"] = microseconds(period, period.max);
  j["wakeup_latency_us"] = microseconds(timing.latencies().stats(), timing.max_latency());
  j["deadline_misses"] = report.counters.deadline_misses;
  return j.dump();
}

void print_realtime_summary(std::FILE* out, const LoopTiming& timing, const RunReport& report) {
  const TimingStats period = timing.periods().stats(), latency = timing.latencies().stats();
  std::fprintf(out,
               "realtime: period [µs] median %.2f  p99 %.2f  max %.2f; "
               "wake-up latency [µs] median %.2f  p99 %.2f  max %.2f\n",
               period.median * 1e6, period.p99 * 1e6, period.max * 1e6, latency.median * 1e6, latency.p99 * 1e6,
               timing.max_latency() * 1e6);
  std::fprintf(out, "realtime: %lld deadline misses in %lld cycles (wall %.3f s)\n",
               static_cast<long long>(report.counters.deadline_misses), static_cast<long long>(report.cycles),
               report.wall_s);
}

}  // namespace vfix::tool
