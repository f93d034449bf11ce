// The allowance of a whole fixture, for setup and tests (the cycle plans per block).
#include "vfix/problem/allowance.hpp"

#include <algorithm>
#include <vector>

namespace vfix {

double fixture_allowance(const Fixture& f, const ToolState& s, const CycleConfig& config) {
  const int dof = static_cast<int>(s.jacobian.cols());
  std::vector<ConstraintBlock> blocks(static_cast<std::size_t>(std::max(f.block_count(), 0)), ConstraintBlock(dof));
  if (blocks.empty()) return 0.0;
  f.linearize(s, blocks);
  double allow = 0.0;
  for (const ConstraintBlock& block : blocks) {
    const BlockForm form = form_in_use(block, config, false);
    const double radius = std::max(block.radius, 0.0);
    allow = std::max(allow, block_allowance(form, radius, block, config) + solver_slack(config.mode));
  }
  return allow;
}

}  // namespace vfix
