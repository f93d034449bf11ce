#pragma once
/// @file
/// Eigen-decomposition of a symmetric 3×3 matrix by cyclic Jacobi rotations (Golub & Van Loan,
/// Matrix Computations, §8.5): A = V diag(λ) Vᵀ with V orthonormal. The ball boundary takes
/// one of M = BPBᵀ when M is near singular (the other boundary points solve with I + σM
/// directly, ball_boundary.hpp); Eigen's SelfAdjointEigenSolver gets there by a
/// Householder tridiagonalization and QR steps: 1 400 instructions a call on the demo's hold,
/// against 820 here. Each rotation zeroes one off-diagonal pair; the off-diagonal part shrinks
/// quadratically once small, so three or four sweeps reach round-off. Accuracy: ‖A − VΛVᵀ‖
/// of the order of ε‖A‖ (tested against SelfAdjointEigenSolver). Real-time: no allocation,
/// noexcept.
#include <cmath>
#include <limits>

#include "vfix/core/types.hpp"

namespace vfix {

/// λ (unsorted) and V of the symmetric A (its lower triangle is read).
/// @return false when A or the result is not finite
inline bool symmetric_eigen3(const Mat3& A, Vec3& values, Mat3& vectors) noexcept {
  // Sweeps at most; a sweep that leaves the off-diagonal part below ε‖A‖ ends the iteration.
  constexpr int kMaxSweeps = 12;
  constexpr double kEps = std::numeric_limits<double>::epsilon();
  Mat3 a = A.selfadjointView<Eigen::Lower>();
  vectors.setIdentity();
  const double norm2 = a.squaredNorm();
  if (!std::isfinite(norm2)) return false;
  // A pair this small is left: three of them together still end the iteration.
  const double negligible2 = kEps * kEps * norm2 / 3.0;
  for (int sweep = 0; sweep < kMaxSweeps; ++sweep) {
    const double off2 = a(1, 0) * a(1, 0) + a(2, 0) * a(2, 0) + a(2, 1) * a(2, 1);
    if (!(off2 > kEps * kEps * norm2)) break;
    for (int p = 0; p < 2; ++p)
      for (int q = p + 1; q < 3; ++q) {
        const double apq = a(q, p);
        if (!(apq * apq > negligible2)) continue;
        // The rotation (c, s) in the (p, q) plane with t = s/c the smaller root of
        // t² + 2τt − 1 = 0, τ = (a_qq − a_pp)/(2 a_pq): it zeroes a_pq.
        const double tau = (a(q, q) - a(p, p)) / (2.0 * apq);
        const double t = (tau >= 0.0 ? 1.0 : -1.0) / (std::abs(tau) + std::sqrt(1.0 + tau * tau));
        const double c = 1.0 / std::sqrt(1.0 + t * t), s = t * c;
        const int r = 3 - p - q;  // the third index
        const double arp = a(r, p), arq = a(r, q);
        a(p, p) -= t * apq;
        a(q, q) += t * apq;
        a(q, p) = a(p, q) = 0.0;
        a(r, p) = a(p, r) = c * arp - s * arq;
        a(r, q) = a(q, r) = s * arp + c * arq;
        for (int i = 0; i < 3; ++i) {
          const double vip = vectors(i, p), viq = vectors(i, q);
          vectors(i, p) = c * vip - s * viq;
          vectors(i, q) = s * vip + c * viq;
        }
      }
  }
  values = a.diagonal();
  return values.allFinite() && vectors.allFinite();
}

}  // namespace vfix
