#pragma once
// ActiveSetQp's small kernels at sizes known at compile time: the dispatch from a run-time n.
// Part of vfix/solvers/active_set_qp.hpp (header-only): include that.
#include <Eigen/Core>
#include <type_traits>

namespace vfix::detail {

/// Calls f(std::integral_constant<int, n>) for 1 ≤ n ≤ 8, f(std::integral_constant<int, 0>)
/// beyond: the kernels' short loops unroll when their size is a constant. A kernel runs the
/// same operations in the same order at every size, so every result is the same.
template <class F>
decltype(auto) with_fixed_size(int n, F&& f) noexcept {
  switch (n) {
    case 1:
      return f(std::integral_constant<int, 1>{});
    case 2:
      return f(std::integral_constant<int, 2>{});
    case 3:
      return f(std::integral_constant<int, 3>{});
    case 4:
      return f(std::integral_constant<int, 4>{});
    case 5:
      return f(std::integral_constant<int, 5>{});
    case 6:
      return f(std::integral_constant<int, 6>{});
    case 7:
      return f(std::integral_constant<int, 7>{});
    case 8:
      return f(std::integral_constant<int, 8>{});
    default:
      return f(std::integral_constant<int, 0>{});
  }
}

/// y_j = Σ_k A_kj x_k (y = Aᵀx, A n×n column-major with leading dimension lda): contiguous
/// dot products, each summed in index order. n = N when N > 0.
template <int N>
void transposed_product(const double* A, long lda, const double* x, double* y, int n) noexcept {
  if constexpr (N > 0) n = N;
#pragma GCC unroll 8
  for (int j = 0; j < n; ++j) {
    const double* aj = A + j * lda;
    double v = 0.0;
#pragma GCC unroll 8
    for (int k = 0; k < n; ++k) v += aj[k] * x[k];
    y[j] = v;
  }
}

/// y = A x, A rows×cols column-major (leading dimension lda): each y_i summed over the columns
/// in order from zero, as Eigen's column-major product sums it below 128 columns (the same
/// bits). rows = N when N > 0; N = 0 is Eigen's product itself.
template <int N>
void product(const double* A, long lda, const double* x, double* y, int rows, int cols) noexcept {
  if constexpr (N == 0) {
    const Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>> a(A, rows, cols, Eigen::OuterStride<>(lda));
    Eigen::Map<Eigen::VectorXd>(y, rows).noalias() = a * Eigen::Map<const Eigen::VectorXd>(x, cols);
  } else {
#pragma GCC unroll 8
    for (int i = 0; i < N; ++i) y[i] = 0.0;
    for (int j = 0; j < cols; ++j) {
      const double* aj = A + j * lda;
      const double xj = x[j];
#pragma GCC unroll 8
      for (int i = 0; i < N; ++i) y[i] += aj[i] * xj;
    }
  }
}

/// Panel width of Eigen's triangular solves: up to it, upper_solve runs Eigen's order.
constexpr int kSolvePanel = 8;

/// x ← R⁻¹x for the upper triangular R (size×size, column-major, leading dimension ldr, size
/// ≤ kSolvePanel): column by column from the last, zero entries skipped, as Eigen's solve
/// does within one panel (the same bits).
inline void upper_solve(const double* R, long ldr, double* x, int size) noexcept {
  for (int i = size - 1; i >= 0; --i) {
    if (x[i] == 0.0) continue;
    const double* ri = R + i * ldr;
    x[i] /= ri[i];
    const double xi = x[i];
    for (int s = 0; s < i; ++s) x[s] -= xi * ri[s];
  }
}

}  // namespace vfix::detail
