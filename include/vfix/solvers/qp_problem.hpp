#pragma once
/// @file
/// A dense convex QP, sized once for the largest problem and refilled in place every cycle:
///     minimize ½ xᵀHx + gᵀx   s.t.  A x ≤ b,  E x = f,  lb ≤ x ≤ ub
/// Only the leading n variables, m inequality rows and p equality rows are in use, so a
/// problem can shrink or grow (rows appended for constraint generation) without allocation.

#include <limits>

#include "vfix/core/types.hpp"

namespace vfix {

struct QpProblem {
  int n = 0;  ///< variables in use
  int m = 0;  ///< inequality rows in use
  int p = 0;  ///< equality rows in use
  MatX H;     ///< max_vars × max_vars, symmetric positive semidefinite (leading n×n used)
  VecX g;
  MatX A;  ///< max_rows × max_vars (leading m×n used)
  VecX b;
  MatX E;  ///< max_eq × max_vars
  VecX f;
  VecX lb;  ///< −inf where unbounded
  VecX ub;  ///< +inf where unbounded

  QpProblem() = default;
  QpProblem(int max_vars, int max_rows, int max_eq = 0) { reserve(max_vars, max_rows, max_eq); }

  /// Size the storage (setup only: allocates). Sets n = max_vars, m = p = 0, bounds to ±inf.
  void reserve(int max_vars, int max_rows, int max_eq = 0) {
    const double inf = std::numeric_limits<double>::infinity();
    H = MatX::Zero(max_vars, max_vars);
    g = VecX::Zero(max_vars);
    A = MatX::Zero(max_rows, max_vars);
    b = VecX::Zero(max_rows);
    E = MatX::Zero(max_eq, max_vars);
    f = VecX::Zero(max_eq);
    lb = VecX::Constant(max_vars, -inf);
    ub = VecX::Constant(max_vars, inf);
    n = max_vars;
    m = 0;
    p = 0;
  }
  int max_vars() const noexcept { return static_cast<int>(H.rows()); }
  int max_rows() const noexcept { return static_cast<int>(A.rows()); }
  int max_eq() const noexcept { return static_cast<int>(E.rows()); }

  /// Append an inequality row aᵀx ≤ β; returns its index, or −1 if the storage is full.
  template <class Row>
  int add_row(const Row& row, double beta) noexcept {
    if (m >= max_rows()) return -1;
    A.row(m).head(n) = row;
    b[m] = beta;
    return m++;
  }
};

}  // namespace vfix
