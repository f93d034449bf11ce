// QP rows from the planned blocks (docs/cycle.md, "Lazy rows and cutting planes").
#include "row_generator.hpp"

#include <algorithm>

namespace vfix::detail {

namespace {

/// Bound on the rows of one problem, far above any real stack: keeps the workspace finite.
constexpr long kMaxRowsCap = 1'000'000;
/// Rows of one solve beyond the blocks' own: the step-norm bound's cuts and spare.
constexpr long kSpareRows = 8;
/// Single rows per block beyond its cut budget (upper, lower, inner, and one spare).
constexpr long kSingleRowsPerBlock = 4;
/// A cut is added once ‖v‖ exceeds r(1 + exact_tolerance) by this many feasibility tolerances,
/// so that the QP's own tolerance on the last cut does not add one more.
constexpr double kCutMarginTolerances = 10.0;

}  // namespace

RowGenerator::RowGenerator(const CycleBlocks& blocks, const CycleConfig& config, int max_rows)
    : blocks_(&blocks), config_(&config) {
  tags_.assign(static_cast<std::size_t>(max_rows), RowTag{});
  facet_used_.assign(static_cast<std::size_t>(std::max(blocks.facet_total(), 1)), 0);
  cuts_.assign(static_cast<std::size_t>(blocks.block_count()), 0);
  single_used_.assign(static_cast<std::size_t>(blocks.block_count()), 0);
  memory_.reserve(static_cast<std::size_t>(max_rows));
  memory_bounds_.reserve(static_cast<std::size_t>(2 * blocks.dof()));
}

int RowGenerator::max_rows_needed(const CycleBlocks& blocks, const CycleConfig& config) {
  // Remembered rows are a subset of one solve's rows.
  long total = kSpareRows;
  for (int b : blocks.hard()) {
    const ConstraintBlock& blk = blocks.block(b);
    if (blk.facets) total += blk.facets->count();
    total += config.exact_max_rounds + kSingleRowsPerBlock;
  }
  return static_cast<int>(std::min<long>(total, kMaxRowsCap));
}

void RowGenerator::begin(QpProblem& pb) noexcept {
  pb.m = 0;
  std::fill(facet_used_.begin(), facet_used_.end(), std::uint8_t{0});
  std::fill(cuts_.begin(), cuts_.end(), 0);
  std::fill(single_used_.begin(), single_used_.end(), std::uint8_t{0});
}

bool RowGenerator::claim(const RowTag& tag) noexcept {
  // The one rule for which rows a block may have in one solve: each facet once, cuts up to
  // the budget, each single row once (and only the ones its form has).
  if (tag.block < 0 || tag.block >= blocks_->block_count()) return false;
  const BlockPlan& p = blocks_->plan_of(tag.block);
  std::uint8_t& single = single_used_[static_cast<std::size_t>(tag.block)];
  const bool has_direction = p.u.squaredNorm() > 0.0;
  auto take = [&single](std::uint8_t bit, bool allowed) {
    const bool ok = allowed && !(single & bit);
    if (ok) single |= bit;
    return ok;
  };
  if (tag.kind == RowKind::inner) return take(kInnerRow, p.inner_eff > 0.0 && has_direction);
  if (p.form == BlockForm::facets && tag.facet >= 0) {
    std::uint8_t& used = facet_used_[static_cast<std::size_t>(p.facet_offset + tag.facet)];
    const bool ok = !used;
    used = 1;
    return ok;
  }
  if (tag.facet >= 0) return false;
  switch (p.form) {
    case BlockForm::band:
      return take(kUpperRow, has_direction);
    case BlockForm::cuts: {
      int& cuts = cuts_[static_cast<std::size_t>(tag.block)];
      if (cuts >= config_->exact_max_rounds) return false;
      ++cuts;
      return true;
    }
    case BlockForm::scalar: {
      const bool upper = tag.dir[0] > 0.0;
      return take(upper ? kUpperRow : kLowerRow, upper || blocks_->block(tag.block).shape == BlockShape::slab);
    }
    case BlockForm::facets:
    case BlockForm::none:
      return false;
  }
  return false;
}

bool RowGenerator::append(QpProblem& pb, const RowTag& tag) noexcept {
  if (pb.m >= pb.max_rows()) return false;
  const int m = pb.m;
  const ConstraintBlock& blk = blocks_->block(tag.block);
  const BlockPlan& p = blocks_->plan_of(tag.block);
  const int k = blk.dim;
  Vec3 d = tag.dir;
  double beta;
  if (tag.kind == RowKind::inner) {
    d = -p.u;  // −ûᵀ(a + BΔq) ≤ −inner
    beta = -p.inner_eff;
  } else if (p.form == BlockForm::band) {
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
  for (int j = 0; j < blocks_->dof(); ++j) {
    double s = 0.0;
    for (int r = 0; r < k; ++r) s += d[r] * blk.B(r, j);
    pb.A(m, j) = s;
  }
  pb.b[m] = beta - da;
  tags_[static_cast<std::size_t>(m)] = tag;
  ++pb.m;
  return true;
}

void RowGenerator::add_remembered(QpProblem& pb, std::vector<ActiveConstraint>& warm,
                                  std::span<const std::uint8_t> cuts_left_out) noexcept {
  for (const RowTag& t : memory_) {
    const bool cut = t.kind == RowKind::outer && t.facet < 0;
    if (cut && static_cast<std::size_t>(t.block) < cuts_left_out.size() &&
        cuts_left_out[static_cast<std::size_t>(t.block)])
      continue;
    if (claim(t) && append(pb, t)) warm.push_back({ConstraintKind::inequality, pb.m - 1});
  }
  for (const ActiveConstraint& a : memory_bounds_) warm.push_back(a);
}

bool RowGenerator::add_all(QpProblem& pb) noexcept {
  for (int b : blocks_->hard()) {
    const BlockPlan& p = blocks_->plan_of(b);
    const ConstraintBlock& blk = blocks_->block(b);
    RowTag tag;
    tag.block = b;
    if (p.form == BlockForm::facets) {
      for (int j = 0; j < blk.facets->count(); ++j) {
        tag.facet = j;
        if (claim(tag) && !append(pb, tag)) return false;
      }
    } else if (p.form == BlockForm::band) {
      if (claim(tag) && !append(pb, tag)) return false;
    } else if (p.form == BlockForm::scalar) {
      tag.dir = Vec3::UnitX();
      if (claim(tag) && !append(pb, tag)) return false;
      tag.dir = -Vec3::UnitX();
      if (claim(tag) && !append(pb, tag)) return false;
    }
    RowTag inner;
    inner.kind = RowKind::inner;
    inner.block = b;
    if (blk.shape == BlockShape::shell && claim(inner) && !append(pb, inner)) return false;
  }
  return true;
}

int RowGenerator::separate_facets(QpProblem& pb, int b, const Vec3& v) noexcept {
  const ConstraintBlock& blk = blocks_->block(b);
  const BlockPlan& p = blocks_->plan_of(b);
  const FacetSet& N = *blk.facets;
  const std::uint8_t* used = facet_used_.data() + p.facet_offset;
  double worst = config_->qp_feasibility_tolerance;
  if (facets_cannot_exceed(v, blk.dim, p.r_rows + worst)) return 0;
  int best = -1;
  N.scan(v, [&](int j, double value) {
    const double d = value - p.r_rows;
    if (d > worst && !used[j]) {
      worst = d;
      best = j;
    }
  });
  if (best < 0) return 0;
  RowTag tag;
  tag.block = b;
  tag.facet = best;
  return claim_and_append(pb, tag) ? 1 : -1;
}

int RowGenerator::separate(QpProblem& pb, const VecX& x, CutDirection* cuts) noexcept {
  const double tol = config_->qp_feasibility_tolerance;
  int added = 0;
  for (int b : blocks_->hard()) {
    const ConstraintBlock& blk = blocks_->block(b);
    const BlockPlan& p = blocks_->plan_of(b);
    const int k = blk.dim;
    const Vec3 v = blocks_->value(b, x);
    RowTag tag;
    tag.block = b;
    bool wanted = false;  // the block's form asks for tag
    switch (p.form) {
      case BlockForm::facets: {
        const int got = separate_facets(pb, b, v);
        if (got < 0) return -1;
        added += got;
        break;
      }
      case BlockForm::cuts: {
        const double nv = norm_k(v, k);
        if (nv > p.r_eff * (1.0 + config_->exact_tolerance) + kCutMarginTolerances * tol) {
          if (!cuts || !cuts->choose(b, v, tag.dir))
            for (int i = 0; i < k; ++i) tag.dir[i] = v[i] / nv;
          wanted = true;
        }
        break;
      }
      case BlockForm::band:
        wanted = p.u.dot(v) > p.r_eff + tol;
        break;
      case BlockForm::scalar:
        if (v[0] > p.r_eff + tol && !(single_used_[static_cast<std::size_t>(b)] & kUpperRow)) {
          tag.dir = Vec3::UnitX();
          wanted = true;
        } else if (blk.shape == BlockShape::slab && v[0] < -p.r_eff - tol) {
          tag.dir = -Vec3::UnitX();
          wanted = true;
        }
        break;
      case BlockForm::none:
        break;
    }
    if (wanted && claim(tag)) {
      if (!append(pb, tag)) return -1;
      ++added;
    }
    RowTag inner;
    inner.kind = RowKind::inner;
    inner.block = b;
    if (blk.shape == BlockShape::shell && p.u.dot(v) < p.inner_eff - tol && claim(inner)) {
      if (!append(pb, inner)) return -1;
      ++added;
    }
  }
  return added;
}

void RowGenerator::remember(const QpResult& r, const QpProblem& pb) noexcept {
  memory_.clear();
  memory_bounds_.clear();
  for (const ActiveConstraint& a : r.active) {
    if (a.kind == ConstraintKind::inequality) {
      if (a.index < 0 || a.index >= pb.m) continue;
      memory_.push_back(tags_[static_cast<std::size_t>(a.index)]);
    } else if (a.kind == ConstraintKind::lower_bound || a.kind == ConstraintKind::upper_bound) {
      memory_bounds_.push_back(a);
    }
  }
}

int RowGenerator::fixture_of_row(int row) const noexcept {
  return blocks_->fixture_of(tags_[static_cast<std::size_t>(row)].block);
}

bool RowGenerator::remembers_fixture(int f) const noexcept {
  for (const RowTag& t : memory_)
    if (blocks_->fixture_of(t.block) == f) return true;
  return false;
}

}  // namespace vfix::detail
