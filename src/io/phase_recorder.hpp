#pragma once
// What the scenario runner records over one phase: status counts, each fixture's residuals
// (true, nonlinear, at the row's joint positions), hard violations that grew, named
// conflicts and the tremor figures. Private to the compiled library.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "vfix/control/operator_input.hpp"
#include "vfix/control/telemetry.hpp"
#include "vfix/io/scenario.hpp"
#include "vfix/io/scenario_runner.hpp"
#include "vfix/problem/cycle_solver.hpp"

namespace vfix::detail {

class FrameTrack;

class PhaseRecorder {
 public:
  /// @param columns per fixture of the phase, its residual column of the trajectory
  /// @param frames the run's moving frames and `fixture_frames` each fixture's frame (none:
  ///        every fixture in the base): residuals are taken against the frame at t + dt
  PhaseRecorder(const PhaseSpec& phase, const CycleSolver& solver, const OperatorInputGenerator& input,
                const ToolState& start, std::vector<int> columns, FrameTrack* frames = nullptr,
                std::vector<int> fixture_frames = {});

  /// After a cycle: `after` is the tool state at the row's joints. Fills the row's residual
  /// cells (`residuals`, `active`, sized to every label) and returns the conflict text.
  const std::string& record(const CycleTelemetry& tel, const ToolState& after, std::vector<double>& residuals,
                            std::vector<std::uint8_t>& active);
  /// The summary, after the phase's last cycle.
  PhaseReport finish();

 private:
  void name_conflict(const CycleResult& result);
  const ToolState& seen_by(std::size_t fixture, const ToolState& s);

  const CycleSolver& solver_;
  const OperatorInputGenerator& input_;
  PhaseReport report_;
  std::vector<int> columns_;
  std::vector<double> before_;  // each fixture's residual before the cycle
  double slack_;                // the verification's slack: what "larger than before" must exceed
  std::array<std::int64_t, 16> status_counts_{};
  std::string conflict_;
  std::vector<int> sorted_;
  std::vector<Vec3> tip_track_, tremor_track_;
  FrameTrack* frames_;
  std::vector<int> fixture_frames_;
};

/// RMS of ‖x_k − trend_k‖ after removing the least-squares straight line of each axis (so
/// that a steady motion is not counted as tremor) [same unit as x].
double detrended_rms(const std::vector<Vec3>& x);

}  // namespace vfix::detail
