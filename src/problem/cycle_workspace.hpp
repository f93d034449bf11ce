#pragma once
// The data of one CycleSolver, sized at setup and refilled every cycle (Model/Data style): the
// stages of the cycle (stages.hpp) read and write it. Private to the problem layer.
#include <memory>
#include <vector>

#include "block_plan.hpp"
#include "cut_loop.hpp"
#include "fixture_screen.hpp"
#include "qp_assembly.hpp"
#include "row_generator.hpp"
#include "solve_log.hpp"
#include "vfix/problem/tool_probe.hpp"
#include "vfix/solvers/active_set_qp.hpp"

namespace vfix::detail {

class ModeSolver;

struct CycleWorkspace {
  CycleWorkspace(const RobotModel& model, const std::vector<std::unique_ptr<Fixture>>& fixtures,
                 const CycleConfig& config, ToolProbe& probe, const ToolState& setup_state);
  ~CycleWorkspace();

  const RobotModel& model;
  const std::vector<std::unique_ptr<Fixture>>& fixtures;
  const CycleConfig& config;
  ToolProbe& probe;
  int n = 0;
  double step_norm = 0.0;  ///< > 0: the ‖Δq‖ bound in use

  CycleBlocks blocks;
  JointMetric metric;
  Objective objective;
  Bounds bounds;
  int max_rows = 0;
  QpProblem qp;     ///< the main problem (and stage B of the recovery)
  QpProblem reach;  ///< stage A of the recovery: bounds only
  ActiveSetQp solver;
  RowGenerator rows;
  CutLoop loop;
  FixtureScreen screen;
  SolveLog log;
  std::unique_ptr<ModeSolver> modes;

  /// Across cycles: the last cycle needed stage A of the recovery, so this one starts with it.
  bool stage_a_first = false;

  VecX dq;  ///< the step being solved and verified
  CycleResult result;
  FrameView frames;  ///< the fixtures' moving frames (none: every fixture in the base)
};

}  // namespace vfix::detail
