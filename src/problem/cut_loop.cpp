// The cut loop (docs/cycle.md, "Lazy rows and cutting planes").
#include "cut_loop.hpp"

#include <algorithm>

namespace vfix::detail {

namespace {

/// A ball's next boundary cut must find it at most this fraction of its last excess outside.
constexpr double kBoundaryProgress = 0.1;
/// Balls of lower dimension are cut at v/‖v‖ on their own: a 1-D ball's cut there is its
/// boundary, and a disk's (the port RCM's, its polygon and last cuts kept between cycles)
/// ends within the tolerance in one or two rounds, which cost less than one boundary point
/// (docs/cycle.md). With a ball of this dimension on its boundary they take the joint
/// boundary point instead: cut at v/‖v‖ while that ball's cut moves, a disk closes in on its
/// boundary by only a quarter per round.
constexpr int kBoundaryCutMinDim = 3;
/// A ball this far outside (‖v‖/r − 1) was reached by a step long enough to have run into
/// bounds that its boundary minimum leaves: its boundary solve releases them first.
constexpr double kLongStepExcess = 1.0;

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
      cut_bounds_(static_cast<std::size_t>(rows.blocks().block_count()), 0) {
  warm_.reserve(static_cast<std::size_t>(max_rows + 2 * dof));
}

LoopOutcome CutLoop::run(QpProblem& pb, bool use_memory, SolveLog& log, CycleResult& result) noexcept {
  rows_->begin(pb);
  pb_ = &pb;
  hessian_ = Hessian::unknown;  // H is the same in every round of this run: factorized once
  std::fill(excess_.begin(), excess_.end(), kInf);
  std::fill(cut_bounds_.begin(), cut_bounds_.end(), 0);
  warm_.clear();
  if (use_memory && config_->warm_start) rows_->add_remembered(pb, warm_);
  if (!config_->lazy_rows && !rows_->add_all(pb)) return LoopOutcome::rows_exhausted;
  auto t0 = Clock::now();
  const QpResult* r = warm_.empty() ? &solver_->solve(pb) : &solver_->solve(pb, warm_);
  log.record(*r, t0);
  for (int round = 0;; ++round) {
    if (r->status == QpStatus::infeasible) return LoopOutcome::infeasible;
    if (r->status != QpStatus::solved) return LoopOutcome::failure;
    chosen_ = -1;  // the joint boundary of this solve: not yet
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

void CutLoop::hold_active(std::span<const int> balls, std::span<Vec3> w, bool hold_bounds) noexcept {
  // The last solve's active rows are held, but for the cuts of `balls`: their multipliers λⱼ
  // and directions dⱼ give w = Σ λⱼdⱼ per ball (the value without the ball is v + M w). Bounds
  // not held are released with their multipliers (upper: +eⱼ, lower: −eⱼ).
  const QpResult& r = solver_->result();
  ball_.release_all();
  for (Vec3& wi : w) wi.setZero();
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
      const auto in = std::find(balls.begin(), balls.end(), t.block);
      if (in != balls.end() && t.kind == RowKind::outer && t.facet < 0)
        w[static_cast<std::size_t>(in - balls.begin())] += mu * t.dir;
      else
        ball_.hold(pb_->A.row(a.index));
    }
  }
}

bool CutLoop::cut_3d_ball_active() const noexcept {
  for (const ActiveConstraint& a : solver_->result().active) {
    if (a.kind != ConstraintKind::inequality) continue;
    const RowTag& t = rows_->tag(a.index);
    if (t.kind == RowKind::outer && t.facet < 0 && rows_->blocks().block(t.block).dim >= kBoundaryCutMinDim)
      return true;
  }
  return false;
}

int CutLoop::balls_on_boundary(std::span<int> balls) const noexcept {
  // The cut blocks outside their ball or held on a cut: the ones active at the joint minimum.
  const CycleBlocks& blocks = rows_->blocks();
  const QpResult& r = solver_->result();
  int count = 0;
  for (int b : blocks.hard()) {
    const BlockPlan& p = blocks.plan_of(b);
    if (p.form != BlockForm::cuts) continue;
    bool on = norm_k(blocks.value(b, r.x), blocks.block(b).dim) > p.r_eff;
    for (const ActiveConstraint& a : r.active)
      on = on || (a.kind == ConstraintKind::inequality && rows_->tag(a.index).block == b &&
                  rows_->tag(a.index).kind == RowKind::outer);
    if (!on) continue;
    if (count == static_cast<int>(balls.size())) return -1;
    balls[static_cast<std::size_t>(count++)] = b;
  }
  return count;
}

void CutLoop::solve_joint() noexcept {
  chosen_ = 0;
  std::array<int, BallBoundary::kMaxBalls> balls{};
  const int count = balls_on_boundary(balls);
  if (count < 2) return;  // one ball: choose() solves it alone
  const auto on = std::span(balls).first(static_cast<std::size_t>(count));
  const CycleBlocks& blocks = rows_->blocks();
  if (std::none_of(on.begin(), on.end(), [&](int b) { return blocks.block(b).dim >= kBoundaryCutMinDim; })) return;
  if (!factorized()) return;
  std::array<Vec3, BallBoundary::kMaxBalls> w{}, v_star{};
  std::array<BallTerm, BallBoundary::kMaxBalls> terms{};
  bool found = false;
  for (bool hold_bounds : {!release_first_, release_first_}) {  // held bounds may leave the balls out of reach
    if (found) break;
    hold_active(on, std::span(w).first(on.size()), hold_bounds);
    for (int i = 0; i < count; ++i) {
      const ConstraintBlock& blk = blocks.block(balls[i]);
      terms[i] = BallTerm{.B = &blk.B,
                          .k = blk.dim,
                          .v = blocks.value(balls[i], solver_->result().x),
                          .w = w[i],
                          .r = blocks.plan_of(balls[i]).r_eff};
    }
    found = ball_.boundary_points(std::span(terms).first(on.size()), v_star);
  }
  if (!found) return;
  for (int i = 0; i < count; ++i) {
    if (!(v_star[i].norm() > 0.0)) continue;
    chosen_block_[static_cast<std::size_t>(chosen_)] = balls[i];
    chosen_dir_[static_cast<std::size_t>(chosen_++)] = v_star[i] / v_star[i].norm();
  }
}

bool CutLoop::factorized() noexcept {
  if (hessian_ == Hessian::unknown) hessian_ = ball_.factorize(pb_->H, pb_->n) ? Hessian::factorized : Hessian::failed;
  return hessian_ == Hessian::factorized;
}

bool CutLoop::choose(int b, const Vec3& v, Vec3& dir) noexcept {
  if (!config_->exact_boundary_cuts || !pb_) return false;
  const ConstraintBlock& blk = rows_->blocks().block(b);
  if (blk.dim < kBoundaryCutMinDim && chosen_ < 0 && !cut_3d_ball_active()) return false;  // no joint point to take
  // A boundary cut that did not bring the ball's excess down tenfold (its active set was not
  // the one held) gives way to cuts at v/‖v‖, which always progress, until the solve's
  // active bounds change: a point from the new ones is another guess, not the same again.
  double& last = excess_[static_cast<std::size_t>(b)];
  std::uint64_t& bounds = cut_bounds_[static_cast<std::size_t>(b)];
  const double excess = norm_k(v, blk.dim) / rows_->blocks().plan_of(b).r_eff - 1.0;
  const std::uint64_t active_bounds = bounds_signature(solver_->result());
  if (!(excess < kBoundaryProgress * last) && active_bounds == bounds) return false;
  release_first_ = excess > kLongStepExcess;
  if (chosen_ < 0) solve_joint();
  for (int i = 0; i < chosen_; ++i) {
    if (chosen_block_[static_cast<std::size_t>(i)] != b) continue;
    dir = chosen_dir_[static_cast<std::size_t>(i)];
    last = excess;
    bounds = active_bounds;
    return true;
  }
  if (blk.dim < kBoundaryCutMinDim) return false;
  last = excess;
  bounds = active_bounds;
  if (!factorized()) return false;
  for (bool hold_bounds : {!release_first_, release_first_}) {  // held bounds may leave the ball out of reach
    Vec3 w, point;
    hold_active(std::span(&b, 1), std::span(&w, 1), hold_bounds);
    if (!ball_.boundary_point(blk.B, blk.dim, v, w, rows_->blocks().plan_of(b).r_eff, point)) continue;
    dir = point / point.norm();
    return true;
  }
  return false;
}

}  // namespace vfix::detail
