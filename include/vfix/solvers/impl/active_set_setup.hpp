#pragma once
// ActiveSetQp, setup and factorization: sizing, validation of a problem, the Cholesky
// factor of H (regularized when only semidefinite).
// Part of vfix/solvers/active_set_qp.hpp (header-only): include that.
#include "vfix/solvers/active_set_qp.hpp"

namespace vfix {

inline ActiveSetQp::ActiveSetQp(int max_vars, int max_rows, int max_eq, QpSettings settings)
    : settings_(settings), max_vars_(max_vars), max_rows_(max_rows), max_eq_(max_eq) {
  if (max_vars < 1) throw std::invalid_argument("ActiveSetQp: max_vars must be >= 1, got " + std::to_string(max_vars));
  if (max_rows < 0) throw std::invalid_argument("ActiveSetQp: max_rows must be >= 0, got " + std::to_string(max_rows));
  if (max_eq < 0) throw std::invalid_argument("ActiveSetQp: max_eq must be >= 0, got " + std::to_string(max_eq));
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v))
      throw std::invalid_argument(std::string("QpSettings.") + name + ": expected a finite value > 0, got " +
                                  std::to_string(v));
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
  reflection_ = VecX::Zero(nv);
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
  // A conflict: the added constraint, the active ones, and the bounds of a box certificate.
  result_.conflict_weights = VecX::Zero(2 * nv + 1);
  result_.active.reserve(static_cast<std::size_t>(nv) + 1);
  result_.conflict.reserve(2 * static_cast<std::size_t>(nv) + 1);
}

inline bool ActiveSetQp::validate(const QpProblem& pb) noexcept {
  const int n = pb.n, m = pb.m, p = pb.p;
  if (n < 1 || n > max_vars_ || m < 0 || m > max_rows_ || p < 0 || p > max_eq_) return false;
  if (pb.H.rows() < n || pb.H.cols() < n || pb.g.size() < n || pb.lb.size() < n || pb.ub.size() < n) return false;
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

inline bool ActiveSetQp::cholesky(const QpProblem& pb, double rho, double scale, Definiteness definiteness) noexcept {
  // H + ρI = LLᵀ from the lower triangle (L kept in J_ as scratch); then J0 = L⁻ᵀ.
  const int n = pb.n;
  const bool tested = definiteness == Definiteness::settings;
  const double tiny = (tested ? settings_.definiteness_tolerance : kRoundoffPivot) * scale;
  double* L = J_.data();
  const Eigen::Index ldl = J_.outerStride();
  const bool definite = detail::with_fixed_size(
      n, [&](auto N) { return detail::factor_lower<N()>(pb.H.data(), pb.H.outerStride(), L, ldl, n, rho, tiny); });
  if (!definite) return false;
  detail::with_fixed_size(n, [&](auto N) {
    detail::invert_transposed<N()>(L, ldl, J0_.data(), J0_.outerStride(), w_.data(), n);  // w_: n ≤ max_vars + 1
  });
  // Pivots can stay far above λ_min(H); trace(H⁻¹) = ‖L⁻¹‖_F² ∈ [1/λ_min, n/λ_min] does not.
  if (tested && !(J0_.topLeftCorner(n, n).squaredNorm() * settings_.definiteness_tolerance * scale < 1.0)) return false;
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
  detail::with_fixed_size(
      n, [&](auto N) { detail::product<N()>(J_.data(), J_.outerStride(), d_.data(), x0_.data(), n, n); });
  x0_.head(n) = -x0_.head(n);
  x_.head(n) = x0_.head(n);
}

}  // namespace vfix
