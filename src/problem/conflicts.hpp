#pragma once
// The conflict set of a cycle: unique fixture ids (or kJointLimits, kStepNormBound) from the
// QP's infeasibility certificate and from stalled recoveries.
#include <vector>

#include "row_generator.hpp"

namespace vfix::detail {

/// Adds `who` to `conflicting` once (no allocation: capacity reserved at setup).
inline void add_conflict(std::vector<int>& conflicting, int who) noexcept {
  for (int c : conflicting)
    if (c == who) return;
  if (conflicting.size() < conflicting.capacity()) conflicting.push_back(who);
}

/// Adds the fixtures of the rows and the limits named by r's certificate (rows of pb).
inline void add_certificate(const QpResult& r, const QpProblem& pb, const RowGenerator& rows,
                            std::vector<int>& conflicting) noexcept {
  for (const ActiveConstraint& a : r.conflict) {
    switch (a.kind) {
      case ConstraintKind::inequality:
        if (a.index >= 0 && a.index < pb.m) add_conflict(conflicting, rows.fixture_of_row(a.index));
        break;
      case ConstraintKind::lower_bound:
      case ConstraintKind::upper_bound:
        add_conflict(conflicting, kJointLimits);
        break;
      case ConstraintKind::equality:
        break;
    }
  }
}

}  // namespace vfix::detail
