// ActiveSetQp against independent oracles: KKT residuals on seeded random feasible QPs
// (cold, warm, resume), closed forms, Farkas certificates on infeasible ones, bad input.
#include <catch2/catch.hpp>

#include <random>

#include "solvers/qp_testing.hpp"
#include "support/alloc_counter.hpp"
#include "support/seed.hpp"
#include "vfix/solvers/active_set_qp.hpp"

using namespace vfix;

namespace {
constexpr double kKktTol = 1e-8;
constexpr int kMaxVars = 20, kMaxRows = 400, kMaxEq = 4;
}  // namespace

TEST_CASE("active set: closed-form box-constrained QP") {
  // min ½‖x − c‖² s.t. x ≤ 1 per coordinate (rows) and x ≥ −1 (bounds): x = clamp(c).
  ActiveSetQp qp(3, 3);
  QpProblem pb(3, 3);
  pb.H.setIdentity();
  pb.g << -2.0, 0.5, 3.0;  // g = −c, c = (2, −0.5, −3)
  for (int j = 0; j < 3; ++j) pb.add_row(Eigen::RowVector3d::Unit(j), 1.0);
  pb.lb.setConstant(-1.0);
  const QpResult& r = qp.solve(pb);
  REQUIRE(r.status == QpStatus::solved);
  CHECK(r.x[0] == Approx(1.0));
  CHECK(r.x[1] == Approx(-0.5));
  CHECK(r.x[2] == Approx(-1.0));
  REQUIRE(r.active.size() == 2);
  CHECK(test::check_kkt(pb, r).worst() < kKktTol);
}

TEST_CASE("active set: seeded random feasible QPs satisfy KKT (cold, warm, resume)") {
  // Every solve of a feasible problem must end solved with KKT residuals ≤ 1e-8, except that
  // vertices made ill-conditioned by nearly parallel rows (1e-7 apart) through a degenerate
  // point may end numerical_error (never infeasible, never a wrong "solved"): at most 1e-3.
  std::mt19937_64 rng(test::seed());
  ActiveSetQp qp(kMaxVars, kMaxRows, kMaxEq);
  ActiveSetQp qp_warm(kMaxVars, kMaxRows, kMaxEq);
  QpProblem pb(kMaxVars, kMaxRows, kMaxEq);
  const int count = test::count(10000);
  int solves = 0, failures = 0, warm_checked = 0, resumed = 0;
  auto accept = [&](const QpResult& r) {
    ++solves;
    if (r.status == QpStatus::solved) {
      const test::KktReport k = test::check_kkt(pb, r);
      INFO(k.str());
      REQUIRE(k.worst() < kKktTol);
      return true;
    }
    REQUIRE(r.status == QpStatus::numerical_error);
    ++failures;
    return false;
  };
  for (int c = 0; c < count; ++c) {
    const std::string what = test::random_feasible_qp(rng, pb);
    INFO("case " << c << ": " << what);
    const QpResult& r = qp.solve(pb);
    if (!accept(r)) continue;
    const double objective = r.objective;
    const double ftol = 1e-8 * (1.0 + std::abs(objective));

    // Warm start from the cold solution's active set: same optimum.
    const std::vector<ActiveConstraint> ws = r.active;
    const QpResult& w = qp_warm.solve(pb, ws);
    if (accept(w)) {
      CHECK(std::abs(w.objective - objective) <= ftol);
      ++warm_checked;
    }
    // Resume: solve the first half of the rows, then append the rest.
    if (pb.m >= 2) {
      const int m_full = pb.m;
      pb.m = m_full / 2;
      const bool half = accept(qp_warm.solve(pb));
      pb.m = m_full;
      if (half) {
        const QpResult& s = qp_warm.resume(pb);
        if (accept(s)) {
          CHECK(std::abs(s.objective - objective) <= ftol);
          ++resumed;
        }
      }
    }
  }
  // Printed on every run, for docs/solvers.md (the rate of numerical_error).
  WARN("random feasible QPs: " << count << " problems, " << solves << " solves (cold, warm, half, resume), " << failures
                               << " numerical_error");
  CHECK(failures <= solves / 1000);
  CHECK(warm_checked >= count - count / 1000 - 1);
  CHECK(resumed > count / 2);
}

TEST_CASE("active set: planted infeasible subsystems are found, with a Farkas certificate") {
  std::mt19937_64 rng(test::seed() + 1);
  ActiveSetQp qp(kMaxVars, kMaxRows + 32, kMaxEq);
  QpProblem pb(kMaxVars, kMaxRows + 32, kMaxEq);
  test::RandomQpOptions opt;
  opt.max_rows = 200;
  opt.semidefinite = false;  // the certificate does not depend on H; keep the cases clean
  const int count = test::count(2000);
  int per_kind[5] = {0, 0, 0, 0, 0};
  for (int c = 0; c < count; ++c) {
    std::string what = test::random_feasible_qp(rng, pb, opt);
    int first = -1;
    const int kind = c % 5;
    what += " | " + test::plant_infeasibility(rng, pb, kind, first);
    INFO("case " << c << ": " << what);
    // Shuffle the planted rows in among the others, so that they are not simply the last.
    if (first >= 0 && first > 0) {
      std::uniform_int_distribution<int> pick(0, pb.m - 1);
      for (int i = first; i < pb.m; ++i) {
        const int j = pick(rng);
        pb.A.row(i).swap(pb.A.row(j));
        std::swap(pb.b[i], pb.b[j]);
      }
    }
    const QpResult& r = qp.solve(pb);
    REQUIRE(r.status == QpStatus::infeasible);
    double gap = 0.0;
    bool signs_ok = false;
    const double residual = test::check_farkas(pb, r, gap, signs_ok);
    INFO("conflict size " << r.conflict.size() << " residual " << residual << " gap " << gap);
    CHECK(signs_ok);
    CHECK(residual < 1e-9);
    CHECK(gap < -1e-9);
    ++per_kind[kind];
  }
  for (int k = 0; k < 5; ++k) CHECK(per_kind[k] >= count / 5);
}

TEST_CASE("active set: small infeasible systems, conflict named exactly") {
  // x ≤ 1 (row 0), x ≥ 2 (row 1), plus an unrelated row y ≤ 5 (row 2).
  ActiveSetQp qp(2, 3);
  QpProblem pb(2, 3);
  pb.H.setIdentity();
  pb.add_row(Eigen::RowVector2d(1, 0), 1.0);
  pb.add_row(Eigen::RowVector2d(-1, 0), -2.0);
  pb.add_row(Eigen::RowVector2d(0, 1), 5.0);
  const QpResult& r = qp.solve(pb);
  REQUIRE(r.status == QpStatus::infeasible);
  REQUIRE(r.conflict.size() == 2);
  std::vector<int> rows{r.conflict[0].index, r.conflict[1].index};
  std::sort(rows.begin(), rows.end());
  CHECK(rows == std::vector<int>{0, 1});
  // Triangle: x ≥ 0, y ≥ 0, x + y ≤ −1: feasible two at a time, not together.
  QpProblem tri(2, 3);
  tri.H.setIdentity();
  tri.add_row(Eigen::RowVector2d(-1, 0), 0.0);
  tri.add_row(Eigen::RowVector2d(0, -1), 0.0);
  tri.add_row(Eigen::RowVector2d(1, 1), -1.0);
  const QpResult& t = qp.solve(tri);
  REQUIRE(t.status == QpStatus::infeasible);
  CHECK(t.conflict.size() == 3);
  double gap = 0.0;
  bool signs_ok = false;
  CHECK(test::check_farkas(tri, t, gap, signs_ok) < 1e-12);
  CHECK(signs_ok);
  CHECK(gap < 0.0);
  // Bound against bound through a row: lb_x = 3 and row x ≤ 1.
  QpProblem bd(2, 1);
  bd.H.setIdentity();
  bd.lb[0] = 3.0;
  bd.add_row(Eigen::RowVector2d(1, 0), 1.0);
  const QpResult& b = qp.solve(bd);
  REQUIRE(b.status == QpStatus::infeasible);
  CHECK(test::check_farkas(bd, b, gap, signs_ok) < 1e-12);
  CHECK(signs_ok);
  CHECK(gap < 0.0);
}

TEST_CASE("active set: NaN, Inf and wrong sizes are invalid input") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  ActiveSetQp qp(3, 4, 1);
  auto base = [] {
    QpProblem pb(3, 4, 1);
    pb.H.setIdentity();
    pb.g << 1, 2, 3;
    pb.add_row(Eigen::RowVector3d(1, 1, 1), 1.0);
    pb.add_row(Eigen::RowVector3d(1, -1, 0), 0.5);
    pb.E.row(0) << 0, 0, 1;
    pb.f[0] = 0.1;
    pb.p = 1;
    pb.lb.setConstant(-2.0);
    pb.ub.setConstant(2.0);
    return pb;
  };
  REQUIRE(qp.solve(base()).status == QpStatus::solved);
  struct Case {
    const char* what;
    void (*edit)(QpProblem&, double, double);
  };
  const Case cases[] = {
      {"NaN in H", [](QpProblem& p, double n, double) { p.H(1, 2) = n; }},
      {"Inf in H", [](QpProblem& p, double, double i) { p.H(0, 0) = i; }},
      {"NaN in g", [](QpProblem& p, double n, double) { p.g[2] = n; }},
      {"Inf in g", [](QpProblem& p, double, double i) { p.g[0] = -i; }},
      {"NaN in A", [](QpProblem& p, double n, double) { p.A(1, 1) = n; }},
      {"Inf in A", [](QpProblem& p, double, double i) { p.A(0, 2) = i; }},
      {"NaN in b", [](QpProblem& p, double n, double) { p.b[1] = n; }},
      {"Inf in b", [](QpProblem& p, double, double i) { p.b[0] = i; }},
      {"NaN in E", [](QpProblem& p, double n, double) { p.E(0, 0) = n; }},
      {"Inf in f", [](QpProblem& p, double, double i) { p.f[0] = i; }},
      {"NaN in lb", [](QpProblem& p, double n, double) { p.lb[1] = n; }},
      {"NaN in ub", [](QpProblem& p, double n, double) { p.ub[2] = n; }},
      {"lb = +inf", [](QpProblem& p, double, double i) { p.lb[0] = i; }},
      {"ub = -inf", [](QpProblem& p, double, double i) { p.ub[0] = -i; }},
      {"lb > ub",
       [](QpProblem& p, double, double) {
         p.lb[1] = 1.0;
         p.ub[1] = 0.0;
       }},
      {"n = 0", [](QpProblem& p, double, double) { p.n = 0; }},
      {"n > max_vars", [](QpProblem& p, double, double) { p.n = 4; }},
      {"m > max_rows", [](QpProblem& p, double, double) { p.m = 5; }},
      {"p > max_eq", [](QpProblem& p, double, double) { p.p = 2; }},
      {"m < 0", [](QpProblem& p, double, double) { p.m = -1; }},
      {"H indefinite", [](QpProblem& p, double, double) { p.H(2, 2) = -1.0; }},
  };
  for (const Case& c : cases) {
    INFO(c.what);
    QpProblem pb = base();
    c.edit(pb, nan, inf);
    const QpResult& r = qp.solve(pb);
    CHECK(r.status == QpStatus::invalid_input);
    CHECK(r.x.allFinite());
    // Warm start and resume must say the same.
    const ActiveConstraint ws[] = {{ConstraintKind::inequality, 0}};
    CHECK(qp.solve(pb, ws).status == QpStatus::invalid_input);
  }
  // A storage too small for the sizes claimed.
  QpProblem small(2, 1);
  small.n = 3;
  CHECK(qp.solve(small).status == QpStatus::invalid_input);
  // Setup errors are exceptions.
  CHECK_THROWS_AS(ActiveSetQp(0, 3), std::invalid_argument);
  CHECK_THROWS_AS(ActiveSetQp(3, -1), std::invalid_argument);
  QpSettings bad;
  bad.feasibility_tolerance = -1.0;
  CHECK_THROWS_AS(ActiveSetQp(3, 3, 0, bad), std::invalid_argument);
  QpSettings no_acceptance;
  no_acceptance.refinement_acceptance = 0.0;
  CHECK_THROWS_AS(ActiveSetQp(3, 3, 0, no_acceptance), std::invalid_argument);
}

TEST_CASE("active set: resume after appending rows equals a cold solve (facet-like rows)") {
  // Lazy constraint generation: a ball ‖v‖ ≤ r approximated by rows added where violated.
  std::mt19937_64 rng(test::seed() + 2);
  std::normal_distribution<double> N(0.0, 1.0);
  const int n = 7, rows = 300;
  ActiveSetQp lazy(n, rows), cold(n, rows);
  QpProblem pb(n, rows);
  const int count = test::count(10000) / 20;
  for (int c = 0; c < count; ++c) {
    MatX J(6, n);
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < n; ++j) J(i, j) = N(rng);
    VecX target(6);
    for (int i = 0; i < 6; ++i) target[i] = 3.0 * N(rng);
    pb.m = 0;
    pb.H.topLeftCorner(n, n) = J.transpose() * J + 1e-6 * MatX::Identity(n, n);
    pb.g.head(n) = -J.transpose() * target;
    const Matrix3X B = J.topRows(3);
    const double radius = 0.5;
    const QpResult* r = &lazy.solve(pb);
    int rounds = 0;
    while (r->status == QpStatus::solved && rounds < 60) {
      const Vec3 v = B * r->x;
      if (v.norm() <= radius * (1.0 + 1e-6)) break;
      const Vec3 nrm = v.normalized();
      if (pb.add_row(nrm.transpose() * B, radius) < 0) break;
      r = &lazy.resume(pb);
      ++rounds;
    }
    REQUIRE(r->status == QpStatus::solved);
    const VecX x_lazy = r->x;
    const double f_lazy = r->objective;
    const QpResult& full = cold.solve(pb);
    REQUIRE(full.status == QpStatus::solved);
    INFO("case " << c << " rows " << pb.m);
    CHECK(std::abs(full.objective - f_lazy) <= 1e-9 * (1.0 + std::abs(f_lazy)));
    CHECK((full.x - x_lazy).norm() <= 1e-7 * (1.0 + x_lazy.norm()));
    CHECK(test::check_kkt(pb, *r).worst() < kKktTol);
  }
}

TEST_CASE("active set: no allocation in solve()/resume() over 10^4 warm-started problems") {
  if (!test::allocation_counting_enabled()) {
    WARN("allocation counting disabled in this build (sanitizers)");
    return;
  }
  std::mt19937_64 rng(test::seed() + 3);
  std::normal_distribution<double> N(0.0, 1.0);
  const int n = 7, facets = 144, count = test::count(10000);
  // A slowly moving state: rows nᵢᵀB x ≤ ε − nᵢᵀa for a dot fixture's facets, plus bounds.
  MatX dirs(3, facets);
  for (int k = 0; k < facets; ++k) {
    const double lat = M_PI * ((k / 12) + 0.5) / 12 - M_PI / 2, lon = 2 * M_PI * (k % 12) / 12;
    dirs.col(k) << std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat);
  }
  MatX J(6, n);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < n; ++j) J(i, j) = 0.1 * N(rng);
  QpProblem pb(n, facets + 8);
  ActiveSetQp qp(n, facets + 8);
  std::vector<ActiveConstraint> ws;
  ws.reserve(n + 1);
  Vec3 a(0.8e-5, -0.3e-5, 0.2e-5);
  std::size_t allocations = 0;
  int solved = 0;
  for (int c = 0; c < count; ++c) {
    const double t = 1e-3 * c;
    a = Vec3(std::sin(t), std::cos(1.3 * t), std::sin(0.7 * t)) * 2e-5;
    pb.H.topLeftCorner(n, n) = J.transpose() * J + 1e-8 * MatX::Identity(n, n);
    VecX target(6);
    target << 1e-5, -2e-5, 0.5e-5, 1e-3, 0, 0;
    pb.g.head(n) = -J.transpose() * target;
    pb.m = 0;
    const Matrix3X B = J.topRows(3);
    for (int k = 0; k < facets; ++k) pb.add_row(dirs.col(k).transpose() * B, 1e-5 - dirs.col(k).dot(a));
    pb.lb.head(n).setConstant(-1e-3);
    pb.ub.head(n).setConstant(1e-3);
    const int m_full = pb.m;
    {
      test::AllocationScope scope;
      pb.m = m_full - 40;
      const QpResult& r = qp.solve(pb, ws);
      pb.m = m_full;
      const QpResult& s = r.status == QpStatus::solved ? qp.resume(pb) : r;
      if (s.status == QpStatus::solved) ++solved;
      allocations += scope.count();
    }
    ws.assign(qp.result().active.begin(), qp.result().active.end());  // capacity reserved
  }
  CHECK(allocations == 0);
  CHECK(solved == count);
}

TEST_CASE("active set: an unsized solver reports invalid input until a sized one is assigned") {
  ActiveSetQp qp;
  QpProblem pb(2, 1);
  pb.H.setIdentity();
  pb.g << 1.0, -1.0;
  CHECK(qp.solve(pb).status == QpStatus::invalid_input);
  CHECK(qp.resume(pb).status == QpStatus::invalid_input);
  qp = ActiveSetQp(2, 1);
  const QpResult& r = qp.solve(pb);
  REQUIRE(r.status == QpStatus::solved);
  CHECK(r.x[0] == Approx(-1.0));
  CHECK(r.x[1] == Approx(1.0));
}
