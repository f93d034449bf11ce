// Benchmark (prints, not a test): ActiveSetQp cold and warm, and NLopt SLSQP, on sequences of
// 4000 slowly changing QPs shaped like the control cycle (Eq. 1, linear form):
//   H = JᵀWJ + λ²I, g = −JᵀWΔx_d, rows n_iᵀB_k x ≤ ε − n_iᵀa_k for 1–3 ball fixtures
//   (144 distinct directions each, 12 latitudes × 12 longitudes), |x_j| ≤ q̇_max·dt (bounds).
// Each solve is timed with std::chrono::steady_clock, so that medians and p99 come out.
// Usage: vfix_bench_qp_active_set [--problems N] [--seed S] [--repeat R]
//                                  [--gbench <google benchmark args>]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "vfix/solvers/active_set_qp.hpp"
#include "vfix/solvers/nlopt_sqp.hpp"

using namespace vfix;

namespace {

/// 144 distinct unit directions: 12 latitudes (no poles) × 12 longitudes.
Matrix3X ball_directions() {
  Matrix3X d(3, 144);
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 12; ++j) {
      const double lat = M_PI * (i + 0.5) / 12.0 - M_PI / 2.0, lon = 2.0 * M_PI * j / 12.0;
      d.col(12 * i + j) << std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat);
    }
  return d;
}

/// A sequence of slowly changing cycle-shaped QPs.
class CycleSequence {
 public:
  CycleSequence(int n, int fixtures, std::uint64_t seed) : n_(n), fixtures_(fixtures), dirs_(ball_directions()) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> N(0.0, 1.0);
    J0_ = MatX(6, n);
    J1_ = MatX(6, n);
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < n; ++j) {
        J0_(i, j) = (i < 3 ? 0.1 : 1.0) * N(rng);  // m/rad and rad/rad
        J1_(i, j) = 0.05 * J0_(i, j) * N(rng);
      }
    for (int k = 0; k < 3; ++k) {
      Eigen::Matrix<double, 3, 6> M = Eigen::Matrix<double, 3, 6>::Zero();
      if (k == 0)
        M.leftCols(3).setIdentity();  // tip position (dot fixture)
      else if (k == 1)
        M.rightCols(3).setIdentity();  // rotation (direction-like)
      else
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 6; ++j) M(i, j) = (j < 3 ? 1.0 : 0.1) * N(rng);
      mix_.push_back(M);
      phase_.push_back(2.0 * M_PI * (0.1 + 0.3 * k));
      eps_.push_back(k == 1 ? 1e-3 : 1e-5);  // rad or m
    }
  }
  int rows() const { return 144 * fixtures_; }

  /// Fills pb with problem number c.
  void fill(int c, QpProblem& pb) const {
    const double t = 1e-3 * c;  // 1 kHz
    const MatX J = J0_ + std::sin(0.5 * t) * J1_;
    Eigen::Matrix<double, 6, 6> W = Eigen::Matrix<double, 6, 6>::Identity();
    W.diagonal().tail(3).setConstant(0.01);
    pb.n = n_;
    pb.H.topLeftCorner(n_, n_) = J.transpose() * W * J;
    pb.H.topLeftCorner(n_, n_).diagonal().array() += 1e-8;
    Vec6 dx;  // the operator pushes outward, in a slowly turning direction
    dx << 2e-5 * std::cos(0.8 * t), 2e-5 * std::sin(0.8 * t), 1e-5 * std::sin(0.3 * t), 1e-4 * std::sin(0.2 * t), 0, 0;
    pb.g.head(n_) = -J.transpose() * W * dx;
    pb.m = 0;
    for (int k = 0; k < fixtures_; ++k) {
      const Matrix3X B = mix_[static_cast<std::size_t>(k)] * J;
      const double eps = eps_[static_cast<std::size_t>(k)], ph = phase_[static_cast<std::size_t>(k)];
      const Vec3 a = 0.8 * eps * Vec3(std::cos(0.7 * t + ph), std::sin(0.7 * t + ph), 0.3 * std::sin(0.4 * t));
      for (int i = 0; i < 144; ++i) pb.add_row(dirs_.col(i).transpose() * B, eps - dirs_.col(i).dot(a));
    }
    pb.lb.head(n_).setConstant(-2e-3);  // q̇_max·dt
    pb.ub.head(n_).setConstant(2e-3);
  }

 private:
  int n_, fixtures_;
  Matrix3X dirs_;
  MatX J0_, J1_;
  std::vector<Eigen::Matrix<double, 3, 6>> mix_;
  std::vector<double> phase_, eps_;
};

struct Stats {
  double median = 0, p99 = 0, worst = 0;
};
Stats stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  Stats s;
  if (v.empty()) return s;
  s.median = v[v.size() / 2];
  s.p99 = v[std::min(v.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(v.size())))];
  s.worst = v.back();
  return s;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void run_table(int problems, std::uint64_t seed, int repeats) {
  std::printf("QP solver benchmark: %d slowly changing cycle-shaped QPs per row (seed %llu)\n", problems,
              static_cast<unsigned long long>(seed));
  std::printf(
      "times per solve in microseconds (median / p99), each solver in its own pass over the\n"
      "sequence (the problem is rebuilt before every solve, as in the cycle); cold and warm:\n"
      "best of %d passes by median, against other load; SLSQP: one pass, from the previous x\n\n",
      repeats);
  std::printf("%2s %5s | %15s | %15s | %17s | %8s | %9s %9s | %6s | %s\n", "n", "rows", "cold med/p99", "warm med/p99",
              "SLSQP med/p99", "SLSQP/wm", "it cold", "it warm", "active", "check");
  for (int n : {6, 7}) {
    for (int fixtures : {1, 2, 3}) {
      const CycleSequence seq(n, fixtures, seed + static_cast<std::uint64_t>(10 * n + fixtures));
      QpProblem pb(n, seq.rows());
      std::vector<double> objective(static_cast<std::size_t>(problems));
      std::vector<VecX> xs(static_cast<std::size_t>(problems));
      double it_cold = 0, it_warm = 0, active = 0, worst_gap = 0;
      int failures = 0, sqp_failures = 0;
      Stats cold_best{1e300, 0, 0}, warm_best{1e300, 0, 0};
      for (int pass = 0; pass < repeats; ++pass) {
        ActiveSetQp cold(n, seq.rows());
        std::vector<double> t;
        t.reserve(static_cast<std::size_t>(problems));
        it_cold = 0;
        for (int c = 0; c < problems; ++c) {
          seq.fill(c, pb);
          const auto t0 = std::chrono::steady_clock::now();
          const QpResult& r = cold.solve(pb);
          t.push_back(seconds_since(t0) * 1e6);
          it_cold += r.iterations;
          if (r.status != QpStatus::solved) ++failures;
          objective[static_cast<std::size_t>(c)] = r.objective;
        }
        const Stats st = stats(t);
        if (st.median < cold_best.median) cold_best = st;
      }
      for (int pass = 0; pass < repeats; ++pass) {
        ActiveSetQp warm(n, seq.rows());
        std::vector<ActiveConstraint> ws;
        ws.reserve(static_cast<std::size_t>(n) + 1);
        std::vector<double> t;
        t.reserve(static_cast<std::size_t>(problems));
        it_warm = 0;
        active = 0;
        for (int c = 0; c < problems; ++c) {
          seq.fill(c, pb);
          const auto t0 = std::chrono::steady_clock::now();
          const QpResult& r = warm.solve(pb, ws);
          t.push_back(seconds_since(t0) * 1e6);
          ws.assign(r.active.begin(), r.active.end());
          it_warm += r.iterations;
          active += static_cast<double>(r.active.size());
          if (r.status != QpStatus::solved) ++failures;
          const double f = objective[static_cast<std::size_t>(c)];
          worst_gap = std::max(worst_gap, std::abs(r.objective - f) / (std::abs(f) + 1e-300));
          xs[static_cast<std::size_t>(c)] = r.x;
        }
        const Stats st = stats(t);
        if (st.median < warm_best.median) warm_best = st;
      }
      NloptSqp sqp(n, seq.rows(), 0);
      std::vector<double> ts;
      ts.reserve(static_cast<std::size_t>(problems));
      double sqp_gap = 0;
      for (int c = 0; c < problems; ++c) {
        seq.fill(c, pb);
        const VecX& x0 = c > 0 ? xs[static_cast<std::size_t>(c - 1)] : xs[0];
        const auto t0 = std::chrono::steady_clock::now();
        const QpResult& r = sqp.solve(pb, {}, &x0);
        ts.push_back(seconds_since(t0) * 1e6);
        if (r.status != QpStatus::solved) {
          ++sqp_failures;
          continue;
        }
        const double f = objective[static_cast<std::size_t>(c)];
        sqp_gap = std::max(sqp_gap, std::abs(r.objective - f) / (std::abs(f) + 1e-300));
      }
      const Stats s = stats(ts);
      char check[160];
      std::snprintf(check, sizeof check, "fail %d, SLSQP fail %d, |f_w - f_c|/|f| %.0e, |f_SLSQP - f|/|f| %.0e",
                    failures, sqp_failures, worst_gap, sqp_gap);
      std::printf("%2d %5d | %6.2f / %6.2f | %6.2f / %6.2f | %7.1f / %7.1f | %7.0fx | %9.2f %9.2f | %6.2f | %s\n", n,
                  seq.rows(), cold_best.median, cold_best.p99, warm_best.median, warm_best.p99, s.median, s.p99,
                  s.median / warm_best.median, it_cold / problems, it_warm / problems, active / problems, check);
      std::fflush(stdout);
    }
  }
}

// The same warm solve under Google Benchmark (for its statistics and CPU-time view).
void BM_warm(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0)), fixtures = static_cast<int>(state.range(1));
  const CycleSequence seq(n, fixtures, 7);
  std::vector<QpProblem> problems(64, QpProblem(n, seq.rows()));
  for (int c = 0; c < 64; ++c) seq.fill(c, problems[static_cast<std::size_t>(c)]);
  ActiveSetQp qp(n, seq.rows());
  std::vector<ActiveConstraint> ws;
  ws.reserve(static_cast<std::size_t>(n) + 1);
  int c = 0;
  for (auto _ : state) {
    const QpResult& r = qp.solve(problems[static_cast<std::size_t>(c++ & 63)], ws);
    ws.assign(r.active.begin(), r.active.end());
    benchmark::DoNotOptimize(r.x.data());
  }
}
BENCHMARK(BM_warm)->Args({6, 1})->Args({7, 1})->Args({7, 3});

}  // namespace

int main(int argc, char** argv) {
  int problems = 4000, repeats = 3;
  std::uint64_t seed = 1;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--problems") && i + 1 < argc)
      problems = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--seed") && i + 1 < argc)
      seed = std::strtoull(argv[++i], nullptr, 10);
    else if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc)
      repeats = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--gbench")) {
      int gargc = argc - i;
      argv[i] = argv[0];
      benchmark::Initialize(&gargc, argv + i);
      benchmark::RunSpecifiedBenchmarks();
      return 0;
    }
  }
  run_table(problems, seed, repeats);
  return 0;
}
