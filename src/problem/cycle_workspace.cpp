// Setup of the cycle's workspace: every size fixed here, nothing allocated per cycle.
#include "cycle_workspace.hpp"

#include "stages.hpp"

namespace vfix::detail {

namespace {

QpSettings qp_settings(const CycleConfig& config) {
  QpSettings qs;
  qs.feasibility_tolerance = config.qp_feasibility_tolerance;
  return qs;
}

}  // namespace

CycleWorkspace::CycleWorkspace(const RobotModel& m, const std::vector<std::unique_ptr<Fixture>>& f,
                               const CycleConfig& c, ToolProbe& p, const ToolState& setup_state)
    : model(m),
      fixtures(f),
      config(c),
      probe(p),
      n(m.dof()),
      step_norm(c.step_norm_max > 0.0 ? c.step_norm_max : 0.0),
      blocks(f, setup_state, m.dof(), c.mode == SolveMode::linear),
      metric(m, c),
      max_rows(RowGenerator::max_rows_needed(blocks, c)),
      qp(n, max_rows),
      reach(n, 0),
      solver(n, max_rows, 0, qp_settings(c)),
      rows(blocks, c, max_rows),
      loop(rows, solver, c, max_rows, n),
      screen(m, f, c) {
  objective.H = MatX::Zero(n, n);
  objective.g = VecX::Zero(n);
  bounds.lb = VecX::Zero(n);
  bounds.ub = VecX::Zero(n);
  modes = make_mode_solver(*this);
  dq = VecX::Zero(n);
  result.dq = VecX::Zero(n);
  result.before = ToolState(n);
  result.after = ToolState(n);
  result.residuals.assign(fixtures.size(), 0.0);
  result.residuals_before.assign(fixtures.size(), 0.0);
  result.conflicting.reserve(fixtures.size() + 2);  // + kJointLimits, kStepNormBound
}

CycleWorkspace::~CycleWorkspace() = default;

}  // namespace vfix::detail
