// The cut loop (docs/cycle.md, "Lazy rows and cutting planes").
#include "cut_loop.hpp"

#include <algorithm>
#include <cmath>

namespace vfix::detail {

namespace {

/// A ball's next boundary cut must find it at most this fraction of its last excess outside.
constexpr double kBoundaryProgress = 0.1;
/// Balls of lower dimension are cut at v/‖v‖: a 1-D ball's cut there is its boundary, and a
/// disk's (the port RCM's, its polygon and last cuts kept between cycles) ends within the
/// tolerance in one or two rounds, which cost less than one boundary point (docs/cycle.md).
constexpr int kBoundaryCutMinDim = 3;
/// A ball this far outside (‖v‖/r − 1) was reached by a step long enough to have run into
/// bounds that its boundary minimum leaves: its boundary solve releases them first.
constexpr double kLongStepExcess = 1.0;
/// Largest angle [rad] between a disk's active cut and v at which a guard cut is placed.
constexpr double kGuardTurn = 0.1;

/// The active bounds of a solve as a number (0: none): equal numbers, the same bounds.
std::uint64_t bounds_signature(const QpResult& r) noexcept {
  std::uint64_t signature = 0;
  for (const ActiveConstraint& a : r.active)
    if (a.kind == ConstraintKind::lower_bound || a.kind == ConstraintKind::upper_bound)
      signature =
          signature * 131 + 2 * static_cast<std::uint64_t>(a.index) + (a.kind == ConstraintKind::upper_bound) + 1;
  return signature;
}

}  // namespace

CutLoop::CutLoop(RowGenerator& rows, ActiveSetQp& solver, const CycleConfig& config, int max_rows, int dof)
    : rows_(&rows),
      solver_(&solver),
      config_(&config),
      ball_(dof),
      excess_(static_cast<std::size_t>(rows.blocks().block_count()), kInf),
      cut_bounds_(static_cast<std::size_t>(rows.blocks().block_count()), 0),
      guarded_(static_cast<std::size_t>(rows.blocks().block_count()), 0) {
  warm_.reserve(static_cast<std::size_t>(max_rows + 2 * dof));
}

LoopOutcome CutLoop::run(QpProblem& pb, bool use_memory, SolveLog& log, CycleResult& result) noexcept {
  rows_->begin(pb);
  pb_ = &pb;
  hessian_ = Hessian::unknown;  // H is the same in every round of this run: factorized once
  std::fill(excess_.begin(), excess_.end(), kInf);
  std::fill(cut_bounds_.begin(), cut_bounds_.end(), 0);
  std::fill(guarded_.begin(), guarded_.end(), std::uint8_t{0});
  warm_.clear();
  if (use_memory && config_->warm_start) rows_->add_remembered(pb, warm_);
  if (!config_->lazy_rows && !rows_->add_all(pb)) return LoopOutcome::rows_exhausted;
  auto t0 = Clock::now();
  const QpResult* r = warm_.empty() ? &solver_->solve(pb) : &solver_->solve(pb, warm_);
  log.record(*r, t0);
  for (int round = 0;; ++round) {
    if (r->status == QpStatus::infeasible) return LoopOutcome::infeasible;
    if (r->status != QpStatus::solved) return LoopOutcome::failure;
    const int added = rows_->separate(pb, r->x, this);
    if (added < 0) return LoopOutcome::rows_exhausted;
    if (added == 0) return LoopOutcome::solved;
    if (round >= config_->max_rounds) return LoopOutcome::rows_exhausted;
    t0 = Clock::now();
    r = &solver_->resume(pb);
    log.record(*r, t0);
    ++result.rounds;
  }
}

void CutLoop::hold_active(int ball, Vec3& w, bool hold_bounds) noexcept {
  // The last solve's active rows are held, but for the ball's cuts: their multipliers λⱼ and
  // directions dⱼ give w = Σ λⱼdⱼ (the value without the ball is v + M w). Bounds not held
  // are released with their multipliers (upper: +eⱼ, lower: −eⱼ).
  const QpResult& r = solver_->result();
  ball_.release_all();
  w.setZero();
  for (std::size_t i = 0; i < r.active.size(); ++i) {
    const ActiveConstraint& a = r.active[i];
    const double mu = r.multipliers[static_cast<Eigen::Index>(i)];
    if (a.kind == ConstraintKind::equality) {
      ball_.hold(pb_->E.row(a.index));
    } else if (a.kind != ConstraintKind::inequality) {
      if (hold_bounds)
        ball_.hold_variable(a.index);
      else
        ball_.release_variable(a.index, a.kind == ConstraintKind::upper_bound ? mu : -mu);
    } else {
      const RowTag& t = rows_->tag(a.index);
      if (t.block == ball && t.kind == RowKind::outer && t.facet < 0)
        w += mu * t.dir;
      else
        ball_.hold(pb_->A.row(a.index));
    }
  }
}

bool CutLoop::factorized() noexcept {
  if (hessian_ == Hessian::unknown) {
    // The solver's factor of this run's H when it has one (the same H in every round).
    const MatX* inverse = solver_->inverse_factor();
    const bool ok = inverse != nullptr ? ball_.use_inverse_factor(*inverse, pb_->n) : ball_.factorize(pb_->H, pb_->n);
    hessian_ = ok ? Hessian::factorized : Hessian::failed;
  }
  return hessian_ == Hessian::factorized;
}

bool CutLoop::guard_cut(int b, const Vec3& v, Vec3& dir) noexcept {
  // Cuts at v/‖v‖ beside an active cut d of the same disk meet it at half their angle from it,
  // so each round halves the angle: from 0.04 rad to within the tolerance takes five rounds.
  // The two tangents at ±δ meet at 1/cos(δ/2) ≈ 1 + δ²/8 of the radius: δ = 2√τ keeps that
  // corner within r(1 + τ/2).
  std::uint8_t& used = guarded_[static_cast<std::size_t>(b)];
  const double delta = 2.0 * std::sqrt(config_->exact_tolerance);
  if (used || !(delta > 0.0) || rows_->blocks().plan_of(b).recovering) return false;
  const QpResult& r = solver_->result();
  const Vec3* d = nullptr;
  double largest = 0.0;
  for (std::size_t i = 0; i < r.active.size(); ++i) {
    const ActiveConstraint& a = r.active[i];
    if (a.kind != ConstraintKind::inequality) continue;
    const RowTag& t = rows_->tag(a.index);
    const double mu = r.multipliers[static_cast<Eigen::Index>(i)];
    if (t.block == b && t.kind == RowKind::outer && t.facet < 0 && mu > largest) {
      largest = mu;
      d = &t.dir;
    }
  }
  if (d == nullptr) return false;
  const double turn = std::atan2((*d)[0] * v[1] - (*d)[1] * v[0], (*d)[0] * v[0] + (*d)[1] * v[1]);
  // Within δ, v/‖v‖ is as near; beyond kGuardTurn the step has slid far along d, and the
  // minimum need not lie near it.
  if (!(std::abs(turn) > delta && std::abs(turn) <= kGuardTurn)) return false;
  const double c = std::cos(delta), s = std::copysign(std::sin(delta), turn);
  dir = Vec3(c * (*d)[0] - s * (*d)[1], s * (*d)[0] + c * (*d)[1], 0.0);
  used = 1;
  return true;
}

bool CutLoop::choose(int b, const Vec3& v, Vec3& dir) noexcept {
  const ConstraintBlock& blk = rows_->blocks().block(b);
  if (!config_->exact_boundary_cuts || !pb_) return false;
  if (blk.dim == 2) return guard_cut(b, v, dir);
  if (blk.dim < kBoundaryCutMinDim) return false;
  // A boundary cut that did not bring the ball's excess down tenfold (its active set was not
  // the one held) gives way to cuts at v/‖v‖, which always progress, until the solve's
  // active bounds change: a point from the new ones is another guess, not the same again.
  double& last = excess_[static_cast<std::size_t>(b)];
  std::uint64_t& bounds = cut_bounds_[static_cast<std::size_t>(b)];
  const double excess = norm_k(v, blk.dim) / rows_->blocks().plan_of(b).r_eff - 1.0;
  const std::uint64_t active_bounds = bounds_signature(solver_->result());
  if (!(excess < kBoundaryProgress * last) && active_bounds == bounds) return false;
  last = excess;
  bounds = active_bounds;
  if (!factorized()) return false;
  // Held bounds may leave the ball out of reach; a long step's may be left by the minimum.
  const bool release_first = excess > kLongStepExcess;
  for (bool hold_bounds : {!release_first, release_first}) {
    Vec3 w, point;
    hold_active(b, w, hold_bounds);
    if (!ball_.boundary_point(blk.B, blk.dim, v, w, rows_->blocks().plan_of(b).r_eff, point)) continue;
    dir = point / point.norm();
    return true;
  }
  return false;
}

}  // namespace vfix::detail
