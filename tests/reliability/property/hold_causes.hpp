#pragma once
// Why a cycle held although the zero step was feasible (liveness, not safety): the holds
// classified by what failed, so that each cause can be replayed and fixed.
#include <cstdint>
#include <iosfwd>
#include <map>
#include <string>
#include <utility>

#include "vfix/problem/cycle_solver.hpp"

namespace vfix::reliability {

/// One hold's cause: "status/mode/what failed/corrections/halvings".
///   verification_failed: what = "joint limits", "step norm" or "<fixture type> <form>";
///   solver_failure, infeasible: what = "qp <QpStatus of the last solve>".
std::string hold_cause(const CycleSolver& solver, const CycleResult& r);

/// The holds by cause, each with its count and first case.
class HoldCauses {
 public:
  void add(const std::string& cause, std::int64_t case_index);
  /// One line per cause, most frequent first: count, cause, first case.
  void print(std::ostream& os) const;
  bool empty() const noexcept { return causes_.empty(); }

 private:
  std::map<std::string, std::pair<std::int64_t, std::int64_t>> causes_;  // count, first case
};

}  // namespace vfix::reliability
