#pragma once
/// @file
/// A dense dual active-set QP solver of the Goldfarb–Idnani family, for the small, dense,
/// strictly convex QPs of the control cycle (Eq. 1 with the linear form of the fixtures):
///     minimize ½ xᵀHx + gᵀx   s.t.  A x ≤ b,  E x = f,  lb ≤ x ≤ ub.
///
/// Method (D. Goldfarb, A. Idnani, "A numerically stable dual method for solving strictly
/// convex quadratic programs", Math. Programming 27, 1983). Start at the unconstrained
/// minimum x = −H⁻¹g, which is dual feasible; add the most violated constraint, dropping
/// active ones whose multiplier would turn negative, until no constraint is violated. Every
/// iterate minimizes the objective on its active manifold, and the objective rises strictly
/// with every constraint added, so no active set repeats (the cycling guard is the
/// iteration cap, for round-off). The factorization kept is J = L⁻ᵀQ, R with H = LLᵀ and
/// Qᵀ L⁻¹ N = [R; 0] (N the active normals), updated by Givens rotations: O(n²) per change.
/// When a constraint to add depends linearly on the active ones and no active one can be
/// dropped, the dual is unbounded: the problem is infeasible, and the dependence
/// coefficients are a Farkas certificate over the conflicting constraints.
///
/// Semidefinite H: when H's smallest eigenvalue (estimated by 1/trace(H⁻¹)) or a Cholesky
/// pivot falls below definiteness_tolerance (relative), H + ρI is
/// factorized instead (ρ = regularization · max(1, max Hᵢᵢ)) and the solution is refined by
/// proximal-point passes x⁺ = argmin f(x) + ½ρ‖x − x⁻‖² (same factorization, g − ρx⁻,
/// warm-started from the last active set) until ρ‖x⁺ − x⁻‖ ≤ refinement_tolerance ·
/// (1 + ‖g‖). Without refinement the regularized solution would carry a stationarity error of
/// ρ‖x‖ and an objective error of up to ½ρ‖x‖²; with it the error is that of the stopping
/// test, at the cost of one warm solve per pass (typically 1–3 passes). See docs/solvers.md.
///
/// Real-time use: all storage is sized at construction; solve() and resume() allocate
/// nothing and throw nothing, with one exception stated in their docs (a change of the
/// problem's n resizes result().x).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "vfix/solvers/qp_problem.hpp"
#include "vfix/solvers/qp_result.hpp"

namespace vfix {

/// Tolerances and limits of ActiveSetQp. Every field has a default suited to the control
/// cycle (rows in metres or radians with entries of order 1e-3…1, right-hand sides ≥ 1e-6).
struct QpSettings {
  /// Cap on active-set changes (constraints added + dropped) per call [-]. Reaching it gives
  /// QpStatus::max_iterations; it is also the guard against cycling through round-off.
  int max_iterations = 1000;
  /// A constraint is violated when it is off by more than this: aᵢᵀx − bᵢ, lbₖ − xₖ,
  /// xₖ − ubₖ, |Eⱼx − fⱼ| [units of the row; absolute].
  double feasibility_tolerance = 1e-10;
  /// A constraint whose normal, measured in the H⁻¹ metric, has a part outside the span of
  /// the active normals smaller than this fraction of its length is treated as linearly
  /// dependent on them [-, a sine].
  double dependence_tolerance = 1e-10;
  /// Rows set aside because they depend on the active ones (within dependence_tolerance)
  /// must hold at the end to feasibility_tolerance + this · (|bᵢ| + ‖aᵢ‖₁‖x‖∞): the accuracy
  /// of a vertex made ill-conditioned by nearly parallel rows [-, relative].
  double degenerate_tolerance = 1e-9;
  /// H counts as only semidefinite when a Cholesky pivot Lₖₖ², or the estimate
  /// 1 / trace(H⁻¹) of its smallest eigenvalue (within a factor n), falls below this ·
  /// max(1, max Hᵢᵢ) [-].
  double definiteness_tolerance = 1e-10;
  /// ρ / max(1, max Hᵢᵢ): the diagonal shift used when H is only semidefinite [-].
  double regularization = 1e-2;
  /// ρ is divided by 10 (down to this · max(1, max Hᵢᵢ)) whenever a refinement pass moves x
  /// by more than 0.3 times the previous one [-]. Passes contract by ρ / (ρ + λ) along an
  /// eigenvector of H with eigenvalue λ, so the floor must lie below the small eigenvalues a
  /// damped Jacobian gives (1e-8 of the largest: the retinal robot at q = 0, where two joints
  /// both move the tip along z); it stays 100× above definiteness_tolerance, so that H + ρI
  /// still passes the definiteness test with up to 99 null directions.
  double regularization_min = 1e-8;
  /// Proximal refinement passes after a regularized solve, at most [-]. 0: none (the
  /// regularized problem's solution is returned).
  int max_refinements = 30;
  /// Refinement stops when ρ‖x⁺ − x⁻‖ ≤ this · (1 + ‖g‖) [-, relative stationarity].
  double refinement_tolerance = 1e-12;
  /// When the passes run out first (eigenvalues of H far below ρ contract slowly), the last
  /// iterate — feasible, as every pass's is — still counts as solved if its stationarity
  /// error ρ‖x⁺ − x⁻‖ is at most this · (1 + ‖g‖); otherwise max_iterations [-, relative].
  double refinement_acceptance = 1e-8;
};

/// Dense dual active-set (Goldfarb–Idnani) solver, sized once. See the file comment.
/// Move it rather than copy it: a copy's result().active has no reserved capacity, so its
/// first solves may allocate.
class ActiveSetQp {
 public:
  /// Setup (allocates): storage for up to max_vars variables, max_rows inequality rows and
  /// max_eq equality rows.
  /// @throws std::invalid_argument if a size is out of range or a setting is not positive.
  ActiveSetQp(int max_vars, int max_rows, int max_eq = 0, QpSettings settings = {});
  /// An unsized solver (max_vars = 0): every solve is invalid_input until a sized one is
  /// move-assigned to it (for members constructed before the sizes are known).
  ActiveSetQp() = default;

  /// Real-time: cold start from the unconstrained minimum.
  /// No allocation (unless problem.n differs from the previous call's, which resizes
  /// result().x once), no exception.
  const QpResult& solve(const QpProblem& problem) noexcept;

  /// Real-time: warm start from a working set, e.g. the previous cycle's result().active with
  /// row indices referring to the new problem. Entries that are out of range, duplicated,
  /// refer to an infinite bound, are linearly dependent on earlier ones, or whose multiplier
  /// comes out negative are dropped; equalities are always active. The result is the same
  /// as a cold start's (up to round-off and the choice among degenerate active sets).
  /// @param same_hessian  hint: problem.H (and n) are unchanged since the last call, so its
  ///                      factorization is reused (ignored when there is none to reuse).
  const QpResult& solve(const QpProblem& problem, std::span<const ActiveConstraint> working_set,
                        bool same_hessian = false) noexcept;

  /// Real-time: continue the last solve after rows were APPENDED to the same problem (H, g,
  /// bounds, equalities and the old rows unchanged; m grew). Reuses the factorization and the
  /// active set: the dual method simply adds the newly violated rows. If the last solve did
  /// not end solved, or n, p or the Hessian storage changed, this is a warm solve from the
  /// last active set instead. Used for lazy constraint generation.
  const QpResult& resume(const QpProblem& problem) noexcept;

  /// Outcome of the last call. multipliers: entry k belongs to active[k] (storage has the
  /// capacity; only the first active.size() entries are meaningful), signs such that
  ///     Hx + g + Σ λᵢ aᵢ + Σ νⱼ Eⱼᵀ + Σ μₖ⁺ eₖ − Σ μₖ⁻ eₖ = 0,
  /// λ (inequality), μ⁺ (upper bound), μ⁻ (lower bound) ≥ 0, ν (equality) of any sign.
  /// conflict / conflict_weights (infeasible): weights w with w ≥ 0 except for equalities,
  /// such that Σ w·row = 0 and Σ w·rhs < 0 over the rows written as "row·x ≤ rhs"
  /// (inequality: (aᵢ, bᵢ); upper bound: (eₖ, ubₖ); lower bound: (−eₖ, −lbₖ); equality:
  /// (Eⱼ, fⱼ)) — a Farkas certificate that these constraints alone are infeasible.
  const QpResult& result() const noexcept { return result_; }
  const QpSettings& settings() const noexcept { return settings_; }
  int max_vars() const noexcept { return max_vars_; }
  int max_rows() const noexcept { return max_rows_; }
  int max_eq() const noexcept { return max_eq_; }
  /// Whether the last factorization had to regularize a semidefinite H.
  bool regularized() const noexcept { return rho_ > 0.0; }

 private:
  enum class Outcome { solved, infeasible, max_iterations, invalid_input, numerical_error };

  bool validate(const QpProblem& pb) noexcept;
  bool cholesky(const QpProblem& pb, double rho, double scale) noexcept;
  Outcome factorize(const QpProblem& pb) noexcept;
  void reset_active() noexcept;
  void clear_skipped() noexcept;
  void start_unconstrained() noexcept;
  /// Loads the ≥-form normal c (into c_) and returns the right-hand side d: cᵀx ≥ d.
  double load_normal(const QpProblem& pb, const ActiveConstraint& ac) noexcept;
  bool valid_entry(const QpProblem& pb, const ActiveConstraint& ac) const noexcept;
  std::uint8_t& flag(const ActiveConstraint& ac) noexcept;
  void compute_d() noexcept;     // d = Jᵀc
  void compute_step() noexcept;  // d = Jᵀc, z = J₂d₂, r = R⁻¹d₁
  void add_to_factorization() noexcept;
  void drop(int l) noexcept;
  Outcome add_equalities(const QpProblem& pb) noexcept;
  Outcome add_working_set(const QpProblem& pb, std::span<const ActiveConstraint> ws) noexcept;
  void solve_on_manifold(const QpProblem& pb) noexcept;
  Outcome iterate(const QpProblem& pb) noexcept;
  bool certified_infeasible(const QpProblem& pb, const ActiveConstraint& p, double rhs,
                            double orientation) noexcept;
  bool skipped_hold(const QpProblem& pb) noexcept;
  void record_conflict(const QpProblem& pb, const ActiveConstraint& p, double orientation) noexcept;
  const QpResult& run(const QpProblem& pb, std::span<const ActiveConstraint> ws, bool warm,
                      bool same_hessian) noexcept;
  Outcome refine(const QpProblem& pb) noexcept;
  const QpResult& finish(const QpProblem& pb, Outcome outcome) noexcept;

  QpSettings settings_;
  int max_vars_ = 0, max_rows_ = 0, max_eq_ = 0;

  // Problem-independent state of the last call.
  int n_ = 0;                 // variables of the factorization
  int p_ = 0;                 // equalities of the last problem
  const double* h_data_ = nullptr;  // storage of the factorized H (for resume)
  bool factorized_ = false;
  double rho_ = 0.0;          // regularization in the factorization (0: none)
  double scale_ = 1.0;        // max(1, max Hᵢᵢ)
  int q_ = 0;                 // active constraints
  int unit_var_ = -1;         // c_ = unit_sign_·e_k for a bound k (set by load_normal)
  double unit_sign_ = 1.0;
  int iterations_ = 0;

  MatX J0_;   // L⁻ᵀ (upper triangular), kept for reuse
  MatX J_;    // L⁻ᵀ Q
  MatX R_;    // upper triangular, leading q×q
  VecX x_, x0_, gbuf_, xprev_;
  VecX c_, d_, z_, r_, u_, w_;
  VecX s_;    // slacks of the inequality rows
  std::vector<ActiveConstraint> act_;   // leading q_ entries in use
  std::vector<ActiveConstraint> ws_;    // scratch working set (refinement, resume fallback)
  std::vector<ActiveConstraint> skipped_;  // dependent rows satisfied within round-off
  int nskipped_ = 0;
  std::vector<std::uint8_t> flag_ineq_, flag_lb_, flag_ub_, flag_eq_;
  QpResult result_;
};

// ------------------------------------------------------------------------------------------
// Implementation (header-only).

inline ActiveSetQp::ActiveSetQp(int max_vars, int max_rows, int max_eq, QpSettings settings)
    : settings_(settings), max_vars_(max_vars), max_rows_(max_rows), max_eq_(max_eq) {
  if (max_vars < 1)
    throw std::invalid_argument("ActiveSetQp: max_vars must be >= 1, got " + std::to_string(max_vars));
  if (max_rows < 0)
    throw std::invalid_argument("ActiveSetQp: max_rows must be >= 0, got " + std::to_string(max_rows));
  if (max_eq < 0)
    throw std::invalid_argument("ActiveSetQp: max_eq must be >= 0, got " + std::to_string(max_eq));
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v))
      throw std::invalid_argument(std::string("QpSettings.") + name +
                                  ": expected a finite value > 0, got " + std::to_string(v));
  };
  if (settings.max_iterations < 1)
    throw std::invalid_argument("QpSettings.max_iterations: expected >= 1, got " +
                                std::to_string(settings.max_iterations));
  if (settings.max_refinements < 0)
    throw std::invalid_argument("QpSettings.max_refinements: expected >= 0, got " +
                                std::to_string(settings.max_refinements));
  positive(settings.feasibility_tolerance, "feasibility_tolerance");
  positive(settings.dependence_tolerance, "dependence_tolerance");
  positive(settings.definiteness_tolerance, "definiteness_tolerance");
  positive(settings.degenerate_tolerance, "degenerate_tolerance");
  positive(settings.regularization, "regularization");
  positive(settings.regularization_min, "regularization_min");
  positive(settings.refinement_tolerance, "refinement_tolerance");
  positive(settings.refinement_acceptance, "refinement_acceptance");

  const int nv = max_vars;
  J0_ = MatX::Zero(nv, nv);
  J_ = MatX::Zero(nv, nv);
  R_ = MatX::Zero(nv, nv);
  x_ = VecX::Zero(nv);
  x0_ = VecX::Zero(nv);
  gbuf_ = VecX::Zero(nv);
  xprev_ = VecX::Zero(nv);
  c_ = VecX::Zero(nv);
  d_ = VecX::Zero(nv);
  z_ = VecX::Zero(nv);
  r_ = VecX::Zero(nv + 1);
  u_ = VecX::Zero(nv + 1);
  w_ = VecX::Zero(nv + 1);
  s_ = VecX::Zero(std::max(max_rows, 1));
  act_.resize(static_cast<std::size_t>(nv) + 1);
  skipped_.resize(static_cast<std::size_t>(max_rows) + 2 * static_cast<std::size_t>(nv));
  ws_.reserve(static_cast<std::size_t>(nv) + 1);
  flag_ineq_.assign(static_cast<std::size_t>(max_rows), 0);
  flag_lb_.assign(static_cast<std::size_t>(nv), 0);
  flag_ub_.assign(static_cast<std::size_t>(nv), 0);
  flag_eq_.assign(static_cast<std::size_t>(max_eq), 0);
  result_.x = VecX::Zero(nv);
  result_.multipliers = VecX::Zero(nv + 1);
  result_.conflict_weights = VecX::Zero(nv + 1);
  result_.active.reserve(static_cast<std::size_t>(nv) + 1);
  result_.conflict.reserve(static_cast<std::size_t>(nv) + 1);
}

inline const QpResult& ActiveSetQp::solve(const QpProblem& problem) noexcept {
  return run(problem, {}, false, false);
}

inline const QpResult& ActiveSetQp::solve(const QpProblem& problem,
                                          std::span<const ActiveConstraint> working_set,
                                          bool same_hessian) noexcept {
  return run(problem, working_set, true, same_hessian);
}

inline const QpResult& ActiveSetQp::resume(const QpProblem& pb) noexcept {
  const bool continuable = result_.status == QpStatus::solved && factorized_ &&
                           pb.n == n_ && pb.p == p_ && pb.H.data() == h_data_;
  if (!continuable) {
    ws_.clear();
    for (int k = 0; k < q_ && k < max_vars_ + 1; ++k) ws_.push_back(act_[static_cast<std::size_t>(k)]);
    return run(pb, ws_, true, false);
  }
  iterations_ = 0;
  clear_skipped();
  if (pb.m < 0 || pb.m > max_rows_ || pb.A.rows() < pb.m || pb.b.size() < pb.m ||
      (pb.m > 0 && pb.A.cols() < pb.n))
    return finish(pb, Outcome::invalid_input);
  Outcome out = iterate(pb);
  if (out == Outcome::solved && rho_ > 0.0) out = refine(pb);
  return finish(pb, out);
}

inline bool ActiveSetQp::validate(const QpProblem& pb) noexcept {
  const int n = pb.n, m = pb.m, p = pb.p;
  if (n < 1 || n > max_vars_ || m < 0 || m > max_rows_ || p < 0 || p > max_eq_) return false;
  if (pb.H.rows() < n || pb.H.cols() < n || pb.g.size() < n || pb.lb.size() < n ||
      pb.ub.size() < n)
    return false;
  if (m > 0 && (pb.A.rows() < m || pb.A.cols() < n || pb.b.size() < m)) return false;
  if (p > 0 && (pb.E.rows() < p || pb.E.cols() < n || pb.f.size() < p)) return false;
  if (!pb.H.topLeftCorner(n, n).allFinite() || !pb.g.head(n).allFinite()) return false;
  if (p > 0 && (!pb.E.topLeftCorner(p, n).allFinite() || !pb.f.head(p).allFinite())) return false;
  const double inf = std::numeric_limits<double>::infinity();
  for (int k = 0; k < n; ++k) {
    const double lo = pb.lb[k], hi = pb.ub[k];
    if (std::isnan(lo) || std::isnan(hi) || lo == inf || hi == -inf || lo > hi) return false;
  }
  return true;  // A and b are checked by the first pass over the rows (iterate()).
}

inline bool ActiveSetQp::cholesky(const QpProblem& pb, double rho, double scale) noexcept {
  // H + ρI = LLᵀ from the lower triangle (L kept in J_ as scratch), column by column with
  // contiguous axpys; then J0 = L⁻ᵀ by solving Lᵀ J0 = I, one column at a time.
  const int n = pb.n;
  const double tiny = settings_.definiteness_tolerance * scale;
  for (int j = 0; j < n; ++j) {
    double* lj = &J_(0, j);
    const double* hj = &pb.H(0, j);
    for (int i = j; i < n; ++i) lj[i] = hj[i];
    lj[j] += rho;
    for (int k = 0; k < j; ++k) {
      const double* lk = &J_(0, k);
      const double f = lk[j];
      for (int i = j; i < n; ++i) lj[i] -= f * lk[i];
    }
    if (!(lj[j] > tiny)) return false;
    const double d = std::sqrt(lj[j]);
    lj[j] = d;
    const double inv = 1.0 / d;
    for (int i = j + 1; i < n; ++i) lj[i] *= inv;
  }
  auto J0 = J0_.topLeftCorner(n, n);
  J0.setZero();
  double* inv_diag = w_.data();  // scratch, n ≤ max_vars + 1 entries
  for (int i = 0; i < n; ++i) inv_diag[i] = 1.0 / J_(i, i);
  for (int col = 0; col < n; ++col) {
    double* y = &J0_(0, col);  // y = column col of L⁻ᵀ: y_i = 0 for i > col
    for (int i = col; i >= 0; --i) {
      const double* li = &J_(0, i);
      double v = (i == col) ? 1.0 : 0.0;
      for (int k = i + 1; k <= col; ++k) v -= li[k] * y[k];
      y[i] = v * inv_diag[i];
    }
  }
  // Pivots can stay far above λ_min(H); trace(H⁻¹) = ‖L⁻¹‖_F² ∈ [1/λ_min, n/λ_min] does not.
  if (!(J0.squaredNorm() * settings_.definiteness_tolerance * scale < 1.0)) return false;
  rho_ = rho;
  return true;
}

inline ActiveSetQp::Outcome ActiveSetQp::factorize(const QpProblem& pb) noexcept {
  scale_ = 1.0;
  for (int k = 0; k < pb.n; ++k) scale_ = std::max(scale_, std::abs(pb.H(k, k)));
  if (!cholesky(pb, 0.0, scale_) && !cholesky(pb, settings_.regularization * scale_, scale_))
    return Outcome::invalid_input;  // not positive semidefinite
  factorized_ = true;
  n_ = pb.n;
  h_data_ = pb.H.data();
  return Outcome::solved;
}

inline void ActiveSetQp::reset_active() noexcept {
  for (int k = 0; k < q_; ++k) flag(act_[static_cast<std::size_t>(k)]) = 0;
  q_ = 0;
  clear_skipped();
}

inline void ActiveSetQp::clear_skipped() noexcept {
  for (int k = 0; k < nskipped_; ++k) flag(skipped_[static_cast<std::size_t>(k)]) = 0;
  nskipped_ = 0;
}

inline void ActiveSetQp::start_unconstrained() noexcept {
  const int n = n_;
  J_.topLeftCorner(n, n) = J0_.topLeftCorner(n, n);
  // x0 = −H⁻¹g = −J Jᵀ g
  d_.head(n).noalias() = J_.topLeftCorner(n, n).transpose() * gbuf_.head(n);
  x0_.head(n).noalias() = J_.topLeftCorner(n, n) * d_.head(n);
  x0_.head(n) = -x0_.head(n);
  x_.head(n) = x0_.head(n);
}

inline std::uint8_t& ActiveSetQp::flag(const ActiveConstraint& ac) noexcept {
  const auto i = static_cast<std::size_t>(ac.index);
  switch (ac.kind) {
    case ConstraintKind::inequality: return flag_ineq_[i];
    case ConstraintKind::equality: return flag_eq_[i];
    case ConstraintKind::lower_bound: return flag_lb_[i];
    case ConstraintKind::upper_bound: return flag_ub_[i];
  }
  return flag_ineq_[i];
}

inline bool ActiveSetQp::valid_entry(const QpProblem& pb, const ActiveConstraint& ac) const noexcept {
  if (ac.index < 0) return false;
  switch (ac.kind) {
    case ConstraintKind::inequality:
      return ac.index < pb.m;  // NaN/Inf in the row: caught by the first pass of iterate()
    case ConstraintKind::equality: return ac.index < pb.p;
    case ConstraintKind::lower_bound: return ac.index < pb.n && std::isfinite(pb.lb[ac.index]);
    case ConstraintKind::upper_bound: return ac.index < pb.n && std::isfinite(pb.ub[ac.index]);
  }
  return false;
}

inline double ActiveSetQp::load_normal(const QpProblem& pb, const ActiveConstraint& ac) noexcept {
  const int n = n_;
  unit_var_ = -1;
  switch (ac.kind) {
    case ConstraintKind::inequality:
      c_.head(n) = -pb.A.row(ac.index).head(n).transpose();
      return -pb.b[ac.index];
    case ConstraintKind::equality:
      c_.head(n) = pb.E.row(ac.index).head(n).transpose();
      return pb.f[ac.index];
    case ConstraintKind::lower_bound:
      c_.head(n).setZero();
      c_[ac.index] = 1.0;
      unit_var_ = ac.index;
      unit_sign_ = 1.0;
      return pb.lb[ac.index];
    case ConstraintKind::upper_bound:
      c_.head(n).setZero();
      c_[ac.index] = -1.0;
      unit_var_ = ac.index;
      unit_sign_ = -1.0;
      return -pb.ub[ac.index];
  }
  return 0.0;
}

inline void ActiveSetQp::compute_d() noexcept {
  const int n = n_;
  if (unit_var_ >= 0)  // a bound: c = ±e_k, so Jᵀc is a row of J
    d_.head(n) = unit_sign_ * J_.row(unit_var_).head(n).transpose();
  else {  // d_j = J.col(j)·c: contiguous dot products (Eigen's gemv costs more at n ≈ 7)
    const double* c = c_.data();
    const Eigen::Index ld = J_.outerStride();
    for (int j = 0; j < n; ++j) {
      const double* jj = J_.data() + j * ld;
      double v = 0.0;
      for (int k = 0; k < n; ++k) v += jj[k] * c[k];
      d_[j] = v;
    }
  }
}

inline void ActiveSetQp::compute_step() noexcept {
  const int n = n_, q = q_;
  compute_d();
  if (q < n)
    z_.head(n).noalias() = J_.block(0, q, n, n - q) * d_.segment(q, n - q);
  else
    z_.head(n).setZero();
  if (q > 0) {
    r_.head(q) = d_.head(q);
    R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(r_.head(q));
  }
}

inline void ActiveSetQp::add_to_factorization() noexcept {
  const int n = n_, q = q_;
  for (int j = n - 1; j > q; --j) {
    const double a = d_[j - 1], b = d_[j];
    if (b == 0.0) continue;
    const double h = std::sqrt(a * a + b * b);  // |a|, |b| ≪ 1e150 here; hypot is 10× slower
    const double cs = a / h, sn = b / h;
    d_[j - 1] = h;
    d_[j] = 0.0;
    for (int k = 0; k < n; ++k) {
      const double t1 = J_(k, j - 1), t2 = J_(k, j);
      J_(k, j - 1) = cs * t1 + sn * t2;
      J_(k, j) = -sn * t1 + cs * t2;
    }
  }
  R_.col(q).head(q + 1) = d_.head(q + 1);
  q_ = q + 1;
}

inline void ActiveSetQp::drop(int l) noexcept {
  const int n = n_, q = q_;
  flag(act_[static_cast<std::size_t>(l)]) = 0;
  for (int k = l; k < q - 1; ++k) {
    act_[static_cast<std::size_t>(k)] = act_[static_cast<std::size_t>(k + 1)];
    u_[k] = u_[k + 1];
    R_.col(k).head(k + 2) = R_.col(k + 1).head(k + 2);
  }
  const int qn = q - 1;
  q_ = qn;
  // Columns l..qn−1 now have one subdiagonal entry each; rotate rows (j, j+1) away.
  for (int j = l; j < qn; ++j) {
    const double a = R_(j, j), b = R_(j + 1, j);
    if (b == 0.0) continue;
    const double h = std::sqrt(a * a + b * b);  // |a|, |b| ≪ 1e150 here; hypot is 10× slower
    const double cs = a / h, sn = b / h;
    R_(j, j) = h;
    R_(j + 1, j) = 0.0;
    for (int k = j + 1; k < qn; ++k) {
      const double t1 = R_(j, k), t2 = R_(j + 1, k);
      R_(j, k) = cs * t1 + sn * t2;
      R_(j + 1, k) = -sn * t1 + cs * t2;
    }
    for (int k = 0; k < n; ++k) {
      const double t1 = J_(k, j), t2 = J_(k, j + 1);
      J_(k, j) = cs * t1 + sn * t2;
      J_(k, j + 1) = -sn * t1 + cs * t2;
    }
  }
}

inline void ActiveSetQp::record_conflict(const QpProblem& pb, const ActiveConstraint& p,
                                         double orientation) noexcept {
  // ≥ form: c_p·orientation = Σ r_j c_j with r_j ≤ 0 for inequalities. Farkas weights
  // y_p = 1, y_j = −r_j (≥ 0); converted to the "row·x ≤ rhs" form of the result: the same
  // weights for inequalities and bounds (their ≤ rows are −c), negated for equalities
  // (whose ≤ row is +c) — and for the added constraint if it was an equality with
  // orientation −1, the two signs cancel.
  (void)pb;
  result_.conflict.clear();
  double scale = 1.0;
  for (int j = 0; j < q_; ++j) scale = std::max(scale, std::abs(r_[j]));
  const double tiny = 1e-14 * scale;
  const bool p_eq = p.kind == ConstraintKind::equality;
  int k = 0;
  result_.conflict.push_back(p);
  result_.conflict_weights[k++] = p_eq ? -orientation : 1.0;
  for (int j = 0; j < q_; ++j) {
    if (std::abs(r_[j]) <= tiny) continue;
    const ActiveConstraint& a = act_[static_cast<std::size_t>(j)];
    const double y = -r_[j] * orientation;
    result_.conflict.push_back(a);
    result_.conflict_weights[k++] = a.kind == ConstraintKind::equality ? -y : y;
  }
}

inline bool ActiveSetQp::certified_infeasible(const QpProblem& pb, const ActiveConstraint& p,
                                               double rhs, double orientation) noexcept {
  // With y_p = 1, y_j = −σr_j: summing the rows gives eᵀx ≥ G, e = σc_p − Σσr_j c_j (≈ 0),
  // G = σd_p − Σσr_j d_j. The combination proves infeasibility when G exceeds both its own
  // round-off and what e can make up within the region of the iterates (‖x‖∞ ≤ X).
  const int n = n_;
  const double eps = std::numeric_limits<double>::epsilon();
  w_.head(n) = orientation * c_.head(n);  // e, accumulated in w_ (scratch)
  double G = orientation * rhs, level = std::abs(rhs);
  for (int j = 0; j < q_; ++j) {
    if (r_[j] == 0.0) continue;
    const double dj = load_normal(pb, act_[static_cast<std::size_t>(j)]);
    const double rj = orientation * r_[j];
    w_.head(n) -= rj * c_.head(n);
    G -= rj * dj;
    level += std::abs(rj) * std::abs(dj);
  }
  load_normal(pb, p);  // restore c_ = c_p
  const double X = std::max(1.0, x_.head(n).cwiseAbs().maxCoeff());
  return G > 100.0 * eps * level && G > w_.head(n).cwiseAbs().sum() * X;
}

inline ActiveSetQp::Outcome ActiveSetQp::add_equalities(const QpProblem& pb) noexcept {
  const int n = n_;
  const double tol = settings_.feasibility_tolerance;
  const double dep2 = settings_.dependence_tolerance * settings_.dependence_tolerance;
  for (int j = 0; j < pb.p; ++j) {
    const ActiveConstraint ac{ConstraintKind::equality, j};
    const double rhs = load_normal(pb, ac);
    compute_step();
    const double zz = d_.segment(q_, n - q_).squaredNorm();
    const double dd = d_.head(n).squaredNorm();
    const double s = c_.head(n).dot(x_.head(n)) - rhs;
    if (zz <= dep2 * dd || q_ >= n) {
      // Orient the equality as the violated inequality σcᵀx ≥ σd, σ = sign(−s).
      const double orientation = s < 0.0 ? 1.0 : -1.0;
      if (std::abs(s) > tol && certified_infeasible(pb, ac, rhs, orientation)) {
        record_conflict(pb, ac, orientation);
        return Outcome::infeasible;
      }
      flag(ac) = 2;  // redundant (consistent within round-off); checked again at the end
      skipped_[static_cast<std::size_t>(nskipped_++)] = ac;
      continue;
    }
    const double t = -s / zz;
    x_.head(n) += t * z_.head(n);
    for (int k = 0; k < q_; ++k) u_[k] -= t * r_[k];
    act_[static_cast<std::size_t>(q_)] = ac;
    u_[q_] = t;
    flag(ac) = 1;
    add_to_factorization();
    ++iterations_;
  }
  return Outcome::solved;
}

inline void ActiveSetQp::solve_on_manifold(const QpProblem& pb) noexcept {
  // Rᵀw = −s(x0), u = R⁻¹w, x = x0 + J₁w.
  const int n = n_, q = q_;
  for (int k = 0; k < q; ++k) {
    const double rhs = load_normal(pb, act_[static_cast<std::size_t>(k)]);
    w_[k] = rhs - c_.head(n).dot(x0_.head(n));
  }
  x_.head(n) = x0_.head(n);
  if (q == 0) return;
  R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().transpose().solveInPlace(w_.head(q));
  x_.head(n).noalias() += J_.leftCols(q).topRows(n) * w_.head(q);
  u_.head(q) = w_.head(q);
  R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(u_.head(q));
}

inline ActiveSetQp::Outcome ActiveSetQp::add_working_set(const QpProblem& pb,
                                                         std::span<const ActiveConstraint> ws) noexcept {
  const int n = n_;
  const double dep2 = settings_.dependence_tolerance * settings_.dependence_tolerance;
  bool added = false;
  for (const ActiveConstraint& ac : ws) {
    if (q_ >= n) break;
    if (ac.kind == ConstraintKind::equality || !valid_entry(pb, ac) || flag(ac)) continue;
    load_normal(pb, ac);
    compute_d();
    const double zz = d_.segment(q_, n - q_).squaredNorm();
    const double dd = d_.head(n).squaredNorm();
    if (zz <= dep2 * dd) continue;
    act_[static_cast<std::size_t>(q_)] = ac;
    flag(ac) = 1;
    add_to_factorization();
    added = true;
  }
  if (!added) return Outcome::solved;
  // x on the manifold, then drop inequalities with negative multipliers (most negative
  // first) until the point is dual feasible, as the dual method requires.
  for (;;) {
    solve_on_manifold(pb);
    int worst = -1;
    double most = 0.0;
    for (int k = 0; k < q_; ++k) {
      if (act_[static_cast<std::size_t>(k)].kind == ConstraintKind::equality) continue;
      if (u_[k] < most) {
        most = u_[k];
        worst = k;
      }
    }
    if (worst < 0) break;
    drop(worst);
    ++iterations_;
  }
  return Outcome::solved;
}

inline ActiveSetQp::Outcome ActiveSetQp::iterate(const QpProblem& pb) noexcept {
  const int n = n_, m = pb.m;
  const double tol = settings_.feasibility_tolerance;
  const double dep2 = settings_.dependence_tolerance * settings_.dependence_tolerance;
  const double inf = std::numeric_limits<double>::infinity();
  bool first = true;
  int rechecks = 0;
  for (;;) {
    // Step 1: the most violated constraint (slack s = cᵀx − d most negative).
    ActiveConstraint p{};
    double worst = -tol;
    bool found = false;
    if (m > 0) {
      // s = b − A x, column by column (A is column-major: contiguous axpys).
      double* s = s_.data();
      const double* bp = pb.b.data();
      for (int i = 0; i < m; ++i) s[i] = bp[i];
      const Eigen::Index lda = pb.A.outerStride();
      for (int j = 0; j < n; ++j) {
        const double xj = x_[j];
        const double* aj = pb.A.data() + j * lda;
        for (int i = 0; i < m; ++i) s[i] -= xj * aj[i];
      }
      // One pass: the most violated row, and (first pass) 0·s summed, which is NaN iff
      // some entry of A or b is NaN or ±Inf (x is finite).
      double nonfinite = 0.0;
      const std::uint8_t* flags = flag_ineq_.data();
      for (int i = 0; i < m; ++i) {
        const double si = s[i];
        nonfinite += 0.0 * si;
        if (si < worst && !flags[i]) {
          worst = si;
          p = {ConstraintKind::inequality, i};
          found = true;
        }
      }
      if (first && nonfinite != 0.0) return Outcome::invalid_input;
    }
    first = false;
    for (int k = 0; k < n; ++k) {
      const double lo = x_[k] - pb.lb[k];
      if (lo < worst && !flag_lb_[static_cast<std::size_t>(k)]) {
        worst = lo;
        p = {ConstraintKind::lower_bound, k};
        found = true;
      }
      const double hi = pb.ub[k] - x_[k];
      if (hi < worst && !flag_ub_[static_cast<std::size_t>(k)]) {
        worst = hi;
        p = {ConstraintKind::upper_bound, k};
        found = true;
      }
    }
    if (!found) {
      if (!x_.head(n).allFinite()) return Outcome::numerical_error;
      if (nskipped_ == 0) return Outcome::solved;
      if (skipped_hold(pb)) return Outcome::solved;
      if (++rechecks > 3) return Outcome::numerical_error;
      clear_skipped();  // the set-aside rows are violated here: try them again
      continue;
    }

    // Step 2: move in the primal and/or dual until p can be added.
    const double rhs = load_normal(pb, p);
    double up = 0.0;  // multiplier of p
    for (;;) {
      if (++iterations_ > settings_.max_iterations) return Outcome::max_iterations;
      compute_step();
      const int q = q_;
      const double zz = q < n ? d_.segment(q, n - q).squaredNorm() : 0.0;
      const double dd = d_.head(n).squaredNorm();
      const bool dependent = zz <= dep2 * dd;
      double t1 = inf;
      int l = -1;
      for (int k = 0; k < q; ++k) {
        if (act_[static_cast<std::size_t>(k)].kind == ConstraintKind::equality) continue;
        if (r_[k] > 0.0) {
          const double ratio = u_[k] / r_[k];
          if (ratio < t1) {
            t1 = ratio;
            l = k;
          }
        }
      }
      const double sp = c_.head(n).dot(x_.head(n)) - rhs;
      // Round-off can leave sp ≥ 0 after a partial step: then p is added where it stands.
      const double t2 = dependent ? inf : std::max(0.0, -sp / zz);
      if (dependent && l < 0) {
        // c_p ≈ Σ r_j c_j with every r_j ≤ 0: a dual ray, unless the certificate is not
        // convincing (near-dependence, round-off): then p is set aside, and checked again
        // at the end.
        if (certified_infeasible(pb, p, rhs, 1.0)) {
          record_conflict(pb, p, 1.0);
          return Outcome::infeasible;
        }
        flag(p) = 2;  // skipped for the rest of this call
        skipped_[static_cast<std::size_t>(nskipped_++)] = p;
        break;
      }
      if (dependent) {  // dual step only
        for (int k = 0; k < q; ++k) u_[k] -= t1 * r_[k];
        up += t1;
        drop(l);
        continue;
      }
      const double t = std::min(t1, t2);
      x_.head(n) += t * z_.head(n);
      for (int k = 0; k < q; ++k) u_[k] -= t * r_[k];
      up += t;
      if (t2 <= t1) {
        act_[static_cast<std::size_t>(q)] = p;
        u_[q] = up;
        flag(p) = 1;
        add_to_factorization();
        break;
      }
      drop(l);
    }
  }
}

inline bool ActiveSetQp::skipped_hold(const QpProblem& pb) noexcept {
  // Rows set aside as dependent must hold to the tolerance of a degenerate vertex.
  const double tol = settings_.feasibility_tolerance;
  const double xn = x_.head(n_).cwiseAbs().maxCoeff();
  for (int k = 0; k < nskipped_; ++k) {
    const ActiveConstraint& ac = skipped_[static_cast<std::size_t>(k)];
    const double rhs = load_normal(pb, ac);
    const double slack = c_.head(n_).dot(x_.head(n_)) - rhs;
    const double allowed = tol + settings_.degenerate_tolerance *
                                     (std::abs(rhs) + c_.head(n_).cwiseAbs().sum() * xn);
    if (ac.kind == ConstraintKind::equality ? std::abs(slack) > allowed : slack < -allowed)
      return false;
  }
  return true;
}

inline ActiveSetQp::Outcome ActiveSetQp::refine(const QpProblem& pb) noexcept {
  const int n = n_;
  const double gnorm = pb.g.head(n).norm();
  const double rho_min = settings_.regularization_min * scale_;
  double last_move = std::numeric_limits<double>::infinity();
  double stationarity = std::numeric_limits<double>::infinity();
  if (settings_.max_refinements == 0) return Outcome::solved;  // the regularized solution
  for (int pass = 0; pass < settings_.max_refinements; ++pass) {
    // Proximal step: minimize f(x) + ½ρ‖x − xprev‖² with xprev = the current x.
    xprev_.head(n) = x_.head(n);
    gbuf_.head(n) = pb.g.head(n) - rho_ * xprev_.head(n);
    ws_.clear();
    for (int k = 0; k < q_; ++k) ws_.push_back(act_[static_cast<std::size_t>(k)]);
    reset_active();
    start_unconstrained();
    Outcome out = add_equalities(pb);
    if (out == Outcome::solved) out = add_working_set(pb, ws_);
    if (out == Outcome::solved) out = iterate(pb);
    if (out != Outcome::solved) return out;
    const double move = (x_.head(n) - xprev_.head(n)).norm();
    stationarity = rho_ * move;
    if (stationarity <= settings_.refinement_tolerance * (1.0 + gnorm)) return Outcome::solved;
    // Slow contraction (curvature small against ρ): a smaller ρ contracts faster.
    if (move > 0.3 * last_move && rho_ > rho_min) {
      const double rho = rho_;
      if (!cholesky(pb, std::max(0.1 * rho, rho_min), scale_) && !cholesky(pb, rho, scale_))
        return Outcome::numerical_error;  // ρ worked a moment ago: only round-off gets here
    }
    last_move = move;
  }
  return stationarity <= settings_.refinement_acceptance * (1.0 + gnorm) ? Outcome::solved
                                                                          : Outcome::max_iterations;
}

inline const QpResult& ActiveSetQp::run(const QpProblem& pb, std::span<const ActiveConstraint> ws,
                                        bool warm, bool same_hessian) noexcept {
  iterations_ = 0;
  reset_active();
  if (!validate(pb)) return finish(pb, Outcome::invalid_input);
  const bool reuse = same_hessian && factorized_ && n_ == pb.n;
  if (!reuse) {
    factorized_ = false;
    n_ = pb.n;
    const Outcome f = factorize(pb);
    if (f != Outcome::solved) {
      factorized_ = false;
      return finish(pb, f);
    }
  }
  p_ = pb.p;
  gbuf_.head(n_) = pb.g.head(n_);
  start_unconstrained();
  Outcome out = add_equalities(pb);
  if (out == Outcome::solved && warm) out = add_working_set(pb, ws);
  if (out == Outcome::solved) out = iterate(pb);
  if (out == Outcome::solved && rho_ > 0.0) out = refine(pb);
  return finish(pb, out);
}

inline const QpResult& ActiveSetQp::finish(const QpProblem& pb, Outcome outcome) noexcept {
  QpResult& res = result_;
  res.iterations = iterations_;
  res.active.clear();
  if (outcome != Outcome::infeasible) res.conflict.clear();
  switch (outcome) {
    case Outcome::solved: res.status = QpStatus::solved; break;
    case Outcome::infeasible: res.status = QpStatus::infeasible; break;
    case Outcome::max_iterations: res.status = QpStatus::max_iterations; break;
    case Outcome::invalid_input: res.status = QpStatus::invalid_input; break;
    case Outcome::numerical_error: res.status = QpStatus::numerical_error; break;
  }
  const int n = (pb.n >= 1 && pb.n <= max_vars_) ? pb.n : 0;
  if (outcome == Outcome::invalid_input || n == 0) {
    res.objective = 0.0;
    res.x.setZero();  // never a garbage x; size kept (no allocation on bad input)
    return res;
  }
  if (res.x.size() != n) res.x.resize(n);  // the only possible allocation (n changed)
  res.x = x_.head(n);
  z_.head(n).noalias() = pb.H.topLeftCorner(n, n) * x_.head(n);
  res.objective = 0.5 * x_.head(n).dot(z_.head(n)) + pb.g.head(n).dot(x_.head(n));
  for (int k = 0; k < q_; ++k) {
    const ActiveConstraint& a = act_[static_cast<std::size_t>(k)];
    res.active.push_back(a);
    // ≥-form multiplier u → the documented sign convention (see result()).
    res.multipliers[k] = a.kind == ConstraintKind::equality ? -u_[k] : u_[k];
  }
  if (outcome == Outcome::solved && !(std::isfinite(res.objective) && res.x.allFinite()))
    res.status = QpStatus::numerical_error;
  return res;
}

}  // namespace vfix
