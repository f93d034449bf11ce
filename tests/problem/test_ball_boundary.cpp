// BallBoundary against independent oracles: the KKT system of the ball-constrained problem
// with the held rows, solved densely (LU) for each multiplier σ and bisected on ‖v(σ)‖ = r; for
// several balls, coordinate ascent on the dual with such a bisection per ball.
#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <random>

#include "problem_testing.hpp"
#include "support/seed.hpp"
#include "vfix/problem/ball_boundary.hpp"

using namespace vfix;
using namespace vfix::ptest;

namespace {

struct BallProblem {
  MatX H, C;   // n×n, q×n
  Matrix3X B;  // k×n in use, zero below
  VecX g, c;
  Vec3 a = Vec3::Zero();
  int n = 0, k = 0;
};

/// The held rows of the problem: the first `bounds` of them are unit rows (bounds on variables).
BallProblem random_problem(std::mt19937_64& rng, int bounds) {
  std::normal_distribution<double> N(0.0, 1.0);
  BallProblem p;
  p.n = static_cast<int>(uniform(rng, 3, 10.999));
  p.k = static_cast<int>(uniform(rng, 1, 3.999));
  const int q = std::min(static_cast<int>(uniform(rng, 0, p.n - p.k + 0.999)), p.n - p.k);
  const MatX R = MatX::NullaryExpr(p.n, p.n, [&] { return N(rng); });
  p.H = R.transpose() * R + 0.1 * MatX::Identity(p.n, p.n);
  p.g = VecX::NullaryExpr(p.n, [&] { return N(rng); });
  p.C = MatX::NullaryExpr(q, p.n, [&] { return N(rng); });
  for (int i = 0; i < std::min(bounds, q); ++i) p.C.row(i) = VecX::Unit(p.n, i % p.n).transpose();
  p.c = VecX::NullaryExpr(q, [&] { return N(rng); });
  p.B = Matrix3X::Zero(3, p.n);
  for (int i = 0; i < p.k; ++i)
    for (int j = 0; j < p.n; ++j) p.B(i, j) = N(rng);
  for (int i = 0; i < p.k; ++i) p.a[i] = N(rng);
  return p;
}

/// Minimum of ½xᵀHx + gᵀx + ½σ‖a + Bx‖² with Cx = c: x of the KKT point with multiplier σ.
VecX penalized_minimum(const BallProblem& p, double sigma) {
  const int q = static_cast<int>(p.C.rows());
  MatX K = MatX::Zero(p.n + q, p.n + q);
  const MatX Bk = p.B.topRows(p.k);
  K.topLeftCorner(p.n, p.n) = p.H + sigma * Bk.transpose() * Bk;
  K.topRightCorner(p.n, q) = p.C.transpose();
  K.bottomLeftCorner(q, p.n) = p.C;
  VecX rhs(p.n + q);
  rhs.head(p.n) = -p.g - sigma * Bk.transpose() * p.a.head(p.k);
  rhs.tail(q) = p.c;
  return K.fullPivLu().solve(rhs).head(p.n);
}

Vec3 value(const BallProblem& p, const VecX& x) {
  Vec3 v = Vec3::Zero();
  v.head(p.k) = p.a.head(p.k) + p.B.topRows(p.k) * x;
  return v;
}

/// The KKT point of the problem with the ball replaced by the cuts dⱼᵀv = r (rows of D, as
/// equalities: any sign of λ): x and w = Σ λⱼdⱼ.
std::pair<VecX, Vec3> cut_point(const BallProblem& p, const MatX& D, double r) {
  const int q = static_cast<int>(p.C.rows()), m = static_cast<int>(D.rows());
  MatX K = MatX::Zero(p.n + q + m, p.n + q + m);
  const MatX N = D * p.B.topRows(p.k);  // m×n
  K.topLeftCorner(p.n, p.n) = p.H;
  K.block(0, p.n, p.n, q) = p.C.transpose();
  K.block(0, p.n + q, p.n, m) = N.transpose();
  K.block(p.n, 0, q, p.n) = p.C;
  K.block(p.n + q, 0, m, p.n) = N;
  VecX rhs = VecX::Zero(p.n + q + m);
  rhs.head(p.n) = -p.g;
  rhs.segment(p.n, q) = p.c;
  for (int j = 0; j < m; ++j) rhs[p.n + q + j] = r - D.row(j).dot(p.a.head(p.k));
  const VecX s = K.fullPivLu().solve(rhs);
  Vec3 w = Vec3::Zero();
  w.head(p.k) = D.transpose() * s.tail(m);
  return {s.head(p.n), w};
}

/// The oracle's σ* with ‖v(σ*)‖ = r (‖v(σ)‖ decreases with σ): bisection.
double oracle_sigma(const BallProblem& p, double r) {
  double lo = 0.0, hi = 1.0;
  while (value(p, penalized_minimum(p, hi)).norm() > r) hi *= 4.0;
  for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (value(p, penalized_minimum(p, mid)).norm() > r ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// U = L⁻ᵀ of H = LLᵀ, as ActiveSetQp::inverse_factor() gives it.
MatX inverse_factor(const MatX& H) {
  const Eigen::LLT<MatX> llt(H);
  MatX U = MatX::Identity(H.rows(), H.cols());
  llt.matrixU().solveInPlace(U);
  return U;
}

/// The problem's H factorized by BallBoundary itself, or given as the QP's inverse factor.
BallBoundary loaded(const BallProblem& p, int bounds, bool from_inverse = false) {
  BallBoundary ball(p.n);
  if (from_inverse)
    REQUIRE(ball.use_inverse_factor(inverse_factor(p.H), p.n));
  else
    REQUIRE(ball.factorize(p.H, p.n));
  for (int i = 0; i < p.C.rows(); ++i) {
    if (i < bounds)
      ball.hold_variable(i % p.n);
    else
      ball.hold(p.C.row(i));
  }
  return ball;
}

}  // namespace

TEST_CASE("BallBoundary finds the KKT point of the ball-constrained QP with rows held", "[problem][ball_boundary]") {
  std::mt19937_64 rng(vfix::test::seed() + 71);
  const int cases = vfix::test::count(300);
  for (int t = 0; t < cases; ++t) {
    const int bounds = t % 3;
    const BallProblem p = random_problem(rng, bounds);
    const Vec3 v_free = value(p, penalized_minimum(p, 0.0));
    const double r = uniform(rng, 0.05, 0.9) * v_free.norm();
    const bool from_inverse = t % 2 == 1;
    BallBoundary ball = loaded(p, bounds, from_inverse);
    // From a KKT point with 0, 1 or 2 cuts at random directions (2 only when k ≥ 2).
    const int cuts = std::min(t % 3, p.k - 1 + (p.k == 1 ? 1 : 0));
    MatX D(cuts, p.k);
    for (int j = 0; j < cuts; ++j) {
      Vec3 d = random_unit(rng);
      d.tail(3 - p.k).setZero();
      if (d.norm() < 1e-3) d = Vec3::UnitX();
      D.row(j) = (d / d.norm()).head(p.k).transpose();
    }
    const auto [x_cut, w] = cut_point(p, D, r);
    Vec3 v_star;
    INFO("case " << t << ": n " << p.n << ", k " << p.k << ", held " << p.C.rows() << ", cuts " << cuts
                 << (from_inverse ? ", from the inverse factor" : ""));
    REQUIRE(ball.boundary_point(p.B, p.k, value(p, x_cut), w, r, v_star));
    const double sigma = oracle_sigma(p, r);
    const Vec3 v_oracle = value(p, penalized_minimum(p, sigma));
    CHECK(std::abs(v_star.norm() - r) <= 1e-12 * r);
    CHECK((v_star - v_oracle).norm() <= 1e-8 * r);
    CHECK(std::abs(ball.sigma() - sigma) <= 1e-6 * sigma);
    CHECK(v_star.tail(3 - p.k).isZero());
  }
}

TEST_CASE("BallBoundary reports no boundary point when the ball is not active or out of reach",
          "[problem][ball_boundary]") {
  std::mt19937_64 rng(vfix::test::seed() + 72);
  const BallProblem p = random_problem(rng, 0);
  BallBoundary ball = loaded(p, 0);
  const Vec3 v_free = value(p, penalized_minimum(p, 0.0));
  Vec3 v_star = Vec3::Constant(7.0);
  CHECK_FALSE(ball.boundary_point(p.B, p.k, v_free, Vec3::Zero(), 1.01 * v_free.norm(), v_star));
  // Every variable held: no step moves v, so a ball that v is outside of cannot be reached.
  for (int j = 0; j < p.n; ++j) ball.hold_variable(j);
  CHECK_FALSE(ball.boundary_point(p.B, p.k, v_free, Vec3::Zero(), 0.5 * v_free.norm(), v_star));
  CHECK(v_star == Vec3::Constant(7.0));
  MatX not_definite = MatX::Zero(p.n, p.n);
  CHECK_FALSE(ball.factorize(not_definite, p.n));
  CHECK_FALSE(ball.boundary_point(p.B, p.k, v_free, Vec3::Zero(), 0.5 * v_free.norm(), v_star));
  // An inverse factor with a zero or non-finite pivot is refused the same way.
  MatX U = inverse_factor(p.H);
  U(p.n - 1, p.n - 1) = 0.0;
  CHECK_FALSE(ball.use_inverse_factor(U, p.n));
  CHECK_FALSE(ball.boundary_point(p.B, p.k, v_free, Vec3::Zero(), 0.5 * v_free.norm(), v_star));
  U(p.n - 1, p.n - 1) = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(ball.use_inverse_factor(U, p.n));
  CHECK(ball.use_inverse_factor(inverse_factor(p.H), p.n));
  CHECK(ball.boundary_point(p.B, p.k, v_free, Vec3::Zero(), 0.5 * v_free.norm(), v_star));
}

namespace {

/// M = V diag(λ) Vᵀ with V a random rotation.
Mat3 with_eigenvalues(std::mt19937_64& rng, const Vec3& lambda) {
  std::normal_distribution<double> N(0.0, 1.0);
  const Mat3 V = Eigen::Quaterniond(N(rng), N(rng), N(rng), N(rng)).normalized().toRotationMatrix();
  return V * lambda.asDiagonal() * V.transpose();
}

/// The root of ‖(I + σM)⁻¹z‖ = r in M's eigenbasis (Eigen's solver), bisected on σ.
double secular_root(const Mat3& M, const Vec3& z, double r) {
  const Eigen::SelfAdjointEigenSolver<Mat3> es(M);
  const Vec3 y = es.eigenvectors().transpose() * z;
  auto norm_at = [&](double sigma) { return y.cwiseQuotient((Vec3::Ones() + sigma * es.eigenvalues()).eval()).norm(); };
  double lo = 0.0, hi = 1.0;
  while (norm_at(hi) > r) hi *= 2.0;
  for (int i = 0; i < 200; ++i) (norm_at(0.5 * (lo + hi)) > r ? lo : hi) = 0.5 * (lo + hi);
  return 0.5 * (lo + hi);
}

}  // namespace

TEST_CASE("The secular equation by LDLᵀ solves: the eigenbasis's root from any start, or declined near singular",
          "[problem][ball_boundary]") {
  std::mt19937_64 rng(vfix::test::seed() + 73);
  std::normal_distribution<double> N(0.0, 1.0);
  const int count = vfix::test::count(2000);
  for (int c = 0; c < count; ++c) {
    // Eigenvalues spread over up to 10³ (above the path's 10⁻⁴ floor), z 1.01–100 radii out.
    const double top = std::exp(uniform(rng, -10.0, 10.0));
    const Vec3 lambda(top, top * std::exp(uniform(rng, -6.9, 0.0)), top * std::exp(uniform(rng, -6.9, 0.0)));
    const Mat3 M = with_eigenvalues(rng, lambda);
    const Vec3 z = Vec3(N(rng), N(rng), N(rng)).normalized() * std::exp(uniform(rng, -5.0, 5.0));
    const double r = z.norm() / std::exp(uniform(rng, 0.01, 4.6));
    Vec3 v;
    double sigma = -1.0;
    INFO("case " << c << ": eigenvalues " << lambda.transpose() << ", |z|/r " << z.norm() / r);
    REQUIRE(detail::secular_by_ldlt(M, z, r, M.trace(), v, sigma));
    const double root = secular_root(M, z, r);
    CHECK(std::abs(sigma - root) <= 1e-9 * root);
    CHECK(std::abs(v.norm() - r) <= 1e-12 * r);
    const Vec3 expected = (Mat3::Identity() + root * M).ldlt().solve(z);
    CHECK((v - expected).norm() <= 1e-9 * r);
    // Started from either side of the root (a hint), the same root.
    for (double hint : {0.3, 0.999, 1.0, 1.001, 2.0, 1e3}) {
      Vec3 v_hinted;
      double sigma_hinted = hint * root;
      INFO("hint " << hint << " of the root");
      REQUIRE(detail::secular_by_ldlt(M, z, r, M.trace(), v_hinted, sigma_hinted));
      CHECK(std::abs(sigma_hinted - root) <= 1e-9 * root);
      CHECK(std::abs(v_hinted.norm() - r) <= 1e-12 * r);
    }
  }
  // Declined: an eigenvalue below 10⁻⁴ of the scale, or M of rank 2; and a pair that passes.
  const Vec3 z(3.0, -2.0, 1.0);
  Vec3 v;
  double sigma = 0.0;
  CHECK_FALSE(detail::secular_by_ldlt(with_eigenvalues(rng, Vec3(1.0, 0.5, 1e-6)), z, 1.0, 1.5, v, sigma));
  CHECK_FALSE(detail::secular_by_ldlt(with_eigenvalues(rng, Vec3(1.0, 0.5, 0.0)), z, 1.0, 1.5, v, sigma));
  CHECK(detail::secular_by_ldlt(with_eigenvalues(rng, Vec3(1.0, 0.5, 1e-3)), z, 1.0, 1.5, v, sigma));
}

namespace {

/// Several balls on one x: ‖a_i + B_i x‖ ≤ r_i, with the rows Cx = c held.
struct JointProblem {
  MatX H, C;
  VecX g, c;
  std::vector<Matrix3X> B;  // k_i×n in use, zero below
  std::vector<Vec3> a;
  std::vector<int> k;
  std::vector<double> r;
  int n = 0;
  int balls() const { return static_cast<int>(B.size()); }
};

JointProblem random_joint_problem(std::mt19937_64& rng, int balls) {
  std::normal_distribution<double> N(0.0, 1.0);
  JointProblem p;
  int rows = 0;
  for (int i = 0; i < balls; ++i) {
    p.k.push_back(static_cast<int>(uniform(rng, 1, 3.999)));
    rows += p.k.back();
  }
  p.n = static_cast<int>(uniform(rng, rows + 1, 11.999));
  const int q = static_cast<int>(uniform(rng, 0, p.n - rows + 0.999));
  const MatX R = MatX::NullaryExpr(p.n, p.n, [&] { return N(rng); });
  p.H = R.transpose() * R + 0.1 * MatX::Identity(p.n, p.n);
  p.g = VecX::NullaryExpr(p.n, [&] { return N(rng); });
  p.C = MatX::NullaryExpr(q, p.n, [&] { return N(rng); });
  p.c = VecX::NullaryExpr(q, [&] { return N(rng); });
  for (int i = 0; i < balls; ++i) {
    Matrix3X B = Matrix3X::Zero(3, p.n);
    Vec3 a = Vec3::Zero();
    for (int row = 0; row < p.k[i]; ++row) {
      for (int j = 0; j < p.n; ++j) B(row, j) = N(rng);
      a[row] = N(rng);
    }
    p.B.push_back(B);
    p.a.push_back(a);
  }
  return p;
}

/// Minimum of ½xᵀHx + gᵀx + Σ ½σ_i‖a_i + B_i x‖² with Cx = c.
VecX penalized_joint_minimum(const JointProblem& p, const VecX& sigma) {
  const int q = static_cast<int>(p.C.rows());
  MatX K = MatX::Zero(p.n + q, p.n + q);
  VecX rhs(p.n + q);
  K.topLeftCorner(p.n, p.n) = p.H;
  rhs.head(p.n) = -p.g;
  for (int i = 0; i < p.balls(); ++i) {
    const MatX Bk = p.B[i].topRows(p.k[i]);
    K.topLeftCorner(p.n, p.n) += sigma[i] * Bk.transpose() * Bk;
    rhs.head(p.n) -= sigma[i] * Bk.transpose() * p.a[i].head(p.k[i]);
  }
  K.topRightCorner(p.n, q) = p.C.transpose();
  K.bottomLeftCorner(q, p.n) = p.C;
  rhs.tail(q) = p.c;
  return K.fullPivLu().solve(rhs).head(p.n);
}

Vec3 joint_value(const JointProblem& p, int i, const VecX& x) {
  Vec3 v = Vec3::Zero();
  v.head(p.k[i]) = p.a[i].head(p.k[i]) + p.B[i].topRows(p.k[i]) * x;
  return v;
}

/// The oracle's multipliers: coordinate ascent on the concave dual, each σ_i by bisection on
/// ‖v_i‖ = r_i with the others fixed (0 where ball i is inside at σ_i = 0).
VecX oracle_joint_sigma(const JointProblem& p) {
  VecX sigma = VecX::Zero(p.balls());
  for (int sweep = 0; sweep < 2000; ++sweep) {
    const VecX before = sigma;
    for (int i = 0; i < p.balls(); ++i) {
      auto norm_at = [&](double s) {
        VecX t = sigma;
        t[i] = s;
        return joint_value(p, i, penalized_joint_minimum(p, t)).norm();
      };
      if (norm_at(0.0) <= p.r[i]) {
        sigma[i] = 0.0;
        continue;
      }
      double lo = 0.0, hi = std::max(1.0, 2.0 * sigma[i]);
      while (norm_at(hi) > p.r[i]) hi *= 4.0;
      for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
        const double mid = 0.5 * (lo + hi);
        (norm_at(mid) > p.r[i] ? lo : hi) = mid;
      }
      sigma[i] = 0.5 * (lo + hi);
    }
    if ((sigma - before).norm() <= 1e-14 * std::max(1.0, sigma.norm())) break;
  }
  return sigma;
}

}  // namespace

TEST_CASE("BallBoundary's joint boundary points are the KKT point of the balls' QP", "[problem][ball_boundary]") {
  std::mt19937_64 rng(vfix::test::seed() + 73);
  const int cases = vfix::test::count(120);
  int solved = 0, both_active = 0;
  for (int t = 0; t < cases; ++t) {
    const int balls = 2 + t % 2;
    JointProblem p = random_joint_problem(rng, balls);
    const VecX x_free = penalized_joint_minimum(p, VecX::Zero(balls));
    for (int i = 0; i < balls; ++i) p.r.push_back(uniform(rng, 0.2, 1.1) * joint_value(p, i, x_free).norm());
    BallBoundary ball(p.n);
    REQUIRE(ball.factorize(p.H, p.n));
    for (int i = 0; i < p.C.rows(); ++i) ball.hold(p.C.row(i));
    std::vector<BallTerm> terms;
    for (int i = 0; i < balls; ++i)
      terms.push_back(
          BallTerm{.B = &p.B[i], .k = p.k[i], .v = joint_value(p, i, x_free), .w = Vec3::Zero(), .r = p.r[i]});
    std::vector<Vec3> v_star(static_cast<std::size_t>(balls), Vec3::Constant(7.0));
    INFO("case " << t << ": n " << p.n << ", balls " << balls << ", held " << p.C.rows());
    // Newton may give up (σ cycling at its clamp); where it answers, the answer is the KKT point.
    if (!ball.boundary_points(terms, v_star)) continue;
    ++solved;
    const VecX sigma = oracle_joint_sigma(p);
    const VecX x = penalized_joint_minimum(p, sigma);
    int active = 0;
    for (int i = 0; i < balls; ++i) {
      const Vec3 v_oracle = joint_value(p, i, x);
      CAPTURE(i, sigma[i], ball.sigma(i), p.r[i]);
      CHECK((v_star[i] - v_oracle).norm() <= 1e-7 * p.r[i]);
      CHECK(std::abs(ball.sigma(i) - sigma[i]) <= 1e-6 * std::max(sigma[i], 1e-3));
      CHECK(v_star[i].norm() <= p.r[i] * (1.0 + 1e-12));
      CHECK(v_star[i].tail(3 - p.k[i]).isZero());
      active += sigma[i] > 0.0 ? 1 : 0;
    }
    both_active += active >= 2 ? 1 : 0;
  }
  // Most cases are answered, and most of those with two or more balls on their boundaries.
  CHECK(solved >= cases * 3 / 4);
  CHECK(both_active >= solved / 3);
}
