#pragma once
// The stages of one cycle after assembly (docs/cycle.md, "The cycle as a pipeline"): solve
// (the mode's solver, with the recovery stages), the ‖Δq‖ bound, the verification. Each
// returns its verdict.
#include "cycle_workspace.hpp"

namespace vfix::detail {

/// How the cycle's problem is solved in its mode: chosen once at setup (make_mode_solver),
/// the one place the solve mode is tested.
class ModeSolver {
 public:
  virtual ~ModeSolver() = default;
  /// The cycle's problem on the current plan; cycle.dq gets the step.
  virtual CycleStatus solve(CycleWorkspace& cycle, const PlanVerdict& plan) noexcept = 0;
  /// The same problem with the Hessian H + μI (the ‖Δq‖ bound's multiplier), warm from cycle.dq.
  virtual CycleStatus solve_shifted(CycleWorkspace& cycle, double mu) noexcept = 0;
  /// The problem again after the verification tightened the plan, warm from cycle.dq.
  virtual CycleStatus resolve(CycleWorkspace& cycle) noexcept = 0;
  /// A shell's inner side is a norm constraint (not the tangent row ûᵀv ≥ inner).
  virtual bool inner_side_is_norm() const noexcept = 0;
};

/// The solver of config.mode for workspace cycle (setup: allocates).
std::unique_ptr<ModeSolver> make_mode_solver(const CycleWorkspace& cycle);
/// Linear and exact modes: the cut loop with the recovery policy around it.
std::unique_ptr<ModeSolver> make_qp_mode_solver();
/// Nonlinear mode: SLSQP on the norms, the exact form as its fallback.
std::unique_ptr<ModeSolver> make_nonlinear_mode_solver(const CycleWorkspace& cycle);

/// The QP modes' solve with the recovery stages (also the nonlinear mode's fallback).
CycleStatus solve_qp_with_recovery(CycleWorkspace& cycle, PlanVerdict plan) noexcept;
/// The main QP with H + μI on the current plan, warm from this cycle.
CycleStatus solve_qp_shifted(CycleWorkspace& cycle, double mu) noexcept;

/// Stage A of the recovery.
enum class ReachVerdict {
  failed,   ///< the bounds-only problem did not solve
  stalled,  ///< some violated block cannot be brought back at all: the limits stop it
  reached   ///< every violated block's r_eff is now what the bounds let it reach
};
/// Stage A: how far each violated block can be brought back with the bounds alone.
ReachVerdict reach_with_bounds_only(CycleWorkspace& cycle) noexcept;
/// Stage B: true when every violated block, with the other hard blocks kept, makes at least
/// recovery_min_progress of the progress stage A found possible.
bool progress_with_stack(CycleWorkspace& cycle) noexcept;

/// ‖Δq‖ ≤ step_norm_max exactly, by the shifted-Hessian root.
class StepNormBound {
 public:
  explicit StepNormBound(int dof) : best_(VecX::Zero(dof)) {}
  CycleStatus enforce(CycleWorkspace& cycle) noexcept;

 private:
  VecX best_;  // the longest step found within the bound
};

/// The largest fraction α ∈ [0, 1] of `dq` along which every hard block's linear model (its
/// form and radii as planned) holds: 1 for a converged solve, less when a row or cut budget
/// ran out (CycleConfig::max_rounds, exact_max_rounds) with the model still broken.
double model_fraction(const CycleWorkspace& cycle, const VecX& dq) noexcept;

/// The FK check of the step, the second-order corrections and the halvings.
class Verifier {
 public:
  /// Setup: room for one fixture's blocks; re-solves are bounded by `step_norm` again.
  Verifier(int dof, int most_blocks_per_fixture, StepNormBound& step_norm);
  /// Verifies cycle.dq at q, correcting and shortening it (CycleConfig::verify_corrections,
  /// verify_halvings); ok or the status to hold with.
  CycleStatus run(CycleWorkspace& cycle, const Eigen::Ref<const VecX>& q) noexcept;

 private:
  struct Verdict {
    CycleStatus status = CycleStatus::ok;
    double excess = 0.0;  ///< how far the failing fixture is beyond its threshold
  };
  Verdict check(CycleWorkspace& cycle, const Eigen::Ref<const VecX>& q) noexcept;
  bool check_limits(CycleWorkspace& cycle, const Eigen::Ref<const VecX>& q) noexcept;
  /// Shortens cycle.dq to model_fraction of it (a solve that ran out of rows or cuts).
  static void shorten_to_model(CycleWorkspace& cycle) noexcept;
  bool tighten(CycleWorkspace& cycle, int fixture, double excess) noexcept;
  bool tighten_block(CycleWorkspace& cycle, int b, const ConstraintBlock& after, int pass, double excess) noexcept;
  CycleStatus correct(CycleWorkspace& cycle, const Eigen::Ref<const VecX>& q, Verdict& verdict) noexcept;
  /// One failed try of a shortened step: fraction α of the step, the failing fixture's rise
  /// above its residual at q and the room below its limit [m or rad].
  struct Try {
    int fixture = kJointLimits;
    double alpha = 1.0;
    double rise = kInf;
    double room = 0.0;
  };
  static Try failed_try(const CycleWorkspace& cycle, const Verdict& verdict, double alpha) noexcept;
  static double next_shortening(const Try& older, const Try& last) noexcept;
  CycleStatus shorten(CycleWorkspace& cycle, const Eigen::Ref<const VecX>& q, Verdict verdict) noexcept;

  StepNormBound* step_norm_;
  std::vector<ConstraintBlock> after_;  // one fixture's blocks re-linearized after the step
  VecX q_next_;
  VecX dq_full_;  // the solved step, while shorter ones are tried
};

}  // namespace vfix::detail
