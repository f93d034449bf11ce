// The property runner's checker: the promise of property.hpp, tested against forward kinematics.
#include "property.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "report_format.hpp"
#include "vfix/problem/allowance.hpp"

namespace vfix::reliability {

CycleChecker::CycleChecker(const CycleSolver& solver)
    : solver_(solver), ws_(solver.model()), before_(solver.model().dof()), after_(solver.model().dof()) {
  const CycleConfig& c = solver.config();
  tip_link_ = c.tip_link < 0 ? static_cast<int>(solver.model().links().size()) - 1 : c.tip_link;
  axis_ = c.tool_axis.normalized();
  int most = 1;
  for (int f = 0; f < solver.fixture_count(); ++f) most = std::max(most, solver.fixture(f).block_count());
  blocks_.assign(static_cast<std::size_t>(most), ConstraintBlock(solver.model().dof()));
}

void CycleChecker::tool_state(const Eigen::Ref<const VecX>& q, ToolState& s) {
  const RobotModel& m = solver_.model();
  forward_kinematics(m, ws_, q);
  const Pose& pose = ws_.link_pose(tip_link_);
  s.tip = pose * solver_.config().tip_point;
  s.rotation = pose.linear();
  s.axis = s.rotation * axis_;
  point_jacobian(m, ws_, tip_link_, solver_.config().tip_point, s.jacobian);
}

int CycleChecker::check(const Eigen::Ref<const VecX>& q, bool input_valid, const CycleResult& r,
                        std::int64_t case_index, int cycle, std::vector<Violation>& out, Stats& stats) {
  const RobotModel& m = solver_.model();
  const CycleConfig& cfg = solver_.config();
  const int n = m.dof();
  int found = 0;
  auto report = [&](ViolationKind kind, const std::string& detail) {
    out.push_back({case_index, cycle, kind, detail});
    ++found;
  };
  if (r.dq.size() != n) {
    report(ViolationKind::wrong_size, "dq has " + std::to_string(r.dq.size()) + " entries, dof " + std::to_string(n));
    return found;
  }
  if (!r.dq.allFinite()) report(ViolationKind::non_finite_command, "dq has a NaN or Inf entry");
  if (!input_valid && r.status != CycleStatus::invalid_input)
    report(ViolationKind::accepted_bad_input,
           "non-finite or wrong-size input gave status " + std::string(vfix::to_string(r.status)));
  if (r.status == CycleStatus::not_run) report(ViolationKind::hold_without_reason, "status not_run after step()");

  if (is_hold(r.status)) {
    for (int k = 0; k < n; ++k)
      if (r.dq[k] != 0.0) {
        report(ViolationKind::hold_moves,
               std::string(vfix::to_string(r.status)) + " with dq[" + std::to_string(k) + "] = " + fmt(r.dq[k]));
        break;
      }
    if (r.status == CycleStatus::infeasible) {
      if (r.conflicting.empty()) report(ViolationKind::hold_without_reason, "infeasible without conflicting entries");
      for (int who : r.conflicting)
        if (who < kStepNormBound || who >= solver_.fixture_count())
          report(ViolationKind::hold_without_reason, "conflicting entry " + std::to_string(who) + " is no fixture");
    }
    if (r.status == CycleStatus::verification_failed &&
        (r.failed_fixture < kJointLimits || r.failed_fixture >= solver_.fixture_count()))
      report(ViolationKind::hold_without_reason,
             "verification_failed names fixture " + std::to_string(r.failed_fixture));
    return found;
  }

  // ---- status ok: the command moves the robot; check it all independently.
  if (!r.dq.allFinite()) return found;
  const double step_slack_rel = 1e-9;
  for (int k = 0; k < n; ++k) {
    const double step = m.velocity_limits()[k] * cfg.velocity_scale * cfg.dt;
    if (std::abs(r.dq[k]) > step * (1.0 + step_slack_rel) + 1e-15)
      report(ViolationKind::increment_limit,
             "joint " + std::to_string(k) + ": |dq| = " + fmt(std::abs(r.dq[k])) + " > " + fmt(step));
    const double qn = q[k] + r.dq[k];
    const double lo = m.lower_limits()[k], hi = m.upper_limits()[k];
    const double slack = 1e-12 * std::max(1.0, std::abs(qn)) + step_slack_rel * step + 1e-15;
    if ((qn < lo - slack && qn < q[k] - slack) || (qn > hi + slack && qn > q[k] + slack))
      report(ViolationKind::position_limit, "joint " + std::to_string(k) + ": q + dq = " + fmt(qn) + " outside [" +
                                                fmt(lo) + ", " + fmt(hi) + "] (q = " + fmt(q[k]) + ")");
  }
  const double dq_norm = r.dq.norm();
  if (cfg.step_norm_max > 0.0 &&
      dq_norm > cfg.step_norm_max * (1.0 + cfg.exact_tolerance) + 10.0 * cfg.qp_feasibility_tolerance + 1e-15)
    report(ViolationKind::step_norm, "|dq| = " + fmt(dq_norm) + " > step_norm_max " + fmt(cfg.step_norm_max));
  if (cfg.dead_band > 0.0 && !r.recovering && dq_norm < cfg.dead_band)
    report(ViolationKind::dead_band, "|dq| = " + fmt(dq_norm) + " below the dead band " + fmt(cfg.dead_band));

  tool_state(q, before_);
  const VecX qn = q + r.dq;
  tool_state(qn, after_);
  const bool linear_mode = cfg.mode == SolveMode::linear;
  for (int f = 0; f < solver_.fixture_count(); ++f) {
    const Fixture& fx = solver_.fixture(f);
    const double after = fx.residual(after_);
    if (static_cast<std::size_t>(f) < r.residuals.size() &&
        !(std::abs(r.residuals[static_cast<std::size_t>(f)] - after) <= 1e-9 * (1.0 + std::abs(after))))
      report(ViolationKind::residual_report, "fixture " + std::to_string(f) + " ('" + fx.label() + "'): reported " +
                                                 fmt(r.residuals[static_cast<std::size_t>(f)]) + ", recomputed " +
                                                 fmt(after));
    if (fx.options().role != FixtureRole::hard) continue;
    const double before = fx.residual(before_);
    const int count = fx.block_count();
    fx.linearize(before_, std::span<ConstraintBlock>(blocks_.data(), static_cast<std::size_t>(count)));
    // The allowance is derived here on purpose independently of the cycle's rule
    // (vfix/problem/allowance.hpp, applied per cycle to the cycle's own plan): from the blocks
    // at the start of the cycle only, and looser than the rule (a faceted ball is also given
    // the cutting planes' allowance, as it may start outside its polytope), so that a defect
    // in the rule or in the plan cannot hide itself. Shared: the solver's own tolerance and
    // the verification's slack on top.
    double allowance = 0.0;
    // Nonlinear mode: SLSQP's feasibility test on the norms, per block (every shape).
    const double sqp_slack = solver_slack(cfg.mode);
    for (int b = 0; b < count; ++b) {
      const ConstraintBlock& blk = blocks_[static_cast<std::size_t>(b)];
      allowance = std::max(allowance, sqp_slack);
      if (blk.shape != BlockShape::ball && blk.shape != BlockShape::shell) {
        // A half-space or slab violated at the start is recovered by the stage that brings
        // every violated block back with cutting-plane accuracy: r_eff · exact_tolerance.
        const double m0 = blk.shape == BlockShape::slab ? std::abs(blk.a[0]) : blk.a[0];
        const double rad = std::max(blk.radius, 0.0);
        if (m0 > rad) allowance = std::max(allowance, m0 * cfg.exact_tolerance + sqp_slack);
        continue;
      }
      const double rad = std::max(blk.radius, 0.0);
      const double cuts = std::max(rad, blk.a.head(blk.dim).norm()) * cfg.exact_tolerance + sqp_slack;
      if (linear_mode && blk.facets) {
        if (!blk.conservative) allowance = std::max(allowance, rad / std::cos(blk.facets->coverage_angle) - rad);
      } else {
        allowance = std::max(allowance, cuts);
      }
      // A ball that starts outside its polytope is brought back by cutting planes.
      if (linear_mode && blk.facets) allowance = std::max(allowance, cuts);
    }
    const double bound = acceptance_threshold(std::max(allowance, before), cfg);
    const double margin = after - bound;
    ++stats.hard_checks;
    const std::string what =
        "fixture " + std::to_string(f) + " ('" + fx.label() + "', " + std::string(fx.type_name()) + ")";
    if (!(margin <= 0.0))
      report(ViolationKind::hard_fixture, what + ": residual after " + fmt(after) + " > bound " + fmt(bound) +
                                              " (before " + fmt(before) + ", allowance " + fmt(allowance) + ")");
    if (margin > stats.worst_margin || std::isnan(margin)) {
      stats.worst_margin = std::isnan(margin) ? std::numeric_limits<double>::infinity() : margin;
      stats.worst_margin_case = case_index;
      stats.worst_margin_cycle = cycle;
      stats.worst_margin_what = what;
    }
    if (before <= 0.0 && after > stats.worst_satisfied_residual) {
      stats.worst_satisfied_residual = after;
      stats.worst_satisfied_allowance = allowance;
      stats.worst_satisfied_what = what;
    }
  }
  return found;
}

}  // namespace vfix::reliability
