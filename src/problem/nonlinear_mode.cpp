// Nonlinear mode: SLSQP on the norms (NLopt), the exact form as its fallback; the only user of
// the NLopt glue.
#include <algorithm>

#include "stages.hpp"
#include "vfix/solvers/nlopt_sqp.hpp"

namespace vfix::detail {

namespace {

/// NLopt's tolerance on the inequality rows (the scalar blocks), tighter than on the norms.
constexpr double kSqpRowTolerance = 1e-12;

class NonlinearModeSolver final : public ModeSolver {
 public:
  explicit NonlinearModeSolver(const CycleWorkspace& cycle) {
    const int n = cycle.n;
    const int hard = static_cast<int>(cycle.blocks.hard().size());
    // Two rows per scalar block (slab), the cut budget of the fallback, and spare.
    const int rows = 2 * hard + cycle.config.exact_max_rounds + 2;
    const int max_norms = std::max(1, 2 * hard);  // a shell has two
    NloptSettings ns;
    ns.max_evaluations = cycle.config.nlopt_max_evaluations;
    ns.xtol_rel = cycle.config.nlopt_xtol_rel;
    ns.constraint_tolerance = kSqpRowTolerance;
    ns.feasibility_tolerance = kSqpFeasibilitySlack;
    sqp_ = std::make_unique<NloptSqp>(n, rows, max_norms, ns);
    problem_.reserve(n, rows);
    NormConstraint proto;
    proto.B = Matrix3X::Zero(3, n);
    norms_.assign(static_cast<std::size_t>(max_norms), proto);
    start_ = VecX::Zero(n);
  }

  CycleStatus solve(CycleWorkspace& cycle, const PlanVerdict& plan) noexcept override {
    for (int b : cycle.blocks.hard()) cycle.blocks.plan_of(b).allowance += solver_slack(cycle.config.mode);
    cycle.result.recovering = plan.any_recovering;
    const bool stage_a = plan.any_recovering && cycle.stage_a_first;
    if (stage_a) {
      const ReachVerdict reach = reach_with_bounds_only(cycle);
      if (reach == ReachVerdict::failed) return CycleStatus::solver_failure;
      if (reach == ReachVerdict::stalled) return CycleStatus::infeasible;
    }
    build(cycle);
    if (run(cycle, nullptr) == QpStatus::solved) {
      cycle.stage_a_first = stage_a;
      return CycleStatus::ok;
    }
    // SLSQP did not solve: classify with the exact form (cutting planes on the same norms),
    // which also runs the recovery stages and names conflicts; then SLSQP again from the
    // exact-form solution with the radii that made the problem feasible, falling back to that
    // solution (within the cutting-plane tolerance of the norms) if SLSQP still fails.
    const CycleStatus status = solve_qp_with_recovery(cycle, plan);
    if (status != CycleStatus::ok) return status;
    start_ = cycle.dq;
    build(cycle);
    if (run(cycle, &start_) != QpStatus::solved) cycle.dq = start_;
    return CycleStatus::ok;
  }

  CycleStatus solve_shifted(CycleWorkspace& cycle, double mu) noexcept override {
    const int n = cycle.n;
    problem_.H.topLeftCorner(n, n) = cycle.objective.H;
    for (int i = 0; i < n; ++i) problem_.H(i, i) += mu;
    start_ = cycle.dq;
    // SLSQP can fail on the shifted problem where it solved the unshifted one (a tiny ‖Δq‖
    // bound against huge objective terms): the exact form of the same problem, as resolve().
    return run(cycle, &start_) == QpStatus::solved ? CycleStatus::ok : solve_qp_shifted(cycle, mu);
  }

  CycleStatus resolve(CycleWorkspace& cycle) noexcept override {
    start_ = cycle.dq;
    build(cycle);
    return run(cycle, &start_) == QpStatus::solved ? CycleStatus::ok : solve_qp_shifted(cycle, 0.0);
  }

  bool inner_side_is_norm() const noexcept override { return true; }

 private:
  void build(const CycleWorkspace& cycle) noexcept;
  QpStatus run(CycleWorkspace& cycle, const VecX* start) noexcept {
    const QpResult& r = cycle.log.record(sqp_->solve(
        problem_, std::span<const NormConstraint>(norms_.data(), static_cast<std::size_t>(norm_count_)), start));
    if (r.status == QpStatus::solved) cycle.dq = r.x;
    return r.status;
  }

  std::unique_ptr<NloptSqp> sqp_;
  QpProblem problem_;
  std::vector<NormConstraint> norms_;
  int norm_count_ = 0;
  VecX start_;
};

void NonlinearModeSolver::build(const CycleWorkspace& cycle) noexcept {
  // Objective and bounds of the cycle; every ball (and a shell's outer side) as the norm
  // ‖a + BΔq‖ ≤ r_eff, a shell's inner side as ‖a + BΔq‖ ≥ inner_eff, scalar blocks as rows.
  load_problem(cycle.objective, cycle.bounds, 0.0, problem_);
  problem_.m = 0;
  norm_count_ = 0;
  for (int b : cycle.blocks.hard()) {
    const ConstraintBlock& blk = cycle.blocks.block(b);
    const BlockPlan& p = cycle.blocks.plan_of(b);
    auto add_norm = [&](double radius, NormSense sense) {
      NormConstraint& c = norms_[static_cast<std::size_t>(norm_count_++)];
      c.dim = blk.dim;
      c.a = blk.a;
      c.B = blk.B;  // same size: no allocation
      c.radius = std::max(radius, 0.0);
      c.sense = sense;
    };
    switch (blk.shape) {
      case BlockShape::ball:
        add_norm(p.r_eff, NormSense::less_equal);
        break;
      case BlockShape::shell:
        add_norm(p.r_eff, NormSense::less_equal);
        if (p.inner_eff > 0.0) add_norm(p.inner_eff, NormSense::greater_equal);
        break;
      case BlockShape::halfspace:
      case BlockShape::slab:
        for (int sign : {1, -1}) {
          if (sign < 0 && blk.shape == BlockShape::halfspace) break;
          const int m = problem_.m++;
          for (int j = 0; j < cycle.n; ++j) problem_.A(m, j) = sign * blk.B(0, j);
          problem_.b[m] = p.r_eff - sign * blk.a[0];
        }
        break;
    }
  }
}

}  // namespace

std::unique_ptr<ModeSolver> make_nonlinear_mode_solver(const CycleWorkspace& cycle) {
  return std::make_unique<NonlinearModeSolver>(cycle);
}

}  // namespace vfix::detail
