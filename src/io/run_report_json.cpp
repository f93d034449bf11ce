// RunReport → the JSON summary of `vfix run --json`.
#include "vfix/io/run_report_json.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace vfix {
namespace {

using nlohmann::json;

json timing_json(const TimingStats& s) {
  return {{"median", s.median}, {"p99", s.p99}, {"p999", s.p999}, {"max", s.max}, {"mean", s.mean}, {"count", s.count}};
}

json counters_json(const RunReport& r) {
  const ControllerCounters& c = r.counters;
  return {{"writes", c.writes},
          {"motion", c.motion},
          {"holds", c.holds},
          {"silent", c.silent},
          {"stale_input", c.stale_input},
          {"stale_state", c.stale_state},
          {"rejected", c.rejected},
          {"failures", c.failures},
          {"read_errors", c.read_errors},
          {"write_errors", c.write_errors},
          {"dropped_commands", r.dropped_commands},
          {"stalled_commands", r.stalled_commands}};
}

/// Non-finite figures (nothing asked, nothing solved) are null.
json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json tracking_json(const TrackingReport& t) {
  return {{"asked_path", t.asked_path},           {"achieved_path", t.achieved_path},
          {"ratio", finite_or_null(t.ratio())},   {"worst_angle", t.worst_angle},
          {"cycles_at_limit", t.cycles_at_limit}, {"sigma_min", finite_or_null(t.sigma_min)},
          {"singular_cycles", t.singular_cycles}, {"singular_at_start", t.singular_at_start}};
}

/// The moving frames and their trackers (the residuals are against the true pose).
json frames_json(const std::vector<FrameReport>& frames) {
  json out = json::array();
  for (const FrameReport& f : frames)
    out.push_back({{"name", f.name},
                   {"tracked", f.tracked()},
                   {"tracker",
                    {{"latency", f.tracker.latency_s},
                     {"noise", f.tracker.position_noise},
                     {"angle_noise", f.tracker.angle_noise},
                     {"seed", f.tracker.seed}}}});
  return out;
}

json phase_json(const PhaseReport& phase) {
  json j;
  j["name"] = phase.name;
  j["cycles"] = phase.cycles;
  for (const char* key : {"max_residual", "initial_residual", "final_residual", "violations"}) j[key] = json::object();
  for (const auto& f : phase.fixtures) {
    j["violations"][f.label] = f.violations;
    j["max_residual"][f.label] = f.max_residual;
    j["initial_residual"][f.label] = f.initial_residual;
    j["final_residual"][f.label] = f.final_residual;
  }
  j["status_counts"] = json::object();
  for (const auto& [status, n] : phase.status_counts) j["status_counts"][status] = n;
  j["conflicts"] = json::object();
  for (const auto& [labels, n] : phase.conflicts) j["conflicts"][labels] = n;
  j["hard_violations"] = phase.hard_violations;
  if (phase.has_tremor) {
    const double db = phase.tremor_attenuation_db();
    j["tremor"] = {{"input_rms", phase.tremor_input_rms},
                   {"tip_rms", phase.tremor_tip_rms},
                   {"attenuation_db", std::isfinite(db) ? json(db) : json(nullptr)}};
  }
  j["tracking"] = tracking_json(phase.tracking);
  return j;
}

}  // namespace

std::string run_report_to_json(const RunReport& r, int indent) {
  json j;
  j["ok"] = r.ok();
  j["completed"] = r.completed;
  j["scenario"] = r.scenario;
  j["cycles"] = r.cycles;
  j["duration_s"] = r.duration_s;
  j["rate_hz"] = r.rate_hz;
  j["hard_violations"] = r.hard_violations;
  j["solver_failures"] = r.solver_failures;
  j["held_cycles"] = r.held_cycles;
  j["phases"] = json::array();
  for (const auto& phase : r.phases) j["phases"].push_back(phase_json(phase));
  j["solve_us"] = timing_json(r.solve_us);
  j["cycle_us"] = timing_json(r.cycle_us);
  j["counters"] = counters_json(r);
  j["warnings"] = r.warnings;
  j["frames"] = frames_json(r.frames);
  j["wall_s"] = r.wall_s;
  return j.dump(indent);
}

}  // namespace vfix
