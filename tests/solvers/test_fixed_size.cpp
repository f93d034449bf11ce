// The QP's fixed-size kernels against what they replace: at every size up to 8 the same bits
// as the run-time-size kernel (N = 0) and as Eigen's column-major product and triangular
// solve; the Cholesky factor and L⁻ᵀ against Eigen's LLT to round-off. Leading dimensions
// larger than n, and right-hand sides with zero entries (the solve skips them, as Eigen's does);
// a strided row's dot product in the order of Eigen's packets.
// Beyond 8 the blocked kernels against the plain loops they reorder, to the bit.
#include <catch2/catch.hpp>

#include <Eigen/Cholesky>
#include <random>

#include "support/seed.hpp"
#include "vfix/core/types.hpp"
#include "vfix/solvers/impl/fixed_size.hpp"

using namespace vfix;

namespace {

constexpr int kStorage = 27;  // leading dimension of every matrix here, > every size tested

MatX random_matrix(std::mt19937_64& rng, int rows, int cols) {
  std::normal_distribution<double> N(0.0, 1.0);
  MatX A = MatX::Zero(kStorage, kStorage);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) A(i, j) = N(rng) * std::pow(10.0, N(rng));
  return A;
}

VecX random_vector(std::mt19937_64& rng, int n, bool with_zeros) {
  std::normal_distribution<double> N(0.0, 1.0);
  VecX x = VecX::Zero(kStorage);
  for (int i = 0; i < n; ++i) x[i] = with_zeros && i % 3 == 1 ? 0.0 : N(rng);
  return x;
}

/// The same bits, entry by entry.
bool identical(const double* a, const double* b, int n) {
  for (int i = 0; i < n; ++i)
    if (!(a[i] == b[i] || (std::isnan(a[i]) && std::isnan(b[i])))) return false;
  return true;
}

/// The kernels' documented order as plain loops, one entry at a time: L_ij = (H_ij [+ ρ] −
/// Σ_{k<j} L_jk L_ik)·(1/L_jj), U_ic = (δ_ic − Σ_{k=i+1..c} L_ki U_kc)·(1/L_ii), y_j = Σ_k A_kj x_k.
bool reference_factor(const MatX& H, int n, double rho, MatX& L) {
  for (int j = 0; j < n; ++j) {
    for (int i = j; i < n; ++i) {
      double v = H(i, j);
      if (i == j) v += rho;
      for (int k = 0; k < j; ++k) v -= L(j, k) * L(i, k);
      L(i, j) = v;
    }
    if (!(L(j, j) > 0.0)) return false;
    L(j, j) = std::sqrt(L(j, j));
    const double inv = 1.0 / L(j, j);
    for (int i = j + 1; i < n; ++i) L(i, j) *= inv;
  }
  return true;
}

void reference_invert(const MatX& L, int n, MatX& U) {
  for (int c = 0; c < n; ++c)
    for (int i = c; i >= 0; --i) {
      double v = i == c ? 1.0 : 0.0;
      for (int k = i + 1; k <= c; ++k) v -= L(k, i) * U(k, c);
      U(i, c) = v * (1.0 / L(i, i));
    }
}

VecX reference_transposed_product(const MatX& A, const VecX& x, int n) {
  VecX y = VecX::Zero(n);
  for (int j = 0; j < n; ++j)
    for (int k = 0; k < n; ++k) y[j] += A(k, j) * x[k];
  return y;
}

}  // namespace

TEST_CASE("blocked kernels: the plain loops' bits at every size", "[solvers]") {
  std::mt19937_64 rng(test::seed() + 34);
  for (int c = 0; c < test::count(600); ++c) {
    const int n = 1 + c % 24;
    const MatX G = random_matrix(rng, n + 2, n);
    MatX H = MatX::Zero(kStorage, kStorage);
    H.topLeftCorner(n, n) = G.topLeftCorner(n + 2, n).transpose() * G.topLeftCorner(n + 2, n);
    const double rho = c % 3 == 0 ? 1e-3 : 0.0;
    MatX L = MatX::Zero(kStorage, kStorage), Lr = L, U = MatX::Constant(kStorage, kStorage, 7.0),
         Ur = MatX::Zero(kStorage, kStorage);
    VecX scratch(kStorage);
    INFO("case " << c << ", n " << n << ", rho " << rho);
    REQUIRE(detail::factor_lower<0>(H.data(), kStorage, L.data(), kStorage, n, rho, 0.0));
    REQUIRE(reference_factor(H, n, rho, Lr));
    detail::invert_transposed<0>(L.data(), kStorage, U.data(), kStorage, scratch.data(), n);
    reference_invert(Lr, n, Ur);
    for (int j = 0; j < n; ++j) {
      CHECK(identical(&L(j, j), &Lr(j, j), n - j));
      CHECK(identical(&U(0, j), &Ur(0, j), n));  // zero below the diagonal, too
    }
    const VecX x = random_vector(rng, n, c % 2 == 0);
    VecX y = VecX::Constant(kStorage, 7.0);
    detail::transposed_product<0>(H.data(), kStorage, x.data(), y.data(), n);
    const VecX yr = reference_transposed_product(H, x, n);
    CHECK(identical(y.data(), yr.data(), n));
  }
}

TEST_CASE("fixed-size products: Eigen's column-major product to the bit, Aᵀx as the generic kernel", "[solvers]") {
  std::mt19937_64 rng(test::seed() + 31);
  for (int c = 0; c < test::count(2000); ++c) {
    const int n = 1 + c % 8, cols = 1 + (c / 8) % n;
    const MatX A = random_matrix(rng, n, n);
    const VecX x = random_vector(rng, n, c % 2 == 0);
    INFO("case " << c << ", n " << n << ", columns " << cols);
    const VecX eigen = A.topLeftCorner(n, cols) * x.head(cols);
    VecX y = VecX::Constant(kStorage, 7.0), generic = VecX::Constant(kStorage, 7.0);
    detail::with_fixed_size(n, [&](auto N) { detail::product<N()>(A.data(), kStorage, x.data(), y.data(), n, cols); });
    CHECK(identical(y.data(), eigen.data(), n));
    detail::with_fixed_size(
        n, [&](auto N) { detail::transposed_product<N()>(A.data(), kStorage, x.data(), y.data(), n); });
    detail::transposed_product<0>(A.data(), kStorage, x.data(), generic.data(), n);
    CHECK(identical(y.data(), generic.data(), n));
    CHECK((y.head(n) - A.topLeftCorner(n, n).transpose() * x.head(n)).norm() <=
          1e-14 * (A.topLeftCorner(n, n).norm() * x.head(n).norm()));
  }
}

TEST_CASE("upper_solve, upper_transposed_solve: Eigen's solves with R and Rᵀ to the bit up to its panel", "[solvers]") {
  std::mt19937_64 rng(test::seed() + 32);
  for (int c = 0; c < test::count(2000); ++c) {
    const int q = 1 + c % detail::kSolvePanel;
    MatX R = random_matrix(rng, q, q);
    for (int i = 0; i < q; ++i) R(i, i) = (c % 2 ? -1.0 : 1.0) * (1.0 + std::abs(R(i, i)));
    const VecX b = random_vector(rng, q, c % 3 == 0);
    INFO("case " << c << ", size " << q);
    VecX expected = b.head(q);
    R.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(expected);
    VecX x = b;
    detail::upper_solve(R.data(), kStorage, x.data(), q);
    CHECK(identical(x.data(), expected.data(), q));
    if constexpr (detail::kEigenPacket == 2) {  // the transposed solve's sums are in packet order
      expected = b.head(q);
      R.topLeftCorner(q, q).triangularView<Eigen::Upper>().transpose().solveInPlace(expected);
      x = b;
      detail::upper_transposed_solve(R.data(), kStorage, x.data(), q);
      CHECK(identical(x.data(), expected.data(), q));
    }
  }
}

TEST_CASE("packet_order_dot: a matrix row times x as Eigen's dot of the copied row, to the bit", "[solvers]") {
  if constexpr (detail::kEigenPacket != 2) {
    WARN("not used in this build: its Eigen packets hold " << detail::kEigenPacket << " doubles");
    return;
  }
  std::mt19937_64 rng(test::seed() + 35);
  for (int c = 0; c < test::count(4000); ++c) {
    const int n = 1 + c % 24, row = (c / 24) % 5;
    const MatX A = random_matrix(rng, 5, n);
    const VecX x = random_vector(rng, n, c % 3 == 0);
    const VecX copied = A.row(row).head(n).transpose();  // contiguous, as the solver's c_
    const double expected = copied.head(n).dot(x.head(n));
    const double got = detail::packet_order_dot(&A(row, 0), A.outerStride(), x.data(), n);
    INFO("case " << c << ", n " << n);
    CHECK(identical(&got, &expected, 1));
  }
}

TEST_CASE("Cholesky kernels: the generic kernel's bits at every fixed size, Eigen's LLT to round-off", "[solvers]") {
  std::mt19937_64 rng(test::seed() + 33);
  for (int c = 0; c < test::count(1000); ++c) {
    const int n = 1 + c % 10;  // 9 and 10 take the generic kernel through the dispatch
    const MatX G = random_matrix(rng, n + 2, n);
    MatX H = MatX::Zero(kStorage, kStorage);
    H.topLeftCorner(n, n) = G.topLeftCorner(n + 2, n).transpose() * G.topLeftCorner(n + 2, n);
    const double rho = c % 4 == 0 ? 1e-3 : 0.0;
    MatX L = MatX::Zero(kStorage, kStorage), L0 = L, U = L, U0 = L;
    VecX scratch(kStorage);
    INFO("case " << c << ", n " << n << ", rho " << rho);
    const bool ok = detail::with_fixed_size(
        n, [&](auto N) { return detail::factor_lower<N()>(H.data(), kStorage, L.data(), kStorage, n, rho, 0.0); });
    REQUIRE(ok);
    REQUIRE(detail::factor_lower<0>(H.data(), kStorage, L0.data(), kStorage, n, rho, 0.0));
    detail::with_fixed_size(
        n, [&](auto N) { detail::invert_transposed<N()>(L.data(), kStorage, U.data(), kStorage, scratch.data(), n); });
    detail::invert_transposed<0>(L0.data(), kStorage, U0.data(), kStorage, scratch.data(), n);
    for (int j = 0; j < n; ++j) {
      CHECK(identical(&L(j, j), &L0(j, j), n - j));
      CHECK(identical(&U(0, j), &U0(0, j), n));
    }
    const MatX Hr = H.topLeftCorner(n, n) + rho * MatX::Identity(n, n);
    const Eigen::LLT<MatX> llt(Hr);
    const MatX lower = L.topLeftCorner(n, n).triangularView<Eigen::Lower>();
    CHECK((lower - MatX(llt.matrixL())).norm() <= 1e-10 * MatX(llt.matrixL()).norm());
    const MatX upper = U.topLeftCorner(n, n);
    CHECK((upper.transpose() * Hr * upper - MatX::Identity(n, n)).norm() <= 1e-8);
    CHECK(upper.triangularView<Eigen::StrictlyLower>().toDenseMatrix().isZero());
  }
  // A pivot not above the threshold is refused.
  MatX H = MatX::Zero(kStorage, kStorage), L = H;
  H(0, 0) = 1.0;  // the second pivot is 0
  CHECK_FALSE(detail::factor_lower<2>(H.data(), kStorage, L.data(), kStorage, 2, 0.0, 0.0));
  CHECK_FALSE(detail::factor_lower<0>(H.data(), kStorage, L.data(), kStorage, 2, 0.0, 0.0));
}
