#pragma once
/// @file
/// Outcome of a QP solve, kept apart from "bad call" errors (which are exceptions at setup).

#include <string_view>
#include <vector>

#include "vfix/core/types.hpp"

namespace vfix {

enum class QpStatus {
  not_run,         ///< no solve yet
  solved,          ///< x is optimal within the tolerances
  infeasible,      ///< no x satisfies the constraints; conflict holds a certificate
  max_iterations,  ///< iteration or time cap reached: x is NOT a solution
  invalid_input,   ///< NaN/Inf in the data, sizes beyond the reserved storage, lb > ub
  numerical_error  ///< factorization broke down: x is NOT a solution
};

constexpr std::string_view to_string(QpStatus s) noexcept {
  switch (s) {
    case QpStatus::not_run:
      return "not_run";
    case QpStatus::solved:
      return "solved";
    case QpStatus::infeasible:
      return "infeasible";
    case QpStatus::max_iterations:
      return "max_iterations";
    case QpStatus::invalid_input:
      return "invalid_input";
    case QpStatus::numerical_error:
      return "numerical_error";
  }
  return "unknown";
}

/// Which constraint an active-set entry or a conflict entry refers to.
enum class ConstraintKind { inequality, equality, lower_bound, upper_bound };

constexpr std::string_view to_string(ConstraintKind k) noexcept {
  switch (k) {
    case ConstraintKind::inequality:
      return "inequality";
    case ConstraintKind::equality:
      return "equality";
    case ConstraintKind::lower_bound:
      return "lower_bound";
    case ConstraintKind::upper_bound:
      return "upper_bound";
  }
  return "unknown";
}

struct ActiveConstraint {
  ConstraintKind kind = ConstraintKind::inequality;
  int index = 0;  ///< row of A or E, or the variable of a bound
  bool operator==(const ActiveConstraint&) const = default;
};

/// Storage is reserved by the solver at construction; solve() only resizes within it.
struct QpResult {
  QpStatus status = QpStatus::not_run;
  VecX x;                                ///< solution (meaningful only when solved)
  double objective = 0.0;                ///< ½xᵀHx + gᵀx
  std::vector<ActiveConstraint> active;  ///< working set at the end
  /// One per entry of `active`, ≥ 0 for inequalities and bounds. Solvers keep fixed storage
  /// here: read the first active.size() entries (see the solver's result() for the signs).
  VecX multipliers;
  /// For infeasible: constraints that cannot hold together (from the dual ray / the
  /// constraint that could not be added and the active ones it depends on).
  std::vector<ActiveConstraint> conflict;
  /// Farkas weights, entry k for conflict[k] (storage has the capacity; read the first
  /// conflict.size()): writing every conflict row as "row·x ≤ rhs" (inequality (aᵢ, bᵢ),
  /// upper bound (eₖ, ubₖ), lower bound (−eₖ, −lbₖ), equality (Eⱼ, fⱼ)), w ≥ 0 except for
  /// equalities, Σ w·row = 0 and Σ w·rhs < 0: no x satisfies those rows together.
  VecX conflict_weights;
  int iterations = 0;
  double solve_time_s = 0.0;  ///< filled by callers that time it
};

}  // namespace vfix
