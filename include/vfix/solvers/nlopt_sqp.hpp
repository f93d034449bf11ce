#pragma once
/// @file
/// The nonlinear backend: NLopt's SLSQP (sequential least-squares quadratic programming,
/// D. Kraft 1988) on the QP of qp_problem.hpp plus norm constraints of the fixtures'
/// nonlinear form (ConstraintBlock, Eqs. 2–15):
///     minimize ½ xᵀHx + gᵀx   s.t.  A x ≤ b,  E x = f,  lb ≤ x ≤ ub,
///                                   ‖a_j + B_j x‖ ≤ r_j  (or ≥ r_j, or = r_j).
/// Analytic gradients for the objective and every constraint. NLopt types stay in
/// src/solvers/nlopt_sqp.cpp (pimpl).
///
/// Norm constraints are handed to SLSQP in the squared, scaled form
///     h(x) = (‖a + Bx‖² − r²) / (2 max(r, norm_scale_floor))   (≤ 0, ≥ 0 or = 0),
/// because ‖v‖ is not differentiable at v = 0 — which is exactly where a dot fixture wants the
/// tool — while ‖v‖² is smooth everywhere; the division by 2r makes h ≈ ‖v‖ − r near the
/// surface, so that constraint_tolerance is in metres (or radians) like the linear rows'.
///
/// Not real-time: NLopt allocates inside every solve, and solve() may therefore allocate.
/// It throws nothing (every outcome is a status).

#include <memory>
#include <span>

#include "vfix/core/types.hpp"
#include "vfix/solvers/qp_problem.hpp"
#include "vfix/solvers/qp_result.hpp"

namespace vfix {

enum class NormSense {
  less_equal,     ///< ‖a + Bx‖ ≤ r  (inside a ball: dot, line, direction, sphere inside)
  greater_equal,  ///< ‖a + Bx‖ ≥ r  (outside a ball; not convex)
  equal           ///< ‖a + Bx‖ = r  (on a sphere surface, Eq. 15; not convex)
};

/// One norm constraint on v = a + Bx ∈ R^dim (the first dim entries of a, rows of B).
struct NormConstraint {
  int dim = 3;            ///< k ∈ {1, 2, 3}
  Vec3 a = Vec3::Zero();  ///< value at x = 0 [m or rad]
  Matrix3X B;             ///< 3×n (first dim rows used) [m or rad per unit x]
  double radius = 0.0;    ///< r [m or rad], ≥ 0
  NormSense sense = NormSense::less_equal;
};

struct NloptSettings {
  int max_evaluations = 2000;  ///< cap on objective evaluations [-] (→ max_iterations)
  double max_time_s = 0.0;     ///< wall-clock cap per solve [s]; ≤ 0: none
  double xtol_rel = 1e-12;     ///< stop when x moves by less than this relatively [-]
  double ftol_rel = 1e-15;     ///< stop when f changes by less than this relatively [-]
  double ftol_abs = 0.0;       ///< stop when f changes by less than this [units of f]; 0: off
  /// Tolerance NLopt applies to every constraint, and the feasibility test on the returned x
  /// (rows, bounds, equalities and the scaled norm form h) [units of the row].
  double constraint_tolerance = 1e-10;
  /// A result is reported solved only if every constraint holds within this at the returned x
  /// (otherwise infeasible, or numerical_error if NLopt failed) [units of the row].
  double feasibility_tolerance = 1e-8;
  /// A feasible x is reported solved only if the least-squares multiplier estimate meets
  /// stationarity and sign conditions to this, relative to ‖g‖∞ + ‖Hx + g‖∞ [-].
  double kkt_tolerance = 1e-6;
  /// Smallest r used to scale a norm constraint, see the file comment [m or rad].
  double norm_scale_floor = 1e-9;
};

/// SLSQP through NLopt, same Settings · Result style as ActiveSetQp.
///
/// Result: x, objective, iterations (= objective evaluations), active (constraints within
/// feasibility_tolerance of their bound at x; norm constraint j is reported as
/// {inequality, m + j}), multipliers (least-squares estimate from the stationarity condition
/// over the active constraints, same signs as ActiveSetQp, gradient of ‖v‖ for norms; see
/// the KKT check below). Status mapping of NLopt's return codes:
///   SUCCESS, FTOL/XTOL/STOPVAL_REACHED, ROUNDOFF_LIMITED, FAILURE → solved if x is
///     feasible within feasibility_tolerance AND the multiplier estimate passes the KKT
///     check (kkt_tolerance); infeasible if x violates a constraint (conflict = the violated
///     constraints: SLSQP has no certificate, conflict_weights are zero; SLSQP also stops
///     so on linearly dependent equalities); else numerical_error (feasible, not optimal);
///   MAXEVAL_REACHED, MAXTIME_REACHED → max_iterations;
///   INVALID_ARGS → invalid_input; OUT_OF_MEMORY, FORCED_STOP → numerical_error.
class NloptSqp {
 public:
  /// Setup: sizes for up to max_vars variables, max_rows rows, max_norms norm constraints.
  /// @throws std::invalid_argument on a negative size or a non-positive setting.
  NloptSqp(int max_vars, int max_rows, int max_norms, NloptSettings settings = {});
  ~NloptSqp();
  NloptSqp(NloptSqp&&) noexcept;
  NloptSqp& operator=(NloptSqp&&) noexcept;

  /// Solve (not real-time; allocates). x0: starting point (size n), clamped into the bounds;
  /// default 0 clamped. Invalid input (NaN/Inf, sizes, lb > ub, a norm block of the wrong
  /// shape or with a negative radius) gives QpStatus::invalid_input.
  const QpResult& solve(const QpProblem& problem, std::span<const NormConstraint> norms = {},
                        const VecX* x0 = nullptr) noexcept;

  const QpResult& result() const noexcept;
  const NloptSettings& settings() const noexcept;
  /// NLopt's return code of the last solve (nlopt_result as int; 0 before any solve).
  int last_return_code() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vfix
