#pragma once
/// @file
/// The minimum of the cycle's quadratic on the boundary of one ball block, with the other active
/// constraints held: where exact mode's tangent cut has to touch the ball so that the next
/// solve lands on it (Eq. 1 with one nonlinear constraint ‖a + BΔq‖ ≤ r of Eqs. 2–4).
///
/// Problem: minimize ½xᵀHx + gᵀx  s.t.  Cx = c (the held rows),  ‖a + Bx‖ ≤ r,  B k×n, k ≤ 3.
/// With P = H⁻¹ − H⁻¹Cᵀ(CH⁻¹Cᵀ)⁻¹CH⁻¹ (the inverse on the held rows' null space) and
/// M = BPBᵀ (k×k), the KKT conditions give v = a + Bx = (I + σM)⁻¹ v₀, σ ≥ 0, where v₀ is the
/// value without the ball. ‖v(σ)‖ = r is a 1-D secular equation, as in a trust-region
/// subproblem; 1/‖v(σ)‖ is concave in σ, so Newton from σ = 0 increases monotonically to the
/// root (Moré & Sorensen 1983). v₀ comes from any KKT point of the problem with the ball
/// replaced by cuts dⱼᵀv ≤ r (multipliers λⱼ): v₀ = v + M Σ λⱼdⱼ, plus BP·μc for each active
/// row of that point that is released rather than held (multiplier μ, normal c).
///
/// Real-time: storage sized at construction; nothing allocates or throws after it.

#include <array>
#include <span>

#include "vfix/core/types.hpp"

namespace vfix {

/// One ball of BallBoundary::boundary_points: ‖a + Bx‖ ≤ r, seen at a KKT point of the
/// problem with the held rows and cuts dⱼᵀv ≤ r of the balls (multipliers λⱼ).
struct BallTerm {
  const Matrix3X* B = nullptr;  ///< the block's k×n map (leading k rows, n columns)
  int k = 3;                    ///< the ball's dimension, 1…3
  Vec3 v = Vec3::Zero();        ///< a + Bx at that point (zero beyond k)
  Vec3 w = Vec3::Zero();        ///< Σ λⱼdⱼ over its active cuts (zero when none)
  double r = 0.0;               ///< radius (> 0) [units of v]
};

namespace detail {
/// v = (I + σM)⁻¹z with ‖v‖ = r by Newton on 1/‖v(σ)‖ − 1/r, each step solving with I + σM
/// by its LDLᵀ: no eigen-decomposition of M. The start σ₀ = (‖z‖/r − 1)/trace M is left of
/// the root (trace M ≥ λ_max gives ‖v(σ₀)‖ ≥ ‖z‖/(1 + σ₀λ_max) ≥ r), so the steps increase
/// monotonically to it as from σ = 0, one or two fewer. sigma in: a start, taken when it is
/// finite and above σ₀ (the last boundary point's root: the hold's next one lies near it);
/// from right of the root, concavity puts the first Newton step left of it (kept ≥ σ₀), and
/// the steps rise from there. sigma out: the root. M symmetric positive semidefinite,
/// ‖z‖ > r > 0; scale bounds M's eigenvalues (BallBoundary passes trace(BH⁻¹Bᵀ) of the ball
/// before the held rows). false: M too near singular (λ_min below 10⁻⁴·scale by the bound
/// det M/c₂, c₂ the sum of its principal 2×2 minors, or det M below 10⁻¹⁰·scale³), a step
/// not finite, or ‖v‖ ending more than 10⁻¹²·r from r: BallBoundary then takes M's
/// eigenbasis. Real-time.
bool secular_by_ldlt(const Mat3& M, const Vec3& z, double r, double scale, Vec3& v, double& sigma) noexcept;
}  // namespace detail

class BallBoundary {
 public:
  /// Balls of one boundary_points call at most.
  static constexpr int kMaxBalls = 3;

  /// Setup (allocates): room for up to max_vars variables (and as many held rows).
  explicit BallBoundary(int max_vars);

  /// Starts a problem with Hessian H (its leading n×n) and no held rows. Real-time.
  /// @return false when H is not positive definite (no boundary point then)
  bool factorize(const MatX& H, int n) noexcept;
  /// Starts a problem from U = L⁻ᵀ of H = LLᵀ (upper triangular, its leading n×n), as
  /// ActiveSetQp::inverse_factor() keeps it: no factorization of its own. Real-time.
  /// @return false when U's diagonal is not positive and finite
  bool use_inverse_factor(const MatX& U, int n) noexcept;

  /// Holds the row cᵀx = const (an n-vector expression: a row of A or E, or a unit vector for
  /// a bound). A row dependent on the held ones (in the H⁻¹ metric) is ignored. Real-time.
  template <class Normal>
  void hold(const Normal& c) noexcept {
    if (held_ >= n_) return;
    for (int i = 0; i < n_; ++i) basis_(i, held_) = c[i];
    add_held();
  }
  /// Holds the bound on variable j (xⱼ = const). Real-time.
  void hold_variable(int j) noexcept;
  /// An active row of the KKT point that is not held: its force μc (μ its multiplier, c its
  /// normal as the stationarity Hx + g + Σ μc = 0 has it) shifts the value without the balls
  /// by BP·μc. Real-time.
  template <class Normal>
  void release(const Normal& c, double mu) noexcept {
    for (int i = 0; i < n_; ++i) force_[i] += mu * c[i];
  }
  /// release() for the bound on variable j, normal sign·eⱼ.
  void release_variable(int j, double sign_mu) noexcept {
    if (j >= 0 && j < n_) force_[j] += sign_mu;
  }
  /// Forgets the held and released rows, keeps the factorization of H. Real-time.
  void release_all() noexcept {
    held_ = 0;
    force_.setZero();
  }

  /// The boundary point v* (‖v*‖ = r, in R^k, zero beyond k) of the problem with the held rows.
  /// @param B  the block's k×n map (leading k rows and n columns used)
  /// @param v  a + Bx at a KKT point of the problem with the held rows and cuts of the ball
  /// @param w  Σ λⱼdⱼ over the ball's active cuts (zero when none is active)
  /// @param r  the ball's radius (> 0) [units of v]
  /// @return false when there is none: H not factorized, v₀ inside the ball (the ball is not
  ///         active with these rows held), or the rows leave the ball out of reach.
  bool boundary_point(const Matrix3X& B, int k, const Vec3& v, const Vec3& w, double r, Vec3& v_star) noexcept;

  /// The joint minimum of several balls (at most kMaxBalls) with the held rows: v*_i on ball
  /// i's boundary where its multiplier σ_i > 0, inside it where σ_i = 0 (complementarity);
  /// coupled secular equations solved by Newton on σ, clamped at σ ≥ 0. false: no solution
  /// found (as above, or Newton gave up: σ repeated, which the clamp causes when a ball's σ
  /// would go negative; about one solve in five on the demo's hold). One ball:
  /// boundary_point. The cycle does not use it: there, one ball at a time with the others'
  /// cuts held is cheaper for as many rounds (docs/cycle.md, "Boundary cuts").
  bool boundary_points(std::span<const BallTerm> balls, std::span<Vec3> v_star) noexcept;

  /// σ_i of the last solve (ball i's multiplier scaled: Hx + g + Cᵀν + Σ σ_i B_iᵀv*_i = 0).
  double sigma(int i = 0) const noexcept { return sigma_[i]; }

  /// The balls' rows stacked: at most kMaxStack, in fixed storage.
  static constexpr int kMaxStack = 3 * kMaxBalls;
  using StackMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxStack, kMaxStack>;
  using StackVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxStack, 1>;

 private:
  /// M and v0 of the balls stacked; their dimension K, −1 on a bad ball.
  int load_map(std::span<const BallTerm> balls, StackMat& M, StackVec& v0) noexcept;

  /// Forgets the last problem; false when n is out of the storage's range.
  bool start(int n) noexcept;
  void add_held() noexcept;
  /// A ball this class can take: radius > 0, dimension 1…3, a map given.
  static bool valid(const BallTerm& t) noexcept { return t.r > 0.0 && t.k >= 1 && t.k <= 3 && t.B != nullptr; }
  /// rows_[slot] = Yᵀ of the ball: its B whitened (B L⁻ᵀ) and projected off the held rows;
  /// scale_ of its rows.
  void load_ball(const BallTerm& ball, int slot) noexcept;
  /// Y_aᵀY_b over the loaded balls a and b (3×3; rows and columns beyond their k unused).
  Mat3 gram(int a, int b) const noexcept;
  /// f ← L⁻¹f projected off the held rows, f the released rows' force (callers clear it after
  /// their last use); false when f = 0.
  bool whiten_force() noexcept;
  /// B P f of the loaded ball in slot, from the whitened f.
  Vec3 released_force(int slot) const noexcept;
  /// y ← L⁻¹y = Uᵀy (the H⁻¹ metric's coordinates).
  void whiten(double* y) const noexcept;
  /// y minus its part in the span of the held basis.
  void off_held(double* y) const noexcept;

  MatX lower_;                            // L of H = LLᵀ when factorize() makes its own (lower triangle)
  VecX inverse_diagonal_;                 // scratch of factorize(): 1/L_ii
  MatX inverse_factor_;                   // U = L⁻ᵀ, leading n×n (upper triangle): given or from lower_
  MatX basis_;                            // orthonormal basis of L⁻¹Cᵀ, leading n×held_
  std::array<Matrix3X, kMaxBalls> rows_;  // per ball: Yᵀ = B L⁻ᵀ projected off the held basis, 3×n
  VecX force_;                            // Σ μc of the released rows
  int n_ = 0;
  int held_ = 0;
  bool factorized_ = false;
  double sigma_[kMaxBalls] = {0.0, 0.0, 0.0};
  Eigen::Matrix<double, kMaxStack, 1> scale_;  // row c of slot s at 3s + c: ‖L⁻¹bᵢ‖² before projection
};

}  // namespace vfix
