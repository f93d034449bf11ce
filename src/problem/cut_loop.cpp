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
      guarded_(static_cast<std::size_t>(rows.blocks().block_count()), 0),
      stale_(static_cast<std::size_t>(rows.blocks().block_count()), 0),
      lower_(VecX::Zero(dof)),
      upper_(VecX::Zero(dof)) {
  warm_.reserve(static_cast<std::size_t>(max_rows + 2 * dof));
}

LoopOutcome CutLoop::run(QpProblem& pb, bool use_memory, SolveLog& log, CycleResult& result) noexcept {
  rows_->begin(pb);
  pb_ = &pb;
  hessian_ = Hessian::unknown;  // H is the same in every round of this run: factorized once
  std::fill(excess_.begin(), excess_.end(), kInf);
  std::fill(cut_bounds_.begin(), cut_bounds_.end(), 0);
  std::fill(guarded_.begin(), guarded_.end(), std::uint8_t{0});
  // A ball's remembered cut is last cycle's tangent: a step pushed in a new direction slides
  // along it into bounds that the step onto this cycle's boundary point leaves, and the
  // resume drops them one by one. So the rounds go without the bounds not remembered until
  // no row is violated; the dual method then adds those still violated, and the result is
  // the bounded problem's. With boundary cuts, a ball whose remembered cut was stale in the
  // last run starts without it: its boundary point comes as well from the solve without the
  // cut, and the resume need not drop it (cuts at v/‖v‖ build on the old ones).
  warm_.clear();
  const bool warm = use_memory && config_->warm_start;
  const bool lift = warm && lifts_bounds();
  std::span<const std::uint8_t> stale;
  if (lift && config_->exact_boundary_cuts) stale = stale_;
  if (warm) rows_->add_remembered(pb, warm_, stale);
  if (!config_->lazy_rows && !rows_->add_all(pb)) return LoopOutcome::rows_exhausted;
  relaxed_ = lift;
  if (relaxed_) relax_bounds(pb);
  const LoopOutcome outcome = rounds(pb, log, result);
  if (relaxed_) restore_bounds(pb);
  judge_remembered_cuts(lift && outcome == LoopOutcome::solved);
  return outcome;
}

LoopOutcome CutLoop::rounds(QpProblem& pb, SolveLog& log, CycleResult& result) noexcept {
  const QpResult* r = warm_.empty() ? &solver_->solve(pb) : &solver_->solve(pb, warm_);
  log.record(*r);
  for (int round = 0;; ++round) {
    if (relaxed_ && r->status != QpStatus::solved) {
      // Statuses and conflicts are the bounded problem's: solve it as it is.
      restore_bounds(pb);
      r = &solver_->solve(pb, warm_, true);
      log.record(*r);
    }
    if (r->status == QpStatus::infeasible) return LoopOutcome::infeasible;
    if (r->status != QpStatus::solved) return LoopOutcome::failure;
    const int added = rows_->separate(pb, r->x, this);
    if (added < 0) {
      // No room for more rows: the step still ends in the box.
      if (relaxed_ && restore_bounds(pb) == BoundsAt::x_beyond) resume(pb, log, result);
      return LoopOutcome::rows_exhausted;
    }
    if (added == 0 && (!relaxed_ || restore_bounds(pb) == BoundsAt::x_within)) return LoopOutcome::solved;
    if (round >= config_->max_rounds) return LoopOutcome::rows_exhausted;
    // The last resume the budget allows has every bound in, so the step ends in the box.
    if (relaxed_ && round + 1 >= config_->max_rounds) restore_bounds(pb);
    r = &resume(pb, log, result);
  }
}

const QpResult& CutLoop::resume(QpProblem& pb, SolveLog& log, CycleResult& result) noexcept {
  const QpResult& r = solver_->resume(pb);
  log.record(r);
  ++result.rounds;
  return r;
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

bool CutLoop::is_ball_cut(const RowTag& t) const noexcept {
  return t.kind == RowKind::outer && t.facet < 0 && t.block >= 0 &&
         rows_->blocks().block(t.block).dim >= kBoundaryCutMinDim;
}

bool CutLoop::lifts_bounds() const noexcept {
  if (!config_->lazy_bounds || config_->max_rounds < 1) return false;
  const auto memory = rows_->remembered();
  if (std::none_of(memory.begin(), memory.end(), [this](const RowTag& t) { return is_ball_cut(t); })) return false;
  // A recovering block moves toward its set as far as the bounds let it: they shape its step.
  for (int b : rows_->blocks().hard())
    if (rows_->blocks().plan_of(b).recovering) return false;
  return true;
}

void CutLoop::judge_remembered_cuts(bool solved) noexcept {
  // The remembered cut d alone would have ended the run within the tolerance when the step
  // slid along it by less than √(2τ) rad from the minimum: ‖v‖ ≈ r/cos θ ≤ r(1 + τ).
  std::fill(stale_.begin(), stale_.end(), std::uint8_t{0});
  if (!solved) return;
  const double cos_limit = std::cos(std::sqrt(2.0 * config_->exact_tolerance));
  const VecX& x = solver_->result().x;
  for (const RowTag& t : rows_->remembered()) {
    if (!is_ball_cut(t)) continue;
    const Vec3 v = rows_->blocks().value(t.block, x);
    stale_[static_cast<std::size_t>(t.block)] = t.dir.dot(v) < cos_limit * v.norm();
  }
}

void CutLoop::relax_bounds(QpProblem& pb) noexcept {
  const int n = pb.n;
  lower_.head(n) = pb.lb.head(n);
  upper_.head(n) = pb.ub.head(n);
  pb.lb.head(n).setConstant(-kInf);
  pb.ub.head(n).setConstant(kInf);
  for (const ActiveConstraint& a : warm_) {
    if (a.kind == ConstraintKind::lower_bound) pb.lb[a.index] = lower_[a.index];
    if (a.kind == ConstraintKind::upper_bound) pb.ub[a.index] = upper_[a.index];
  }
}

CutLoop::BoundsAt CutLoop::restore_bounds(QpProblem& pb) noexcept {
  const int n = pb.n;
  pb.lb.head(n) = lower_.head(n);
  pb.ub.head(n) = upper_.head(n);
  relaxed_ = false;
  const VecX& x = solver_->result().x;
  const double tolerance = solver_->settings().feasibility_tolerance;
  for (int k = 0; k < n && k < x.size(); ++k)
    if (x[k] < lower_[k] - tolerance || x[k] > upper_[k] + tolerance) return BoundsAt::x_beyond;
  return BoundsAt::x_within;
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
