#pragma once
// ActiveSetQp, the working set: constraint normals, adding and dropping active constraints
// (the QR update of J and R), equalities, warm-start sets, infeasibility certificates.
// Part of vfix/solvers/active_set_qp.hpp (header-only): include that.
#include "vfix/solvers/active_set_qp.hpp"

namespace vfix {

namespace detail {
/// √(a² + b²) of a Givens rotation: the plain formula (std::hypot is 10× slower; |a|, |b| ≪
/// 1e150 here), and hypot only where the squares underflow — subnormal entries of H give
/// a² + b² = 0 and the rotation 0/0.
inline double rotation_norm(double a, double b) noexcept {
  const double h = std::sqrt(a * a + b * b);
  return h >= 0x1p-500 ? h : std::hypot(a, b);
}

/// Beyond this many variables a new column of R is made by one Householder reflection: its
/// update of J is two passes over contiguous columns, where the n − q − 1 Givens rotations
/// each wait on the last one's square root (at smaller sizes they take fewer operations).
constexpr int kReflectBeyond = 8;

/// A ← A(I − β uuᵀ) for the rows × m block A (column-major, leading dimension lda); w scratch
/// of `rows`. Out of line, as the blocked kernels (fixed_size.hpp).
[[gnu::noinline]] inline void reflect_columns(double* A, Eigen::Index lda, int rows, const double* u, int m,
                                              double beta, double* w) noexcept {
  // w = Au by Eigen's gemv, whose accumulators stay in registers across the columns.
  const Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>> a(A, rows, m, Eigen::OuterStride<>(lda));
  Eigen::Map<Eigen::VectorXd>(w, rows).noalias() = a * Eigen::Map<const Eigen::VectorXd>(u, m);
  for (int j = 0; j < m; ++j) {
    double* aj = A + j * lda;
    const double s = beta * u[j];
    for (int k = 0; k < rows; ++k) aj[k] -= s * w[k];
  }
}
}  // namespace detail

inline std::uint8_t& ActiveSetQp::flag(const ActiveConstraint& ac) noexcept {
  const auto i = static_cast<std::size_t>(ac.index);
  switch (ac.kind) {
    case ConstraintKind::inequality:
      return flag_ineq_[i];
    case ConstraintKind::equality:
      return flag_eq_[i];
    case ConstraintKind::lower_bound:
      return flag_lb_[i];
    case ConstraintKind::upper_bound:
      return flag_ub_[i];
  }
  return flag_ineq_[i];
}

inline bool ActiveSetQp::valid_entry(const QpProblem& pb, const ActiveConstraint& ac) const noexcept {
  if (ac.index < 0) return false;
  switch (ac.kind) {
    case ConstraintKind::inequality:
      return ac.index < pb.m;  // NaN/Inf in the row: caught by the first pass of iterate()
    case ConstraintKind::equality:
      return ac.index < pb.p;
    case ConstraintKind::lower_bound:
      return ac.index < pb.n && std::isfinite(pb.lb[ac.index]);
    case ConstraintKind::upper_bound:
      return ac.index < pb.n && std::isfinite(pb.ub[ac.index]);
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

inline double ActiveSetQp::slack_at(const QpProblem& pb, const ActiveConstraint& ac, const VecX& x) noexcept {
  // load_normal's d − cᵀx with the same operations: a bound's cᵀx is ±x_k exactly.
  const int n = n_;
  const auto i = ac.index;
  switch (ac.kind) {
    case ConstraintKind::inequality:
      return -pb.b[i] - -detail::packet_order_dot(&pb.A(i, 0), pb.A.outerStride(), x.data(), n);
    case ConstraintKind::equality:
      return pb.f[i] - detail::packet_order_dot(&pb.E(i, 0), pb.E.outerStride(), x.data(), n);
    case ConstraintKind::lower_bound:
      return pb.lb[i] - x[i];
    case ConstraintKind::upper_bound:
      return -pb.ub[i] - -x[i];
  }
  return 0.0;
}

inline void ActiveSetQp::compute_d() noexcept {
  const int n = n_;
  if (unit_var_ >= 0)  // a bound: c = ±e_k, so Jᵀc is a row of J
    d_.head(n) = unit_sign_ * J_.row(unit_var_).head(n).transpose();
  else {  // d_j = J.col(j)·c: contiguous dot products (Eigen's gemv costs more at n ≈ 7)
    detail::with_fixed_size(
        n, [&](auto N) { detail::transposed_product<N()>(J_.data(), J_.outerStride(), c_.data(), d_.data(), n); });
  }
}

inline void ActiveSetQp::compute_step() noexcept {
  const int n = n_, q = q_;
  compute_d();
  if (q < n)
    detail::with_fixed_size(
        n, [&](auto N) { detail::product<N()>(&J_(0, q), J_.outerStride(), &d_[q], z_.data(), n, n - q); });
  else
    z_.head(n).setZero();
  if (q > 0) {
    r_.head(q) = d_.head(q);
    if (q <= detail::kSolvePanel)
      detail::upper_solve(R_.data(), R_.outerStride(), r_.data(), q);
    else
      R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(r_.head(q));
  }
}

inline void ActiveSetQp::add_to_factorization() noexcept {
  const int q = q_;
  if (n_ <= detail::kReflectBeyond || !reflect_tail()) rotate_tail();
  R_.col(q).head(q + 1) = d_.head(q + 1);
  q_ = q + 1;
}

inline bool ActiveSetQp::reflect_tail() noexcept {
  // t = d[q, n) → −sign(t₀)‖t‖e₀ by Q = I − uuᵀ/(‖t‖(‖t‖ + |t₀|)), u = t + sign(t₀)‖t‖e₀
  // (no cancellation in u₀); J ← JQ keeps d = Jᵀc. Tails whose squares underflow are left
  // to the rotations, which take hypot there.
  const int n = n_, q = q_, m = n - q;
  double below = 0.0;
  for (int j = q + 1; j < n; ++j) below += d_[j] * d_[j];
  if (below == 0.0) return true;  // nothing to zero: as the rotations, which skip b = 0
  const double head = d_[q];
  const double norm = std::sqrt(head * head + below);
  if (!(norm >= 0x1p-500)) return false;
  const double sign = head < 0.0 ? -1.0 : 1.0;
  d_[q] = head + sign * norm;
  detail::reflect_columns(&J_(0, q), J_.outerStride(), n, &d_[q], m, 1.0 / (norm * (norm + std::abs(head))),
                          reflection_.data());
  d_[q] = -sign * norm;
  d_.segment(q + 1, m - 1).setZero();
  return true;
}

inline void ActiveSetQp::rotate_tail() noexcept {
  const int n = n_, q = q_;
  for (int j = n - 1; j > q; --j) {
    const double a = d_[j - 1], b = d_[j];
    if (b == 0.0) continue;
    const double h = detail::rotation_norm(a, b);
    const double cs = a / h, sn = b / h;
    d_[j - 1] = h;
    d_[j] = 0.0;
    for (int k = 0; k < n; ++k) {
      const double t1 = J_(k, j - 1), t2 = J_(k, j);
      J_(k, j - 1) = cs * t1 + sn * t2;
      J_(k, j) = -sn * t1 + cs * t2;
    }
  }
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
    const double h = detail::rotation_norm(a, b);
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

inline void ActiveSetQp::record_conflict(const QpProblem& pb, const ActiveConstraint& p, double orientation,
                                         Certificate certificate) noexcept {
  // ≥ form: c_p·orientation = Σ r_j c_j with r_j ≤ 0 for inequalities. Farkas weights
  // y_p = 1, y_j = −r_j (≥ 0); converted to the "row·x ≤ rhs" form of the result: the same
  // weights for inequalities and bounds (their ≤ rows are −c), negated for equalities
  // (whose ≤ row is +c) — and for the added constraint if it was an equality with
  // orientation −1, the two signs cancel.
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
  if (certificate == Certificate::rows_and_bounds) add_box_terms(pb, k);
}

inline void ActiveSetQp::add_box_terms(const QpProblem& pb, int k) noexcept {
  // The residual e of the combination (in w_, from certified_infeasible) is cancelled by the
  // bounds: eⱼ > 0 with weight eⱼ on xⱼ ≤ ubⱼ, eⱼ < 0 with weight −eⱼ on −xⱼ ≤ −lbⱼ; the sum
  // of the right-hand sides grows by max over the box of eᵀx and stays negative. A bound
  // that is infinite on that side cannot enter (its right-hand side would be too): there the
  // certificate rested on the iterates' region, and the conflict keeps the rows alone.
  for (int j = 0; j < n_; ++j) {
    const double e = w_[j];
    if (e == 0.0 || !std::isfinite(e > 0.0 ? pb.ub[j] : pb.lb[j])) continue;
    const ActiveConstraint bound{e > 0.0 ? ConstraintKind::upper_bound : ConstraintKind::lower_bound, j};
    int at = 0;
    while (at < k && result_.conflict[static_cast<std::size_t>(at)] != bound) ++at;
    if (at == k) {
      result_.conflict.push_back(bound);
      result_.conflict_weights[k++] = 0.0;
    }
    result_.conflict_weights[at] += std::abs(e);
  }
}

inline ActiveSetQp::Certificate ActiveSetQp::certified_infeasible(const QpProblem& pb, const ActiveConstraint& p,
                                                                  double rhs, double orientation) noexcept {
  // With y_p = 1, y_j = −σr_j: summing the rows gives eᵀx ≥ G, e = σc_p − Σσr_j c_j (≈ 0),
  // G = σd_p − Σσr_j d_j. The combination proves infeasibility when G exceeds both its own
  // round-off and the most eᵀx can be: over the box where both bounds are finite (every
  // feasible x is in it), else within the region of the iterates (‖x‖∞ ≤ X).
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
  double reach = 0.0;  // the largest eᵀx
  for (int k = 0; k < n; ++k) {
    const double e = w_[k];
    const bool boxed = std::isfinite(pb.lb[k]) && std::isfinite(pb.ub[k]);
    reach += boxed ? std::max(e * pb.lb[k], e * pb.ub[k]) : std::abs(e) * X;
  }
  if (!(G > 100.0 * eps * level && G > reach)) return Certificate::none;
  return G > w_.head(n).cwiseAbs().sum() * X ? Certificate::rows : Certificate::rows_and_bounds;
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
      const Certificate certificate =
          std::abs(s) > tol ? certified_infeasible(pb, ac, rhs, orientation) : Certificate::none;
      if (certificate != Certificate::none) {
        record_conflict(pb, ac, orientation, certificate);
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
  if (detail::packet_order_pays(n)) {
    for (int k = 0; k < q; ++k) w_[k] = slack_at(pb, act_[static_cast<std::size_t>(k)], x0_);
  } else {
    for (int k = 0; k < q; ++k) {
      const double rhs = load_normal(pb, act_[static_cast<std::size_t>(k)]);
      w_[k] = rhs - c_.head(n).dot(x0_.head(n));
    }
  }
  x_.head(n) = x0_.head(n);
  if (q == 0) return;
  if (detail::kEigenPacket == 2 && q <= detail::kSolvePanel)
    detail::upper_transposed_solve(R_.data(), R_.outerStride(), w_.data(), q);
  else
    R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().transpose().solveInPlace(w_.head(q));
  // x += J₁w and u = R⁻¹w by the kernels that run Eigen's order (the same bits) without its
  // dynamic-size dispatch; z_ is scratch until the next step is computed.
  detail::with_fixed_size(
      n, [&](auto N) { detail::product<N()>(J_.data(), J_.outerStride(), w_.data(), z_.data(), n, q); });
  x_.head(n) += z_.head(n);
  u_.head(q) = w_.head(q);
  if (q <= detail::kSolvePanel)
    detail::upper_solve(R_.data(), R_.outerStride(), u_.data(), q);
  else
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

}  // namespace vfix
