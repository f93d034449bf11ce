// The classification of the holds on feasible cycles (see hold_causes.hpp).
#include "hold_causes.hpp"

#include <algorithm>
#include <ostream>
#include <string>
#include <vector>

namespace vfix::reliability {

namespace {

std::string what_failed(const CycleSolver& solver, const CycleResult& r) {
  if (r.status != CycleStatus::verification_failed) return "qp " + std::string(to_string(r.qp_status));
  if (r.failed_fixture == kJointLimits) return "joint limits";
  if (r.failed_fixture == kStepNormBound) return "step norm";
  if (r.failed_fixture < 0 || r.failed_fixture >= solver.fixture_count()) return "bad index";
  const Fixture& f = solver.fixture(r.failed_fixture);
  return std::string(f.type_name()) + (f.options().form == FixtureForm::linear ? " linear" : " nonlinear");
}

}  // namespace

std::string hold_cause(const CycleSolver& solver, const CycleResult& r) {
  return std::string(to_string(r.status)) + '/' + std::string(to_string(solver.config().mode)) + '/' +
         what_failed(solver, r) + "/c" + std::to_string(r.corrections) + "/h" + std::to_string(r.halvings);
}

void HoldCauses::add(const std::string& cause, std::int64_t case_index) {
  auto [it, inserted] = causes_.try_emplace(cause, 0, case_index);
  ++it->second.first;
}

void HoldCauses::print(std::ostream& os) const {
  std::vector<std::pair<std::string, std::pair<std::int64_t, std::int64_t>>> rows(causes_.begin(), causes_.end());
  std::stable_sort(rows.begin(), rows.end(),
                   [](const auto& a, const auto& b) { return a.second.first > b.second.first; });
  for (const auto& [cause, n_first] : rows)
    os << "    " << n_first.first << "  " << cause << " (first: case " << n_first.second << ")\n";
}

}  // namespace vfix::reliability
