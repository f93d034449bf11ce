#pragma once
// ActiveSetQp, the dual iteration (Goldfarb–Idnani steps 1 and 2) and the public entry
// points.
// Part of vfix/solvers/active_set_qp.hpp (header-only): include that.
#include "vfix/solvers/active_set_qp.hpp"

namespace vfix {

inline const QpResult& ActiveSetQp::solve(const QpProblem& problem) noexcept { return run(problem, {}, false, false); }

inline const QpResult& ActiveSetQp::solve(const QpProblem& problem, std::span<const ActiveConstraint> working_set,
                                          bool same_hessian) noexcept {
  return run(problem, working_set, true, same_hessian);
}

inline const QpResult& ActiveSetQp::resume(const QpProblem& pb) noexcept {
  const bool continuable =
      result_.status == QpStatus::solved && factorized_ && pb.n == n_ && pb.p == p_ && pb.H.data() == h_data_;
  if (!continuable) {
    ws_.clear();
    for (int k = 0; k < q_ && k < max_vars_ + 1; ++k) ws_.push_back(act_[static_cast<std::size_t>(k)]);
    return run(pb, ws_, true, false);
  }
  iterations_ = 0;
  clear_skipped();
  if (pb.m < 0 || pb.m > max_rows_ || pb.A.rows() < pb.m || pb.b.size() < pb.m || (pb.m > 0 && pb.A.cols() < pb.n))
    return finish(pb, Outcome::invalid_input);
  Outcome out = iterate(pb);
  if (out == Outcome::solved && rho_ > 0.0) out = refine(pb);
  return finish(pb, out);
}

inline ActiveSetQp::Pick ActiveSetQp::most_violated(const QpProblem& pb, bool check_finite,
                                                    ActiveConstraint& p) noexcept {
  // Step 1: the most violated constraint (slack s = cᵀx − d most negative).
  const int n = n_, m = pb.m;
  double worst = -settings_.feasibility_tolerance;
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
    if (check_finite && nonfinite != 0.0) return Pick::invalid;
  }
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
  return found ? Pick::found : Pick::none;
}

inline bool ActiveSetQp::runs_away(double t) const noexcept {
  // A primal step this long along a nearly dependent direction is more often an infeasible
  // problem than a far solution: followed, it carried x out to 1e12 on the jumped port's row
  // with a free variable, and the multipliers to 1e28, until nothing could be decided.
  constexpr double kRunaway = 1e3;
  return t * z_.head(n_).cwiseAbs().maxCoeff() > kRunaway * std::max(1.0, x_.head(n_).cwiseAbs().maxCoeff());
}

inline ActiveSetQp::Outcome ActiveSetQp::add_violated(const QpProblem& pb, const ActiveConstraint& p) noexcept {
  // Step 2: move in the primal and/or dual until p can be added. Returns solved when p was
  // added or set aside.
  const int n = n_;
  const double dep2 = settings_.dependence_tolerance * settings_.dependence_tolerance;
  const double inf = std::numeric_limits<double>::infinity();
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
    if (!dependent && l < 0 && zz <= kNearlyDependent * dd && runs_away(t2)) {
      // Nearly a dual ray: the residual of the combination may already prove infeasibility.
      if (const Certificate certificate = certified_infeasible(pb, p, rhs, 1.0); certificate != Certificate::none) {
        record_conflict(pb, p, 1.0, certificate);
        return Outcome::infeasible;
      }
    }
    if (dependent && l < 0) {
      // c_p ≈ Σ r_j c_j with every r_j ≤ 0: a dual ray, unless the certificate is not
      // convincing (near-dependence, round-off): then p is set aside, and checked again
      // at the end.
      if (const Certificate certificate = certified_infeasible(pb, p, rhs, 1.0); certificate != Certificate::none) {
        record_conflict(pb, p, 1.0, certificate);
        return Outcome::infeasible;
      }
      flag(p) = 2;  // skipped for the rest of this call
      skipped_[static_cast<std::size_t>(nskipped_++)] = p;
      return Outcome::solved;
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
      return Outcome::solved;
    }
    drop(l);
  }
}

inline ActiveSetQp::Outcome ActiveSetQp::iterate(const QpProblem& pb) noexcept {
  // Set-aside rows violated at the end are tried again this many times before giving up.
  constexpr int kMaxRechecks = 3;
  bool first = true;
  int rechecks = 0;
  for (;;) {
    ActiveConstraint p{};
    const Pick pick = most_violated(pb, first, p);
    first = false;
    if (pick == Pick::invalid) return Outcome::invalid_input;
    if (pick == Pick::none) {
      if (!x_.head(n_).allFinite()) return Outcome::numerical_error;
      if (nskipped_ == 0) return Outcome::solved;
      if (skipped_hold(pb)) return Outcome::solved;
      if (++rechecks > kMaxRechecks) return Outcome::numerical_error;
      clear_skipped();  // the set-aside rows are violated here: try them again
      continue;
    }
    const Outcome added = add_violated(pb, p);
    if (added != Outcome::solved) return added;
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
    const double allowed = tol + settings_.degenerate_tolerance * (std::abs(rhs) + c_.head(n_).cwiseAbs().sum() * xn);
    if (ac.kind == ConstraintKind::equality ? std::abs(slack) > allowed : slack < -allowed) return false;
  }
  return true;
}

inline const QpResult& ActiveSetQp::run(const QpProblem& pb, std::span<const ActiveConstraint> ws, bool warm,
                                        bool same_hessian) noexcept {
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
    case Outcome::solved:
      res.status = QpStatus::solved;
      break;
    case Outcome::infeasible:
      res.status = QpStatus::infeasible;
      break;
    case Outcome::max_iterations:
      res.status = QpStatus::max_iterations;
      break;
    case Outcome::invalid_input:
      res.status = QpStatus::invalid_input;
      break;
    case Outcome::numerical_error:
      res.status = QpStatus::numerical_error;
      break;
  }
  const int n = (pb.n >= 1 && pb.n <= max_vars_) ? pb.n : 0;
  if (outcome == Outcome::invalid_input || n == 0) {
    res.objective = 0.0;
    res.x.setZero();  // never a garbage x; size kept (no allocation on bad input)
    return res;
  }
  if (res.x.size() != n) res.x.resize(n);  // the only possible allocation (n changed)
  res.x = x_.head(n);
  detail::with_fixed_size(
      n, [&](auto N) { detail::product<N()>(pb.H.data(), pb.H.outerStride(), x_.data(), z_.data(), n, n); });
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
