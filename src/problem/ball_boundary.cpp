// The minimum of the quadratic on a ball's boundary with rows held (the secular equation).
#include "vfix/problem/ball_boundary.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

namespace vfix {

namespace {

/// A held row whose part outside the span of the earlier ones (H⁻¹ metric) is below this
/// fraction of its length depends on them [-, a sine].
constexpr double kDependence = 1e-10;
/// Eigenvalues of M below this fraction of trace(BH⁻¹Bᵀ) are directions no step reaches [-].
constexpr double kNullEigenvalue = 1e-14;
/// Newton stops once ‖v‖ is within this many units of round-off of r.
constexpr double kRootUlps = 4.0;
/// Newton steps at most (it converges quadratically; far fewer are taken).
constexpr int kMaxNewton = 60;

}  // namespace

BallBoundary::BallBoundary(int max_vars)
    : llt_(max_vars), basis_(MatX::Zero(max_vars, max_vars)), yb_(MatX::Zero(max_vars, 3)) {}

bool BallBoundary::factorize(const MatX& H, int n) noexcept {
  held_ = 0;
  n_ = n;
  factorized_ = false;
  if (n <= 0 || n > basis_.rows()) return false;
  llt_.compute(H.topLeftCorner(n, n));
  factorized_ = llt_.info() == Eigen::Success;
  return factorized_;
}

template <class Column>
void BallBoundary::off_held(Column&& y) const noexcept {
  // Gram–Schmidt twice: the second pass removes what round-off left of the first.
  for (int pass = 0; pass < 2; ++pass)
    for (int j = 0; j < held_; ++j) y -= basis_.col(j).head(n_).dot(y) * basis_.col(j).head(n_);
}

void BallBoundary::add_held() noexcept {
  if (!factorized_) return;
  auto y = basis_.col(held_).head(n_);
  llt_.matrixL().solveInPlace(y);
  const double length = y.norm();
  off_held(y);
  const double rest = y.norm();
  if (!(rest > kDependence * length)) return;
  y /= rest;
  ++held_;
}

void BallBoundary::hold_variable(int j) noexcept {
  if (held_ >= n_ || j < 0 || j >= n_) return;
  basis_.col(held_).head(n_).setZero();
  basis_(j, held_) = 1.0;
  add_held();
}

bool BallBoundary::boundary_point(const Matrix3X& B, int k, const Vec3& v, const Vec3& w, double r,
                                  Vec3& v_star) noexcept {
  if (!factorized_ || !(r > 0.0) || k < 1 || k > 3) return false;
  // M = BPBᵀ = YᵀY with Y = L⁻¹Bᵀ projected off the held rows (P's square root).
  double scale = 0.0;  // the largest eigenvalue M could have with no row held
  for (int i = 0; i < k; ++i) {
    auto y = yb_.col(i).head(n_);
    for (int j = 0; j < n_; ++j) y[j] = B(i, j);
    llt_.matrixL().solveInPlace(y);
    scale += y.squaredNorm();
    off_held(y);
  }
  Mat3 M = Mat3::Zero();
  Vec3 vk = Vec3::Zero(), wk = Vec3::Zero();
  for (int i = 0; i < k; ++i) {
    vk[i] = v[i];
    wk[i] = w[i];
    for (int j = 0; j <= i; ++j) M(i, j) = M(j, i) = yb_.col(i).head(n_).dot(yb_.col(j).head(n_));
  }
  const Vec3 v0 = vk + M * wk;
  if (!(v0.norm() > r)) return false;
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(M);
  if (eig.info() != Eigen::Success) return false;
  Vec3 mu = eig.eigenvalues().cwiseMax(0.0);
  const Vec3 z = eig.eigenvectors().transpose() * v0;
  double unreachable = 0.0;  // ‖v‖² no σ can remove
  for (int i = 0; i < 3; ++i) {
    if (mu[i] > kNullEigenvalue * scale) continue;
    mu[i] = 0.0;
    unreachable += z[i] * z[i];
  }
  if (!(unreachable < r * r)) return false;
  // Newton on f(σ) = 1/‖v(σ)‖ − 1/r, concave and increasing: monotone from σ = 0.
  double sigma = 0.0;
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
  v_star = eig.eigenvectors() * z.cwiseProduct(t);
  sigma_ = sigma;
  return v_star.allFinite() && std::isfinite(sigma);
}

}  // namespace vfix
