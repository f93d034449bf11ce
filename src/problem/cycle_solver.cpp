// The cycle of Eq. (1) as a pipeline of stages: sense, assemble, plan, solve, bound the step,
// verify, finish. The stages live in the files named in docs/architecture.md; the design and
// the acceptance rule are documented in docs/cycle.md.
#include "vfix/problem/cycle_solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "cycle_workspace.hpp"
#include "stages.hpp"

namespace vfix {

std::string_view to_string(CycleStatus s) noexcept {
  switch (s) {
    case CycleStatus::not_run:
      return "not_run";
    case CycleStatus::ok:
      return "ok";
    case CycleStatus::dead_band:
      return "dead_band";
    case CycleStatus::infeasible:
      return "infeasible";
    case CycleStatus::verification_failed:
      return "verification_failed";
    case CycleStatus::solver_failure:
      return "solver_failure";
    case CycleStatus::invalid_input:
      return "invalid_input";
  }
  return "unknown";
}

std::string_view to_string(SolveMode m) noexcept {
  switch (m) {
    case SolveMode::linear:
      return "linear";
    case SolveMode::nonlinear:
      return "nonlinear";
    case SolveMode::exact:
      return "exact";
  }
  return "unknown";
}

namespace {

const CycleConfig& checked(const CycleConfig& c) {
  auto bad = [](const std::string& field, const std::string& expected, double got) {
    throw std::invalid_argument("CycleConfig." + field + ": expected " + expected + ", got " + std::to_string(got));
  };
  auto finite_nonneg = [&](const char* f, double v) {
    if (!std::isfinite(v) || v < 0.0) bad(f, "a finite number >= 0", v);
  };
  if (!std::isfinite(c.dt) || c.dt <= 0.0) bad("dt", "a finite period > 0 [s]", c.dt);
  finite_nonneg("position_weight", c.position_weight);
  finite_nonneg("orientation_weight", c.orientation_weight);
  finite_nonneg("damping", c.damping);
  if (c.mode != SolveMode::linear && c.mode != SolveMode::nonlinear && c.mode != SolveMode::exact)
    bad("mode", "linear, nonlinear or exact", static_cast<int>(c.mode));
  if (!std::isfinite(c.velocity_scale) || c.velocity_scale <= 0.0 || c.velocity_scale > 1.0)
    bad("velocity_scale", "a fraction in (0, 1] of the URDF velocity limits", c.velocity_scale);
  if (!std::isfinite(c.step_norm_max)) bad("step_norm_max", "a finite number (<= 0: none)", c.step_norm_max);
  finite_nonneg("dead_band", c.dead_band);
  if (!c.tip_point.allFinite()) throw std::invalid_argument("CycleConfig.tip_point: expected finite coordinates");
  if (!std::isfinite(c.verify_tolerance) || c.verify_tolerance <= 0.0)
    bad("verify_tolerance", "a finite number > 0 [m or rad]", c.verify_tolerance);
  if (c.exact_max_rounds < 1) bad("exact_max_rounds", "an integer >= 1", c.exact_max_rounds);
  if (!std::isfinite(c.exact_tolerance) || c.exact_tolerance <= 0.0 || c.exact_tolerance >= 1.0)
    bad("exact_tolerance", "a number in (0, 1)", c.exact_tolerance);
  finite_nonneg("second_order_tolerance", c.second_order_tolerance);
  if (!std::isfinite(c.recovery_min_progress) || c.recovery_min_progress < 0.0 || c.recovery_min_progress > 1.0)
    bad("recovery_min_progress", "a fraction in [0, 1]", c.recovery_min_progress);
  if (c.max_rounds < 1) bad("max_rounds", "an integer >= 1", c.max_rounds);
  if (c.verify_corrections < 0) bad("verify_corrections", "an integer >= 0", c.verify_corrections);
  if (c.verify_halvings < 0 || c.verify_halvings > 60)
    bad("verify_halvings", "an integer in [0, 60]", c.verify_halvings);
  if (!std::isfinite(c.qp_feasibility_tolerance) || c.qp_feasibility_tolerance <= 0.0)
    bad("qp_feasibility_tolerance", "a finite number > 0", c.qp_feasibility_tolerance);
  if (!std::isfinite(c.nlopt_xtol_rel) || c.nlopt_xtol_rel <= 0.0)
    bad("nlopt_xtol_rel", "a finite number > 0", c.nlopt_xtol_rel);
  if (c.nlopt_max_evaluations < 1) bad("nlopt_max_evaluations", "an integer >= 1", c.nlopt_max_evaluations);
  if (!std::isfinite(c.regularization) || c.regularization < 0.0 || c.regularization >= 1.0)
    bad("regularization", "a number in [0, 1)", c.regularization);
  if (!std::isfinite(c.posture_weight) || c.posture_weight < 0.0 || c.posture_weight * c.dt > 1.0)
    bad("posture_weight", "a rate in [0, 1/dt] [1/s]", c.posture_weight);
  if (!std::isfinite(c.singular_threshold) || c.singular_threshold < 0.0 || c.singular_threshold >= 1.0)
    bad("singular_threshold", "a fraction in [0, 1)", c.singular_threshold);
  finite_nonneg("singular_damping", c.singular_damping);
  if (!std::isfinite(c.limit_zone) || c.limit_zone < 0.0 || c.limit_zone > 0.5)
    bad("limit_zone", "a fraction in [0, 0.5] of each joint's range", c.limit_zone);
  return c;
}

/// The tool state the setup linearizes the fixtures at: q = 0 clamped into the limits.
ToolState setup_state(const RobotModel& model, ToolProbe& probe) {
  const int n = model.dof();
  if (n < 1) throw std::invalid_argument("CycleSolver: the robot model '" + model.source() + "' has no moving joint");
  VecX q0 = VecX::Zero(n);
  for (int k = 0; k < n; ++k) {
    const double lo = model.lower_limits()[k], hi = model.upper_limits()[k];
    q0[k] = std::isfinite(lo) && std::isfinite(hi) ? std::clamp(0.0, lo, hi) : 0.0;
  }
  ToolState s(n);
  probe.probe(q0, s);
  return s;
}

int most_blocks_per_fixture(const detail::CycleBlocks& blocks, std::size_t fixtures) {
  int most = 1;
  for (std::size_t i = 0; i < fixtures; ++i)
    most = std::max(most, blocks.first_block(static_cast<int>(i) + 1) - blocks.first_block(static_cast<int>(i)));
  return most;
}

}  // namespace

// ------------------------------------------------------------------------------------------

struct CycleSolver::Impl {
  RobotModel model;
  std::vector<std::unique_ptr<Fixture>> fixtures;
  CycleConfig cfg;
  ToolProbe probe;
  detail::CycleWorkspace cycle;
  detail::StepNormBound step_norm;
  detail::Verifier verifier;

  std::vector<double> residuals_next;  // per fixture, at q against its frame at t + dt

  Impl(const RobotModel& m, std::vector<std::unique_ptr<Fixture>> f, CycleConfig c, const FrameSetup& frames)
      : model(m),
        fixtures(std::move(f)),
        cfg(checked(c)),
        probe(model, cfg),
        cycle(model, fixtures, cfg, probe, setup_state(model, probe)),
        step_norm(cycle.n),
        verifier(cycle.n, most_blocks_per_fixture(cycle.blocks, fixtures.size()), step_norm),
        residuals_next(fixtures.size(), 0.0) {
    cycle.frames = detail::FrameView(frames, static_cast<int>(fixtures.size()), cycle.n);
    // A clearance measured in the base says nothing of a fixture whose frame moves.
    for (int f = 0; f < static_cast<int>(fixtures.size()); ++f)
      if (cycle.frames.frame_of(f) != kBaseFrame) cycle.screen.keep_in(f);
  }

  const CycleResult& step(const Eigen::Ref<const VecX>& q, const OperatorInput& in,
                          std::span<const FrameState> frames) noexcept;
  void sense_frames() noexcept;
  void begin_cycle() noexcept;
  const CycleResult& reject_input() noexcept;
  const CycleResult& hold(CycleStatus s) noexcept;
};

void CycleSolver::Impl::begin_cycle() noexcept {
  CycleResult& res = cycle.result;
  res.conflicting.clear();
  res.qp_iterations = 0;
  res.rounds = 0;
  res.solves = 0;
  res.corrections = 0;
  res.halvings = 0;
  res.rows = 0;
  res.recovering = false;
  res.failed_fixture = kJointLimits;
  res.qp_status = QpStatus::not_run;
  cycle.log.begin(res);
}

const CycleResult& CycleSolver::Impl::reject_input() noexcept {
  CycleResult& res = cycle.result;
  res.status = CycleStatus::invalid_input;
  res.dq.setZero();
  for (std::size_t f = 0; f < fixtures.size(); ++f) {
    res.residuals[f] = std::numeric_limits<double>::quiet_NaN();
    res.residuals_before[f] = std::numeric_limits<double>::quiet_NaN();
  }
  res.solve_time_s = 0.0;
  return res;
}

const CycleResult& CycleSolver::Impl::hold(CycleStatus s) noexcept {
  CycleResult& res = cycle.result;
  res.status = s;
  res.dq.setZero();
  res.after = res.before;  // same size: no allocation
  // Held at q: against the frames at t + dt, where they are when the step would be reached.
  const std::vector<double>& held = cycle.frames.active() ? residuals_next : res.residuals_before;
  for (std::size_t f = 0; f < fixtures.size(); ++f) res.residuals[f] = held[f];
  return res;
}

void CycleSolver::Impl::sense_frames() noexcept {
  // A fixture's residual at q is judged against its frame at t (its violation now); the part
  // of the violation against the frame at t + dt that the frame's motion adds is the motion
  // the plan forgives, so that a steadily moving frame is followed, not "recovered".
  CycleResult& res = cycle.result;
  cycle.frames.sense(res.before, cfg.dt);
  for (std::size_t f = 0; f < fixtures.size(); ++f) {
    const int i = static_cast<int>(f);
    res.residuals_before[f] = fixtures[f]->residual(cycle.frames.now(i, res.before));
    if (cycle.frames.frame_of(i) == kBaseFrame) {
      residuals_next[f] = res.residuals_before[f];
      continue;
    }
    residuals_next[f] = fixtures[f]->residual(cycle.frames.next(i, res.before, detail::FrameView::Slot::before));
    cycle.blocks.set_frame_motion(i, std::max(0.0, residuals_next[f] - std::max(res.residuals_before[f], 0.0)));
  }
}

const CycleResult& CycleSolver::Impl::step(const Eigen::Ref<const VecX>& q, const OperatorInput& wanted,
                                           std::span<const FrameState> frames) noexcept {
  CycleResult& res = cycle.result;
  begin_cycle();
  if (q.size() != cycle.n || !q.allFinite() || !wanted.linear.allFinite() || !wanted.angular.allFinite())
    return reject_input();
  if (!cycle.frames.take(frames) || wanted.frame < kBaseFrame || wanted.frame >= cycle.frames.count())
    return reject_input();
  // Sense: the tool at q, the fixtures' residuals and blocks there (in their frames).
  probe.probe(q, res.before);
  sense_frames();
  const OperatorInput in = cycle.frames.in_base(wanted, res.before.tip);
  if (cycle.screen.run(res.before, cycle.rows)) cycle.blocks.leave_out(cycle.screen.left_out());
  if (!cycle.blocks.linearize(res.before, cycle.frames)) {
    res.solve_time_s = 0.0;
    return hold(CycleStatus::invalid_input);
  }
  // Assemble the objective and the bounds of Eq. (1); plan each hard block's form and radii.
  const bool joints_outside = detail::build_bounds(model, cfg, q, false, cycle.bounds, cycle.objective);
  detail::build_objective(res.before, in, cfg, fixtures, cycle.blocks, cycle.bounds, cycle.metric, q, cycle.objective);
  res.conditioning = cycle.objective.conditioning;
  // A block outside by less than the verification's slack keeps its form (see plan()).
  const double planning_slack = cfg.verify_tolerance + cfg.second_order_tolerance;
  detail::PlanVerdict plan = cycle.blocks.plan(cfg, planning_slack, false);
  // Solve in the cycle's mode (cut loop, recovery stages), then bound ‖Δq‖: the solve stage.
  const auto solve_start = detail::Clock::now();
  CycleStatus st = cycle.modes->solve(cycle, plan);
  if (st == CycleStatus::infeasible && joints_outside) {
    // A joint outside its limits cannot be brought back at full rate with the hard
    // fixtures kept: keep it from going further out instead, and try again.
    res.conflicting.clear();
    detail::build_bounds(model, cfg, q, true, cycle.bounds, cycle.objective);
    plan = cycle.blocks.plan(cfg, planning_slack, false);
    st = cycle.modes->solve(cycle, plan);
  }
  if (st == CycleStatus::ok) st = step_norm.enforce(cycle);
  cycle.log.time_since(solve_start);
  res.solve_time_s = cycle.log.seconds();
  // Verify the step by FK (corrections, halvings).
  if (st != CycleStatus::ok) return hold(st);
  st = verifier.run(cycle, q);
  if (st != CycleStatus::ok) return hold(st);
  // Finish: below the dead band the step is not sent (a recovering fixture always moves).
  if (cfg.dead_band > 0.0 && !res.recovering && cycle.dq.norm() < cfg.dead_band) return hold(CycleStatus::dead_band);
  res.status = CycleStatus::ok;
  res.dq = cycle.dq;
  return res;
}

// ------------------------------------------------------------------------------------------

CycleSolver::CycleSolver(const RobotModel& model, std::vector<std::unique_ptr<Fixture>> fixtures, CycleConfig config)
    : impl_(std::make_unique<Impl>(model, std::move(fixtures), config, FrameSetup{})) {}
CycleSolver::CycleSolver(const RobotModel& model, std::vector<std::unique_ptr<Fixture>> fixtures, CycleConfig config,
                         FrameSetup frames)
    : impl_(std::make_unique<Impl>(model, std::move(fixtures), config, frames)) {}
CycleSolver::~CycleSolver() = default;
CycleSolver::CycleSolver(CycleSolver&&) noexcept = default;
CycleSolver& CycleSolver::operator=(CycleSolver&&) noexcept = default;

const CycleResult& CycleSolver::step(const Eigen::Ref<const VecX>& q, const OperatorInput& input) noexcept {
  return impl_->step(q, input, impl_->cycle.frames.registry());
}
void CycleSolver::set_frames(std::span<const FrameState> frames) noexcept { impl_->cycle.frames.set_registry(frames); }
const CycleResult& CycleSolver::step(const Eigen::Ref<const VecX>& q, const OperatorInput& input,
                                     std::span<const FrameState> frames) noexcept {
  return impl_->step(q, input, frames);
}
const Pose& CycleSolver::frame_pose(int i) const noexcept { return impl_->cycle.frames.pose_next(i); }
int CycleSolver::frame_count() const noexcept { return impl_->cycle.frames.count(); }
const QpProblem& CycleSolver::last_problem() const noexcept { return impl_->cycle.qp; }
const RobotModel& CycleSolver::model() const noexcept { return impl_->model; }
const CycleConfig& CycleSolver::config() const noexcept { return impl_->cfg; }
int CycleSolver::fixture_count() const noexcept { return static_cast<int>(impl_->fixtures.size()); }
const Fixture& CycleSolver::fixture(int i) const {
  if (i < 0 || i >= fixture_count())
    throw std::out_of_range("CycleSolver::fixture: index " + std::to_string(i) + " outside [0, " +
                            std::to_string(fixture_count()) + ")");
  return *impl_->fixtures[static_cast<std::size_t>(i)];
}

}  // namespace vfix
