// NLopt SLSQP backend (see include/vfix/solvers/nlopt_sqp.hpp). NLopt's C API only.
#include "vfix/solvers/nlopt_sqp.hpp"

#include <nlopt.h>

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace vfix {

namespace {

/// Non-negative least squares min ‖Gλ − y‖, λ ≥ 0 (Lawson & Hanson's active-set method).
VecX nnls(const MatX& G, const VecX& y) {
  const int q = static_cast<int>(G.cols());
  VecX lam = VecX::Zero(q);
  std::vector<bool> in_p(static_cast<std::size_t>(q), false);
  const double tol = 1e-12 * (1.0 + G.cwiseAbs().maxCoeff() * (1.0 + y.cwiseAbs().maxCoeff()));
  auto solve_p = [&](VecX& sol) {
    std::vector<int> idx;
    for (int j = 0; j < q; ++j)
      if (in_p[static_cast<std::size_t>(j)]) idx.push_back(j);
    MatX Gp(G.rows(), static_cast<Eigen::Index>(idx.size()));
    for (std::size_t k = 0; k < idx.size(); ++k) Gp.col(static_cast<Eigen::Index>(k)) = G.col(idx[k]);
    const VecX sp = Gp.colPivHouseholderQr().solve(y);
    sol = VecX::Zero(q);
    for (std::size_t k = 0; k < idx.size(); ++k) sol[idx[k]] = sp[static_cast<Eigen::Index>(k)];
  };
  for (int outer = 0; outer < 3 * q + 10; ++outer) {
    const VecX w = G.transpose() * (y - G * lam);
    int t = -1;
    double best = tol;
    for (int j = 0; j < q; ++j)
      if (!in_p[static_cast<std::size_t>(j)] && w[j] > best) {
        best = w[j];
        t = j;
      }
    if (t < 0) break;
    in_p[static_cast<std::size_t>(t)] = true;
    VecX sol;
    for (int inner = 0; inner < 3 * q + 10; ++inner) {
      solve_p(sol);
      double alpha = 1.0;
      bool clipped = false;
      for (int j = 0; j < q; ++j)
        if (in_p[static_cast<std::size_t>(j)] && sol[j] <= 0.0) {
          clipped = true;
          const double denom = lam[j] - sol[j];
          if (denom > 0.0) alpha = std::min(alpha, lam[j] / denom);
        }
      if (!clipped) break;
      lam += alpha * (sol - lam);
      for (int j = 0; j < q; ++j)
        if (in_p[static_cast<std::size_t>(j)] && lam[j] <= tol) {
          in_p[static_cast<std::size_t>(j)] = false;
          lam[j] = 0.0;
        }
    }
    for (int j = 0; j < q; ++j) lam[j] = in_p[static_cast<std::size_t>(j)] ? std::max(sol[j], 0.0) : 0.0;
  }
  return lam;
}

/// The status of a finished SLSQP run from NLopt's code and our own checks of x.
QpStatus classify(nlopt_result code, bool feasible, bool verified) noexcept {
  switch (code) {
    case NLOPT_SUCCESS:
    case NLOPT_STOPVAL_REACHED:
    case NLOPT_FTOL_REACHED:
    case NLOPT_XTOL_REACHED:
    case NLOPT_ROUNDOFF_LIMITED:
    case NLOPT_FAILURE:
      return verified ? QpStatus::solved : !feasible ? QpStatus::infeasible : QpStatus::numerical_error;
    case NLOPT_MAXEVAL_REACHED:
    case NLOPT_MAXTIME_REACHED:
      return QpStatus::max_iterations;
    case NLOPT_INVALID_ARGS:
      return QpStatus::invalid_input;
    default:
      return QpStatus::numerical_error;  // OUT_OF_MEMORY, FORCED_STOP
  }
}

}  // namespace

struct NloptSqp::Impl {
  NloptSettings settings;
  int max_vars = 0, max_rows = 0, max_norms = 0;
  QpResult result;
  int code = 0;

  // Data of the solve in progress (valid inside solve() only).
  const QpProblem* pb = nullptr;
  std::span<const NormConstraint> norms;
  int n = 0;
  VecX hx;  // scratch H x

  struct NormData {
    Impl* self;
    int j;
  };
  std::vector<NormData> norm_data;

  double norm_scale(const NormConstraint& c) const { return 2.0 * std::max(c.radius, settings.norm_scale_floor); }
  /// Scaled squared form h(x) of norm j (≤ 0 when satisfied for every sense, see below) and,
  /// if grad, its gradient. For greater_equal the sign is flipped so that h ≤ 0 is wanted.
  double norm_value(int j, const double* x, double* grad) const {
    const NormConstraint& c = norms[static_cast<std::size_t>(j)];
    const int k = c.dim;
    Eigen::Map<const VecX> xm(x, n);
    // Written over the k rows in use with plain loops (rows ≥ k of B may hold anything).
    double v[3] = {0.0, 0.0, 0.0}, vv = 0.0;
    for (int i = 0; i < k; ++i) {
      v[i] = c.a[i] + c.B.row(i).head(n).dot(xm);
      vv += v[i] * v[i];
    }
    const double s = norm_scale(c);
    const double sign = c.sense == NormSense::greater_equal ? -1.0 : 1.0;
    if (grad) {
      Eigen::Map<VecX> gm(grad, n);
      gm.setZero();
      for (int i = 0; i < k; ++i) gm += (2.0 * sign * v[i] / s) * c.B.row(i).head(n).transpose();
    }
    return sign * (vv - c.radius * c.radius) / s;
  }

  static double objective(unsigned n, const double* x, double* grad, void* data) {
    auto* self = static_cast<Impl*>(data);
    const QpProblem& pb = *self->pb;
    Eigen::Map<const VecX> xm(x, n);
    self->hx.head(n).noalias() = pb.H.topLeftCorner(n, n) * xm;
    if (grad) Eigen::Map<VecX>(grad, n) = self->hx.head(n) + pb.g.head(n);
    return 0.5 * xm.dot(self->hx.head(n)) + pb.g.head(n).dot(xm);
  }
  static void rows(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
    auto* self = static_cast<Impl*>(data);
    const QpProblem& pb = *self->pb;
    Eigen::Map<const VecX> xm(x, n);
    Eigen::Map<VecX>(result, m) = pb.A.topLeftCorner(m, n) * xm - pb.b.head(m);
    if (grad)  // m×n row-major
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(grad, m, n) =
          pb.A.topLeftCorner(m, n);
  }
  static void equalities(unsigned p, double* result, unsigned n, const double* x, double* grad, void* data) {
    auto* self = static_cast<Impl*>(data);
    const QpProblem& pb = *self->pb;
    Eigen::Map<const VecX> xm(x, n);
    Eigen::Map<VecX>(result, p) = pb.E.topLeftCorner(p, n) * xm - pb.f.head(p);
    if (grad)
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(grad, p, n) =
          pb.E.topLeftCorner(p, n);
  }
  static double norm(unsigned, const double* x, double* grad, void* data) {
    auto* d = static_cast<NormData*>(data);
    return d->self->norm_value(d->j, x, grad);
  }

  bool validate(const QpProblem& p, std::span<const NormConstraint> nc) const {
    const int n = p.n, m = p.m, q = p.p;
    if (n < 1 || n > max_vars || m < 0 || m > max_rows || q < 0 || q > n) return false;
    if (static_cast<int>(nc.size()) > max_norms) return false;
    if (p.H.rows() < n || p.H.cols() < n || p.g.size() < n || p.lb.size() < n || p.ub.size() < n) return false;
    if (m > 0 && (p.A.rows() < m || p.A.cols() < n || p.b.size() < m)) return false;
    if (q > 0 && (p.E.rows() < q || p.E.cols() < n || p.f.size() < q)) return false;
    if (!p.H.topLeftCorner(n, n).allFinite() || !p.g.head(n).allFinite()) return false;
    if (m > 0 && (!p.A.topLeftCorner(m, n).allFinite() || !p.b.head(m).allFinite())) return false;
    if (q > 0 && (!p.E.topLeftCorner(q, n).allFinite() || !p.f.head(q).allFinite())) return false;
    const double inf = std::numeric_limits<double>::infinity();
    for (int k = 0; k < n; ++k) {
      const double lo = p.lb[k], hi = p.ub[k];
      if (std::isnan(lo) || std::isnan(hi) || lo == inf || hi == -inf || lo > hi) return false;
    }
    for (const NormConstraint& c : nc) {
      if (c.dim < 1 || c.dim > 3 || c.B.cols() < n || !(c.radius >= 0.0) || !std::isfinite(c.radius)) return false;
      for (int i = 0; i < c.dim; ++i)
        if (!std::isfinite(c.a[i]) || !c.B.row(i).head(n).allFinite()) return false;
    }
    return true;
  }

  /// Worst violation at x over all constraints, and fills `violated` (if given).
  double violation(const VecX& x, std::vector<ActiveConstraint>* violated, double tol) const {
    const QpProblem& p = *pb;
    double worst = 0.0;
    auto note = [&](double v, ConstraintKind kind, int index) {
      worst = std::max(worst, v);
      if (violated && v > tol) violated->push_back({kind, index});
    };
    for (int i = 0; i < p.m; ++i) note(p.A.row(i).head(n).dot(x) - p.b[i], ConstraintKind::inequality, i);
    for (int i = 0; i < p.p; ++i) note(std::abs(p.E.row(i).head(n).dot(x) - p.f[i]), ConstraintKind::equality, i);
    for (int k = 0; k < n; ++k) {
      note(p.lb[k] - x[k], ConstraintKind::lower_bound, k);
      note(x[k] - p.ub[k], ConstraintKind::upper_bound, k);
    }
    for (int j = 0; j < static_cast<int>(norms.size()); ++j) {
      double h = norm_value(j, x.data(), nullptr);
      if (norms[static_cast<std::size_t>(j)].sense == NormSense::equal) h = std::abs(h);
      note(h, ConstraintKind::inequality, p.m + j);
    }
    return worst;
  }

  /// Active constraints at x and least-squares multipliers (signs of ActiveSetQp).
  /// Bounds, objective, rows, norms and stopping rules of the solve in progress.
  void configure(nlopt_opt opt, std::vector<double>& lo, std::vector<double>& hi) {
    const int m = pb->m, p = pb->p;
    const NloptSettings& st = settings;
    nlopt_set_lower_bounds(opt, lo.data());
    nlopt_set_upper_bounds(opt, hi.data());
    nlopt_set_min_objective(opt, &Impl::objective, this);
    std::vector<double> row_tol(static_cast<std::size_t>(std::max(m, p)), st.constraint_tolerance);
    if (m > 0) nlopt_add_inequality_mconstraint(opt, static_cast<unsigned>(m), &Impl::rows, this, row_tol.data());
    if (p > 0) nlopt_add_equality_mconstraint(opt, static_cast<unsigned>(p), &Impl::equalities, this, row_tol.data());
    norm_data.clear();
    norm_data.reserve(norms.size());
    for (int j = 0; j < static_cast<int>(norms.size()); ++j) norm_data.push_back({this, j});
    for (int j = 0; j < static_cast<int>(norms.size()); ++j) {
      void* data = &norm_data[static_cast<std::size_t>(j)];
      if (norms[static_cast<std::size_t>(j)].sense == NormSense::equal)
        nlopt_add_equality_constraint(opt, &Impl::norm, data, st.constraint_tolerance);
      else
        nlopt_add_inequality_constraint(opt, &Impl::norm, data, st.constraint_tolerance);
    }
    nlopt_set_maxeval(opt, st.max_evaluations);
    if (st.max_time_s > 0.0) nlopt_set_maxtime(opt, st.max_time_s);
    nlopt_set_xtol_rel(opt, st.xtol_rel);
    nlopt_set_ftol_rel(opt, st.ftol_rel);
    if (st.ftol_abs > 0.0) nlopt_set_ftol_abs(opt, st.ftol_abs);
  }

  void fill_active(const VecX& x) {
    const QpProblem& p = *pb;
    const double tol = settings.feasibility_tolerance;
    result.active.clear();
    std::vector<VecX> normals;  // ≤-form gradient of each active constraint
    for (int i = 0; i < p.p; ++i) {
      result.active.push_back({ConstraintKind::equality, i});
      normals.emplace_back(p.E.row(i).head(n).transpose());
    }
    for (int i = 0; i < p.m; ++i)
      if (p.A.row(i).head(n).dot(x) - p.b[i] >= -tol) {
        result.active.push_back({ConstraintKind::inequality, i});
        normals.emplace_back(p.A.row(i).head(n).transpose());
      }
    for (int k = 0; k < n; ++k) {
      if (x[k] - p.lb[k] <= tol) {
        result.active.push_back({ConstraintKind::lower_bound, k});
        normals.emplace_back(VecX::Unit(n, k));  // sign applied via the convention (−μ⁻)
      }
      if (p.ub[k] - x[k] <= tol) {
        result.active.push_back({ConstraintKind::upper_bound, k});
        normals.emplace_back(VecX::Unit(n, k));
      }
    }
    for (int j = 0; j < static_cast<int>(norms.size()); ++j) {
      const NormConstraint& c = norms[static_cast<std::size_t>(j)];
      const double h = norm_value(j, x.data(), nullptr);
      const bool active = c.sense == NormSense::equal ? true : h >= -tol;
      if (!active) continue;
      // Gradient of ‖v‖ (≤ sense; flipped for ≥): Bᵀv/‖v‖.
      VecX grad = VecX::Zero(n);
      double vv = 0.0;
      for (int i = 0; i < c.dim; ++i) {
        const double vi = c.a[i] + c.B.row(i).head(n).dot(x);
        vv += vi * vi;
        grad += vi * c.B.row(i).head(n).transpose();
      }
      grad /= std::max(std::sqrt(vv), 1e-300);
      if (c.sense == NormSense::greater_equal) grad = -grad;
      result.active.push_back({ConstraintKind::inequality, p.m + j});
      normals.push_back(grad);
    }
    const int q = static_cast<int>(normals.size());
    result.multipliers = VecX::Zero(std::max(q, 1));
    if (q == 0) {
      const double g0 = (p.H.topLeftCorner(n, n) * x + p.g.head(n)).cwiseAbs().maxCoeff();
      stationarity = g0 / (1.0 + p.g.head(n).cwiseAbs().maxCoeff());
      min_multiplier = 0.0;
      return;
    }
    MatX G(n, q);
    for (int k = 0; k < q; ++k) {
      G.col(k) = normals[static_cast<std::size_t>(k)];
      if (result.active[static_cast<std::size_t>(k)].kind == ConstraintKind::lower_bound) G.col(k) = -G.col(k);
    }
    const VecX rhs = -(p.H.topLeftCorner(n, n) * x + p.g.head(n));
    // Multipliers ≥ 0 except for equalities (and sphere-surface norms), which get a ± pair.
    std::vector<int> free_cols;
    for (int k = 0; k < q; ++k) {
      const ActiveConstraint& ac = result.active[static_cast<std::size_t>(k)];
      const bool is_free = ac.kind == ConstraintKind::equality ||
                           (ac.kind == ConstraintKind::inequality && ac.index >= p.m &&
                            norms[static_cast<std::size_t>(ac.index - p.m)].sense == NormSense::equal);
      if (is_free) free_cols.push_back(k);
    }
    const int nf = static_cast<int>(free_cols.size());
    MatX Gs(n, q + nf);
    Gs.leftCols(q) = G;
    for (int k = 0; k < nf; ++k) Gs.col(q + k) = -G.col(free_cols[static_cast<std::size_t>(k)]);
    const VecX lam_s = nnls(Gs, rhs);
    VecX lam = lam_s.head(q);
    for (int k = 0; k < nf; ++k) lam[free_cols[static_cast<std::size_t>(k)]] -= lam_s[q + k];
    result.multipliers.head(q) = lam;
    const double scale = 1.0 + rhs.cwiseAbs().maxCoeff() + p.g.head(n).cwiseAbs().maxCoeff();
    stationarity = (G * lam - rhs).cwiseAbs().maxCoeff() / scale;
    min_multiplier = 0.0;  // by construction
  }
  double stationarity = 0.0, min_multiplier = 0.0;
  bool kkt_ok() const { return stationarity <= settings.kkt_tolerance && min_multiplier >= -settings.kkt_tolerance; }
};

NloptSqp::NloptSqp(int max_vars, int max_rows, int max_norms, NloptSettings settings)
    : impl_(std::make_unique<Impl>()) {
  if (max_vars < 1) throw std::invalid_argument("NloptSqp: max_vars must be >= 1, got " + std::to_string(max_vars));
  if (max_rows < 0) throw std::invalid_argument("NloptSqp: max_rows must be >= 0, got " + std::to_string(max_rows));
  if (max_norms < 0) throw std::invalid_argument("NloptSqp: max_norms must be >= 0, got " + std::to_string(max_norms));
  if (settings.max_evaluations < 1)
    throw std::invalid_argument("NloptSettings.max_evaluations: expected >= 1, got " +
                                std::to_string(settings.max_evaluations));
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v))
      throw std::invalid_argument(std::string("NloptSettings.") + name + ": expected a finite value > 0, got " +
                                  std::to_string(v));
  };
  positive(settings.constraint_tolerance, "constraint_tolerance");
  positive(settings.feasibility_tolerance, "feasibility_tolerance");
  positive(settings.norm_scale_floor, "norm_scale_floor");
  positive(settings.kkt_tolerance, "kkt_tolerance");
  if (!(settings.xtol_rel >= 0.0) || !(settings.ftol_rel >= 0.0) || !(settings.ftol_abs >= 0.0))
    throw std::invalid_argument("NloptSettings: xtol_rel, ftol_rel and ftol_abs must be >= 0");
  impl_->settings = settings;
  impl_->max_vars = max_vars;
  impl_->max_rows = max_rows;
  impl_->max_norms = max_norms;
  impl_->hx = VecX::Zero(max_vars);
  impl_->result.x = VecX::Zero(max_vars);
  impl_->result.multipliers = VecX::Zero(max_vars);
  impl_->result.conflict_weights = VecX::Zero(1);
}

NloptSqp::~NloptSqp() = default;
NloptSqp::NloptSqp(NloptSqp&&) noexcept = default;
NloptSqp& NloptSqp::operator=(NloptSqp&&) noexcept = default;

const QpResult& NloptSqp::result() const noexcept { return impl_->result; }
const NloptSettings& NloptSqp::settings() const noexcept { return impl_->settings; }
int NloptSqp::last_return_code() const noexcept { return impl_->code; }

const QpResult& NloptSqp::solve(const QpProblem& problem, std::span<const NormConstraint> norms,
                                const VecX* x0) noexcept {
  Impl& s = *impl_;
  QpResult& res = s.result;
  res.active.clear();
  res.conflict.clear();
  res.iterations = 0;
  res.objective = 0.0;
  s.code = 0;
  try {
    if (!s.validate(problem, norms) || (x0 && (x0->size() != problem.n || !x0->allFinite()))) {
      res.status = QpStatus::invalid_input;
      res.x.setZero();
      return res;
    }
    const int n = problem.n;
    s.pb = &problem;
    s.norms = norms;
    s.n = n;
    const NloptSettings& st = s.settings;

    nlopt_opt opt = nlopt_create(NLOPT_LD_SLSQP, static_cast<unsigned>(n));
    if (!opt) {
      res.status = QpStatus::numerical_error;
      return res;
    }
    struct Guard {
      nlopt_opt o;
      ~Guard() { nlopt_destroy(o); }
    } guard{opt};

    std::vector<double> lo(problem.lb.data(), problem.lb.data() + n);
    std::vector<double> hi(problem.ub.data(), problem.ub.data() + n);
    s.configure(opt, lo, hi);

    VecX x = x0 ? *x0 : VecX::Zero(n);
    for (int k = 0; k < n; ++k)
      x[k] = std::clamp(x[k], lo[static_cast<std::size_t>(k)], hi[static_cast<std::size_t>(k)]);
    double fmin = 0.0;
    const nlopt_result code = nlopt_optimize(opt, x.data(), &fmin);
    s.code = static_cast<int>(code);
    res.iterations = nlopt_get_numevals(opt);
    res.x = x;
    res.objective = Impl::objective(static_cast<unsigned>(n), x.data(), nullptr, &s);

    const bool finite = x.allFinite() && std::isfinite(res.objective);
    const double worst = finite ? s.violation(x, nullptr, 0.0) : std::numeric_limits<double>::infinity();
    const bool feasible = worst <= st.feasibility_tolerance;
    // A feasible x counts as solved only when the KKT conditions check out (SLSQP may stop
    // early on XTOL, or report ROUNDOFF_LIMITED at an optimum).
    const bool verified = finite && feasible && (s.fill_active(x), s.kkt_ok());
    res.status = classify(code, feasible, verified);
    if (!finite && res.status != QpStatus::invalid_input) res.status = QpStatus::numerical_error;
    if (res.status == QpStatus::infeasible) {
      s.violation(x, &res.conflict, st.feasibility_tolerance);
      res.conflict_weights = VecX::Zero(std::max<Eigen::Index>(1, static_cast<Eigen::Index>(res.conflict.size())));
    }
    if (res.status != QpStatus::solved) res.active.clear();
    s.pb = nullptr;
    return res;
  } catch (...) {  // bad_alloc from NLopt's or our buffers: a status, never an exception
    s.pb = nullptr;
    res.status = QpStatus::numerical_error;
    return res;
  }
}

}  // namespace vfix
