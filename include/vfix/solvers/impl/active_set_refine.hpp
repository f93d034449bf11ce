#pragma once
// ActiveSetQp, the refinement of a regularized solve (semidefinite H): proximal-point passes,
// the jump along a direction in which H is flat when the passes only creep along it, and the
// solve with H itself when H was definite after all, only too ill-conditioned for the test.
// Part of vfix/solvers/active_set_qp.hpp (header-only): include that.
#include "vfix/solvers/active_set_qp.hpp"

namespace vfix {

inline ActiveSetQp::Outcome ActiveSetQp::refine(const QpProblem& pb) noexcept {
  if (settings_.max_refinements == 0) return Outcome::solved;  // the regularized solution
  Outcome out = proximal_passes(pb, false);
  if (out != Outcome::max_iterations) return out;
  // The passes ran out, creeping along a direction in which H is flat (a box QP with a
  // semidefinite H): as many passes again, now jumping along that direction when they creep.
  out = proximal_passes(pb, true);
  if (out != Outcome::max_iterations) return out;
  return exact_pass(pb) ? Outcome::solved : Outcome::max_iterations;
}

inline double ActiveSetQp::objective_here(const QpProblem& pb) noexcept {
  const int n = n_;
  z_.head(n).noalias() = pb.H.topLeftCorner(n, n) * x_.head(n);
  return 0.5 * x_.head(n).dot(z_.head(n)) + pb.g.head(n).dot(x_.head(n));
}

inline double ActiveSetQp::stationarity_error(const QpProblem& pb) noexcept {
  // ‖Hx + g − Σ uₖcₖ‖∞ over the size of its terms (the ≥ form's stationarity; z_ = Hx).
  const int n = n_;
  objective_here(pb);
  w_.head(n) = z_.head(n) + pb.g.head(n);
  double size = z_.head(n).cwiseAbs().maxCoeff() + pb.g.head(n).cwiseAbs().maxCoeff();
  for (int k = 0; k < q_; ++k) {
    load_normal(pb, act_[static_cast<std::size_t>(k)]);
    w_.head(n) -= u_[k] * c_.head(n);
    size += std::abs(u_[k]) * c_.head(n).cwiseAbs().maxCoeff();
  }
  return w_.head(n).cwiseAbs().maxCoeff() / std::max(size, std::numeric_limits<double>::min());
}

inline bool ActiveSetQp::exact_pass(const QpProblem& pb) noexcept {
  // H can be definite yet fail the trace test (condition above ~1/definiteness_tolerance):
  // then ρ stays far above its small eigenvalues and the passes creep along them. One solve
  // with H itself from the passes' active set ends it. The trace test guarded against a
  // semidefinite H, so the solve must earn its place: stationary to round-off in H's own
  // terms, and no worse than the passes' point (both are feasible).
  const int n = n_;
  const double f_passes = objective_here(pb);
  xprev_.head(n) = x_.head(n);
  ws_.clear();
  for (int k = 0; k < q_; ++k) ws_.push_back(act_[static_cast<std::size_t>(k)]);
  const double rho = rho_;
  bool kept = cholesky(pb, 0.0, scale_, Definiteness::roundoff);
  if (kept) {
    reset_active();
    gbuf_.head(n) = pb.g.head(n);
    start_unconstrained();
    Outcome out = add_equalities(pb);
    if (out == Outcome::solved) out = add_working_set(pb, ws_);
    if (out == Outcome::solved) out = iterate(pb);
    kept = out == Outcome::solved && x_.head(n).allFinite() && stationarity_error(pb) <= kStationarity &&
           objective_here(pb) <= f_passes + settings_.refinement_acceptance * (1.0 + std::abs(f_passes));
  }
  if (!kept) {
    x_.head(n) = xprev_.head(n);
    rho_ = rho;
    factorized_ = false;  // J0 may hold the attempt's factor: the next solve factorizes anew
  }
  return kept;
}

inline ActiveSetQp::Outcome ActiveSetQp::proximal_passes(const QpProblem& pb, bool jump) noexcept {
  // A pass moving x by more than this fraction of the previous pass, at the floor of ρ, creeps.
  constexpr double kCreeping = 0.9;
  const int n = n_;
  const double gnorm = pb.g.head(n).norm();
  const double rho_min = settings_.regularization_min * scale_;
  double last_move = std::numeric_limits<double>::infinity();
  double stationarity = std::numeric_limits<double>::infinity();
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
    const bool creeping = rho_ <= rho_min && move > kCreeping * last_move && pass + 1 < settings_.max_refinements;
    if (jump && creeping && extrapolate(pb)) {
      last_move = std::numeric_limits<double>::infinity();
      continue;
    }
    // Slow contraction (curvature small against ρ): a smaller ρ contracts faster.
    if (move > 0.3 * last_move && rho_ > rho_min) {
      const double rho = rho_;
      if (!cholesky(pb, std::max(0.1 * rho, rho_min), scale_) && !cholesky(pb, rho, scale_))
        return Outcome::numerical_error;  // ρ worked a moment ago: only round-off gets here
    }
    last_move = move;
  }
  return stationarity <= settings_.refinement_acceptance * (1.0 + gnorm) ? Outcome::solved : Outcome::max_iterations;
}

inline bool ActiveSetQp::extrapolate(const QpProblem& pb) noexcept {
  // Each pass moved x by about the same d = x − xprev: f is nearly flat along d (curvature
  // far below ρ), so the passes contract by ρ/(ρ + dᵀHd/‖d‖²) ≈ 1. f is quadratic along d,
  // so its minimum on the feasible ray x + td is exact: the smaller of the unconstrained
  // minimizer and the first constraint not active met. The next pass starts from there.
  const int n = n_;
  const auto x = x_.head(n);
  auto d = w_.head(n);  // scratch
  d = x - xprev_.head(n);
  z_.head(n).noalias() = pb.H.topLeftCorner(n, n) * d;  // Hd
  const double slope = z_.head(n).dot(x) + pb.g.head(n).dot(d), curvature = z_.head(n).dot(d);
  if (!(slope < 0.0)) return false;
  double t = curvature > 0.0 ? -slope / curvature : std::numeric_limits<double>::infinity();
  for (int i = 0; i < pb.m; ++i) {
    if (flag_ineq_[static_cast<std::size_t>(i)]) continue;  // active, or set aside
    const double ad = pb.A.row(i).head(n).dot(d);
    if (ad > 0.0) t = std::min(t, std::max(0.0, (pb.b[i] - pb.A.row(i).head(n).dot(x)) / ad));
  }
  for (int k = 0; k < n; ++k) {
    if (d[k] > 0.0 && !flag_ub_[static_cast<std::size_t>(k)]) t = std::min(t, (pb.ub[k] - x[k]) / d[k]);
    if (d[k] < 0.0 && !flag_lb_[static_cast<std::size_t>(k)]) t = std::min(t, (pb.lb[k] - x[k]) / d[k]);
  }
  if (!(t > 1.0) || !std::isfinite(t)) return false;  // no further than the passes go
  x_.head(n) += t * d;
  return true;
}

}  // namespace vfix
