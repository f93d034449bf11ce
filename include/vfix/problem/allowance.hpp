#pragma once
/// @file
/// The one rule for how far beyond its radius a hard fixture may end up after a verified
/// step, in the form the cycle gives it. The form's stated linearization error is its
/// allowance; the verification accepts a true residual up to
///     max(allowance + verify_tolerance + second_order_tolerance, residual before the step)
/// (docs/cycle.md, "Verification"). Used by the cycle, by `vfix run`'s count of violations
/// that grew, and by the tests.

#include <cmath>
#include <cstdint>

#include "vfix/fixtures/constraint_block.hpp"
#include "vfix/fixtures/fixture.hpp"
#include "vfix/fixtures/tool_state.hpp"
#include "vfix/problem/cycle_solver.hpp"

namespace vfix {

/// How a hard block enters the problem this cycle.
enum class BlockForm : std::uint8_t {
  none,
  facets,  ///< polyhedral rows Nv ≤ r (linear form), generated lazily
  cuts,    ///< tangent planes at v/‖v‖ until ‖v‖ ≤ r(1 + exact_tolerance) (exact form, recovery)
  band,    ///< shell in linear mode: the tangent plane at the current radial direction (Eq. 15)
  scalar   ///< k = 1: the row itself (half-space, slab)
};

/// SLSQP's feasibility test on the norms (NloptSettings::feasibility_tolerance of the
/// nonlinear mode): SLSQP accepts a norm that exceeds its radius by this much [m or rad].
inline constexpr double kSqpFeasibilitySlack = 1e-10;

/// Whether a ball or shell takes its polyhedral (facet) form: linear mode and a fixture of
/// linear form (which gives its blocks a facet set).
inline bool polyhedral(const ConstraintBlock& block, const CycleConfig& config) noexcept {
  return config.mode == SolveMode::linear && block.facets != nullptr;
}

/// The form of a block that is not recovering: facets for a ball or shell with a facet set
/// in linear mode (a shell's tangent band with CycleConfig::shell_band), cutting planes for
/// every other ball or shell (exact and nonlinear modes, fixtures of nonlinear form), the row
/// itself for a half-space or slab. A recovering ball or shell is brought back by cuts.
inline BlockForm form_in_use(const ConstraintBlock& block, const CycleConfig& config, bool recovering) noexcept {
  if (block.shape == BlockShape::halfspace || block.shape == BlockShape::slab) return BlockForm::scalar;
  const bool facets = polyhedral(block, config);
  if (recovering) return BlockForm::cuts;
  if (facets && block.shape == BlockShape::shell && config.shell_band) return BlockForm::band;
  return facets ? BlockForm::facets : BlockForm::cuts;
}

/// The polytope's error on a ball of radius r: 0 when it lies inside the ball (conservative),
/// else r/cos θ − r, θ the facet set's coverage angle [m or rad]; cos θ given.
inline double facet_allowance_cos(double radius, double cos_coverage, bool conservative) noexcept {
  return conservative ? 0.0 : radius / cos_coverage - radius;
}

/// The same with θ given.
inline double facet_allowance(double radius, double coverage_angle, bool conservative) noexcept {
  return facet_allowance_cos(radius, std::cos(coverage_angle), conservative);
}

/// The cutting planes' error on a ball of radius r: r · exact_tolerance [m or rad].
inline double cut_allowance(double radius, const CycleConfig& config) noexcept {
  return radius * config.exact_tolerance;
}

/// What `form` lets the block's value exceed `radius` by (before the solver's own slack).
/// @param radius the radius the form is built on: the block's radius, or a recovering
///        block's effective radius [m or rad]
/// @param cos_coverage cos θ of the block's facet set (used by the facet form only)
inline double block_allowance(BlockForm form, double radius, const ConstraintBlock& block, const CycleConfig& config,
                              double cos_coverage) noexcept {
  switch (form) {
    case BlockForm::facets:
      return facet_allowance_cos(radius, cos_coverage, block.conservative);
    case BlockForm::cuts:
      return cut_allowance(radius, config);
    case BlockForm::none:
    case BlockForm::band:  // exact to second order, which the verification's slack covers
    case BlockForm::scalar:
      return 0.0;
  }
  return 0.0;
}

/// The same with cos θ of the block's facet set computed.
inline double block_allowance(BlockForm form, double radius, const ConstraintBlock& block,
                              const CycleConfig& config) noexcept {
  const double cos_coverage = form == BlockForm::facets ? std::cos(block.facets->coverage_angle) : 1.0;
  return block_allowance(form, radius, block, config, cos_coverage);
}

/// The solver's own tolerance on a block, added to its form's allowance: SLSQP's
/// feasibility test in nonlinear mode, 0 for the QP modes (whose rows are met to
/// qp_feasibility_tolerance, inside the verification's slack) [m or rad].
inline double solver_slack(SolveMode mode) noexcept {
  return mode == SolveMode::nonlinear ? kSqpFeasibilitySlack : 0.0;
}

/// The verification's threshold for a fixture with this allowance: allowance +
/// verify_tolerance + second_order_tolerance [m or rad]. A fixture violated beyond it before
/// the step is accepted when not worse than before.
inline double acceptance_threshold(double allowance, const CycleConfig& config) noexcept {
  return allowance + config.verify_tolerance + config.second_order_tolerance;
}

/// The allowance the cycle's verification gives fixture `f` when it is satisfied at `s`
/// (not recovering): the largest over its blocks of block_allowance(form_in_use(...)) plus
/// solver_slack. Setup-time and test use: linearizes `f`, allocates. Meaningful for hard
/// fixtures (the cycle verifies only those) [m or rad].
double fixture_allowance(const Fixture& f, const ToolState& s, const CycleConfig& config);

}  // namespace vfix
