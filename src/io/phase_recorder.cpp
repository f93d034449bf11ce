// Per-phase bookkeeping of the scenario runner (phase_recorder.hpp).
#include "phase_recorder.hpp"

#include "frame_track.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "vfix/problem/allowance.hpp"

namespace vfix::detail {
namespace {

constexpr ControlStatus kStatuses[] = {ControlStatus::not_run,        ControlStatus::ok,
                                       ControlStatus::dead_band,      ControlStatus::hold,
                                       ControlStatus::infeasible,     ControlStatus::verification_failed,
                                       ControlStatus::solver_failure, ControlStatus::invalid_input,
                                       ControlStatus::rejected,       ControlStatus::fault,
                                       ControlStatus::inactive};

/// The name of a conflicting entry that is not a fixture (CycleResult::conflicting).
std::string_view non_fixture_name(int index) { return index == kStepNormBound ? "step_norm" : "joint_limits"; }

}  // namespace

double detrended_rms(const std::vector<Vec3>& x) {
  const std::size_t n = x.size();
  if (n < 3) return 0.0;
  const double tm = 0.5 * static_cast<double>(n - 1);
  double stt = 0.0;
  Vec3 mean = Vec3::Zero(), sxt = Vec3::Zero();
  for (std::size_t k = 0; k < n; ++k) mean += x[k];
  mean /= static_cast<double>(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) - tm;
    stt += t * t;
    sxt += t * (x[k] - mean);
  }
  const Vec3 slope = sxt / stt;
  double sum = 0.0;
  for (std::size_t k = 0; k < n; ++k) sum += (x[k] - mean - slope * (static_cast<double>(k) - tm)).squaredNorm();
  return std::sqrt(sum / static_cast<double>(n));
}

PhaseRecorder::PhaseRecorder(const PhaseSpec& phase, const CycleSolver& solver, const OperatorInputGenerator& input,
                             const ToolState& start, std::vector<int> columns, FrameTrack* frames,
                             std::vector<int> fixture_frames)
    : solver_(solver),
      input_(input),
      columns_(std::move(columns)),
      slack_(acceptance_threshold(0.0, solver.config())),
      frames_(frames),
      fixture_frames_(std::move(fixture_frames)) {
  report_.name = phase.name;
  report_.cycles = phase.cycles;
  report_.has_tremor = input.has_tremor();
  const int count = solver.fixture_count();
  before_.resize(static_cast<std::size_t>(count));
  sorted_.reserve(static_cast<std::size_t>(count) + 2);
  for (int i = 0; i < count; ++i) {
    const auto& spec = phase.fixtures[static_cast<std::size_t>(i)];
    FixtureReport f;
    f.label = spec.options.label;
    f.type = spec.type;
    f.hard = spec.options.role == FixtureRole::hard;
    f.frame = spec.frame;
    f.epsilon = spec.epsilon;
    f.allowance = fixture_allowance(solver.fixture(i), seen_by(std::size_t(i), start), solver.config());
    f.max_residual = -std::numeric_limits<double>::infinity();
    f.initial_residual = solver.fixture(i).residual(seen_by(std::size_t(i), start));
    f.violated_at_start = f.initial_residual > acceptance_threshold(f.allowance, solver.config());
    before_[static_cast<std::size_t>(i)] = f.initial_residual;
    report_.fixtures.push_back(std::move(f));
  }
  if (report_.has_tremor) {
    tip_track_.reserve(static_cast<std::size_t>(phase.cycles));
    tremor_track_.reserve(static_cast<std::size_t>(phase.cycles));
  }
}

const std::string& PhaseRecorder::record(const CycleTelemetry& tel, const ToolState& after,
                                         std::vector<double>& residuals, std::vector<std::uint8_t>& active) {
  ++status_counts_[static_cast<std::size_t>(tel.status)];
  std::fill(active.begin(), active.end(), std::uint8_t{0});
  bool violated = false;
  for (std::size_t i = 0; i < report_.fixtures.size(); ++i) {
    const double r = solver_.fixture(static_cast<int>(i)).residual(seen_by(i, after));
    FixtureReport& f = report_.fixtures[i];
    f.max_residual = std::max(f.max_residual, r);
    f.final_residual = r;
    // A hard fixture is broken when it is violated beyond what its form allows and the
    // cycle let the violation grow (a violated fixture being brought back is recovering).
    if (f.hard && r > acceptance_threshold(f.allowance, solver_.config()) && r > before_[i] + slack_) {
      violated = true;
      ++f.violations;
    }
    before_[i] = r;
    const auto col = static_cast<std::size_t>(columns_[i]);
    residuals[col] = r;
    active[col] = 1;
  }
  if (violated) ++report_.hard_violations;
  if (report_.has_tremor) {
    tip_track_.push_back(after.tip);
    tremor_track_.push_back(input_.tremor_position());
  }
  conflict_.clear();
  if (tel.result != nullptr && !tel.result->conflicting.empty()) name_conflict(*tel.result);
  return conflict_;
}

void PhaseRecorder::name_conflict(const CycleResult& result) {
  // Fixtures in scenario order, then the joint limits and the step-norm bound.
  sorted_.assign(result.conflicting.begin(), result.conflicting.end());
  std::sort(sorted_.begin(), sorted_.end(), [](int a, int b) {
    if ((a < 0) != (b < 0)) return a >= 0;
    return a >= 0 ? a < b : a > b;
  });
  sorted_.erase(std::unique(sorted_.begin(), sorted_.end()), sorted_.end());
  for (const int index : sorted_) {
    if (!conflict_.empty()) conflict_ += '+';
    if (index >= 0 && static_cast<std::size_t>(index) < report_.fixtures.size())
      conflict_ += report_.fixtures[static_cast<std::size_t>(index)].label;
    else
      conflict_ += non_fixture_name(index);
  }
  ++report_.conflicts[conflict_];
}

const ToolState& PhaseRecorder::seen_by(std::size_t fixture, const ToolState& s) {
  if (frames_ == nullptr || fixture >= fixture_frames_.size()) return s;
  return frames_->after_in(fixture_frames_[fixture], s);
}

PhaseReport PhaseRecorder::finish() {
  for (const ControlStatus s : kStatuses)
    if (const auto n = status_counts_[static_cast<std::size_t>(s)]; n > 0)
      report_.status_counts[std::string(to_string(s))] = n;
  if (report_.has_tremor) {
    report_.tremor_input_rms = detrended_rms(tremor_track_);
    report_.tremor_tip_rms = detrended_rms(tip_track_);
  }
  return std::move(report_);
}

}  // namespace vfix::detail
