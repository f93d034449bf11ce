// The minimum of the quadratic on a ball's boundary with rows held (the secular equation).
#include "vfix/problem/ball_boundary.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "vfix/solvers/impl/fixed_size.hpp"
#include "vfix/solvers/small_lu.hpp"
#include "vfix/solvers/symmetric_eigen3.hpp"

namespace vfix {

namespace {

/// Σ a_i b_i in index order: the vectors here are a few entries long, where a loop beats
/// Eigen's dynamic-size dispatch.
double dot(const double* a, const double* b, int n) noexcept {
  double s = 0.0;
  for (int i = 0; i < n; ++i) s += a[i] * b[i];
  return s;
}

/// A held row whose part outside the span of the earlier ones (H⁻¹ metric) is below this
/// fraction of its length depends on them [-, a sine].
constexpr double kDependence = 1e-10;
/// Eigenvalues of M below this fraction of trace(BH⁻¹Bᵀ) are directions no step reaches [-].
constexpr double kNullEigenvalue = 1e-14;
/// Newton stops once ‖v‖ is within this many units of round-off of r.
constexpr double kRootUlps = 4.0;
/// Newton steps at most (it converges quadratically; far fewer are taken).
constexpr int kMaxNewton = 60;

/// The direct path (detail::secular_by_ldlt) takes M whose smallest eigenvalue is above this
/// fraction of trace(BH⁻¹Bᵀ), by the lower bound det M / c₂(M) (c₂ the sum of M's principal
/// 2×2 minors, at least λ_max·λ_mid): I + σM's condition is below its inverse for every σ.
/// Nearer singular, the eigenbasis decides which directions no step reaches [-].
constexpr double kDirectEigenvalue = 1e-4;
/// ... and det M above this fraction of trace³, where its own round-off (a few ε·trace³)
/// cannot make the bound [-].
constexpr double kDirectDeterminant = 1e-10;
/// The direct path's root must have ‖v‖ within this fraction of r [-].
constexpr double kDirectRoot = 1e-12;

/// c₂, the sum of the principal 2×2 minors of the symmetric 3×3 A (upper triangle read).
double principal_minors(const Mat3& A) noexcept {
  return (A(1, 1) * A(2, 2) - A(1, 2) * A(1, 2)) + (A(0, 0) * A(2, 2) - A(0, 2) * A(0, 2)) +
         (A(0, 0) * A(1, 1) - A(0, 1) * A(0, 1));
}

/// Solves with a symmetric positive definite 3×3 A = LDLᵀ (lower triangle read): no square
/// roots, backward stable, so a solution loses round-off of A's condition only.
class Ldlt3 {
 public:
  explicit Ldlt3(const Mat3& A) noexcept {
    inverse_d0_ = 1.0 / A(0, 0);
    l10_ = A(1, 0) * inverse_d0_;
    l20_ = A(2, 0) * inverse_d0_;
    const double d1 = A(1, 1) - l10_ * A(1, 0);
    inverse_d1_ = 1.0 / d1;
    l21_ = (A(2, 1) - l20_ * A(1, 0)) * inverse_d1_;
    inverse_d2_ = 1.0 / (A(2, 2) - l20_ * A(2, 0) - l21_ * l21_ * d1);
  }
  Vec3 solve(const Vec3& b) const noexcept {
    const double y1 = b[1] - l10_ * b[0], y2 = b[2] - l20_ * b[0] - l21_ * y1;
    const double x2 = y2 * inverse_d2_, x1 = y1 * inverse_d1_ - l21_ * x2;
    return {b[0] * inverse_d0_ - l10_ * x1 - l20_ * x2, x1, x2};
  }

 private:
  double inverse_d0_, inverse_d1_, inverse_d2_, l10_, l20_, l21_;
};

/// Solves with I + MS: SmallLu up to 8 stacked rows (Eigen's LU to the bit, without its
/// dispatch), Eigen's LU beyond (three 3-D balls), so that every result stays Eigen's.
class StackLu {
 public:
  using StackMat = BallBoundary::StackMat;
  using StackVec = BallBoundary::StackVec;
  void compute(const StackMat& A) noexcept {
    small_ = A.rows() <= kSmall;
    if (small_)
      small_lu_.compute(A, static_cast<int>(A.rows()));
    else
      large_lu_.compute(A);
  }
  void solve(const StackVec& b, StackVec& x) const noexcept {
    if (small_)
      small_lu_.solve(b, x);
    else
      x = large_lu_.solve(b);
  }

 private:
  static constexpr int kSmall = 8;
  bool small_ = true;
  SmallLu<kSmall> small_lu_;
  Eigen::PartialPivLU<StackMat> large_lu_;
};

/// The balls of one joint solve, stacked: M and v0 (load_map), and v(σ) with (I + MS)v = v0,
/// S = diag(σ_i I), at the σ of the last values() call.
struct JointBalls {
  using StackMat = BallBoundary::StackMat;
  using StackVec = BallBoundary::StackVec;
  using Multipliers = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, BallBoundary::kMaxBalls, 1>;
  using Coupling =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, BallBoundary::kMaxBalls, BallBoundary::kMaxBalls>;

  explicit JointBalls(std::span<const BallTerm> terms) : balls(terms), m(static_cast<int>(terms.size())) {
    for (int i = 0; i < m; ++i) first[i + 1] = first[i] + balls[i].k;
  }

  int size() const noexcept { return first[m]; }
  auto value(int i) const noexcept { return v.segment(first[i], balls[i].k); }

  /// v at σ; the factorization of I + MS is kept for coupling().
  void values(const Multipliers& sigma) noexcept {
    const int K = size();
    StackMat A = StackMat::Identity(K, K);
    for (int j = 0; j < m; ++j) A.middleCols(first[j], balls[j].k) += sigma[j] * M.middleCols(first[j], balls[j].k);
    lu.compute(A);
    v.resize(K);
    lu.solve(v0, v);
  }

  /// G(i, j) = v_iᵀ[(I + MS)⁻¹M E_j v]_i = −v_iᵀ ∂v_i/∂σ_j at the σ of the last values().
  void coupling(Coupling& G) const noexcept {
    const int K = size();
    StackVec MEjv(K), t(K);
    G.resize(m, m);
    for (int j = 0; j < m; ++j) {
      // M E_j v: the sum over ball j's columns alone, in column order (the others add zeros).
      for (int r = 0; r < K; ++r) {
        double s = 0.0;
        for (int c = first[j]; c < first[j + 1]; ++c) s += M(r, c) * v[c];
        MEjv[r] = s;
      }
      lu.solve(MEjv, t);
      for (int i = 0; i < m; ++i) G(i, j) = value(i).dot(t.segment(first[i], balls[i].k));
    }
  }

  std::span<const BallTerm> balls;
  int m;
  int first[BallBoundary::kMaxBalls + 1] = {0};
  StackMat M;
  StackVec v0, v;
  StackLu lu;
};

using Multipliers = JointBalls::Multipliers;

/// ‖v_i‖ within kRootUlps of r_i where σ_i > 0, at most that outside where σ_i = 0.
bool on_boundaries(const JointBalls& joint, const Multipliers& sigma) noexcept {
  for (int i = 0; i < joint.m; ++i) {
    const double r = joint.balls[i].r;
    const double off = (joint.value(i).norm() - r) / (kRootUlps * std::numeric_limits<double>::epsilon() * r);
    if (!(sigma[i] > 0.0 ? std::abs(off) <= 1.0 : off <= 1.0)) return false;
  }
  return true;
}

/// Newton on F_i(σ) = 1/‖v_i(σ)‖ − 1/r_i over the balls with σ_i > 0 or outside, σ clamped at
/// 0: quadratic where it converges. false when σ repeats (the clamp at 0 sends it back to a
/// point already visited; an iteration depends on σ alone, so it would cycle for ever) or
/// the system is singular; joint.v is then not the solution.
bool secular_newton(JointBalls& joint, Multipliers& sigma) noexcept {
  const int m = joint.m;
  Multipliers F(m), step(m);
  JointBalls::Coupling J(m, m);
  SmallLu<BallBoundary::kMaxBalls> jacobian_lu;
  std::array<Multipliers, kMaxNewton + 1> tried;  // σ at the start of each iteration
  tried[0] = sigma;
  for (int it = 0; it < kMaxNewton; ++it) {
    joint.values(sigma);
    if (on_boundaries(joint, sigma)) return true;
    for (int i = 0; i < m; ++i) {
      const double nv = joint.value(i).norm(), r = joint.balls[i].r;
      F[i] = (sigma[i] > 0.0 || nv > r) ? 1.0 / nv - 1.0 / r : 0.0;
    }
    joint.coupling(J);
    for (int i = 0; i < m; ++i) {
      const double nv = joint.value(i).norm();
      for (int j = 0; j < m; ++j) J(i, j) = F[i] == 0.0 ? (i == j ? 1.0 : 0.0) : J(i, j) / (nv * nv * nv);
    }
    jacobian_lu.compute(J, m);
    jacobian_lu.solve(-F, step);
    if (!step.allFinite()) return false;
    sigma = (sigma + step).cwiseMax(0.0);
    for (int j = 0; j <= it; ++j)
      if (tried[j] == sigma) return false;
    tried[it + 1] = sigma;
  }
  return false;
}

}  // namespace

namespace detail {

bool secular_by_ldlt(const Mat3& M, const Vec3& z, double r, double scale, Vec3& v, double& sigma) noexcept {
  const double det = M.determinant();
  if (!(det > kDirectEigenvalue * scale * principal_minors(M) && det > kDirectDeterminant * scale * scale * scale))
    return false;
  const double eps = std::numeric_limits<double>::epsilon();
  const double lower = std::max(0.0, (z.norm() / r - 1.0) / M.trace());
  const bool hinted = std::isfinite(sigma) && sigma > lower;
  sigma = hinted ? sigma : lower;
  for (int it = 0; it < kMaxNewton; ++it) {
    const Ldlt3 A(Mat3::Identity() + sigma * M);
    v = A.solve(z);
    const double s = v.squaredNorm(), nv = std::sqrt(s);
    const bool right_of_root = hinted && it == 0 && nv < r * (1.0 - kRootUlps * eps);
    if (!right_of_root && nv - r <= kRootUlps * eps * r) return std::abs(nv - r) <= kDirectRoot * r;  // v at σ
    const double pull = v.dot(A.solve(M * v));  // vᵀ(I + σM)⁻¹Mv = −½ d‖v‖²/dσ
    const double step = (nv / r - 1.0) * s / pull;
    if (right_of_root && std::isfinite(step)) {
      sigma = std::max(lower, sigma + step);
      continue;
    }
    if (!(step > 0.0) || !std::isfinite(step)) return false;
    sigma += step;
    if (!(step > eps * sigma)) break;
  }
  v = Ldlt3(Mat3::Identity() + sigma * M).solve(z);
  return std::abs(v.norm() - r) <= kDirectRoot * r && std::isfinite(sigma);
}

}  // namespace detail

BallBoundary::BallBoundary(int max_vars)
    : lower_(MatX::Zero(max_vars, max_vars)),
      inverse_diagonal_(VecX::Zero(max_vars)),
      inverse_factor_(MatX::Zero(max_vars, max_vars)),
      basis_(MatX::Zero(max_vars, max_vars)),
      force_(VecX::Zero(max_vars)) {
  for (Matrix3X& rows : rows_) rows = Matrix3X::Zero(3, max_vars);
}

bool BallBoundary::start(int n) noexcept {
  held_ = 0;
  force_.setZero();
  n_ = n;
  factorized_ = false;
  return n > 0 && n <= basis_.rows();
}

bool BallBoundary::factorize(const MatX& H, int n) noexcept {
  if (!start(n) || H.rows() < n || H.cols() < n) return false;
  // H = LLᵀ and U = L⁻ᵀ by the QP's own kernels: one whitening path, and the same factor
  // as the QP's for the same H.
  const bool definite = detail::with_fixed_size(n, [&](auto N) {
    return detail::factor_lower<N()>(H.data(), H.outerStride(), lower_.data(), lower_.outerStride(), n, 0.0, 0.0);
  });
  if (!definite) return false;
  detail::with_fixed_size(n, [&](auto N) {
    detail::invert_transposed<N()>(lower_.data(), lower_.outerStride(), inverse_factor_.data(),
                                   inverse_factor_.outerStride(), inverse_diagonal_.data(), n);
  });
  factorized_ = inverse_factor_.topLeftCorner(n, n).allFinite();
  return factorized_;
}

bool BallBoundary::use_inverse_factor(const MatX& U, int n) noexcept {
  if (!start(n) || U.rows() < n || U.cols() < n) return false;
  for (int i = 0; i < n; ++i)
    if (!(U(i, i) > 0.0 && std::isfinite(U(i, i)))) return false;
  for (int i = 0; i < n; ++i) std::copy_n(&U(0, i), i + 1, &inverse_factor_(0, i));  // its upper triangle
  factorized_ = true;
  return true;
}

void BallBoundary::whiten(double* y) const noexcept {
  // L⁻¹ = Uᵀ, lower triangular: entry i takes entries 0…i, so from the last one down in place.
  for (int i = n_ - 1; i >= 0; --i) y[i] = dot(&inverse_factor_(0, i), y, i + 1);
}

void BallBoundary::off_held(double* y) const noexcept {
  // Gram–Schmidt twice: the second pass removes what round-off left of the first.
  for (int pass = 0; pass < 2; ++pass)
    for (int j = 0; j < held_; ++j) {
      const double* q = &basis_(0, j);
      const double along = dot(q, y, n_);
      for (int i = 0; i < n_; ++i) y[i] -= along * q[i];
    }
}

void BallBoundary::add_held() noexcept {
  if (!factorized_) return;
  double* y = &basis_(0, held_);
  whiten(y);
  const double length = std::sqrt(dot(y, y, n_));
  off_held(y);
  const double rest = std::sqrt(dot(y, y, n_));
  if (!(rest > kDependence * length)) return;
  for (int i = 0; i < n_; ++i) y[i] /= rest;
  ++held_;
}

void BallBoundary::hold_variable(int j) noexcept {
  if (held_ >= n_ || j < 0 || j >= n_) return;
  std::fill_n(&basis_(0, held_), n_, 0.0);
  basis_(j, held_) = 1.0;
  add_held();
}

void BallBoundary::load_ball(const BallTerm& ball, int slot) noexcept {
  // The three rows at once, column by column: Yᵀ = B L⁻ᵀ = B U, and each column of Yᵀ a
  // 3-vector (the same sums, in the same order, as whitening each row alone).
  const Matrix3X& B = *ball.B;
  Matrix3X& Y = rows_[static_cast<std::size_t>(slot)];
  Vec3 squares = Vec3::Zero();
  for (int i = n_ - 1; i >= 0; --i) {
    const double* u = &inverse_factor_(0, i);
    Vec3 column = Vec3::Zero();
    for (int k = 0; k <= i; ++k) column += u[k] * B.col(k);
    Y.col(i) = column;
    squares += column.cwiseAbs2();
  }
  for (int c = 0; c < ball.k; ++c) scale_[3 * slot + c] = squares[c];
  for (int pass = 0; pass < 2; ++pass)  // off the held rows, Gram–Schmidt twice as off_held
    for (int j = 0; j < held_; ++j) {
      const double* q = &basis_(0, j);
      Vec3 along = Vec3::Zero();
      for (int i = 0; i < n_; ++i) along += q[i] * Y.col(i);
      for (int i = 0; i < n_; ++i) Y.col(i) -= q[i] * along;
    }
}

Mat3 BallBoundary::gram(int a, int b) const noexcept {
  const Matrix3X& Ya = rows_[static_cast<std::size_t>(a)];
  const Matrix3X& Yb = rows_[static_cast<std::size_t>(b)];
  Mat3 G = Mat3::Zero();
  for (int i = 0; i < n_; ++i) G.noalias() += Ya.col(i) * Yb.col(i).transpose();
  return G;
}

bool BallBoundary::whiten_force() noexcept {
  if (!(dot(force_.data(), force_.data(), n_) > 0.0)) return false;
  whiten(force_.data());
  off_held(force_.data());
  return true;
}

Vec3 BallBoundary::released_force(int slot) const noexcept {
  // B P f = Yᵀ (L⁻¹f projected off the held rows), f the released rows' force.
  const Matrix3X& Y = rows_[static_cast<std::size_t>(slot)];
  Vec3 push = Vec3::Zero();
  for (int i = 0; i < n_; ++i) push += force_[i] * Y.col(i);
  return push;
}

int BallBoundary::load_map(std::span<const BallTerm> balls, StackMat& M, StackVec& v0) noexcept {
  // M = BPBᵀ = YᵀY with Y = L⁻¹Bᵀ projected off the held rows (P's square root), the balls'
  // B stacked; v0 = v + M w + B P f, the value without the balls.
  const int m = static_cast<int>(balls.size());
  if (m > kMaxBalls) return -1;
  int first[kMaxBalls + 1] = {0};
  for (int b = 0; b < m; ++b) {
    if (!valid(balls[b])) return -1;
    first[b + 1] = first[b] + balls[b].k;
  }
  const int K = first[m];
  for (int b = 0; b < m; ++b) load_ball(balls[b], b);
  M.resize(K, K);
  for (int a = 0; a < m; ++a)
    for (int b = 0; b < m; ++b)
      M.block(first[a], first[b], balls[a].k, balls[b].k) = gram(a, b).topLeftCorner(balls[a].k, balls[b].k);
  StackVec w(K);
  v0.resize(K);
  const bool forced = whiten_force();
  for (int b = 0; b < m; ++b) {
    const Vec3 push = forced ? released_force(b) : Vec3::Zero();
    for (int c = 0; c < balls[b].k; ++c) v0[first[b] + c] = balls[b].v[c] + push[c], w[first[b] + c] = balls[b].w[c];
  }
  force_.setZero();
  v0 += M * w;
  return K;
}

bool BallBoundary::boundary_point(const Matrix3X& B, int k, const Vec3& v, const Vec3& w, double r,
                                  Vec3& v_star) noexcept {
  const BallTerm ball{.B = &B, .k = k, .v = v, .w = w, .r = r};
  if (!factorized_ || !valid(ball)) return false;
  // M = BPBᵀ and v0 = v + M w + B P f as load_map has them, in 3×3 storage (zero beyond k).
  load_ball(ball, 0);
  Mat3 M3 = Mat3::Zero();
  M3.topLeftCorner(k, k) = gram(0, 0).topLeftCorner(k, k);
  Vec3 z3 = Vec3::Zero();
  const Vec3 push = whiten_force() ? released_force(0) : Vec3::Zero();
  force_.setZero();
  for (int i = 0; i < k; ++i) {
    double Mw = 0.0;
    for (int j = 0; j < k; ++j) Mw += M3(i, j) * w[j];
    z3[i] = v[i] + Mw + push[i];
  }
  if (!(z3.norm() > r)) return false;
  double sigma = sigma_[0];
  if (k == 3 && detail::secular_by_ldlt(M3, z3, r, scale_.head(k).sum(), v_star, sigma)) {
    sigma_[0] = sigma;
    return true;
  }
  Vec3 mu;
  Mat3 V;
  if (!symmetric_eigen3(M3, mu, V)) return false;
  mu = mu.cwiseMax(0.0);
  const Vec3 z = V.transpose() * z3;
  const double scale = scale_.head(k).sum();  // the largest eigenvalue M could have, none held
  double unreachable = 0.0;                   // ‖v‖² no σ can remove
  for (int i = 0; i < 3; ++i) {
    if (mu[i] > kNullEigenvalue * scale) continue;
    mu[i] = 0.0;
    unreachable += z[i] * z[i];
  }
  if (!(unreachable < r * r)) return false;
  // Newton on f(σ) = 1/‖v(σ)‖ − 1/r, concave and increasing: monotone from σ = 0.
  sigma = 0.0;
  Vec3 t;
  for (int it = 0; it < kMaxNewton; ++it) {
    double s = 0.0, ds = 0.0;
    for (int i = 0; i < 3; ++i) {
      t[i] = 1.0 / (1.0 + sigma * mu[i]);
      s += z[i] * z[i] * t[i] * t[i];
      ds -= 2.0 * mu[i] * z[i] * z[i] * t[i] * t[i] * t[i];
    }
    const double nv = std::sqrt(s);
    if (nv - r <= kRootUlps * std::numeric_limits<double>::epsilon() * r) break;
    const double slope = -0.5 * ds / (s * nv);
    if (!(slope > 0.0)) return false;
    const double step = (1.0 / r - 1.0 / nv) / slope;
    sigma += step;
    if (!(step > std::numeric_limits<double>::epsilon() * sigma)) break;
  }
  for (int i = 0; i < 3; ++i) t[i] = 1.0 / (1.0 + sigma * mu[i]);
  v_star = V * z.cwiseProduct(t);
  sigma_[0] = sigma;
  return v_star.allFinite() && std::isfinite(sigma);
}

bool BallBoundary::boundary_points(std::span<const BallTerm> balls, std::span<Vec3> v_star) noexcept {
  if (balls.size() == 1 && !v_star.empty())
    return boundary_point(*balls[0].B, balls[0].k, balls[0].v, balls[0].w, balls[0].r, v_star[0]);
  const int m = static_cast<int>(balls.size());
  if (!factorized_ || m < 1 || m > kMaxBalls || static_cast<int>(v_star.size()) < m) return false;
  JointBalls joint(balls);
  if (load_map(balls, joint.M, joint.v0) < 0) return false;
  Multipliers sigma = Multipliers::Zero(m);
  if (!secular_newton(joint, sigma)) return false;
  for (int i = 0; i < m; ++i) {
    v_star[i].setZero();
    v_star[i].head(balls[i].k) = joint.v.segment(joint.first[i], balls[i].k);
    sigma_[i] = sigma[i];
  }
  return joint.v.allFinite();
}

}  // namespace vfix
