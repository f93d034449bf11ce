#pragma once
// Shared helpers of the solver tests: seeded random QPs shaped like the hard cases
// (duplicated, scaled and nearly parallel rows, degenerate vertices, equalities,
// semidefinite H), and an independent KKT checker that looks only at the problem and the
// returned x and multipliers.
#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "vfix/solvers/qp_problem.hpp"
#include "vfix/solvers/qp_result.hpp"

namespace vfix::test {

struct RandomQpOptions {
  int min_vars = 2, max_vars = 20;
  int min_rows = 0, max_rows = 400;
  bool equalities = true;
  bool semidefinite = true;
};

/// Fills `pb` (reserved for max_vars/max_rows/max_eq) with a feasible random QP: x0 drawn
/// first, b = A x0 + slack (slack ≥ 0, often 0), f = E x0, lb ≤ x0 ≤ ub.
/// Returns a short description of the kind of case for failure messages.
inline std::string random_feasible_qp(std::mt19937_64& rng, QpProblem& pb, const RandomQpOptions& opt = {}) {
  std::uniform_int_distribution<int> nd(opt.min_vars, std::min(opt.max_vars, pb.max_vars()));
  std::uniform_int_distribution<int> md(opt.min_rows, std::min(opt.max_rows, pb.max_rows()));
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const double inf = std::numeric_limits<double>::infinity();
  const int n = nd(rng);
  const int m = md(rng);
  pb.n = n;
  pb.m = 0;
  std::string kind;

  // Hessian: MᵀM (+ δI): full rank, or rank-deficient (semidefinite).
  const bool semidef = opt.semidefinite && U(rng) < 0.25;
  const int rank = semidef ? std::uniform_int_distribution<int>(0, n - 1)(rng) : n + 2;
  MatX M(rank, n);
  for (int i = 0; i < rank; ++i)
    for (int j = 0; j < n; ++j) M(i, j) = N(rng);
  pb.H.setZero();
  pb.H.topLeftCorner(n, n) = M.transpose() * M;
  if (!semidef) pb.H.topLeftCorner(n, n).diagonal().array() += 0.01 + U(rng);
  kind += semidef ? "semidefinite(rank " + std::to_string(rank) + ")" : "definite";
  const double gscale = std::pow(10.0, 2.0 * U(rng));  // 1…100: pushes the optimum out
  for (int j = 0; j < n; ++j) pb.g[j] = gscale * N(rng);

  VecX x0(n);
  for (int j = 0; j < n; ++j) x0[j] = N(rng);

  // Bounds: always for a semidefinite H (bounded problem), else sometimes.
  pb.lb.setConstant(-inf);
  pb.ub.setConstant(inf);
  if (semidef || U(rng) < 0.5) {
    for (int j = 0; j < n; ++j) {
      if (semidef || U(rng) < 0.7) pb.lb[j] = x0[j] - (U(rng) < 0.2 ? 0.0 : 2.0 * U(rng));
      if (semidef || U(rng) < 0.7) pb.ub[j] = x0[j] + (U(rng) < 0.2 ? 0.0 : 2.0 * U(rng));
    }
    kind += " bounds";
  }

  // Rows: fresh, duplicated, scaled, nearly parallel; slack zero for a share of them
  // (degenerate vertex at x0 when more than n are tight).
  const double tight_share = U(rng) < 0.3 ? 0.8 : 0.2;
  for (int i = 0; i < m; ++i) {
    const double pick = U(rng);
    VecX a(n);
    double slack = U(rng) < tight_share ? 0.0 : U(rng);
    if (i > 0 && pick < 0.1) {  // exact duplicate
      const int k = std::uniform_int_distribution<int>(0, i - 1)(rng);
      a = pb.A.row(k).head(n).transpose();
      slack = pb.b[k] - a.dot(x0);
    } else if (i > 0 && pick < 0.15) {  // scaled copy
      const int k = std::uniform_int_distribution<int>(0, i - 1)(rng);
      const double sc = 0.1 + 5.0 * U(rng);
      a = sc * pb.A.row(k).head(n).transpose();
      slack = sc * (pb.b[k] - pb.A.row(k).head(n).dot(x0));
    } else if (i > 0 && pick < 0.25) {  // nearly parallel
      const int k = std::uniform_int_distribution<int>(0, i - 1)(rng);
      a = pb.A.row(k).head(n).transpose();
      for (int j = 0; j < n; ++j) a[j] += 1e-7 * N(rng);
    } else {
      for (int j = 0; j < n; ++j) a[j] = N(rng);
    }
    pb.add_row(a.transpose(), a.dot(x0) + std::max(slack, 0.0));
  }
  if (m > 0) kind += " rows " + std::to_string(m);

  pb.p = 0;
  if (opt.equalities && pb.max_eq() > 0 && U(rng) < 0.3) {
    const int p = std::uniform_int_distribution<int>(1, std::min(pb.max_eq(), n - 1))(rng);
    for (int i = 0; i < p; ++i) {
      for (int j = 0; j < n; ++j) pb.E(i, j) = N(rng);
      if (i > 0 && U(rng) < 0.2) pb.E.row(i).head(n) = 2.0 * pb.E.row(i - 1).head(n);  // redundant
      pb.f[i] = pb.E.row(i).head(n).dot(x0);
    }
    pb.p = p;
    kind += " eq " + std::to_string(p);
  }
  return "n " + std::to_string(n) + " " + kind;
}

struct KktReport {
  double primal = 0.0;           ///< worst constraint violation, relative
  double dual = 0.0;             ///< most negative inequality/bound multiplier, relative
  double stationarity = 0.0;     ///< ‖Hx + g + Σ…‖∞, relative
  double complementarity = 0.0;  ///< max |multiplier · slack|, relative
  double worst() const { return std::max({primal, dual, stationarity, complementarity}); }
  std::string str() const {
    return "primal " + std::to_string(primal) + " dual " + std::to_string(dual) + " stat " +
           std::to_string(stationarity) + " compl " + std::to_string(complementarity);
  }
};

/// KKT residuals of (x, multipliers on `active`) with the sign convention of ActiveSetQp:
/// Hx + g + Σ λᵢaᵢ + Σ νⱼEⱼᵀ + Σ μₖ⁺eₖ − Σ μₖ⁻eₖ = 0. Relative to the sizes of the terms.
inline KktReport check_kkt(const QpProblem& pb, const QpResult& r) {
  const int n = pb.n;
  KktReport k;
  const VecX x = r.x.head(n);
  VecX grad = pb.H.topLeftCorner(n, n) * x + pb.g.head(n);
  double scale = 1.0 + pb.g.head(n).cwiseAbs().maxCoeff() + (pb.H.topLeftCorner(n, n) * x).cwiseAbs().maxCoeff();
  const double xs = 1.0 + x.cwiseAbs().maxCoeff();
  // primal
  for (int i = 0; i < pb.m; ++i) {
    const double v = pb.A.row(i).head(n).dot(x) - pb.b[i];
    const double s = 1.0 + std::abs(pb.b[i]) + pb.A.row(i).head(n).cwiseAbs().maxCoeff() * xs;
    k.primal = std::max(k.primal, v / s);
  }
  for (int i = 0; i < pb.p; ++i) {
    const double v = std::abs(pb.E.row(i).head(n).dot(x) - pb.f[i]);
    const double s = 1.0 + std::abs(pb.f[i]) + pb.E.row(i).head(n).cwiseAbs().maxCoeff() * xs;
    k.primal = std::max(k.primal, v / s);
  }
  for (int j = 0; j < n; ++j) {
    k.primal = std::max(k.primal, (pb.lb[j] - x[j]) / xs);
    k.primal = std::max(k.primal, (x[j] - pb.ub[j]) / xs);
  }
  // dual, stationarity, complementarity
  double lam_max = 0.0;
  for (std::size_t e = 0; e < r.active.size(); ++e) lam_max = std::max(lam_max, std::abs(r.multipliers[e]));
  for (std::size_t e = 0; e < r.active.size(); ++e) {
    const ActiveConstraint& a = r.active[e];
    const double lam = r.multipliers[static_cast<Eigen::Index>(e)];
    double slack = 0.0, rownorm = 1.0;
    switch (a.kind) {
      case ConstraintKind::inequality:
        grad += lam * pb.A.row(a.index).head(n).transpose();
        rownorm = pb.A.row(a.index).head(n).cwiseAbs().maxCoeff();
        slack = pb.b[a.index] - pb.A.row(a.index).head(n).dot(x);
        break;
      case ConstraintKind::equality:
        grad += lam * pb.E.row(a.index).head(n).transpose();
        rownorm = pb.E.row(a.index).head(n).cwiseAbs().maxCoeff();
        break;
      case ConstraintKind::upper_bound:
        grad[a.index] += lam;
        slack = pb.ub[a.index] - x[a.index];
        break;
      case ConstraintKind::lower_bound:
        grad[a.index] -= lam;
        slack = x[a.index] - pb.lb[a.index];
        break;
    }
    scale = std::max(scale, 1.0 + std::abs(lam) * rownorm);
    if (a.kind != ConstraintKind::equality) {
      k.dual = std::max(k.dual, -lam / (1.0 + lam_max));
      k.complementarity = std::max(k.complementarity, std::abs(lam * slack) / ((1.0 + lam_max) * xs * (1.0 + rownorm)));
    }
  }
  k.stationarity = grad.cwiseAbs().maxCoeff() / scale;
  return k;
}

/// Checks a Farkas certificate in the convention of QpResult::conflict_weights. Returns the
/// relative residual ‖Σ w·row‖∞ / Σ|w|‖row‖ (should be ~0) and sets `gap` to
/// Σ w·rhs / Σ|w|(|rhs| + ‖row‖) (should be < 0), `signs_ok` to whether w ≥ 0 off equalities.
inline double check_farkas(const QpProblem& pb, const QpResult& r, double& gap, bool& signs_ok) {
  const int n = pb.n;
  VecX sum = VecX::Zero(n);
  double rhs = 0.0, scale = 0.0, rscale = 0.0;
  signs_ok = !r.conflict.empty();
  for (std::size_t e = 0; e < r.conflict.size(); ++e) {
    const ActiveConstraint& a = r.conflict[e];
    const double w = r.conflict_weights[static_cast<Eigen::Index>(e)];
    VecX row = VecX::Zero(n);
    double beta = 0.0;
    switch (a.kind) {
      case ConstraintKind::inequality:
        row = pb.A.row(a.index).head(n).transpose();
        beta = pb.b[a.index];
        break;
      case ConstraintKind::equality:
        row = pb.E.row(a.index).head(n).transpose();
        beta = pb.f[a.index];
        break;
      case ConstraintKind::upper_bound:
        row[a.index] = 1.0;
        beta = pb.ub[a.index];
        break;
      case ConstraintKind::lower_bound:
        row[a.index] = -1.0;
        beta = -pb.lb[a.index];
        break;
    }
    if (a.kind != ConstraintKind::equality && w < 0.0) signs_ok = false;
    sum += w * row;
    rhs += w * beta;
    scale += std::abs(w) * row.cwiseAbs().maxCoeff();
    rscale += std::abs(w) * (std::abs(beta) + row.cwiseAbs().maxCoeff());
  }
  gap = rhs / std::max(rscale, 1e-300);
  return sum.cwiseAbs().maxCoeff() / std::max(scale, 1e-300);
}

}  // namespace vfix::test

namespace vfix::test {

/// Plants an infeasible subsystem into a feasible random QP (rows appended to A, or
/// equalities/bounds changed). Kinds: 0 opposite parallel rows, 1 a simplex of k+1 rows
/// feasible k at a time but not together, 2 a row against a bound, 3 inconsistent
/// equalities, 4 an equality against rows. Returns a description; `planted_first` receives
/// the index of the first planted row (or −1 for kind 3).
inline std::string plant_infeasibility(std::mt19937_64& rng, QpProblem& pb, int kind, int& planted_first) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const int n = pb.n;
  const double gap = std::pow(10.0, -4.0 * U(rng));  // 1e-4 … 1: how far from feasible
  planted_first = pb.m;
  VecX x0 = VecX::Zero(n);  // a reference point: rows are written relative to it
  auto random_row = [&] {
    VecX a(n);
    for (int j = 0; j < n; ++j) a[j] = N(rng);
    return a;
  };
  switch (kind) {
    case 0: {
      const VecX a = random_row();
      const double beta = N(rng);
      pb.add_row(a.transpose(), beta);
      pb.add_row(-a.transpose(), -beta - gap);
      return "opposite rows, gap " + std::to_string(gap);
    }
    case 1: {
      const int k = std::uniform_int_distribution<int>(2, n)(rng);
      VecX last = VecX::Zero(n);
      double beta_sum = 0.0;
      for (int i = 0; i < k; ++i) {
        const VecX a = random_row();
        const double w = 0.2 + U(rng), beta = N(rng);
        pb.add_row(a.transpose(), beta);
        last -= w * a;
        beta_sum += w * beta;
      }
      pb.add_row(last.transpose(), -beta_sum - gap);  // Σ w a + last = 0, Σ w β + β_last < 0
      return "simplex of " + std::to_string(k + 1) + " rows, gap " + std::to_string(gap);
    }
    case 2: {
      const int j = std::uniform_int_distribution<int>(0, n - 1)(rng);
      if (!std::isfinite(pb.ub[j])) pb.ub[j] = N(rng);
      if (pb.lb[j] > pb.ub[j]) pb.lb[j] = pb.ub[j] - 1.0;
      VecX a = VecX::Zero(n);
      a[j] = -1.0;
      pb.add_row(a.transpose(), -pb.ub[j] - gap);  // x_j ≥ ub_j + gap
      return "row against the upper bound of x" + std::to_string(j);
    }
    case 3: {
      if (pb.max_eq() < 2) return plant_infeasibility(rng, pb, 0, planted_first);
      const int p = std::max(pb.p, 1);
      if (pb.p == 0) {
        pb.E.row(0).head(n) = random_row().transpose();
        pb.f[0] = 0.0;
      }
      const int dst = std::min(p, pb.max_eq() - 1);
      const int src = std::uniform_int_distribution<int>(0, dst - 1)(rng);
      const double alpha = 0.5 + U(rng);
      pb.E.row(dst).head(n) = alpha * pb.E.row(src).head(n);
      pb.f[dst] = alpha * pb.f[src] + gap;
      pb.p = dst + 1;
      planted_first = -1;
      return "inconsistent equalities, gap " + std::to_string(gap);
    }
    default: {
      if (pb.max_eq() < 1 || pb.p >= pb.max_eq()) return plant_infeasibility(rng, pb, 1, planted_first);
      const VecX a = random_row();
      const double beta = N(rng);
      pb.E.row(pb.p).head(n) = a.transpose();
      pb.f[pb.p] = beta + gap;  // aᵀx = β + gap against aᵀx ≤ β
      ++pb.p;
      pb.add_row(a.transpose(), beta);
      (void)x0;
      return "equality against a row, gap " + std::to_string(gap);
    }
  }
}

}  // namespace vfix::test
