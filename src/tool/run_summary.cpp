// The human summary of `vfix run`: per phase the status counts, conflicts, each fixture's
// largest residual (µm, or degrees for angular fixtures) and the tremor; then the totals.
#include "run_summary.hpp"

#include <cmath>
#include <numbers>
#include <string>

namespace vfix::tool {
namespace {

/// Unit of a fixture's residual, for the human summary: angles for direction and spin.
bool angular(FixtureType t) { return t == FixtureType::direction || t == FixtureType::spin; }

std::string micro(double value, bool is_angle) {
  char buf[64];
  if (is_angle)
    std::snprintf(buf, sizeof buf, "%.4g°", value * 180.0 / std::numbers::pi);
  else
    std::snprintf(buf, sizeof buf, "%.4g µm", value * 1e6);
  return buf;
}

std::string counts_text(const std::map<std::string, std::int64_t>& counts) {
  std::string text;
  for (const auto& [k, v] : counts) text += (text.empty() ? "" : " ") + k + " " + std::to_string(v);
  return text;
}

std::string residuals_text(const PhaseReport& phase) {
  std::string res;
  for (const auto& f : phase.fixtures) {
    const bool a = angular(f.type);
    res += (res.empty() ? "" : ", ") + f.label + (f.hard ? "" : " (soft)") + " " + micro(f.max_residual, a);
    // A fixture violated when the phase began was being brought back: say where it ended.
    if (f.violated_at_start)
      res += " (violated at the start: " + micro(f.initial_residual, a) + ", at the end " + micro(f.final_residual, a) +
             ")";
  }
  return res.empty() ? "(no fixtures)" : res;
}

/// How much of the asked motion reached the tip; only for phases that asked for motion.
void print_tracking(std::FILE* out, const TrackingReport& t) {
  if (!(t.asked_path > 0.0)) return;
  std::fprintf(out, "%-16s %8s  tracking: asked %.4g mm, achieved along it %.4g mm (%.1f %%), worst angle %.3g°, ", "",
               "", t.asked_path * 1e3, t.achieved_path * 1e3, 100.0 * t.ratio(),
               t.worst_angle * 180.0 / std::numbers::pi);
  std::fprintf(out, "cycles at a joint limit %lld, sigma_min %.3g mm/s\n", static_cast<long long>(t.cycles_at_limit),
               t.sigma_min * 1e3);
}

void print_phase(std::FILE* out, const PhaseReport& phase) {
  std::fprintf(out, "%-16s %8lld  %-28s %s\n", phase.name.c_str(), static_cast<long long>(phase.cycles),
               counts_text(phase.status_counts).c_str(), residuals_text(phase).c_str());
  if (!phase.conflicts.empty())
    std::fprintf(out, "%-16s %8s  conflicts: %s\n", "", "", counts_text(phase.conflicts).c_str());
  if (phase.has_tremor)
    std::fprintf(out, "%-16s %8s  tremor: input %.1f µm RMS, tip %.2f µm RMS (%.1f dB below)\n", "", "",
                 phase.tremor_input_rms * 1e6, phase.tremor_tip_rms * 1e6, phase.tremor_attenuation_db());
  print_tracking(out, phase.tracking);
}

void print_timing(std::FILE* out, const char* what, const TimingStats& t) {
  std::fprintf(out, "%s [µs]: median %.2f  p99 %.2f  p99.9 %.2f  max %.2f\n", what, t.median, t.p99, t.p999, t.max);
}

}  // namespace

void print_run_summary(std::FILE* out, const RunReport& r) {
  std::fprintf(out, "vfix run %s: %lld cycles (%.3f s simulated at %g Hz) in %.2f s\n", r.scenario.c_str(),
               static_cast<long long>(r.cycles), r.duration_s, r.rate_hz, r.wall_s);
  std::fprintf(out, "%-16s %8s  %-28s %s\n", "phase", "cycles", "status",
               "largest residual per fixture (<= 0: satisfied)");
  for (const auto& phase : r.phases) print_phase(out, phase);
  std::fprintf(out, "hard-fixture violations that grew: %lld%s\n", static_cast<long long>(r.hard_violations),
               r.hard_violations == 0 ? " (every hard fixture held or was being recovered)" : "");
  if (r.solver_failures > 0)
    std::fprintf(out, "cycles the solver could not solve or verify (held still): %lld\n",
                 static_cast<long long>(r.solver_failures));
  print_timing(out, "solve time ", r.solve_us);
  print_timing(out, "cycle time ", r.cycle_us);
  const ControllerCounters& c = r.counters;
  std::fprintf(out, "commands: %lld written (%lld motion, %lld hold), %lld dropped, %lld read / %lld write errors\n",
               static_cast<long long>(c.writes), static_cast<long long>(c.motion), static_cast<long long>(c.holds),
               static_cast<long long>(r.dropped_commands), static_cast<long long>(c.read_errors),
               static_cast<long long>(c.write_errors));
  std::fprintf(out, "ok: %s (completed, no hard violation, every cycle solved and verified; cycles held: %lld)\n",
               r.ok() ? "yes" : "no", static_cast<long long>(r.held_cycles));
}

}  // namespace vfix::tool
