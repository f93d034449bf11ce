#pragma once
// Small dense kernels of ActiveSetQp (and of BallBoundary, which shares its factorization),
// at sizes known at compile time when n ≤ 8: the dispatch from a run-time n, the Cholesky
// factor and its inverse, products and a triangular solve.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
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

/// Rows (or dot products) a blocked kernel keeps in flight. Beyond 8 the kernels' sums are
/// long dependency chains; four independent ones at a time let them overlap. The kernels for
/// any n are kept out of line: inlined into the size dispatch, they changed what GCC inlined
/// around it, and the QP at n = 7 lost 25 % on a cold solve of 432 rows.
constexpr int kBlock = 4;

/// factor_lower for any n: each entry of L gets the same operations in the same order as in
/// the unrolled kernel (the same bits), four rows of a column at a time.
[[gnu::noinline]] inline bool factor_lower_blocked(const double* H, Eigen::Index ldh, double* L, Eigen::Index ldl,
                                                   int n, double rho, double tiny) noexcept {
  for (int j = 0; j < n; ++j) {
    double* lj = L + j * ldl;
    const double* hj = H + j * ldh;
    int i0 = j;
    for (; i0 + kBlock <= n; i0 += kBlock) {
      double acc[kBlock];
      for (int r = 0; r < kBlock; ++r) acc[r] = hj[i0 + r];
      if (i0 == j) acc[0] += rho;
      for (int k = 0; k < j; ++k) {
        const double* lk = L + k * ldl;
        const double f = lk[j];
        for (int r = 0; r < kBlock; ++r) acc[r] -= f * lk[i0 + r];
      }
      for (int r = 0; r < kBlock; ++r) lj[i0 + r] = acc[r];
    }
    for (int i = i0; i < n; ++i) {
      double acc = hj[i];
      if (i == j) acc += rho;
      for (int k = 0; k < j; ++k) acc -= L[k * ldl + j] * L[k * ldl + i];
      lj[i] = acc;
    }
    if (!(lj[j] > tiny)) return false;
    const double d = std::sqrt(lj[j]);
    lj[j] = d;
    const double inv = 1.0 / d;
    for (int i = j + 1; i < n; ++i) lj[i] *= inv;
  }
  return true;
}

/// H + ρI = LLᵀ from H's lower triangle into L's, column by column with contiguous axpys
/// (column-major, leading dimensions ldh and ldl). n = N when N > 0; N = 0 is the blocked kernel.
/// @return false at a pivot not above tiny
template <int N>
bool factor_lower(const double* H, Eigen::Index ldh, double* L, Eigen::Index ldl, int n, double rho,
                  double tiny) noexcept {
  if constexpr (N == 0) return factor_lower_blocked(H, ldh, L, ldl, n, rho, tiny);
  n = N;
#pragma GCC unroll 8
  for (int j = 0; j < n; ++j) {
    double* lj = L + j * ldl;
    const double* hj = H + j * ldh;
#pragma GCC unroll 8
    for (int i = j; i < n; ++i) lj[i] = hj[i];
    lj[j] += rho;
#pragma GCC unroll 8
    for (int k = 0; k < j; ++k) {
      const double* lk = L + k * ldl;
      const double f = lk[j];
#pragma GCC unroll 8
      for (int i = j; i < n; ++i) lj[i] -= f * lk[i];
    }
    if (!(lj[j] > tiny)) return false;
    const double d = std::sqrt(lj[j]);
    lj[j] = d;
    const double inv = 1.0 / d;
#pragma GCC unroll 8
    for (int i = j + 1; i < n; ++i) lj[i] *= inv;
  }
  return true;
}

/// invert_transposed for any n, by rows from the last: a row's entries are independent sums
/// (each in the unrolled kernel's order, the same bits), so they overlap where a column's
/// entries, each waiting for the one below, could not.
[[gnu::noinline]] inline void invert_transposed_by_rows(const double* L, Eigen::Index ldl, double* U, Eigen::Index ldu,
                                                        double* inv_diag, int n) noexcept {
  for (int i = 0; i < n; ++i) inv_diag[i] = 1.0 / L[i * ldl + i];
  for (int c = 0; c < n; ++c)
    for (int i = c + 1; i < n; ++i) U[c * ldu + i] = 0.0;
  for (int i = n - 1; i >= 0; --i) {
    const double* li = L + i * ldl;
    U[i * ldu + i] = inv_diag[i];  // 1·(1/L_ii)
    for (int c = i + 1; c < n; ++c) {
      const double* uc = U + c * ldu;
      double v = 0.0;
      for (int k = i + 1; k <= c; ++k) v -= li[k] * uc[k];
      U[c * ldu + i] = v * inv_diag[i];
    }
  }
}

/// U = L⁻ᵀ (upper triangular, zero below) by solving LᵀU = I one column at a time; inv_diag
/// is scratch for n entries. n = N when N > 0; N = 0 is the kernel by rows.
template <int N>
void invert_transposed(const double* L, Eigen::Index ldl, double* U, Eigen::Index ldu, double* inv_diag,
                       int n) noexcept {
  if constexpr (N == 0) {
    invert_transposed_by_rows(L, ldl, U, ldu, inv_diag, n);
    return;
  }
  n = N;
#pragma GCC unroll 8
  for (int i = 0; i < n; ++i) inv_diag[i] = 1.0 / L[i * ldl + i];
#pragma GCC unroll 8
  for (int col = 0; col < n; ++col) {
    double* y = U + col * ldu;  // y_i = 0 for i > col
#pragma GCC unroll 8
    for (int i = col + 1; i < n; ++i) y[i] = 0.0;
#pragma GCC unroll 8
    for (int i = col; i >= 0; --i) {
      const double* li = L + i * ldl;
      double v = (i == col) ? 1.0 : 0.0;
#pragma GCC unroll 8
      for (int k = i + 1; k <= col; ++k) v -= li[k] * y[k];
      y[i] = v * inv_diag[i];
    }
  }
}

/// transposed_product for any n: kBlock dot products at a time, each summed in index order.
[[gnu::noinline]] inline void transposed_product_blocked(const double* A, Eigen::Index lda, const double* x, double* y,
                                                         int n) noexcept {
  int j = 0;
  for (; j + kBlock <= n; j += kBlock) {
    double v[kBlock] = {};
    for (int k = 0; k < n; ++k)
      for (int l = 0; l < kBlock; ++l) v[l] += A[(j + l) * lda + k] * x[k];
    for (int l = 0; l < kBlock; ++l) y[j + l] = v[l];
  }
  for (; j < n; ++j) {
    double v = 0.0;
    for (int k = 0; k < n; ++k) v += A[j * lda + k] * x[k];
    y[j] = v;
  }
}

/// y_j = Σ_k A_kj x_k (y = Aᵀx, A n×n column-major with leading dimension lda): contiguous
/// dot products, each summed in index order. n = N when N > 0; N = 0 is the blocked kernel.
template <int N>
void transposed_product(const double* A, Eigen::Index lda, const double* x, double* y, int n) noexcept {
  if constexpr (N == 0) {
    transposed_product_blocked(A, lda, x, y, n);
  } else {
#pragma GCC unroll 8
    for (int j = 0; j < N; ++j) {
      const double* aj = A + j * lda;
      double v = 0.0;
#pragma GCC unroll 8
      for (int k = 0; k < N; ++k) v += aj[k] * x[k];
      y[j] = v;
    }
  }
}

/// y = A x, A rows×cols column-major (leading dimension lda): each y_i summed over the columns
/// in order from zero, as Eigen's column-major product sums it below 128 columns (the same
/// bits). rows = N when N > 0; N = 0 is Eigen's product itself.
template <int N>
void product(const double* A, Eigen::Index lda, const double* x, double* y, int rows, int cols) noexcept {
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

/// Doubles in one packet of Eigen's vectorized reductions: 2 in the portable x86-64 build (SSE2).
constexpr int kEigenPacket = Eigen::internal::packet_traits<double>::size;

/// Whether the packet-order kernels below take the place of Eigen's reductions over n entries:
/// with two-double packets, up to the fixed sizes (beyond, the strided loads cost more than
/// Eigen's set-up they save).
constexpr bool packet_order_pays(int n) noexcept { return kEigenPacket == 2 && n <= 8; }

/// aᵀx for a with stride `inc` (a row of a column-major matrix) and a contiguous x, summed in
/// the order of Eigen's dot product of two contiguous vectors with two-double packets (the
/// same bits as copying the row and calling dot(), without the copy, whose narrow stores the
/// dot's packet loads then wait on): two packet sums over blocks of four entries, joined, the
/// remaining pair, the packet's two lanes, and a last odd entry. Only for kEigenPacket == 2.
inline double packet_order_dot(const double* a, Eigen::Index inc, const double* x, int n) noexcept {
  if (n < 2) return n == 1 ? a[0] * x[0] : 0.0;
  const int pairs_end = n / 2 * 2, quads_end = n / 4 * 4;
  double lo0 = a[0] * x[0], hi0 = a[inc] * x[1];
  if (pairs_end > 2) {
    double lo1 = a[2 * inc] * x[2], hi1 = a[3 * inc] * x[3];
    for (int i = 4; i < quads_end; i += 4) {
      lo0 += a[i * inc] * x[i];
      hi0 += a[(i + 1) * inc] * x[i + 1];
      lo1 += a[(i + 2) * inc] * x[i + 2];
      hi1 += a[(i + 3) * inc] * x[i + 3];
    }
    lo0 += lo1;
    hi0 += hi1;
    if (pairs_end > quads_end) {
      lo0 += a[quads_end * inc] * x[quads_end];
      hi0 += a[(quads_end + 1) * inc] * x[quads_end + 1];
    }
  }
  double sum = lo0 + hi0;
  if (pairs_end < n) sum += a[pairs_end * inc] * x[pairs_end];
  return sum;
}

/// Panel width of Eigen's triangular solves: up to it, upper_solve runs Eigen's order.
constexpr int kSolvePanel = 8;

/// x ← R⁻¹x for the upper triangular R (size×size, column-major, leading dimension ldr, size
/// ≤ kSolvePanel): column by column from the last, zero entries skipped, as Eigen's solve
/// does within one panel (the same bits).
inline void upper_solve(const double* R, Eigen::Index ldr, double* x, int size) noexcept {
  for (int i = size - 1; i >= 0; --i) {
    if (x[i] == 0.0) continue;
    const double* ri = R + i * ldr;
    x[i] /= ri[i];
    const double xi = x[i];
    for (int s = 0; s < i; ++s) x[s] -= xi * ri[s];
  }
}

/// x ← R⁻ᵀx for the upper triangular R (size×size, column-major, leading dimension ldr, size
/// ≤ kSolvePanel): forward substitution with the dot products of R's columns in packet order
/// and zero entries not divided, as Eigen's solve with the transposed view does within one
/// panel (the same bits). Only for kEigenPacket == 2.
inline void upper_transposed_solve(const double* R, Eigen::Index ldr, double* x, int size) noexcept {
  for (int i = 0; i < size; ++i) {
    const double* ri = R + i * ldr;
    if (i > 0) x[i] -= packet_order_dot(ri, 1, x, i);
    if (x[i] != 0.0) x[i] /= ri[i];
  }
}

}  // namespace vfix::detail
