// The human summary of `vfix run`: per phase the status counts, conflicts, each fixture's
// largest residual (µm, or degrees for angular fixtures) and the tremor; then the totals, each
// hard fixture that was violated (where, by how much), the trackers between a moving frame and
// the cycle, and in words why a run is not ok.
#include "run_summary.hpp"

#include <cmath>
#include <numbers>
#include <string>

namespace vfix::tool {
namespace {

/// An allowance below this is the cutting planes' r·10⁻⁶, not worth a word [m or rad].
constexpr double kNegligibleAllowance = 1e-9;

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

/// Each hard fixture that went past its allowance and got worse: where, by how much, how often.
void print_violations(std::FILE* out, const RunReport& r) {
  std::fprintf(out, "hard-fixture violations that grew: %lld cycles%s\n", static_cast<long long>(r.hard_violations),
               r.hard_violations == 0 ? " (every hard fixture held or was being recovered)" : "");
  for (const auto& phase : r.phases)
    for (const auto& f : phase.fixtures) {
      if (f.violations == 0) continue;
      const bool a = angular(f.type);
      const std::string where = f.frame.empty() ? "" : ", in frame " + f.frame;
      // The allowance is worth naming only where the form's polyhedron gives one (linear mode).
      const std::string allows = f.allowance > kNegligibleAllowance ? ", its form allows " + micro(f.allowance, a) : "";
      std::fprintf(out, "  %s: %s (%s%s) up to %s past its ε of %s%s, worse than before in %lld cycles\n",
                   phase.name.c_str(), f.label.c_str(), std::string(to_string(f.type)).c_str(), where.c_str(),
                   micro(f.max_residual, a).c_str(), micro(f.epsilon, a).c_str(), allows.c_str(),
                   static_cast<long long>(f.violations));
    }
}

/// A frame given to the cycle late or noisy: the residuals above are against its true pose.
void print_trackers(std::FILE* out, const RunReport& r) {
  for (const FrameReport& f : r.frames) {
    if (!f.tracked()) continue;
    std::fprintf(out,
                 "frame %s: the cycle was given a tracker's pose (latency %.4g ms, noise %.4g µm, angle noise %.4g°); "
                 "its fixtures were held against that pose, their residuals are measured against the true frame\n",
                 f.name.c_str(), f.tracker.latency_s * 1e3, f.tracker.position_noise * 1e6,
                 f.tracker.angle_noise * 180.0 / std::numbers::pi);
  }
}

/// Why `ok` is no: each criterion that failed, in words.
std::string not_ok_reasons(const RunReport& r) {
  std::string why;
  const auto add = [&why](const std::string& text) { why += (why.empty() ? "" : "; ") + text; };
  if (!r.completed) add("the run stopped after " + std::to_string(r.cycles) + " cycles");
  if (r.hard_violations > 0) {
    std::string labels;
    for (const auto& phase : r.phases)
      for (const auto& f : phase.fixtures)
        if (f.violations > 0) labels += (labels.empty() ? "" : ", ") + f.label + " in " + phase.name;
    add("a hard fixture went past its allowance and got worse in " + std::to_string(r.hard_violations) + " cycles (" +
        labels + ")");
  }
  if (r.solver_failures > 0) add(std::to_string(r.solver_failures) + " cycles not solved or not verified");
  return why;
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
  print_violations(out, r);
  print_trackers(out, r);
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
  if (r.ok())
    std::fprintf(out, "ok: yes (completed, no hard violation, every cycle solved and verified; cycles held: %lld)\n",
                 static_cast<long long>(r.held_cycles));
  else
    std::fprintf(out, "ok: no (%s; cycles held: %lld)\n", not_ok_reasons(r).c_str(),
                 static_cast<long long>(r.held_cycles));
}

}  // namespace vfix::tool
