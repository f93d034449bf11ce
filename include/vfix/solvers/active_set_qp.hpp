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
/// Qᵀ L⁻¹ N = [R; 0] (N the active normals), updated by Givens rotations (beyond 8 variables,
/// one Householder reflection adds a constraint): O(n²) per change.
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
  /// error ρ‖x⁺ − x⁻‖ is at most this · (1 + ‖g‖); otherwise a last solve with H itself is
  /// kept if it is stationary to round-off and its objective exceeds the passes' by at most
  /// this · (1 + |f|), and the result is max_iterations when it is not [-, relative].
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
  /// L⁻ᵀ of the last factorization H = LLᵀ (upper triangular, its leading n×n), for callers
  /// that need H⁻¹ of the same problem; nullptr when there is none or it is of a regularized
  /// H + ρI. Valid until the next solve that factorizes.
  const MatX* inverse_factor() const noexcept { return factorized_ && rho_ == 0.0 ? &J0_ : nullptr; }

 private:
  enum class Outcome { solved, infeasible, max_iterations, invalid_input, numerical_error };

  bool validate(const QpProblem& pb) noexcept;
  /// How definite H + ρI must be to be factorized: as the settings say (every pivot and the
  /// estimate 1/trace(H⁻¹) of the smallest eigenvalue above definiteness_tolerance · scale),
  /// or only above round-off (pivots above kRoundoffPivot · scale).
  enum class Definiteness { settings, roundoff };
  static constexpr double kRoundoffPivot = 1e3 * std::numeric_limits<double>::epsilon();
  /// H + ρI = LLᵀ and J0 = L⁻ᵀ; false when H + ρI is not definite enough.
  bool cholesky(const QpProblem& pb, double rho, double scale,
                Definiteness definiteness = Definiteness::settings) noexcept;
  Outcome factorize(const QpProblem& pb) noexcept;
  void reset_active() noexcept;
  void clear_skipped() noexcept;
  void start_unconstrained() noexcept;
  /// Loads the ≥-form normal c (into c_) and returns the right-hand side d: cᵀx ≥ d.
  double load_normal(const QpProblem& pb, const ActiveConstraint& ac) noexcept;
  bool valid_entry(const QpProblem& pb, const ActiveConstraint& ac) const noexcept;
  /// d − cᵀx of the ≥-form constraint ac (cᵀx ≥ d), as load_normal and Eigen's dot product
  /// give it, without loading c (where detail::packet_order_pays(n)).
  double slack_at(const QpProblem& pb, const ActiveConstraint& ac, const VecX& x) noexcept;
  std::uint8_t& flag(const ActiveConstraint& ac) noexcept;
  void compute_d() noexcept;     // d = Jᵀc
  void compute_step() noexcept;  // d = Jᵀc, z = J₂d₂, r = R⁻¹d₁
  /// Adds the constraint whose d = Jᵀc is loaded: d's tail below q zeroed (J updated with
  /// it), d's head the new column of R.
  void add_to_factorization() noexcept;
  /// The tail zeroed by one reflection; false (nothing changed) when its squares underflow.
  bool reflect_tail() noexcept;
  /// The tail zeroed by Givens rotations from the last entry up.
  void rotate_tail() noexcept;
  void drop(int l) noexcept;
  Outcome add_equalities(const QpProblem& pb) noexcept;
  Outcome add_working_set(const QpProblem& pb, std::span<const ActiveConstraint> ws) noexcept;
  void solve_on_manifold(const QpProblem& pb) noexcept;
  Outcome iterate(const QpProblem& pb) noexcept;
  enum class Pick { found, none, invalid };
  /// Step 1: the most violated constraint not active into p; invalid when check_finite and
  /// some entry of A or b is not finite.
  Pick most_violated(const QpProblem& pb, bool check_finite, ActiveConstraint& p) noexcept;
  /// Step 2: primal/dual steps until p is added (or set aside as dependent): solved, or the
  /// outcome that ends the solve.
  Outcome add_violated(const QpProblem& pb, const ActiveConstraint& p) noexcept;
  /// Directions this close to dependence (‖z‖² ≤ this·‖d‖²) whose step runs_away() are first
  /// checked for a certificate of infeasibility.
  static constexpr double kNearlyDependent = 1e-12;
  /// True when a full primal step t along z would carry x far beyond where it has been.
  bool runs_away(double t) const noexcept;
  /// How a dual ray proves the problem infeasible: by its rows alone, or with bounds that
  /// absorb the round-off residual of their combination; none when it does not convince.
  enum class Certificate { none, rows, rows_and_bounds };
  Certificate certified_infeasible(const QpProblem& pb, const ActiveConstraint& p, double rhs,
                                   double orientation) noexcept;
  bool skipped_hold(const QpProblem& pb) noexcept;
  void record_conflict(const QpProblem& pb, const ActiveConstraint& p, double orientation,
                       Certificate certificate) noexcept;
  /// Appends to the conflict (k entries so far) the bounds that cancel a box certificate's residual.
  void add_box_terms(const QpProblem& pb, int k) noexcept;
  const QpResult& run(const QpProblem& pb, std::span<const ActiveConstraint> ws, bool warm, bool same_hessian) noexcept;
  Outcome refine(const QpProblem& pb) noexcept;
  /// Up to max_refinements proximal passes; jump: extrapolate() when they creep.
  Outcome proximal_passes(const QpProblem& pb, bool jump) noexcept;
  /// After the passes ran out: the solve with H itself from their active set, kept when it is
  /// stationary and no worse than their point (x restored otherwise).
  bool exact_pass(const QpProblem& pb) noexcept;
  /// ½xᵀHx + gᵀx at the current x (z_ holds Hx afterwards).
  double objective_here(const QpProblem& pb) noexcept;
  /// The stationarity residual of the current x and multipliers, relative to its terms.
  double stationarity_error(const QpProblem& pb) noexcept;
  /// The exact pass's largest stationarity_error(): round-off of H's own size.
  static constexpr double kStationarity = 1e-9;
  /// Moves x along the last refinement pass's direction to the minimum on the feasible ray;
  /// false (x unchanged) when that gains nothing over another pass.
  bool extrapolate(const QpProblem& pb) noexcept;
  const QpResult& finish(const QpProblem& pb, Outcome outcome) noexcept;

  QpSettings settings_;
  int max_vars_ = 0, max_rows_ = 0, max_eq_ = 0;

  // Problem-independent state of the last call.
  int n_ = 0;                       // variables of the factorization
  int p_ = 0;                       // equalities of the last problem
  const double* h_data_ = nullptr;  // storage of the factorized H (for resume)
  bool factorized_ = false;
  double rho_ = 0.0;    // regularization in the factorization (0: none)
  double scale_ = 1.0;  // max(1, max Hᵢᵢ)
  int q_ = 0;           // active constraints
  int unit_var_ = -1;   // c_ = unit_sign_·e_k for a bound k (set by load_normal)
  double unit_sign_ = 1.0;
  int iterations_ = 0;

  MatX J0_;  // L⁻ᵀ (upper triangular), kept for reuse
  MatX J_;   // L⁻ᵀ Q
  MatX R_;   // upper triangular, leading q×q
  VecX x_, x0_, gbuf_, xprev_;
  VecX c_, d_, z_, r_, u_, w_;
  VecX reflection_;                        // J·u of reflect_tail
  VecX s_;                                 // slacks of the inequality rows
  std::vector<ActiveConstraint> act_;      // leading q_ entries in use
  std::vector<ActiveConstraint> ws_;       // scratch working set (refinement, resume fallback)
  std::vector<ActiveConstraint> skipped_;  // dependent rows satisfied within round-off
  int nskipped_ = 0;
  std::vector<std::uint8_t> flag_ineq_, flag_lb_, flag_ub_, flag_eq_;
  QpResult result_;
};

}  // namespace vfix

// Implementation (header-only), by concept.
#include "vfix/solvers/impl/fixed_size.hpp"
#include "vfix/solvers/impl/active_set_setup.hpp"
#include "vfix/solvers/impl/active_set_working_set.hpp"
#include "vfix/solvers/impl/active_set_iterate.hpp"
#include "vfix/solvers/impl/active_set_refine.hpp"
