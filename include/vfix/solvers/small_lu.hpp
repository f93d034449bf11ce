#pragma once
/// @file
/// LU with partial pivoting of a matrix of at most N×N, in fixed storage: the ball boundary's
/// Newton solves a K×K (K ≤ 9) and an m×m (m ≤ 3) system every iteration, where Eigen's
/// dynamic-size LU spends more on dispatch than on arithmetic. The elimination and the
/// triangular solves run in the order of Eigen's unblocked LU and column-wise substitution,
/// so the results are Eigen's PartialPivLU's to the bit for sizes up to 8 (one substitution
/// panel). Real-time: no allocation, noexcept.
#include <cassert>
#include <cmath>
#include <utility>

#include "vfix/core/types.hpp"

namespace vfix {

template <int N>
class SmallLu {
 public:
  /// Factorizes the top-left size×size block of A. @pre 0 ≤ size ≤ N (debug assert).
  template <class Matrix>
  void compute(const Matrix& A, int size) noexcept {
    assert(size >= 0 && size <= N);
    n_ = size;
    for (int j = 0; j < n_; ++j)
      for (int i = 0; i < n_; ++i) lu_[j][i] = A(i, j);
    for (int k = 0; k < n_; ++k) eliminate(k);
  }

  /// x = A⁻¹ b for the factorized A (b and x of size ≥ size; may alias).
  template <class In, class Out>
  void solve(const In& b, Out& x) const noexcept {
    double y[N];
    for (int i = 0; i < n_; ++i) y[i] = b[i];
    for (int k = 0; k < n_; ++k) std::swap(y[k], y[pivot_[k]]);
    for (int i = 0; i < n_; ++i) {  // unit lower, column by column
      if (y[i] == 0.0) continue;
      for (int r = i + 1; r < n_; ++r) y[r] -= y[i] * lu_[i][r];
    }
    for (int i = n_ - 1; i >= 0; --i) {  // upper, column by column from the last
      if (y[i] == 0.0) continue;
      y[i] /= lu_[i][i];
      for (int r = 0; r < i; ++r) y[r] -= y[i] * lu_[i][r];
    }
    for (int i = 0; i < n_; ++i) x[i] = y[i];
  }

 private:
  void eliminate(int k) noexcept {
    int p = k;  // the first row of the largest magnitude in column k
    double biggest = std::abs(lu_[k][k]);
    for (int i = k + 1; i < n_; ++i)
      if (std::abs(lu_[k][i]) > biggest) biggest = std::abs(lu_[k][i]), p = i;
    pivot_[k] = p;
    if (biggest != 0.0) {
      if (p != k)
        for (int j = 0; j < n_; ++j) std::swap(lu_[j][k], lu_[j][p]);
      for (int i = k + 1; i < n_; ++i) lu_[k][i] /= lu_[k][k];
    }
    for (int j = k + 1; j < n_; ++j)
      for (int i = k + 1; i < n_; ++i) lu_[j][i] -= lu_[k][i] * lu_[j][k];
  }

  double lu_[N][N] = {};  // lu_[column][row]
  int pivot_[N] = {};     // row k was swapped with row pivot_[k]
  int n_ = 0;
};

}  // namespace vfix
