// ActiveSetQp on the degenerate Hessians the long property run found: entries of H in the
// subnormal range (the Givens rotations' a² + b² underflowed to 0), and box QPs whose H is
// semidefinite to round-off (the proximal refinement crept along the flat direction until
// its passes ran out), definite Hessians too ill-conditioned for the definiteness test (the
// passes crept along their small eigenvalues), and a row whose near-zero entries tie it to
// the bounds. Oracles: the KKT conditions, the same QP with the tiny entries set to zero,
// NLopt's SLSQP on the same QP, and the box's closed-form reach of a single row.
#include <catch2/catch.hpp>

#include <Eigen/QR>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "solvers/qp_testing.hpp"
#include "support/seed.hpp"
#include "vfix/solvers/active_set_qp.hpp"
#include "vfix/solvers/nlopt_sqp.hpp"
#include "vfix/solvers/qp_json.hpp"

using namespace vfix;

namespace {

constexpr double kKktTol = 1e-8;
constexpr double kInf = std::numeric_limits<double>::infinity();

QpProblem dumped(const std::string& name) {
  return read_qp_json(std::string(VFIX_SOURCE_DIR) + "/tests/data/qp/" + name);
}

/// The problem with every entry of H below `below` in magnitude set to zero.
QpProblem flushed(QpProblem pb, double below) {
  for (int j = 0; j < pb.n; ++j)
    for (int i = 0; i < pb.n; ++i)
      if (std::abs(pb.H(i, j)) < below) pb.H(i, j) = 0.0;
  return pb;
}

void require_solved_like(const QpProblem& pb, const QpProblem& oracle_pb) {
  ActiveSetQp qp(pb.n, std::max(pb.m, 1), pb.p), oracle(pb.n, std::max(pb.m, 1), pb.p);
  const QpResult& r = qp.solve(pb);
  INFO(test::check_kkt(pb, r).str());
  REQUIRE(r.status == QpStatus::solved);
  CHECK(test::check_kkt(pb, r).worst() < kKktTol);
  const QpResult& o = oracle.solve(oracle_pb);
  REQUIRE(o.status == QpStatus::solved);
  CHECK(std::abs(r.objective - o.objective) <= 1e-9 * std::abs(o.objective));
}

/// The least value of row i of A over the box (closed form).
double least_over_box(const QpProblem& pb, int i) {
  double least = 0.0;
  for (int j = 0; j < pb.n; ++j) least += std::min(pb.A(i, j) * pb.lb[j], pb.A(i, j) * pb.ub[j]);
  return least;
}

/// The conflict's rows summed with their weights: sᵀx ≤ β. It proves a boxed problem
/// infeasible when even the least sᵀx over the box exceeds β (exact, whatever s's round-off).
bool proves_infeasible_in_box(const QpProblem& pb, const QpResult& r) {
  VecX s = VecX::Zero(pb.n);
  double beta = 0.0;
  for (std::size_t e = 0; e < r.conflict.size(); ++e) {
    const ActiveConstraint& a = r.conflict[e];
    const double w = r.conflict_weights[static_cast<Eigen::Index>(e)];
    if (w < 0.0) return false;
    if (a.kind == ConstraintKind::inequality) {
      s += w * pb.A.row(a.index).head(pb.n).transpose();
      beta += w * pb.b[a.index];
    } else if (a.kind == ConstraintKind::upper_bound) {
      s[a.index] += w;
      beta += w * pb.ub[a.index];
    } else if (a.kind == ConstraintKind::lower_bound) {
      s[a.index] -= w;
      beta -= w * pb.lb[a.index];
    } else {
      return false;  // no equalities in these problems
    }
  }
  double least = 0.0;
  for (int j = 0; j < pb.n; ++j) least += std::min(s[j] * pb.lb[j], s[j] * pb.ub[j]);
  return least > beta;
}

void require_certified_infeasible(const QpProblem& pb) {
  ActiveSetQp qp(pb.n, std::max(pb.m, 1), pb.p);
  const QpResult& r = qp.solve(pb);
  REQUIRE(r.status == QpStatus::infeasible);
  CHECK(proves_infeasible_in_box(pb, r));
}

}  // namespace

TEST_CASE("active set: subnormal Hessian entries (property case 19087)", "[regression]") {
  const QpProblem pb = dumped("subnormal_hessian_case19087.json");
  REQUIRE(std::abs(pb.H(4, 0)) < 1e-300);  // the dump still holds the subnormal entries
  require_solved_like(pb, flushed(pb, 1e-300));
}

TEST_CASE("active set: seeded random QPs with subnormal Hessian entries", "[regression]") {
  // Definite H = MᵀM + δI with a few off-diagonal pairs replaced by ±1e-305…1e-320, a box:
  // the answer must be that of the same QP with those entries zero.
  std::mt19937_64 rng(test::seed());
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int c = 0; c < test::count(200); ++c) {
    const int n = 2 + static_cast<int>(U(rng) * 7);
    QpProblem pb(n, 0);
    MatX M(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) M(i, j) = (U(rng) < 0.5 ? 0.0 : N(rng));
    pb.H = M.transpose() * M;
    pb.H.diagonal().array() += 1e-3 + U(rng);
    for (int k = 0; k < n; ++k) {
      const int i = static_cast<int>(U(rng) * n), j = static_cast<int>(U(rng) * n);
      if (i == j) continue;
      // Moving |Hᵢⱼ| onto both diagonal entries adds the semidefinite [e −e; −e e]: H stays definite.
      const double e = std::abs(pb.H(i, j));
      pb.H(i, i) += e;
      pb.H(j, j) += e;
      pb.H(i, j) = pb.H(j, i) = (U(rng) < 0.5 ? -1.0 : 1.0) * std::pow(10.0, -305.0 - 15.0 * U(rng));
    }
    for (int j = 0; j < n; ++j) {
      pb.g[j] = N(rng);
      pb.lb[j] = -0.1 - U(rng);
      pb.ub[j] = 0.1 + U(rng);
    }
    INFO("case " << c << ", n " << n);
    require_solved_like(pb, flushed(pb, 1e-300));
  }
}

TEST_CASE("active set: a box QP with a semidefinite Hessian (property case 7523)", "[regression]") {
  const QpProblem pb = dumped("semidefinite_box_case7523.json");
  ActiveSetQp qp(pb.n, 1);
  const QpResult& r = qp.solve(pb);
  INFO(test::check_kkt(pb, r).str());
  REQUIRE(r.status == QpStatus::solved);
  CHECK(qp.regularized());
  CHECK(test::check_kkt(pb, r).worst() < kKktTol);
}

TEST_CASE("active set: seeded random box QPs with a rank-deficient Hessian of large scale", "[regression]") {
  // H = JᵀWJ with J of rank n − 1 (more joints than task rows) and weights 1e3…1e5, a small
  // box, as in the cycle without damping: the flat direction of H runs to the box's corner.
  std::mt19937_64 rng(test::seed());
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int c = 0; c < test::count(200); ++c) {
    const int n = 3 + static_cast<int>(U(rng) * 6);
    QpProblem pb(n, 0);
    MatX J(n - 1, n);
    for (int i = 0; i < n - 1; ++i)
      for (int j = 0; j < n; ++j) J(i, j) = N(rng);
    const double w = std::pow(10.0, 3.0 + 2.0 * U(rng));
    pb.H = w * J.transpose() * J;
    // g mostly in the range of H (the task's pull), with a part of 1e-8 along the flat
    // direction: the passes move x along it by ~1e-8/ρ per pass, far short of the box.
    VecX pull(n - 1);
    for (int i = 0; i < n - 1; ++i) pull[i] = 1e-6 * w * N(rng);
    pb.g.head(n) = J.transpose() * pull;
    for (int j = 0; j < n; ++j) {
      pb.g[j] += 1e-8 * N(rng);
      pb.lb[j] = -2e-3 * (1.0 + U(rng));
      pb.ub[j] = 2e-3 * (1.0 + U(rng));
    }
    ActiveSetQp qp(n, 1);
    const QpResult& r = qp.solve(pb);
    INFO("case " << c << ", n " << n << ", weight " << w << ": " << test::check_kkt(pb, r).str());
    REQUIRE(r.status == QpStatus::solved);
    CHECK(test::check_kkt(pb, r).worst() < kKktTol);
  }
}

TEST_CASE("active set: a definite box QP too ill-conditioned for the definiteness test (property case 854)",
          "[regression]") {
  // H's eigenvalues run from 0.02 to 5e8: the trace test calls it semidefinite, and the
  // proximal passes at the floor of ρ (5) contracted by 0.996 a pass until they ran out.
  const QpProblem pb = dumped("ill_conditioned_box_case854.json");
  ActiveSetQp qp(pb.n, pb.m);
  const QpResult& r = qp.solve(pb);
  INFO(test::check_kkt(pb, r).str());
  REQUIRE(r.status == QpStatus::solved);
  CHECK(test::check_kkt(pb, r).worst() < kKktTol);
  CHECK_FALSE(qp.regularized());  // the answer of H itself
  NloptSqp sqp(pb.n, pb.m, 0);
  const QpResult& o = sqp.solve(pb);
  REQUIRE(o.status == QpStatus::solved);
  CHECK(r.objective <= o.objective + 1e-9 * std::abs(o.objective));
  CHECK((r.x - o.x).cwiseAbs().maxCoeff() <= 1e-9);
}

TEST_CASE("active set: seeded random box QPs with one stiff eigenvalue and several below the floor of ρ",
          "[regression]") {
  // As in case 854: H = Q diag(λ) Qᵀ with one stiff eigenvalue of 1e8…1e9 (a heavily weighted
  // term) and the others 1e-2…1e1, mostly below the refinement's floor ρ_min = 1e-8 of the
  // stiff one (1…10). The condition is 1e7…1e11: the trace test calls the worse ones
  // semidefinite, the others are solved as they are. The unconstrained minimum lies 1e-5 along
  // the soft directions, the box presses on half the joints and leaves the others free: the
  // passes contract by ρ/(ρ + λ) ≈ 1 along several soft directions at once.
  std::mt19937_64 rng(test::seed() + 5);
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const int cases = test::count(200);
  for (int c = 0; c < cases; ++c) {
    const int n = 3 + static_cast<int>(U(rng) * 6);
    QpProblem pb(n, 0);
    const MatX Q = Eigen::HouseholderQR<MatX>(MatX::NullaryExpr(n, n, [&] { return N(rng); })).householderQ();
    VecX lambda(n), along(n);
    lambda[0] = std::pow(10.0, 8.0 + U(rng));
    along[0] = 1e-9 * N(rng);
    for (int k = 1; k < n; ++k) lambda[k] = std::pow(10.0, -2.0 + 3.0 * U(rng)), along[k] = 3e-5 * N(rng);
    pb.H = Q * lambda.asDiagonal() * Q.transpose();
    pb.H = 0.5 * (pb.H + pb.H.transpose()).eval();
    const VecX x_free = Q * along;
    pb.g.head(n) = -pb.H * x_free;
    for (int j = 0; j < n; ++j) {
      const double reach = std::abs(x_free[j]) * (j % 2 == 0 ? 0.3 + 0.6 * U(rng) : 3.0 + U(rng)) + 1e-9;
      pb.lb[j] = -reach;
      pb.ub[j] = reach;
    }
    ActiveSetQp qp(n, 1);
    const QpResult& r = qp.solve(pb);
    INFO("case " << c << ", n " << n << ", λ " << lambda.transpose() << ": " << test::check_kkt(pb, r).str());
    REQUIRE(r.status == QpStatus::solved);
    CHECK(test::check_kkt(pb, r).worst() < kKktTol);
  }
}

TEST_CASE("active set: a row tied to the bounds by near-zero entries (a jumped port)", "[regression]") {
  // One row asks more than the box allows; its last entries (3e-12, 6e-42) made the dual
  // method's steps run to 1e11 and end in numerical_error instead of the certificate.
  const QpProblem pb = dumped("infeasible_row_jumped_port.json");
  REQUIRE(least_over_box(pb, 0) > pb.b[0]);
  require_certified_infeasible(pb);
}

namespace {

/// A definite, ill-conditioned H over n boxed variables (and `open` more, unbounded) and
/// row 0 with a few entries of 1e-12…1e-42 among the boxed ones; b is left to the caller.
QpProblem row_with_near_zero_entries(std::mt19937_64& rng, int n, int open, int rows) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const int nv = n + open;
  QpProblem pb(nv, rows);
  pb.m = rows;
  MatX M(nv, nv);
  for (int i = 0; i < nv; ++i)
    for (int j = 0; j < nv; ++j) M(i, j) = N(rng);
  pb.H = M.transpose() * M + std::pow(10.0, -5.0 * U(rng)) * MatX::Identity(nv, nv);
  for (int j = 0; j < nv; ++j) {
    pb.g[j] = 1e-6 * N(rng);
    pb.ub[j] = j < n ? 1e-4 * (0.1 + U(rng)) : kInf;
    pb.lb[j] = -pb.ub[j];
    pb.A(0, j) = j > 0 && j < n && U(rng) < 0.3 ? std::pow(10.0, -12.0 - 30.0 * U(rng)) * N(rng) : N(rng);
  }
  return pb;
}

}  // namespace

TEST_CASE("active set: seeded rows with near-zero entries against a box", "[regression]") {
  // b a little below the box's reach (infeasible: a certificate) or a little above it
  // (solved: KKT).
  std::mt19937_64 rng(test::seed() + 3);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int c = 0; c < test::count(300); ++c) {
    const int n = 3 + static_cast<int>(U(rng) * 6);
    QpProblem pb = row_with_near_zero_entries(rng, n, 0, 1);
    const double least = least_over_box(pb, 0), margin = std::abs(least) * (0.01 + U(rng));
    const bool infeasible = U(rng) < 0.5;
    pb.b[0] = infeasible ? least - margin : least + margin;
    INFO("case " << c << ", n " << n << (infeasible ? ", infeasible" : ", feasible"));
    if (infeasible) {
      require_certified_infeasible(pb);
    } else {
      ActiveSetQp qp(n, 1);
      const QpResult& r = qp.solve(pb);
      INFO(test::check_kkt(pb, r).str());
      REQUIRE(r.status == QpStatus::solved);
      CHECK(test::check_kkt(pb, r).worst() < kKktTol);
    }
  }
}

TEST_CASE("active set: the jumped port's row with a free variable held by a second row", "[regression]") {
  // The dumped row gains κ·u, u free in both directions, and a second row −s·u ≤ 0 keeps
  // u ≥ 0: still infeasible. The certificate needs the bounds, and the combination leaves a
  // round-off residual on u that no bound can absorb: the conflict may hold only finite
  // bounds, and its sum must still prove the problem infeasible where the certificate
  // judges u, in the iterates' region |u| ≤ 1.
  const QpProblem port = dumped("infeasible_row_jumped_port.json");
  const int n = port.n + 1;
  for (const double kappa : {0.1, 0.3, 0.7, 1.1, 1.9}) {
    for (const double s : {0.2, 0.3, 0.6, 1.7, 3.1}) {
      QpProblem pb(n, 2);
      pb.m = 2;
      pb.H.setIdentity();
      pb.H.topLeftCorner(port.n, port.n) = port.H;
      pb.g.head(port.n) = port.g;
      pb.lb.head(port.n) = port.lb;
      pb.ub.head(port.n) = port.ub;
      pb.lb[port.n] = -kInf;
      pb.ub[port.n] = kInf;
      pb.A.setZero();
      pb.A.row(0).head(port.n) = port.A.row(0).head(port.n);
      pb.A(0, port.n) = kappa;
      pb.A(1, port.n) = -s;
      pb.b[0] = port.b[0];
      pb.b[1] = 0.0;
      INFO("κ " << kappa << ", s " << s);
      ActiveSetQp qp(n, 2);
      const QpResult& r = qp.solve(pb);
      REQUIRE(r.status == QpStatus::infeasible);
      for (const ActiveConstraint& a : r.conflict) {
        if (a.kind == ConstraintKind::upper_bound) CHECK(std::isfinite(pb.ub[a.index]));
        if (a.kind == ConstraintKind::lower_bound) CHECK(std::isfinite(pb.lb[a.index]));
      }
      QpProblem closed = pb;
      closed.lb[port.n] = -1.0;
      closed.ub[port.n] = 1.0;
      CHECK(proves_infeasible_in_box(closed, r));
    }
  }
}
