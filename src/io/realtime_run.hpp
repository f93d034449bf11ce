#pragma once
// The wall-clock run of a scenario (RunOptions::realtime): the controller on a RealtimeLoop, the
// operator's inputs from an input thread through the loop's mailbox (InputHandover), the
// telemetry through the loop's ring to the thread that called run_scenario(), which records the
// phases and feeds the sinks as in a simulated run (it is the logger). Private to the library.

#include <cstdint>
#include <memory>
#include <vector>

#include "vfix/control/controller.hpp"
#include "vfix/control/monotonic_clock.hpp"
#include "vfix/control/operator_input.hpp"
#include "vfix/io/scenario.hpp"
#include "vfix/io/scenario_runner.hpp"

namespace vfix::detail {

/// The joints of a trajectory row after a cycle: the set-point written, else the measured
/// position (kept when that is not finite either).
inline void update_row_joints(const CycleTelemetry& tel, VecX& q) noexcept {
  if (tel.wrote)
    q = tel.command;
  else if (tel.measured.allFinite())
    q = tel.measured;
}

/// What of run_scenario()'s setup the wall-clock run uses (not owned; each outlives the run).
struct RealtimeRunParts {
  const Scenario& scenario;
  const RobotModel& model;
  const CycleConfig& config;
  const VecX& q0;
  Controller& controller;  ///< built on `clock`
  MonotonicClock& clock;
  std::vector<CycleSolver>& solvers;                  ///< one per phase
  const std::vector<OperatorInputGenerator>& inputs;  ///< one per phase, copied for each thread
};

class RealtimeRun {
 public:
  /// Setup (allocates; sizes the controller's failure dumps for every phase's QP).
  RealtimeRun(const RealtimeRunParts& parts, const RunOptions& options);
  ~RealtimeRun();
  RealtimeRun(const RealtimeRun&) = delete;
  RealtimeRun& operator=(const RealtimeRun&) = delete;

  /// Posts input 0, starts the input thread and the loop (which starts the controller).
  void start();
  /// The telemetry of the next cycle, in order, waiting for it; `input` becomes the input that
  /// cycle used. `time_s` counts from the first cycle's start. @throws std::runtime_error if
  /// the loop ended first or a sample was dropped.
  const CycleTelemetry& next(OperatorInput& input);
  /// Ends the threads and fills the report's wall-clock part. Rethrows an error of the input
  /// thread (RunOptions::before_input_post).
  void finish(RunReport& report);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vfix::detail
