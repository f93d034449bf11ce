#pragma once
// ActiveSetQp's small kernels at sizes known at compile time: the dispatch from a run-time n.
// Part of vfix/solvers/active_set_qp.hpp (header-only): include that.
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

/// (a, b) ← (c·a + s·b, −s·a + c·b) entry by entry: a Givens rotation of two columns of n
/// entries. n = N when N > 0.
template <int N>
void rotate_columns(double* a, double* b, int n, double c, double s) noexcept {
  if constexpr (N > 0) n = N;
#pragma GCC unroll 8
  for (int k = 0; k < n; ++k) {
    const double t1 = a[k], t2 = b[k];
    a[k] = c * t1 + s * t2;
    b[k] = -s * t1 + c * t2;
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

}  // namespace vfix::detail
