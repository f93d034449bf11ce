// SmallLu against Eigen's PartialPivLU on the same matrices: the same solution to the bit for
// sizes up to 8 (the order of operations is Eigen's), including ties for the pivot, zero
// pivots and right-hand sides with zero entries; and the residual of the solve for size 9.
#include <catch2/catch.hpp>

#include <Eigen/LU>
#include <random>

#include "support/seed.hpp"
#include "vfix/solvers/small_lu.hpp"

using namespace vfix;

namespace {

using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 9, 9>;
using SmallVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 9, 1>;

/// Entries of mixed scale, some repeated in magnitude (pivot ties), some zero.
Small random_matrix(std::mt19937_64& rng, int n) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  Small A(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double u = U(rng);
      A(i, j) = u < 0.1 ? 0.0 : u < 0.2 ? (U(rng) < 0.5 ? 1.0 : -1.0) : N(rng) * std::pow(10.0, 4.0 * N(rng));
    }
  return A;
}

}  // namespace

TEST_CASE("small LU: Eigen's PartialPivLU to the bit, sizes 1 to 8", "[solvers]") {
  std::mt19937_64 rng(test::seed() + 11);
  std::normal_distribution<double> N(0.0, 1.0);
  for (int c = 0; c < test::count(4000); ++c) {
    const int n = 1 + c % 8;
    const Small A = random_matrix(rng, n);
    SmallVec b(n);
    for (int i = 0; i < n; ++i) b[i] = i % 3 == 1 ? 0.0 : N(rng);
    const Eigen::PartialPivLU<Small> eigen_lu(A);
    const SmallVec expected = eigen_lu.solve(b);
    SmallLu<9> lu;
    lu.compute(A, n);
    SmallVec x(n);
    lu.solve(b, x);
    INFO("case " << c << ", n " << n);
    for (int i = 0; i < n; ++i) {
      const bool same = (std::isnan(expected[i]) && std::isnan(x[i])) || expected[i] == x[i];
      CHECK(same);
    }
  }
}

TEST_CASE("small LU: the solve of size 9 has a small residual, and may alias", "[solvers]") {
  std::mt19937_64 rng(test::seed() + 12);
  std::normal_distribution<double> N(0.0, 1.0);
  for (int c = 0; c < test::count(500); ++c) {
    Small A(9, 9);
    for (int j = 0; j < 9; ++j)
      for (int i = 0; i < 9; ++i) A(i, j) = N(rng) + (i == j ? 4.0 : 0.0);
    SmallVec b(9);
    for (int i = 0; i < 9; ++i) b[i] = N(rng);
    SmallLu<9> lu;
    lu.compute(A, 9);
    SmallVec x = b;
    lu.solve(x, x);
    CHECK((A * x - b).norm() <= 1e-12 * (A.norm() * x.norm() + b.norm()));
  }
}
