// Screening of the fixtures the tool cannot reach in one cycle (docs/cycle.md, "Screening").
#include "fixture_screen.hpp"

#include <algorithm>
#include <cmath>

namespace vfix::detail {

namespace {

/// A fixture is left out when its clearance exceeds the tip's reach by this factor: the
/// reach is first order (the true motion adds O(Δq²)), and the QP meets the bounds only to
/// its feasibility tolerance.
constexpr double kReachFactor = 2.0;
/// Absolute floor of the clearance needed [m]: a tool that stands still is not screened
/// against rows it touches.
constexpr double kMinClearance = 1e-9;

}  // namespace

double tip_reach(const ToolState& s, const VecX& step) noexcept {
  double reach = 0.0;
  for (int k = 0; k < static_cast<int>(step.size()); ++k) reach += s.jacobian.col(k).head<3>().norm() * step[k];
  return reach;
}

FixtureScreen::FixtureScreen(const RobotModel& model, const std::vector<std::unique_ptr<Fixture>>& fixtures,
                             const CycleConfig& config)
    : fixtures_(&fixtures),
      left_out_(fixtures.size(), 0),
      expiry_(fixtures.size(), 0.0),
      step_(VecX::Zero(model.dof())) {
  for (int k = 0; k < model.dof(); ++k) step_[k] = model.velocity_limits()[k] * config.velocity_scale * config.dt;
  if (config.mode == SolveMode::nonlinear || !config.lazy_rows) return;
  for (std::size_t f = 0; f < fixtures.size(); ++f)
    if (fixtures[f] && fixtures[f]->options().role == FixtureRole::hard) candidates_.push_back(static_cast<int>(f));
}

void FixtureScreen::travel_to(const Vec3& tip) noexcept {
  const double d = has_tip_ ? (tip - last_tip_).norm() : 0.0;
  if (std::isfinite(d)) {
    path_ += d;
  } else {  // a non-finite tip: every fixture is asked again
    path_ = 0.0;
    std::fill(expiry_.begin(), expiry_.end(), 0.0);
  }
  last_tip_ = tip;
  has_tip_ = tip.allFinite();
}

void FixtureScreen::keep_in(int f) { std::erase(candidates_, f); }

bool FixtureScreen::run(const ToolState& s, const RowGenerator& rows) noexcept {
  if (candidates_.empty()) return false;
  travel_to(s.tip);
  // A NaN or infinite reach leaves every fixture in (the comparisons are false).
  const double needed = std::max(kReachFactor * tip_reach(s, step_), kMinClearance);
  bool changed = false;
  for (int f : candidates_) {
    const auto i = static_cast<std::size_t>(f);
    std::uint8_t& out = left_out_[i];
    if (out && expiry_[i] - path_ > needed) continue;  // its clearance cannot have fallen below
    const double clearance = (*fixtures_)[i]->clearance(s);
    expiry_[i] = clearance + path_;
    // A fixture in the problem has its rows in the warm-start memory only while it is in.
    const bool now_out = clearance > needed && (out || !rows.remembers_fixture(f));
    changed = changed || now_out != static_cast<bool>(out);
    out = static_cast<std::uint8_t>(now_out);
  }
  return changed;
}

}  // namespace vfix::detail
