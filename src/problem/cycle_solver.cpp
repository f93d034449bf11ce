// The cycle of Eq. (1): problem assembly from the fixtures' blocks, lazy rows / cutting planes,
// recovery of violated fixtures, conflicts, and the independent FK verification of the step.
// The design and the acceptance rule are documented in docs/cycle.md.
#include "vfix/problem/cycle_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include "vfix/problem/allowance.hpp"
#include "vfix/problem/tool_probe.hpp"
#include "vfix/solvers/active_set_qp.hpp"
#include "vfix/solvers/nlopt_sqp.hpp"

namespace vfix {

std::string_view to_string(CycleStatus s) noexcept {
  switch (s) {
    case CycleStatus::not_run: return "not_run";
    case CycleStatus::ok: return "ok";
    case CycleStatus::dead_band: return "dead_band";
    case CycleStatus::infeasible: return "infeasible";
    case CycleStatus::verification_failed: return "verification_failed";
    case CycleStatus::solver_failure: return "solver_failure";
    case CycleStatus::invalid_input: return "invalid_input";
  }
  return "unknown";
}

namespace {

using Clock = std::chrono::steady_clock;

enum class RowKind : std::uint8_t { outer, inner };

/// What a QP row stands for (to rebuild it next cycle and to map conflicts to fixtures).
struct RowTag {
  RowKind kind = RowKind::outer;
  int block = -1;           ///< hard block (outer, inner rows)
  int facet = -1;           ///< ≥ 0: facet index; −1: a cut or scalar row
  Vec3 dir = Vec3::Zero();  ///< cut / scalar direction in R^k
};

enum class LoopOutcome { solved, infeasible, failure, rows_exhausted };

/// ‖v.head(k)‖ for k ≤ 3, written out (avoids a dynamic-size head on a fixed vector).
inline double norm_k(const Vec3& v, int k) noexcept {
  double s = 0.0;
  for (int i = 0; i < k; ++i) s += v[i] * v[i];
  return std::sqrt(s);
}

constexpr double kInf = std::numeric_limits<double>::infinity();

/// The per-cycle plan of one block: how it enters the QP and with which effective radii.
struct BlockPlan {
  bool hard = false;
  BlockForm treat = BlockForm::none;
  bool recovering = false;   ///< violated at q (outside the form in use)
  bool inner_recovering = false;
  double r_target = 0.0;     ///< radius the form guarantees when satisfied (true-ball metric)
  double r_eff = 0.0;        ///< outer radius / bound used this cycle
  double r_rows = 0.0;       ///< right-hand side of facet rows (r_eff, or r_eff·cos θ)
  double inner_eff = 0.0;    ///< shell: inner radius used this cycle
  double metric0 = 0.0;      ///< ‖a‖ (ball, shell), a (halfspace), |a| (slab)
  double r_required = 0.0;   ///< recovery: the radius stage A found reachable (required rate)
  double inner_required = 0.0;
  double allowance = 0.0;    ///< what the form lets the residual exceed the radius by
  Vec3 u = Vec3::Zero();     ///< shell: unit radial direction a/‖a‖ (inner linearization)
  int facet_offset = 0;      ///< into Impl::facet_used
  int cuts = 0;              ///< cuts appended in the current solve
  std::uint8_t scalar_used = 0;  ///< bit 0: +1 row, bit 1: −1 row, bit 2: inner row
};

const CycleConfig& checked(const CycleConfig& c) {
  auto bad = [](const std::string& field, const std::string& expected, double got) {
    throw std::invalid_argument("CycleConfig." + field + ": expected " + expected + ", got " +
                                std::to_string(got));
  };
  auto finite_nonneg = [&](const char* f, double v) {
    if (!std::isfinite(v) || v < 0.0) bad(f, "a finite number >= 0", v);
  };
  if (!std::isfinite(c.dt) || c.dt <= 0.0) bad("dt", "a finite period > 0 [s]", c.dt);
  finite_nonneg("position_weight", c.position_weight);
  finite_nonneg("orientation_weight", c.orientation_weight);
  finite_nonneg("damping", c.damping);
  if (c.mode != SolveMode::linear && c.mode != SolveMode::nonlinear && c.mode != SolveMode::exact)
    bad("mode", "linear, nonlinear or exact", static_cast<int>(c.mode));
  if (!std::isfinite(c.velocity_scale) || c.velocity_scale <= 0.0 || c.velocity_scale > 1.0)
    bad("velocity_scale", "a fraction in (0, 1] of the URDF velocity limits", c.velocity_scale);
  if (!std::isfinite(c.step_norm_max)) bad("step_norm_max", "a finite number (<= 0: none)", c.step_norm_max);
  finite_nonneg("dead_band", c.dead_band);
  if (!c.tip_point.allFinite()) throw std::invalid_argument("CycleConfig.tip_point: expected finite coordinates");
  if (!std::isfinite(c.verify_tolerance) || c.verify_tolerance <= 0.0)
    bad("verify_tolerance", "a finite number > 0 [m or rad]", c.verify_tolerance);
  if (c.exact_max_rounds < 1) bad("exact_max_rounds", "an integer >= 1", c.exact_max_rounds);
  if (!std::isfinite(c.exact_tolerance) || c.exact_tolerance <= 0.0 || c.exact_tolerance >= 1.0)
    bad("exact_tolerance", "a number in (0, 1)", c.exact_tolerance);
  finite_nonneg("second_order_tolerance", c.second_order_tolerance);
  if (!std::isfinite(c.recovery_min_progress) || c.recovery_min_progress < 0.0 || c.recovery_min_progress > 1.0)
    bad("recovery_min_progress", "a fraction in [0, 1]", c.recovery_min_progress);
  if (c.max_rounds < 1) bad("max_rounds", "an integer >= 1", c.max_rounds);
  if (c.verify_corrections < 0) bad("verify_corrections", "an integer >= 0", c.verify_corrections);
  if (c.verify_halvings < 0 || c.verify_halvings > 60) bad("verify_halvings", "an integer in [0, 60]", c.verify_halvings);
  if (!std::isfinite(c.qp_feasibility_tolerance) || c.qp_feasibility_tolerance <= 0.0)
    bad("qp_feasibility_tolerance", "a finite number > 0", c.qp_feasibility_tolerance);
  if (!std::isfinite(c.nlopt_xtol_rel) || c.nlopt_xtol_rel <= 0.0)
    bad("nlopt_xtol_rel", "a finite number > 0", c.nlopt_xtol_rel);
  if (c.nlopt_max_evaluations < 1) bad("nlopt_max_evaluations", "an integer >= 1", c.nlopt_max_evaluations);
  return c;
}

}  // namespace

// ------------------------------------------------------------------------------------------

struct CycleSolver::Impl {
  RobotModel model;
  std::vector<std::unique_ptr<Fixture>> fixtures;
  CycleConfig cfg;
  ToolProbe probe;
  int n = 0;
  double step_norm = 0.0;  // > 0: the ‖Δq‖ bound in use

  std::vector<ConstraintBlock> blocks;
  std::vector<ConstraintBlock> scratch;  // one fixture's blocks re-linearized after the step
  std::vector<int> first_block;  // per fixture, size fixtures + 1
  std::vector<BlockPlan> plan;
  std::vector<std::uint8_t> facet_used;
  std::vector<int> hard;         // hard block indices

  QpProblem qp;       // main problem (and the stack-constrained recovery)
  QpProblem rec;      // bounds-only recovery problem
  ActiveSetQp solver;
  MatX H_main;
  VecX g_main;
  VecX lb, ub;        // the cycle's bounds (position + increment limits)
  std::vector<RowTag> tags;  // per row of qp


  // Warm start: the previous cycle's active rows (same order) and bounds.
  std::vector<RowTag> memory;
  std::vector<ActiveConstraint> memory_bounds;
  std::vector<ActiveConstraint> warm;
  bool last_used_recovery = false;

  // Nonlinear mode: SLSQP on the norms (and the scalar rows), see solve_nonlinear().
  std::unique_ptr<NloptSqp> sqp;
  QpProblem nl;
  std::vector<NormConstraint> norms;
  int norm_count = 0;
  VecX x0;

  VecX q_next, dq, x_rec;
  CycleResult res;
  Clock::duration solve_time{};

  Impl(const RobotModel& m, std::vector<std::unique_ptr<Fixture>> f, CycleConfig c);

  // -- setup helpers
  int max_rows_needed() const;

  // -- cycle pieces (all noexcept, allocation-free)
  bool linearize_all(const ToolState& s) noexcept;
  bool build_bounds(const Eigen::Ref<const VecX>& q, bool relax) noexcept;
  double input_scale(const Eigen::Ref<const Matrix3X>& Jv, const Eigen::Ref<const Matrix3X>& Jw,
                     const OperatorInput& in) const noexcept;
  void build_objective(const ToolState& s, const OperatorInput& in) noexcept;
  void plan_blocks(double slack, bool hold_gauge = false) noexcept;
  bool gauge_held = false;  // the last plan_blocks held some facet block at its gauge
  bool near_outside = false;  // some block is outside its form by less than the planning slack
  Vec3 block_value(int b, const VecX& x) const noexcept;
  bool append_row(QpProblem& pb, const RowTag& tag) noexcept;
  int separate(QpProblem& pb, const VecX& x) noexcept;
  LoopOutcome run_loop(QpProblem& pb, bool use_memory) noexcept;
  const QpResult& timed(const QpResult& r, Clock::time_point t0) noexcept;
  void remember(const QpResult& r) noexcept;
  double block_metric(int b, const Vec3& v) const noexcept;
  double inner_metric(int b, const Vec3& v) const noexcept;
  bool recovery_bounds_only() noexcept;
  bool stalled = false;  // stage A: a violated block that the bounds do not let improve at all
  bool recovery_stack() noexcept;
  void collect_conflict(const QpResult& r) noexcept;
  void add_conflict(int who) noexcept;
  CycleStatus solve_qp_modes() noexcept;
  CycleStatus resolve_qp() noexcept;
  CycleStatus solve_qp_shifted(double mu) noexcept;
  void build_nonlinear() noexcept;
  QpStatus run_sqp(const VecX* start) noexcept;
  CycleStatus solve_nonlinear() noexcept;
  CycleStatus solve_shifted(double mu) noexcept;
  CycleStatus enforce_step_norm() noexcept;
  VecX dq_best;
  VecX dq_full;  // the solved step, while shorter ones are tried
  CycleStatus verify(const Eigen::Ref<const VecX>& q) noexcept;
  bool tighten(int fixture, double excess) noexcept;
  double excess = 0.0;  // verification: how far the failing fixture is beyond its threshold
  void hold(CycleStatus s) noexcept;
  const CycleResult& step(const Eigen::Ref<const VecX>& q, const OperatorInput& in) noexcept;
};

CycleSolver::Impl::Impl(const RobotModel& m, std::vector<std::unique_ptr<Fixture>> f, CycleConfig c)
    : model(m), fixtures(std::move(f)), cfg(checked(c)), probe(model, cfg), solver(1, 0) {
  n = model.dof();
  if (n < 1) throw std::invalid_argument("CycleSolver: the robot model '" + model.source() + "' has no moving joint");
  step_norm = cfg.step_norm_max > 0.0 ? cfg.step_norm_max : 0.0;

  first_block.assign(fixtures.size() + 1, 0);
  int facets_total = 0;
  for (std::size_t i = 0; i < fixtures.size(); ++i) {
    if (!fixtures[i]) throw std::invalid_argument("CycleSolver: fixture " + std::to_string(i) + " is null");
    const int count = fixtures[i]->block_count();
    if (count < 0 || count > 16)
      throw std::invalid_argument("CycleSolver: fixture " + std::to_string(i) + " ('" + fixtures[i]->label() +
                                  "') reports " + std::to_string(count) + " blocks; expected 0..16");
    first_block[i + 1] = first_block[i] + count;
  }
  const int nb = first_block.back();
  blocks.assign(static_cast<std::size_t>(nb), ConstraintBlock(n));
  int most = 1;
  for (std::size_t i = 0; i < fixtures.size(); ++i) most = std::max(most, first_block[i + 1] - first_block[i]);
  scratch.assign(static_cast<std::size_t>(most), ConstraintBlock(n));
  plan.assign(static_cast<std::size_t>(nb), BlockPlan{});

  // Linearize once at q = 0 (clamped into the limits) to learn the facet sets and validate the
  // blocks' dimensions; facet sets are immutable per fixture, so their sizes are fixed.
  ToolState s(n);
  VecX q0 = VecX::Zero(n);
  for (int k = 0; k < n; ++k) {
    const double lo = model.lower_limits()[k], hi = model.upper_limits()[k];
    q0[k] = std::isfinite(lo) && std::isfinite(hi) ? std::clamp(0.0, lo, hi) : 0.0;
  }
  probe.probe(q0, s);
  for (std::size_t i = 0; i < fixtures.size(); ++i) {
    const Fixture& fx = *fixtures[i];
    const int b0 = first_block[i], count = first_block[i + 1] - b0;
    if (count == 0) continue;
    fx.linearize(s, std::span<ConstraintBlock>(blocks.data() + b0, static_cast<std::size_t>(count)));
    for (int b = b0; b < b0 + count; ++b) {
      ConstraintBlock& blk = blocks[static_cast<std::size_t>(b)];
      const std::string who = "CycleSolver: fixture " + std::to_string(i) + " ('" + fx.label() + "', " +
                              std::string(fx.type_name()) + ") block " + std::to_string(b - b0);
      if (blk.dim < 1 || blk.dim > 3) throw std::invalid_argument(who + ": dim must be 1..3, got " + std::to_string(blk.dim));
      if (blk.B.cols() != n) throw std::invalid_argument(who + ": B must have " + std::to_string(n) + " columns");
      if ((blk.shape == BlockShape::halfspace || blk.shape == BlockShape::slab) && blk.dim != 1)
        throw std::invalid_argument(who + ": a halfspace or slab block must have dim 1");
      BlockPlan& p = plan[static_cast<std::size_t>(b)];
      p.hard = fx.options().role == FixtureRole::hard;
      p.facet_offset = facets_total;
      if (blk.facets) {
        if (blk.facets->dim != blk.dim)
          throw std::invalid_argument(who + ": facet set of dim " + std::to_string(blk.facets->dim) +
                                      " for a block of dim " + std::to_string(blk.dim));
        facets_total += blk.facets->count();
      }
      if (p.hard) hard.push_back(b);
    }
  }
  facet_used.assign(static_cast<std::size_t>(std::max(facets_total, 1)), 0);

  const int max_rows = max_rows_needed();
  qp.reserve(n, max_rows);
  rec.reserve(n, 0);
  QpSettings qs;
  qs.feasibility_tolerance = cfg.qp_feasibility_tolerance;
  solver = ActiveSetQp(n, max_rows, 0, qs);
  H_main = MatX::Zero(n, n);
  g_main = VecX::Zero(n);
  lb = VecX::Zero(n);
  ub = VecX::Zero(n);
  tags.assign(static_cast<std::size_t>(max_rows), RowTag{});

  memory.reserve(static_cast<std::size_t>(max_rows));
  memory_bounds.reserve(static_cast<std::size_t>(2 * n));
  warm.reserve(static_cast<std::size_t>(max_rows + 2 * n));
  if (cfg.mode == SolveMode::nonlinear) {
    const int rows = 2 * static_cast<int>(hard.size()) + cfg.exact_max_rounds + 2;
    const int max_norms = std::max(1, 2 * static_cast<int>(hard.size()));
    NloptSettings ns;
    ns.max_evaluations = cfg.nlopt_max_evaluations;
    ns.xtol_rel = cfg.nlopt_xtol_rel;
    ns.constraint_tolerance = 1e-12;
    ns.feasibility_tolerance = kSqpFeasibilitySlack;
    sqp = std::make_unique<NloptSqp>(n, rows, max_norms, ns);
    nl.reserve(n, rows);
    NormConstraint proto;
    proto.B = Matrix3X::Zero(3, n);
    norms.assign(static_cast<std::size_t>(max_norms), proto);
  }
  x0 = VecX::Zero(n);
  dq_best = VecX::Zero(n);
  dq_full = VecX::Zero(n);
  q_next = VecX::Zero(n);
  dq = VecX::Zero(n);
  x_rec = VecX::Zero(n);
  res.dq = VecX::Zero(n);
  res.before = ToolState(n);
  res.after = ToolState(n);
  res.residuals.assign(fixtures.size(), 0.0);
  res.residuals_before.assign(fixtures.size(), 0.0);
  res.conflicting.reserve(fixtures.size() + 2);
}

int CycleSolver::Impl::max_rows_needed() const {
  // Every facet once, plus per block the cut budget of one solve and the scalar/inner rows,
  // plus the step-norm cuts; remembered rows are a subset of one solve's rows.
  long total = 8;
  for (int b : hard) {
    const ConstraintBlock& blk = blocks[static_cast<std::size_t>(b)];
    if (blk.facets) total += blk.facets->count();
    total += cfg.exact_max_rounds + 4;
  }
  return static_cast<int>(std::min<long>(total, 1'000'000));
}

bool CycleSolver::Impl::linearize_all(const ToolState& s) noexcept {
  for (std::size_t i = 0; i < fixtures.size(); ++i) {
    const int b0 = first_block[i], count = first_block[i + 1] - b0;
    if (count == 0) continue;
    fixtures[i]->linearize(s, std::span<ConstraintBlock>(blocks.data() + b0, static_cast<std::size_t>(count)));
    for (int b = b0; b < b0 + count; ++b) {
      ConstraintBlock& blk = blocks[static_cast<std::size_t>(b)];
      blk.fixture = static_cast<int>(i);
      const int k = blk.dim;
      if (!blk.a.head(k).allFinite() || !blk.B.topRows(k).allFinite() || !std::isfinite(blk.radius) ||
          !std::isfinite(blk.inner))
        return false;
    }
  }
  return true;
}

bool CycleSolver::Impl::build_bounds(const Eigen::Ref<const VecX>& q, bool relax) noexcept {
  // Increment limits ±q̇_max·scale·dt, intersected with the position limits. A joint outside
  // its limits is brought back as fast as its increment limit allows (the bound is clamped
  // into [−step, step], so the box is never empty); relax: only "not further out" (the bound
  // on that side is 0), for when the hard fixtures cannot follow the forced return.
  // Returns whether some joint is outside its limits.
  bool outside = false;
  for (int k = 0; k < n; ++k) {
    const double step = model.velocity_limits()[k] * cfg.velocity_scale * cfg.dt;
    const double lo = model.lower_limits()[k] - q[k];
    const double hi = model.upper_limits()[k] - q[k];
    lb[k] = std::clamp(std::max(-step, lo), -step, step);
    ub[k] = std::clamp(std::min(step, hi), -step, step);
    // relax: the return becomes a heavily weighted objective term w(Δq_k − forced_k)², so
    // the joint comes back as fast as the hard fixtures let it.
    double forced = 0.0;
    if (lo > 0.0) {
      outside = true;
      forced = lb[k];
      if (relax) lb[k] = 0.0;
    }
    if (hi < 0.0) {
      outside = true;
      forced = ub[k];
      if (relax) ub[k] = 0.0;
    }
    if (relax && forced != 0.0) {
      double h = 1.0;
      for (int i = 0; i < n; ++i) h = std::max(h, H_main(i, i));
      const double w = 1e3 * h;
      H_main(k, k) += w;
      g_main[k] -= w * forced;
    }
    if (lb[k] > ub[k]) lb[k] = ub[k];  // limits narrower than nothing: pin (rounding)
  }
  return outside;
}

double CycleSolver::Impl::input_scale(const Eigen::Ref<const Matrix3X>& Jv, const Eigen::Ref<const Matrix3X>& Jw,
                                      const OperatorInput& in) const noexcept {
  // A finite but absurd wanted motion (1e300 m per cycle, ±DBL_MAX) would overflow g and the
  // QP's iterates, and the cycle would hold. Beyond kInputReach times the farthest the tool
  // can move in one cycle (Σ‖J_k‖·max|Δq_k| over the increment bounds), only the direction
  // of the input matters, so it is scaled down to that; one factor for both parts keeps the
  // ratio of translation to rotation. Ordinary inputs are left exactly as they are.
  constexpr double kInputReach = 1e3;
  double reach_v = 0.0, reach_w = 0.0;
  for (int k = 0; k < n; ++k) {
    const double step = std::max(std::abs(lb[k]), std::abs(ub[k]));
    reach_v += Jv.col(k).norm() * step;
    reach_w += Jw.col(k).norm() * step;
  }
  double scale = 1.0;
  // Largest entries, not norms: ‖(DBL_MAX, DBL_MAX, 0)‖ overflows.
  const double lin = in.linear.cwiseAbs().maxCoeff(), ang = in.angular.cwiseAbs().maxCoeff();
  if (reach_v > 0.0 && lin > kInputReach * reach_v) scale = std::min(scale, kInputReach * reach_v / lin);
  if (reach_w > 0.0 && ang > kInputReach * reach_w) scale = std::min(scale, kInputReach * reach_w / ang);
  return scale;
}

void CycleSolver::Impl::build_objective(const ToolState& s, const OperatorInput& in) noexcept {
  // Σ c‖JΔq − Δx^d‖² + soft terms: H = 2Σ cJᵀJ + λ²I + 2Σ w BᵀB, g = −2Σ cJᵀΔx^d + 2Σ w Bᵀa.
  const auto Jv = s.jacobian.topRows<3>();
  const auto Jw = s.jacobian.bottomRows<3>();
  const double cp = 2.0 * cfg.position_weight, cr = 2.0 * cfg.orientation_weight;
  const double input_factor = input_scale(Jv, Jw, in);
  const Vec3 dx = input_factor * in.linear, dw = input_factor * in.angular;
  for (int i = 0; i < n; ++i) {
    for (int j = i; j < n; ++j) {
      const double h = cp * Jv.col(i).dot(Jv.col(j)) + cr * Jw.col(i).dot(Jw.col(j));
      H_main(i, j) = h;
      H_main(j, i) = h;
    }
    g_main[i] = -cp * Jv.col(i).dot(dx) - cr * Jw.col(i).dot(dw);
  }
  for (int i = 0; i < n; ++i) H_main(i, i) += cfg.damping;

  for (std::size_t f = 0; f < fixtures.size(); ++f) {
    if (fixtures[f]->options().role != FixtureRole::soft) continue;
    const double w2 = 2.0 * fixtures[f]->options().weight;
    for (int b = first_block[f]; b < first_block[f + 1]; ++b) {
      const ConstraintBlock& blk = blocks[static_cast<std::size_t>(b)];
      const int k = blk.dim;
      // Each soft block contributes w·Σ_rows (cᵣᵀB Δq + eᵣ)² with rows chosen by shape.
      auto add_term = [&](const Vec3& c, double e) {
        // row = cᵀB (k entries of c used)
        for (int i = 0; i < n; ++i) {
          double ri = 0.0;
          for (int r = 0; r < k; ++r) ri += c[r] * blk.B(r, i);
          g_main[i] += w2 * ri * e;
          for (int j = 0; j < n; ++j) {
            double rj = 0.0;
            for (int r = 0; r < k; ++r) rj += c[r] * blk.B(r, j);
            H_main(i, j) += w2 * ri * rj;
          }
        }
      };
      switch (blk.shape) {
        case BlockShape::ball:
        case BlockShape::slab:
          for (int r = 0; r < k; ++r) add_term(Vec3::Unit(r), blk.a[r]);  // w‖v‖²
          break;
        case BlockShape::halfspace:
          if (blk.a[0] > blk.radius) add_term(Vec3::UnitX(), blk.a[0] - blk.radius);  // w(v − r)² when violated
          break;
        case BlockShape::shell: {
          const double na = norm_k(blk.a, k);
          if (na > 0.0) {
            Vec3 u = Vec3::Zero();
            for (int i = 0; i < k; ++i) u[i] = blk.a[i] / na;
            add_term(u, na - 0.5 * (blk.inner + blk.radius));  // w(ûᵀv − mid)²
          }
          break;
        }
      }
    }
  }
}

void CycleSolver::Impl::plan_blocks(double slack, bool hold_gauge) noexcept {
  // A block outside its form by more than `slack` is recovering (see docs/cycle.md); one
  // outside by less (the second-order overshoot of the last step, normally) keeps its form and
  // is simply moved back in by the rows, unless that turns out infeasible (near_outside).
  // hold_gauge (the re-plan after that): a facet block outside its polytope but inside the
  // ball the polytope is stated to lie in gets its rows at its current gauge instead — not
  // further out in any facet direction — so that its own overshoot alone does not make the
  // stack infeasible (the verification still bounds the true residual).
  const bool linear_mode = cfg.mode == SolveMode::linear;
  const double tol = cfg.qp_feasibility_tolerance;
  near_outside = false;
  gauge_held = false;
  for (int b : hard) {
    const ConstraintBlock& blk = blocks[static_cast<std::size_t>(b)];
    BlockPlan& p = plan[static_cast<std::size_t>(b)];
    const int k = blk.dim;
    const double r = std::max(blk.radius, 0.0);
    const double rec = blk.recovery_step > 0.0 ? blk.recovery_step : kInf;
    p.cuts = 0;
    p.scalar_used = 0;
    p.recovering = false;
    p.inner_recovering = false;
    p.allowance = 0.0;
    switch (blk.shape) {
      case BlockShape::ball:
      case BlockShape::shell: {
        const double na = norm_k(blk.a, k);
        p.metric0 = na;
        const bool facets = linear_mode && blk.facets != nullptr;
        const double cos_t = facets ? std::cos(blk.facets->coverage_angle) : 1.0;
        const double r_rows = (facets && blk.conservative) ? r * cos_t : r;
        p.r_target = r_rows;  // the polytope {Nv ≤ r_rows} contains the ball of radius r_rows
        bool outside;
        double gauge = -kInf;
        if (facets) {
          const auto& N = blk.facets->directions;
          for (int j = 0; j < N.cols(); ++j) {
            double d = 0.0;
            for (int i = 0; i < k; ++i) d += N(i, j) * blk.a[i];
            gauge = std::max(gauge, d);
          }
          // Outside the polytope but inside the ball it is stated to lie in (r_rows / cos θ):
          // within the form's tolerance, so not recovering; its rows move it back in. (This
          // matters for fixtures whose block basis turns with the state, as the port RCM's:
          // last cycle's vertex at r/cos θ is this cycle's facet direction.)
          outside = gauge > r_rows + tol + slack && na > r_rows / cos_t + tol + slack;
          near_outside = near_outside || gauge > r_rows + tol;
        } else {
          outside = na > r * (1.0 + cfg.exact_tolerance) + tol + slack;
          near_outside = near_outside || na > r * (1.0 + cfg.exact_tolerance) + tol;
        }
        p.treat = form_in_use(blk, cfg, outside);
        p.recovering = outside;
        switch (p.treat) {
          case BlockForm::cuts: p.r_eff = outside ? std::max(p.r_target, na - rec) : r; break;
          case BlockForm::facets:
            p.r_eff = r;
            p.r_rows = hold_gauge ? std::max(r_rows, gauge) : r_rows;
            gauge_held = gauge_held || p.r_rows > r_rows;
            break;
          default: p.r_eff = r; break;
        }
        if (p.treat != BlockForm::facets) p.r_rows = p.r_eff;
        p.allowance = block_allowance(p.treat, p.r_eff, blk, cfg);
        if (blk.shape == BlockShape::shell) {
          const double inner = std::max(blk.inner, 0.0);
          if (na > 0.0) {
            p.u.setZero();
            for (int i = 0; i < k; ++i) p.u[i] = blk.a[i] / na;
          } else {
            p.u.setZero();
          }
          near_outside = near_outside || (inner > 0.0 && na < inner - tol);
          if (inner > 0.0 && na < inner - tol - slack) {
            p.inner_recovering = true;
            p.inner_eff = std::min(inner, na + rec);
          } else {
            p.inner_eff = inner;
          }
        }
        break;
      }
      case BlockShape::halfspace:
      case BlockShape::slab: {
        const double m0 = blk.shape == BlockShape::slab ? std::abs(blk.a[0]) : blk.a[0];
        p.metric0 = m0;
        p.treat = BlockForm::scalar;
        p.r_target = r;
        near_outside = near_outside || m0 > r + tol;
        if (m0 > r + tol + slack) {
          p.recovering = true;
          p.r_eff = std::max(r, m0 - rec);
        } else {
          p.r_eff = r;
        }
        p.r_rows = p.r_eff;
        break;
      }
    }
  }
}

Vec3 CycleSolver::Impl::block_value(int b, const VecX& x) const noexcept {
  const ConstraintBlock& blk = blocks[static_cast<std::size_t>(b)];
  Vec3 v = Vec3::Zero();
  for (int r = 0; r < blk.dim; ++r) {
    double s = blk.a[r];
    for (int j = 0; j < n; ++j) s += blk.B(r, j) * x[j];
    v[r] = s;
  }
  return v;
}

bool CycleSolver::Impl::append_row(QpProblem& pb, const RowTag& tag) noexcept {
  if (pb.m >= pb.max_rows()) return false;
  const int m = pb.m;
  {
    const ConstraintBlock& blk = blocks[static_cast<std::size_t>(tag.block)];
    const BlockPlan& p = plan[static_cast<std::size_t>(tag.block)];
    const int k = blk.dim;
    Vec3 d = tag.dir;
    double beta;
    if (tag.kind == RowKind::inner) {
      d = -p.u;  // −ûᵀ(a + BΔq) ≤ −inner
      beta = -p.inner_eff;
    } else if (p.treat == BlockForm::band) {
      d = p.u;
      beta = p.r_eff;
    } else if (tag.facet >= 0) {
      d.setZero();
      for (int i = 0; i < k; ++i) d[i] = blk.facets->directions(i, tag.facet);
      beta = p.r_rows;
    } else {
      beta = p.r_eff;
    }
    double da = 0.0;
    for (int r = 0; r < k; ++r) da += d[r] * blk.a[r];
    for (int j = 0; j < n; ++j) {
      double s = 0.0;
      for (int r = 0; r < k; ++r) s += d[r] * blk.B(r, j);
      pb.A(m, j) = s;
    }
    pb.b[m] = beta - da;
  }
  RowTag& t = tags[static_cast<std::size_t>(m)];
  t = tag;
  ++pb.m;
  return true;
}

int CycleSolver::Impl::separate(QpProblem& pb, const VecX& x) noexcept {
  const double tol = cfg.qp_feasibility_tolerance;
  int added = 0;
  for (int b : hard) {
    const ConstraintBlock& blk = blocks[static_cast<std::size_t>(b)];
    BlockPlan& p = plan[static_cast<std::size_t>(b)];
    const int k = blk.dim;
    const Vec3 v = block_value(b, x);
    RowTag tag;
    tag.block = b;
    switch (p.treat) {
      case BlockForm::facets: {
        const auto& N = blk.facets->directions;
        std::uint8_t* used = facet_used.data() + p.facet_offset;
        double worst = tol;
        int best = -1;
        for (int j = 0; j < N.cols(); ++j) {
          if (used[j]) continue;
          double d = 0.0;
          for (int i = 0; i < k; ++i) d += N(i, j) * v[i];
          d -= p.r_rows;
          if (d > worst) {
            worst = d;
            best = j;
          }
        }
        if (best >= 0) {
          tag.kind = RowKind::outer;
          tag.facet = best;
          if (!append_row(pb, tag)) return -1;
          used[best] = 1;
          ++added;
        }
        break;
      }
      case BlockForm::cuts: {
        const double nv = norm_k(v, k);
        if (nv > p.r_eff * (1.0 + cfg.exact_tolerance) + 10.0 * tol && p.cuts < cfg.exact_max_rounds) {
          tag.kind = RowKind::outer;
          tag.facet = -1;
          tag.dir.setZero();
          for (int i = 0; i < k; ++i) tag.dir[i] = v[i] / nv;
          if (!append_row(pb, tag)) return -1;
          ++p.cuts;
          ++added;
        }
        break;
      }
      case BlockForm::band: {
        if (p.u.dot(v) > p.r_eff + tol && !(p.scalar_used & 1u) && p.u.squaredNorm() > 0.0) {
          tag.kind = RowKind::outer;
          tag.facet = -1;
          if (!append_row(pb, tag)) return -1;
          p.scalar_used |= 1u;
          ++added;
        }
        break;
      }
      case BlockForm::scalar: {
        tag.kind = RowKind::outer;
        tag.facet = -1;
        if (v[0] > p.r_eff + tol && !(p.scalar_used & 1u)) {
          tag.dir = Vec3::UnitX();
          if (!append_row(pb, tag)) return -1;
          p.scalar_used |= 1u;
          ++added;
        } else if (blk.shape == BlockShape::slab && v[0] < -p.r_eff - tol && !(p.scalar_used & 2u)) {
          tag.dir = -Vec3::UnitX();
          if (!append_row(pb, tag)) return -1;
          p.scalar_used |= 2u;
          ++added;
        }
        break;
      }
      case BlockForm::none: break;
    }
    if (blk.shape == BlockShape::shell && p.inner_eff > 0.0 && !(p.scalar_used & 4u) && p.u.squaredNorm() > 0.0) {
      if (p.u.dot(v) < p.inner_eff - tol) {
        RowTag t;
        t.kind = RowKind::inner;
        t.block = b;
        if (!append_row(pb, t)) return -1;
        p.scalar_used |= 4u;
        ++added;
      }
    }
  }
  return added;
}

const QpResult& CycleSolver::Impl::timed(const QpResult& r, Clock::time_point t0) noexcept {
  solve_time += Clock::now() - t0;
  res.qp_status = r.status;
  res.qp_iterations += r.iterations;
  ++res.solves;
  return r;
}

LoopOutcome CycleSolver::Impl::run_loop(QpProblem& pb, bool use_memory) noexcept {
  pb.m = 0;
  std::fill(facet_used.begin(), facet_used.end(), std::uint8_t{0});
  for (int b : hard) {
    plan[static_cast<std::size_t>(b)].cuts = 0;
    plan[static_cast<std::size_t>(b)].scalar_used = 0;
  }
  warm.clear();
  if (use_memory && cfg.warm_start) {
    for (const RowTag& t : memory) {
      bool ok = false;
      if (t.block >= 0 && t.block < static_cast<int>(plan.size())) {
        BlockPlan& p = plan[static_cast<std::size_t>(t.block)];
        if (t.kind == RowKind::inner) {
          ok = p.inner_eff > 0.0 && p.u.squaredNorm() > 0.0 && !(p.scalar_used & 4u);
          if (ok) p.scalar_used |= 4u;
        } else if (p.treat == BlockForm::facets && t.facet >= 0) {
          std::uint8_t& used = facet_used[static_cast<std::size_t>(p.facet_offset + t.facet)];
          ok = !used;
          used = 1;
        } else if (p.treat == BlockForm::band && t.facet < 0) {
          ok = !(p.scalar_used & 1u) && p.u.squaredNorm() > 0.0;
          if (ok) p.scalar_used |= 1u;
        } else if (p.treat == BlockForm::cuts && t.facet < 0) {
          ok = p.cuts < cfg.exact_max_rounds;
          if (ok) ++p.cuts;
        } else if (p.treat == BlockForm::scalar && t.facet < 0) {
          const std::uint8_t bit = t.dir[0] > 0.0 ? 1u : 2u;
          ok = !(p.scalar_used & bit) &&
               (bit == 1u || blocks[static_cast<std::size_t>(t.block)].shape == BlockShape::slab);
          if (ok) p.scalar_used |= bit;
        }
      }
      if (ok && append_row(pb, t)) warm.push_back({ConstraintKind::inequality, pb.m - 1});
    }
    for (const ActiveConstraint& a : memory_bounds) warm.push_back(a);
  }
  if (!cfg.lazy_rows) {
    // The full polyhedral QP: every facet row (and scalar/inner rows) up front.
    for (int b : hard) {
      BlockPlan& p = plan[static_cast<std::size_t>(b)];
      const ConstraintBlock& blk = blocks[static_cast<std::size_t>(b)];
      RowTag tag;
      tag.block = b;
      tag.kind = RowKind::outer;
      if (p.treat == BlockForm::facets) {
        for (int j = 0; j < blk.facets->count(); ++j) {
          std::uint8_t& used = facet_used[static_cast<std::size_t>(p.facet_offset + j)];
          if (used) continue;
          tag.facet = j;
          if (!append_row(pb, tag)) return LoopOutcome::rows_exhausted;
          used = 1;
        }
      } else if (p.treat == BlockForm::band && p.u.squaredNorm() > 0.0 && !(p.scalar_used & 1u)) {
        tag.facet = -1;
        if (!append_row(pb, tag)) return LoopOutcome::rows_exhausted;
        p.scalar_used |= 1u;
      } else if (p.treat == BlockForm::scalar) {
        tag.facet = -1;
        if (!(p.scalar_used & 1u)) {
          tag.dir = Vec3::UnitX();
          if (!append_row(pb, tag)) return LoopOutcome::rows_exhausted;
          p.scalar_used |= 1u;
        }
        if (blk.shape == BlockShape::slab && !(p.scalar_used & 2u)) {
          tag.dir = -Vec3::UnitX();
          if (!append_row(pb, tag)) return LoopOutcome::rows_exhausted;
          p.scalar_used |= 2u;
        }
      }
      if (blk.shape == BlockShape::shell && p.inner_eff > 0.0 && p.u.squaredNorm() > 0.0 && !(p.scalar_used & 4u)) {
        RowTag t;
        t.kind = RowKind::inner;
        t.block = b;
        if (!append_row(pb, t)) return LoopOutcome::rows_exhausted;
        p.scalar_used |= 4u;
      }
    }
  }
  auto t0 = Clock::now();
  const QpResult* r = warm.empty() ? &solver.solve(pb) : &solver.solve(pb, warm);
  timed(*r, t0);
  for (int round = 0;; ++round) {
    if (r->status == QpStatus::infeasible) return LoopOutcome::infeasible;
    if (r->status != QpStatus::solved) return LoopOutcome::failure;
    const int added = separate(pb, r->x);
    if (added < 0) return LoopOutcome::rows_exhausted;
    if (added == 0) return LoopOutcome::solved;
    if (round >= cfg.max_rounds) return LoopOutcome::rows_exhausted;
    t0 = Clock::now();
    r = &solver.resume(pb);
    timed(*r, t0);
    ++res.rounds;
  }
}

void CycleSolver::Impl::remember(const QpResult& r) noexcept {
  memory.clear();
  memory_bounds.clear();
  for (const ActiveConstraint& a : r.active) {
    if (a.kind == ConstraintKind::inequality) {
      if (a.index < 0 || a.index >= qp.m) continue;
      memory.push_back(tags[static_cast<std::size_t>(a.index)]);
    } else if (a.kind == ConstraintKind::lower_bound || a.kind == ConstraintKind::upper_bound) {
      memory_bounds.push_back(a);
    }
  }
}

double CycleSolver::Impl::block_metric(int b, const Vec3& v) const noexcept {
  const ConstraintBlock& blk = blocks[static_cast<std::size_t>(b)];
  switch (blk.shape) {
    case BlockShape::ball:
    case BlockShape::shell: return norm_k(v, blk.dim);
    case BlockShape::halfspace: return v[0];
    case BlockShape::slab: return std::abs(v[0]);
  }
  return 0.0;
}

double CycleSolver::Impl::inner_metric(int b, const Vec3& v) const noexcept {
  return plan[static_cast<std::size_t>(b)].u.dot(v);
}

bool CycleSolver::Impl::recovery_bounds_only() noexcept {
  // Stage A: minimize Σ (violation_b / violation_b(0))² subject to the bounds (and the ‖Δq‖
  // bound): how far each violated block can be brought back this cycle. Sets r_eff to it.
  rec.n = n;
  rec.m = 0;
  rec.H.setZero();
  rec.g.setZero();
  for (int b : hard) {
    const BlockPlan& p = plan[static_cast<std::size_t>(b)];
    if (!p.recovering && !p.inner_recovering) continue;
    const ConstraintBlock& blk = blocks[static_cast<std::size_t>(b)];
    const int k = blk.dim;
    auto add_term = [&](const Vec3& c, double e, double scale) {
      const double w = 2.0 / std::max(scale * scale, 1e-300);
      for (int i = 0; i < n; ++i) {
        double ri = 0.0;
        for (int r = 0; r < k; ++r) ri += c[r] * blk.B(r, i);
        rec.g[i] += w * ri * e;
        for (int j = 0; j < n; ++j) {
          double rj = 0.0;
          for (int r = 0; r < k; ++r) rj += c[r] * blk.B(r, j);
          rec.H(i, j) += w * ri * rj;
        }
      }
    };
    if (p.recovering) {
      const double viol = std::max(p.metric0 - p.r_target, 1e-300);
      switch (blk.shape) {
        case BlockShape::ball:
        case BlockShape::shell:
          for (int r = 0; r < k; ++r) add_term(Vec3::Unit(r), blk.a[r], p.metric0);
          break;
        case BlockShape::halfspace: add_term(Vec3::UnitX(), blk.a[0] - p.r_target, viol); break;
        case BlockShape::slab:
          add_term(Vec3::UnitX(), blk.a[0] - std::copysign(p.r_target, blk.a[0]), viol);
          break;
      }
    }
    if (p.inner_recovering) {
      const double inner = std::max(blk.inner, 0.0);
      add_term(p.u, p.metric0 - inner, std::max(inner - p.metric0, 1e-300));
    }
  }
  // Normalize (the minimizer does not depend on the objective's scale) and damp relative to
  // it, so the Hessian is well conditioned whatever the violations' magnitudes.
  double scale = 0.0;
  for (int i = 0; i < n; ++i) scale = std::max(scale, rec.H(i, i));
  if (scale > 0.0) {
    rec.H.topLeftCorner(n, n) /= scale;
    rec.g.head(n) /= scale;
  }
  for (int i = 0; i < n; ++i) rec.H(i, i) += 1e-9;
  rec.lb.head(n) = lb;
  rec.ub.head(n) = ub;
  if (step_norm > 0.0) {
    // Bounds-only problem with a ‖Δq‖ bound: shrink the box to the inscribed cube (cheap,
    // conservative: the reach is then a lower bound of what the norm allows).
    const double c = step_norm / std::sqrt(static_cast<double>(n));
    for (int i = 0; i < n; ++i) {
      rec.lb[i] = std::clamp(rec.lb[i], -c, c);
      rec.ub[i] = std::clamp(rec.ub[i], -c, c);
    }
  }
  const auto t0 = Clock::now();
  const QpResult& r = solver.solve(rec);
  timed(r, t0);
  if (r.status != QpStatus::solved) return false;
  x_rec = r.x;
  stalled = false;
  for (int b : hard) {
    BlockPlan& p = plan[static_cast<std::size_t>(b)];
    if (!p.recovering && !p.inner_recovering) continue;
    const Vec3 v = block_value(b, x_rec);
    const double stall = 1e-9 * p.metric0 + 10.0 * cfg.qp_feasibility_tolerance;
    if (p.recovering) {
      const double reach = block_metric(b, v);
      if (p.metric0 - reach <= stall) {
        stalled = true;
        add_conflict(blocks[static_cast<std::size_t>(b)].fixture);
      }
      const double margin = std::max(reach, p.r_target) * cfg.exact_tolerance + 10.0 * cfg.qp_feasibility_tolerance;
      p.r_eff = std::min(std::max(p.r_eff, reach + margin), p.metric0);
      p.r_rows = p.r_eff;
    }
    if (p.inner_recovering) {
      const double reach = inner_metric(b, v);
      if (reach - p.metric0 <= stall) {
        stalled = true;
        add_conflict(blocks[static_cast<std::size_t>(b)].fixture);
      }
      const double margin = 10.0 * cfg.qp_feasibility_tolerance;
      p.inner_eff = std::max(std::min(p.inner_eff, reach - margin), p.metric0);
    }
  }
  if (stalled) add_conflict(kJointLimits);  // the limits stop it: nothing brings it back
  return true;
}

bool CycleSolver::Impl::recovery_stack() noexcept {
  // Stage B: stage A's objective, subject to the bounds AND every hard block, the violated
  // ones kept "not worse" (r_eff = their value at q). Returns true when every violated block
  // makes at least recovery_min_progress of the progress stage A found possible; r_eff is then
  // set to what this solve reached. Otherwise the stalled fixtures are added to the conflict.
  for (int b : hard) {
    BlockPlan& p = plan[static_cast<std::size_t>(b)];
    if (p.recovering) {
      p.r_required = p.r_eff;
      p.r_eff = p.metric0;
      p.r_rows = p.r_eff;
    }
    if (p.inner_recovering) {
      p.inner_required = p.inner_eff;
      p.inner_eff = p.metric0;
    }
  }
  qp.H.topLeftCorner(n, n) = rec.H.topLeftCorner(n, n);
  qp.g.head(n) = rec.g.head(n);
  const LoopOutcome out = run_loop(qp, false);
  bool ok = out == LoopOutcome::solved;
  if (ok) x_rec = solver.result().x;
  const double tiny = 10.0 * cfg.qp_feasibility_tolerance;
  for (int b : hard) {
    BlockPlan& p = plan[static_cast<std::size_t>(b)];
    if (!p.recovering && !p.inner_recovering) continue;
    const int fx = blocks[static_cast<std::size_t>(b)].fixture;
    const Vec3 v = ok ? block_value(b, x_rec) : Vec3::Zero();
    if (p.recovering) {
      const double required = p.metric0 - p.r_required;
      if (ok) {
        const double reach = block_metric(b, v);
        const double progress = p.metric0 - reach;
        if (!(required > tiny) || progress < cfg.recovery_min_progress * required) {
          ok = false;
          add_conflict(fx);
          if (!(required > tiny)) add_conflict(kJointLimits);
        }
        const double margin = std::max(reach, p.r_target) * cfg.exact_tolerance + tiny;
        p.r_eff = std::min(std::max(p.r_required, reach + margin), p.metric0);
      } else {
        p.r_eff = p.r_required;
      }
      p.r_rows = p.r_eff;
      p.allowance = cut_allowance(p.r_eff, cfg);
    }
    if (p.inner_recovering) {
      const double required = p.inner_required - p.metric0;
      if (ok) {
        const double reach = inner_metric(b, v);
        const double progress = reach - p.metric0;
        if (!(required > tiny) || progress < cfg.recovery_min_progress * required) {
          ok = false;
          add_conflict(fx);
          if (!(required > tiny)) add_conflict(kJointLimits);
        }
        p.inner_eff = std::max(std::min(p.inner_required, reach - tiny), p.metric0);
      } else {
        p.inner_eff = p.inner_required;
      }
    }
  }
  qp.H.topLeftCorner(n, n) = H_main;
  qp.g.head(n) = g_main;
  return ok;
}

void CycleSolver::Impl::add_conflict(int who) noexcept {
  for (int c : res.conflicting)
    if (c == who) return;
  if (res.conflicting.size() < res.conflicting.capacity()) res.conflicting.push_back(who);
}

void CycleSolver::Impl::collect_conflict(const QpResult& r) noexcept {
  for (const ActiveConstraint& a : r.conflict) {
    switch (a.kind) {
      case ConstraintKind::inequality: {
        if (a.index < 0 || a.index >= qp.m) break;
        add_conflict(blocks[static_cast<std::size_t>(tags[static_cast<std::size_t>(a.index)].block)].fixture);
        break;
      }
      case ConstraintKind::lower_bound:
      case ConstraintKind::upper_bound: add_conflict(kJointLimits); break;
      case ConstraintKind::equality: break;
    }
  }
}

CycleStatus CycleSolver::Impl::solve_qp_modes() noexcept {
  qp.n = n;
  qp.p = 0;
  qp.H.topLeftCorner(n, n) = H_main;
  qp.g.head(n) = g_main;
  qp.lb.head(n) = lb;
  qp.ub.head(n) = ub;

  bool any_recovering = false;
  for (int b : hard) {
    const BlockPlan& p = plan[static_cast<std::size_t>(b)];
    any_recovering = any_recovering || p.recovering || p.inner_recovering;
  }
  res.recovering = any_recovering;

  bool stage_a_done = false;
  if (any_recovering && last_used_recovery) {
    // The last cycle needed the bounds-only recovery; skip the attempt that would fail again.
    if (!recovery_bounds_only()) return CycleStatus::solver_failure;
    if (stalled) return CycleStatus::infeasible;
    stage_a_done = true;
  }
  LoopOutcome out = run_loop(qp, true);
  if (out == LoopOutcome::infeasible && !any_recovering && near_outside) {
    // A block slightly outside could not simply be moved back in: plan it as recovering, or
    // (a facet block within its form's allowance) as not getting further out.
    plan_blocks(0.0, true);
    for (int b : hard) {
      const BlockPlan& p = plan[static_cast<std::size_t>(b)];
      any_recovering = any_recovering || p.recovering || p.inner_recovering;
    }
    res.recovering = any_recovering;
    if (any_recovering || gauge_held) out = run_loop(qp, true);
  }
  if (out == LoopOutcome::infeasible && any_recovering && !stage_a_done) {
    if (!recovery_bounds_only()) return CycleStatus::solver_failure;
    last_used_recovery = true;
    if (stalled) return CycleStatus::infeasible;
    stage_a_done = true;
    out = run_loop(qp, true);
  }
  last_used_recovery = stage_a_done;
  if (out == LoopOutcome::infeasible) {
    collect_conflict(solver.result());
    if (!any_recovering) return CycleStatus::infeasible;
    // Stage B: can the violated fixtures make progress with the others kept?
    if (!recovery_stack()) return CycleStatus::infeasible;
    res.conflicting.clear();
    out = run_loop(qp, false);
    if (out == LoopOutcome::infeasible) {
      collect_conflict(solver.result());
      return CycleStatus::infeasible;
    }
  }
  if (out == LoopOutcome::failure) return CycleStatus::solver_failure;
  // rows_exhausted: a cut budget ran out; the step goes to verification as it is.
  const QpResult& r = solver.result();
  if (r.status != QpStatus::solved) return CycleStatus::solver_failure;
  dq = r.x;
  res.rows = qp.m;
  remember(r);
  return CycleStatus::ok;
}

CycleStatus CycleSolver::Impl::resolve_qp() noexcept {
  // The main problem again with the current plan (after tighten()), warm from this cycle.
  return solve_qp_shifted(0.0);
}

CycleStatus CycleSolver::Impl::solve_qp_shifted(double mu) noexcept {
  // The main QP with the Hessian H + μI and the current plan, warm from this cycle.
  qp.n = n;
  qp.p = 0;
  qp.H.topLeftCorner(n, n) = H_main;
  for (int i = 0; i < n; ++i) qp.H(i, i) += mu;
  qp.g.head(n) = g_main;
  qp.lb.head(n) = lb;
  qp.ub.head(n) = ub;
  const LoopOutcome out = run_loop(qp, true);
  if (out == LoopOutcome::infeasible) {
    collect_conflict(solver.result());
    return CycleStatus::infeasible;
  }
  if (out == LoopOutcome::failure || solver.result().status != QpStatus::solved) return CycleStatus::solver_failure;
  dq = solver.result().x;
  res.rows = qp.m;
  remember(solver.result());
  return CycleStatus::ok;
}

void CycleSolver::Impl::build_nonlinear() noexcept {
  // Objective and bounds of the cycle; every ball (and a shell's outer side) as the norm
  // ‖a + BΔq‖ ≤ r_eff, a shell's inner side as ‖a + BΔq‖ ≥ inner_eff, scalar blocks as rows.
  nl.n = n;
  nl.m = 0;
  nl.p = 0;
  nl.H.topLeftCorner(n, n) = H_main;
  nl.g.head(n) = g_main;
  nl.lb.head(n) = lb;
  nl.ub.head(n) = ub;
  norm_count = 0;
  for (int b : hard) {
    const ConstraintBlock& blk = blocks[static_cast<std::size_t>(b)];
    const BlockPlan& p = plan[static_cast<std::size_t>(b)];
    auto add_norm = [&](double radius, NormSense sense) {
      NormConstraint& c = norms[static_cast<std::size_t>(norm_count++)];
      c.dim = blk.dim;
      c.a = blk.a;
      c.B = blk.B;  // same size: no allocation
      c.radius = std::max(radius, 0.0);
      c.sense = sense;
    };
    switch (blk.shape) {
      case BlockShape::ball: add_norm(p.r_eff, NormSense::less_equal); break;
      case BlockShape::shell:
        add_norm(p.r_eff, NormSense::less_equal);
        if (p.inner_eff > 0.0) add_norm(p.inner_eff, NormSense::greater_equal);
        break;
      case BlockShape::halfspace:
      case BlockShape::slab:
        for (int sign : {1, -1}) {
          if (sign < 0 && blk.shape == BlockShape::halfspace) break;
          const int m = nl.m++;
          for (int j = 0; j < n; ++j) nl.A(m, j) = sign * blk.B(0, j);
          nl.b[m] = p.r_eff - sign * blk.a[0];
        }
        break;
    }
  }
}

QpStatus CycleSolver::Impl::run_sqp(const VecX* start) noexcept {
  const auto t0 = Clock::now();
  const QpResult& r =
      sqp->solve(nl, std::span<const NormConstraint>(norms.data(), static_cast<std::size_t>(norm_count)), start);
  timed(r, t0);
  if (r.status == QpStatus::solved) dq = r.x;
  return r.status;
}

CycleStatus CycleSolver::Impl::solve_nonlinear() noexcept {
  bool any_recovering = false;
  for (int b : hard) {
    BlockPlan& p = plan[static_cast<std::size_t>(b)];
    any_recovering = any_recovering || p.recovering || p.inner_recovering;
    p.allowance += solver_slack(cfg.mode);
  }
  res.recovering = any_recovering;
  const bool stage_a = any_recovering && last_used_recovery;
  if (stage_a && !recovery_bounds_only()) return CycleStatus::solver_failure;
  if (stage_a && stalled) return CycleStatus::infeasible;
  build_nonlinear();
  if (run_sqp(nullptr) == QpStatus::solved) {
    last_used_recovery = stage_a;
    return CycleStatus::ok;
  }
  // SLSQP did not solve: classify with the exact form (cutting planes on the same norms),
  // which also runs the recovery stages and names conflicts; then SLSQP again from the
  // exact-form solution with the radii that made the problem feasible, falling back to that
  // solution (within the cutting-plane tolerance of the norms) if SLSQP still fails.
  const CycleStatus st = solve_qp_modes();
  if (st != CycleStatus::ok) return st;
  x0 = dq;
  build_nonlinear();
  if (run_sqp(&x0) != QpStatus::solved) dq = x0;
  return CycleStatus::ok;
}

CycleStatus CycleSolver::Impl::solve_shifted(double mu) noexcept {
  // The cycle's problem with the Hessian H + μI (the ‖Δq‖ bound's multiplier), warm.
  if (cfg.mode == SolveMode::nonlinear) {
    nl.H.topLeftCorner(n, n) = H_main;
    for (int i = 0; i < n; ++i) nl.H(i, i) += mu;
    x0 = dq;
    return run_sqp(&x0) == QpStatus::solved ? CycleStatus::ok : CycleStatus::solver_failure;
  }
  return solve_qp_shifted(mu);
}

CycleStatus CycleSolver::Impl::enforce_step_norm() noexcept {
  // ‖Δq‖ ≤ s exactly: the solution of the problem with the ball is the solution of the problem
  // without it and with H + μI, for the μ ≥ 0 at which ‖Δq(μ)‖ = s (KKT; ‖Δq(μ)‖ does not
  // increase with μ). 1/‖Δq(μ)‖ is nearly linear in μ (exactly so for H = hI and no active
  // rows), so regula falsi on it (Illinois variant) converges in a few warm solves.
  if (step_norm <= 0.0) return CycleStatus::ok;
  const double s = step_norm, upper = s * (1.0 + cfg.exact_tolerance), lower = s * (1.0 - 1e-4);
  double nx = dq.norm();
  if (nx <= upper) return CycleStatus::ok;
  double h = 0.0;
  for (int i = 0; i < n; ++i) h = std::max(h, H_main(i, i));
  h = std::max(h, 1e-12);
  double mu_lo = 0.0, f_lo = 1.0 / nx - 1.0 / s, mu_hi = 0.0, f_hi = 0.0;
  bool have_hi = false, have_best = false;
  int side = 0;  // Illinois: which end was kept last
  double mu = h * (nx / s - 1.0);
  for (int it = 0; it < 60; ++it) {
    const CycleStatus st = solve_shifted(mu);
    ++res.rounds;
    if (st != CycleStatus::ok) return st;
    nx = dq.norm();
    const double f = 1.0 / nx - 1.0 / s;
    if (nx <= upper) {
      dq_best = dq;
      have_best = true;
      if (nx >= lower) break;
      mu_hi = mu;
      f_hi = f;
      have_hi = true;
      if (side == 1) f_lo *= 0.5;
      side = 1;
    } else {
      mu_lo = mu;
      f_lo = f;
      if (side == -1 && have_hi) f_hi *= 0.5;
      side = -1;
    }
    double next;
    if (have_hi) {
      next = mu_lo - f_lo * (mu_hi - mu_lo) / (f_hi - f_lo);
      if (!(next > mu_lo && next < mu_hi)) next = 0.5 * (mu_lo + mu_hi);
      if (mu_hi - mu_lo <= 1e-14 * mu_hi) break;
    } else {
      next = std::max(4.0 * mu, h);
    }
    if (!(next < 1e18 * h)) break;
    mu = next;
  }
  if (!have_best) {
    add_conflict(kStepNormBound);
    return CycleStatus::infeasible;
  }
  dq = dq_best;
  return CycleStatus::ok;
}

CycleStatus CycleSolver::Impl::verify(const Eigen::Ref<const VecX>& q) noexcept {
  if (!dq.allFinite()) return CycleStatus::solver_failure;
  // Limits: increment limits, and position limits (or not worse when already outside).
  for (int k = 0; k < n; ++k) {
    const double step = model.velocity_limits()[k] * cfg.velocity_scale * cfg.dt;
    // The solvers meet bounds to an absolute tolerance (1e-10), which is more than a whole
    // increment of a very slow joint: the increment limit is a promise to the hardware, so
    // the step is put exactly on it (a change within that tolerance; the fixtures are
    // checked below on the clamped step). Far beyond it, the check fails instead.
    if (std::abs(dq[k]) > step && std::abs(dq[k]) <= step + cfg.qp_feasibility_tolerance)
      dq[k] = std::copysign(step, dq[k]);
    const double slack = 1e-9 * step + 1e-15;
    if (std::abs(dq[k]) > step + slack) {
      res.failed_fixture = kJointLimits;
      return CycleStatus::verification_failed;
    }
    const double qn = q[k] + dq[k];
    const double lo = model.lower_limits()[k], hi = model.upper_limits()[k];
    const double pos_slack = 1e-12 * std::max(1.0, std::abs(qn)) + slack;
    if ((qn < lo - pos_slack && qn < q[k] - pos_slack) || (qn > hi + pos_slack && qn > q[k] + pos_slack)) {
      res.failed_fixture = kJointLimits;
      return CycleStatus::verification_failed;
    }
  }
  if (step_norm > 0.0 && dq.norm() > step_norm * (1.0 + cfg.exact_tolerance) + 1e-15) {
    res.failed_fixture = kStepNormBound;
    return CycleStatus::verification_failed;
  }
  q_next = q + dq;
  probe.probe(q_next, res.after);
  // Hard fixtures: true residual within what the form allows, or not worse than before.
  for (std::size_t f = 0; f < fixtures.size(); ++f) {
    const double t = fixtures[f]->residual(res.after);
    res.residuals[f] = t;
    if (fixtures[f]->options().role != FixtureRole::hard) continue;
    double allow = 0.0;
    for (int b = first_block[f]; b < first_block[f + 1]; ++b)
      allow = std::max(allow, plan[static_cast<std::size_t>(b)].allowance);
    // Accepted: within the threshold (what the form allows + verification and second-order
    // slack), or — for a fixture that was violated beyond it — not worse than before.
    const double threshold = acceptance_threshold(allow, cfg);
    const double before = res.residuals_before[f];
    const double limit = std::max(threshold, before);
    if (!std::isfinite(t) || t > limit) {
      res.failed_fixture = static_cast<int>(f);
      excess = std::isfinite(t) ? t - limit : kInf;
      return CycleStatus::verification_failed;
    }
  }
  return CycleStatus::ok;
}

bool CycleSolver::Impl::tighten(int f, double by) noexcept {
  // The step's linear prediction v = a + BΔq met the bounds, the true residual does not: the
  // second-order terms. Measure them per block — the fixture linearized again at the state
  // after the step gives the true task vector, whose norm (basis-independent) or value is
  // compared with the prediction's — and move each block's bound inside the prediction by
  // that error plus half the verification slack, so that the re-solve lands inside. If no
  // block shows such an error (the excess has another cause), every near-active block is
  // tightened by twice the fixture's excess instead.
  if (!(by < kInf)) return false;
  const std::size_t fi = static_cast<std::size_t>(f);
  const int b0 = first_block[fi], count = first_block[fi + 1] - b0;
  if (count <= 0) return false;
  fixtures[fi]->linearize(res.after, std::span<ConstraintBlock>(scratch.data(), static_cast<std::size_t>(count)));
  const double margin = 0.5 * (cfg.verify_tolerance + cfg.second_order_tolerance);
  const bool sqp_norms = cfg.mode == SolveMode::nonlinear;
  bool any = false;
  for (int pass = 0; pass < 3 && !any; ++pass) {
    for (int i = 0; i < count; ++i) {
      const int b = b0 + i;
      BlockPlan& p = plan[static_cast<std::size_t>(b)];
      if (!p.hard || p.treat == BlockForm::none) continue;
      const ConstraintBlock& blk = blocks[static_cast<std::size_t>(b)];
      const ConstraintBlock& after = scratch[static_cast<std::size_t>(i)];
      const int k = blk.dim;
      const Vec3 v = block_value(b, dq);
      const double t_norm = norm_k(after.a, k), p_norm = norm_k(v, k);
      // Inner side of a shell: true radius below the prediction.
      if (blk.shape == BlockShape::shell && p.inner_eff > 0.0) {
        const double pred_in = sqp_norms ? p_norm : p.u.dot(v);
        const double e_in = pass < 2 ? pred_in - t_norm : 2.0 * by;
        if (e_in > 0.0 && (pass > 0 || t_norm < std::max(blk.inner, 0.0))) {
          const double in_new = std::max(p.inner_eff, pred_in) + e_in + margin;
          if (in_new < p.r_eff) {
            p.inner_eff = in_new;
            any = true;
          }
        }
      }
      // Outer side (ball, shell), or the scalar bound.
      double pred, truth;
      if (blk.shape == BlockShape::halfspace) {
        pred = v[0];
        truth = after.a[0];
      } else if (blk.shape == BlockShape::slab) {
        pred = std::abs(v[0]);
        truth = std::abs(after.a[0]);
      } else if (p.treat == BlockForm::band) {
        // The band bounds ûᵀv, blind to the radial growth d²/2R of a tangential step d: if
        // that is what failed, this block falls back to its exact form (cutting planes).
        if (pass == 0 && t_norm <= blk.radius) continue;
        const double e2 = std::max(0.0, t_norm - p_norm);
        p.treat = BlockForm::cuts;
        p.r_eff = std::max(p.r_eff - e2 - margin, p.inner_eff > 0.0 ? p.inner_eff : 0.0);
        p.r_rows = p.r_eff;
        any = true;
        continue;
      } else {
        pred = p_norm;
        truth = t_norm;
      }
      double e = pass < 2 ? truth - pred : 2.0 * by;
      if (!(e > 0.0)) continue;
      double bound = p.r_eff, pred_rows = pred;
      if (p.treat == BlockForm::facets) {
        bound = p.r_rows;
        pred_rows = -kInf;
        const auto& N = blk.facets->directions;
        for (int j = 0; j < N.cols(); ++j) {
          double d = 0.0;
          for (int r = 0; r < k; ++r) d += N(r, j) * v[r];
          pred_rows = std::max(pred_rows, d);
        }
      }
      // pass 0: only blocks whose true value is beyond their radius; pass 1: any with an
      // error that are near their bound; pass 2: near-active blocks by the excess.
      if (pass == 0 && truth <= blk.radius) continue;
      if (pass > 0 && pred_rows < bound - e - margin) continue;
      const double b_new = std::min(bound, pred_rows) - e - margin;
      if (blk.shape != BlockShape::halfspace && b_new <= 0.0) continue;
      if (p.treat == BlockForm::facets) {
        p.r_eff = p.r_rows > 0.0 ? p.r_eff * (b_new / p.r_rows) : b_new;
        p.r_rows = b_new;
      } else {
        p.r_eff = b_new;
        p.r_rows = b_new;
      }
      any = true;
    }
  }
  return any;
}

void CycleSolver::Impl::hold(CycleStatus s) noexcept {
  res.status = s;
  res.dq.setZero();
  res.after = res.before;  // same size: no allocation
  for (std::size_t f = 0; f < fixtures.size(); ++f) res.residuals[f] = res.residuals_before[f];
}

const CycleResult& CycleSolver::Impl::step(const Eigen::Ref<const VecX>& q, const OperatorInput& in) noexcept {
  res.conflicting.clear();
  res.qp_iterations = 0;
  res.rounds = 0;
  res.solves = 0;
  res.corrections = 0;
  res.halvings = 0;
  res.rows = 0;
  res.recovering = false;
  res.failed_fixture = kJointLimits;
  res.qp_status = QpStatus::not_run;
  solve_time = Clock::duration::zero();

  if (q.size() != n || !q.allFinite() || !in.linear.allFinite() || !in.angular.allFinite()) {
    res.status = CycleStatus::invalid_input;
    res.dq.setZero();
    for (std::size_t f = 0; f < fixtures.size(); ++f) {
      res.residuals[f] = std::numeric_limits<double>::quiet_NaN();
      res.residuals_before[f] = std::numeric_limits<double>::quiet_NaN();
    }
    res.solve_time_s = 0.0;
    return res;
  }
  probe.probe(q, res.before);
  for (std::size_t f = 0; f < fixtures.size(); ++f) res.residuals_before[f] = fixtures[f]->residual(res.before);
  if (!linearize_all(res.before)) {
    hold(CycleStatus::invalid_input);
    res.solve_time_s = 0.0;
    return res;
  }
  const bool joints_outside = build_bounds(q, false);
  build_objective(res.before, in);
  plan_blocks(cfg.verify_tolerance + cfg.second_order_tolerance);

  CycleStatus st = CycleStatus::solver_failure;
  for (int attempt = 0; attempt < 2; ++attempt) {
    switch (cfg.mode) {
      case SolveMode::linear:
      case SolveMode::exact: st = solve_qp_modes(); break;
      case SolveMode::nonlinear: st = solve_nonlinear(); break;
    }
    if (st != CycleStatus::infeasible || !joints_outside || attempt > 0) break;
    // A joint outside its limits cannot be brought back at full rate with the hard
    // fixtures kept: keep it from going further out instead, and try again.
    res.conflicting.clear();
    build_bounds(q, true);
    plan_blocks(cfg.verify_tolerance + cfg.second_order_tolerance);
  }
  if (st == CycleStatus::ok) st = enforce_step_norm();
  res.solve_time_s = std::chrono::duration<double>(solve_time).count();
  if (st != CycleStatus::ok) {
    hold(st);
    return res;
  }
  st = verify(q);
  for (int c = 0; st == CycleStatus::verification_failed && res.failed_fixture >= 0 && c < cfg.verify_corrections; ++c) {
    if (!tighten(res.failed_fixture, excess)) break;
    ++res.corrections;
    dq_full = dq;  // the step that failed: shortened below if the correction fails
    const int failed = res.failed_fixture;
    if (cfg.mode == SolveMode::nonlinear) {
      x0 = dq;
      build_nonlinear();
      st = run_sqp(&x0) == QpStatus::solved ? CycleStatus::ok : resolve_qp();
    } else {
      st = resolve_qp();
    }
    if (st == CycleStatus::ok) st = enforce_step_norm();
    res.solve_time_s = std::chrono::duration<double>(solve_time).count();
    if (st != CycleStatus::ok) {
      // The tightened problem has no solution (the excess ate the room left by the other
      // fixtures): not a conflict of the stack, so go back to the failed step and shorten it.
      dq = dq_full;
      res.failed_fixture = failed;
      res.conflicting.clear();
      st = CycleStatus::verification_failed;
      break;
    }
    st = verify(q);
  }
  if (st == CycleStatus::verification_failed && res.failed_fixture >= 0 && cfg.verify_halvings > 0) {
    // Shorter steps along the same direction (see CycleConfig::verify_halvings); each one is
    // verified in full, so a pass is as safe as the full step's would have been.
    dq_full = dq;
    double alpha = 1.0;
    while (st == CycleStatus::verification_failed && res.failed_fixture >= 0 && res.halvings < cfg.verify_halvings) {
      alpha *= 0.5;
      ++res.halvings;
      dq = alpha * dq_full;
      st = verify(q);
    }
  }
  if (st != CycleStatus::ok) {
    hold(st);
    return res;
  }
  if (cfg.dead_band > 0.0 && !res.recovering && dq.norm() < cfg.dead_band) {
    hold(CycleStatus::dead_band);
    return res;
  }
  res.status = CycleStatus::ok;
  res.dq = dq;
  return res;
}

// ------------------------------------------------------------------------------------------

CycleSolver::CycleSolver(const RobotModel& model, std::vector<std::unique_ptr<Fixture>> fixtures, CycleConfig config)
    : impl_(std::make_unique<Impl>(model, std::move(fixtures), config)) {}
CycleSolver::~CycleSolver() = default;
CycleSolver::CycleSolver(CycleSolver&&) noexcept = default;
CycleSolver& CycleSolver::operator=(CycleSolver&&) noexcept = default;

const CycleResult& CycleSolver::step(const Eigen::Ref<const VecX>& q, const OperatorInput& input) noexcept {
  return impl_->step(q, input);
}
const QpProblem& CycleSolver::last_problem() const noexcept { return impl_->qp; }
const RobotModel& CycleSolver::model() const noexcept { return impl_->model; }
const CycleConfig& CycleSolver::config() const noexcept { return impl_->cfg; }
int CycleSolver::fixture_count() const noexcept { return static_cast<int>(impl_->fixtures.size()); }
const Fixture& CycleSolver::fixture(int i) const {
  if (i < 0 || i >= fixture_count())
    throw std::out_of_range("CycleSolver::fixture: index " + std::to_string(i) + " outside [0, " +
                            std::to_string(fixture_count()) + ")");
  return *impl_->fixtures[static_cast<std::size_t>(i)];
}

}  // namespace vfix
