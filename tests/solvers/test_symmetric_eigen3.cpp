// symmetric_eigen3 against Eigen's SelfAdjointEigenSolver on the same matrices: the same
// eigenvalues to round-off of ‖A‖, V orthonormal and VΛVᵀ = A, on Gram matrices of full and
// deficient rank (as the ball boundary's M = YᵀY), repeated and clustered eigenvalues, a wide
// range of scales, and the diagonal and zero matrices it must leave alone.
#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <random>

#include "support/seed.hpp"
#include "vfix/solvers/symmetric_eigen3.hpp"

using namespace vfix;

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

/// A random orthonormal 3×3 (QR of a Gaussian matrix).
Mat3 random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  Mat3 G;
  for (int i = 0; i < 9; ++i) G(i) = N(rng);
  return Eigen::HouseholderQR<Mat3>(G).householderQ();
}

/// The matrices of one case: c cycles through Gram matrices of rank 3, 2 and 1, a spectrum
/// with a repeated or clustered pair, and one spread over 16 orders of magnitude.
Mat3 case_matrix(std::mt19937_64& rng, int c) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(-6.0, 6.0);
  const double scale = std::pow(10.0, U(rng));
  switch (c % 5) {
    case 0:
    case 1:
    case 2: {  // YᵀY with Y of rank 3 − (c % 3): B P Bᵀ with 0, 1 or 2 directions held
      const int rank = 3 - c % 3;
      Eigen::Matrix<double, 6, 3> Y = Eigen::Matrix<double, 6, 3>::Zero();
      for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 6; ++i) Y(i, j) = N(rng);
      Eigen::Matrix<double, 6, 6> Q =
          Eigen::HouseholderQR<Eigen::Matrix<double, 6, 6>>(Eigen::Matrix<double, 6, 6>::NullaryExpr([&] {
            return N(rng);
          })).householderQ();
      const auto kept = Q.leftCols(rank);
      Y = kept * (kept.transpose() * Y);  // projected onto a rank-dimensional subspace
      return scale * (Y.transpose() * Y);
    }
    case 3: {  // a repeated pair, or one split by a few ulps
      const double a = N(rng), split = (c / 5) % 2 == 0 ? 0.0 : 8.0 * kEps * std::abs(a);
      const Vec3 lambda(a, a + split, N(rng));
      const Mat3 R = random_rotation(rng);
      return scale * R * lambda.asDiagonal() * R.transpose();
    }
    default: {  // 1, 1e-8, 1e-16 of the largest
      const Vec3 lambda(1.0, 1e-8, 1e-16);
      const Mat3 R = random_rotation(rng);
      return scale * R * lambda.asDiagonal() * R.transpose();
    }
  }
}

}  // namespace

TEST_CASE("symmetric 3×3 eigen-decomposition: Eigen's eigenvalues, an orthonormal V, VΛVᵀ = A", "[solvers]") {
  std::mt19937_64 rng(test::seed() + 23);
  for (int c = 0; c < test::count(5000); ++c) {
    Mat3 A = case_matrix(rng, c);
    A = (0.5 * (A + A.transpose())).eval();
    Vec3 values;
    Mat3 V;
    INFO("case " << c << ", A\n" << A);
    REQUIRE(symmetric_eigen3(A, values, V));
    const double norm = A.norm();
    CHECK((V.transpose() * V - Mat3::Identity()).cwiseAbs().maxCoeff() <= 20.0 * kEps);
    CHECK((V * values.asDiagonal() * V.transpose() - A).norm() <= 20.0 * kEps * norm);
    const Eigen::SelfAdjointEigenSolver<Mat3> oracle(A);
    Vec3 sorted = values;
    std::sort(sorted.data(), sorted.data() + 3);
    CHECK((sorted - oracle.eigenvalues()).cwiseAbs().maxCoeff() <= 20.0 * kEps * norm);
  }
}

TEST_CASE("symmetric 3×3 eigen-decomposition: diagonal and zero matrices unchanged, non-finite refused", "[solvers]") {
  Vec3 values;
  Mat3 V;
  const Mat3 D = Vec3(3.0, -1.0, 2.0).asDiagonal();
  REQUIRE(symmetric_eigen3(D, values, V));
  CHECK(values == Vec3(3.0, -1.0, 2.0));
  CHECK(V == Mat3::Identity());
  REQUIRE(symmetric_eigen3(Mat3::Zero(), values, V));
  CHECK(values == Vec3::Zero());
  Mat3 bad = D;
  bad(2, 1) = bad(1, 2) = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(symmetric_eigen3(bad, values, V));
  bad(2, 1) = bad(1, 2) = std::numeric_limits<double>::infinity();
  CHECK_FALSE(symmetric_eigen3(bad, values, V));
}
