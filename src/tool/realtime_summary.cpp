#include "realtime_summary.hpp"

#include <nlohmann/json.hpp>

namespace vfix::tool {
namespace {

nlohmann::json microseconds(const TimingStats& s, double max_s) {
  return {{"median", s.median * 1e6}, {"p99", s.p99 * 1e6}, {"max", max_s * 1e6}};
}

}  // namespace

std::string with_realtime_json(const std::string& report_json, const RunReport& report) {
  const RealtimeStats& rt = *report.realtime;
  nlohmann::json j = nlohmann::json::parse(report_json);
  j["period_us"] = microseconds(rt.period_s, rt.period_s.max);
  j["wakeup_latency_us"] = microseconds(rt.wakeup_latency_s, rt.max_wakeup_latency_s);
  j["deadline_misses"] = rt.deadline_misses;
  j["input_misses"] = report.input_misses;
  j["telemetry_dropped"] = rt.telemetry_dropped;
  return j.dump();
}

void print_realtime_summary(std::FILE* out, const RunReport& report) {
  const RealtimeStats& rt = *report.realtime;
  const TimingStats &period = rt.period_s, &latency = rt.wakeup_latency_s;
  std::fprintf(out,
               "realtime: period [µs] median %.2f  p99 %.2f  max %.2f; "
               "wake-up latency [µs] median %.2f  p99 %.2f  max %.2f\n",
               period.median * 1e6, period.p99 * 1e6, period.max * 1e6, latency.median * 1e6, latency.p99 * 1e6,
               rt.max_wakeup_latency_s * 1e6);
  std::fprintf(out, "realtime: %lld deadline misses, %lld input misses in %lld cycles (wall %.3f s)\n",
               static_cast<long long>(rt.deadline_misses), static_cast<long long>(report.input_misses),
               static_cast<long long>(report.cycles), report.wall_s);
}

}  // namespace vfix::tool
