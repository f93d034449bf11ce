// The randomized safety property: the runner executable on 10⁴ cases (seed and
// count from VFIX_SEED / VFIX_COUNT, or VFIX_PROPERTY_COUNT for this test alone), and the
// checker itself against results corrupted on purpose (a checker that cannot fail is no test).
#include <catch2/catch.hpp>

#include <cstdlib>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "property.hpp"
#include "reliability_helpers.hpp"
#include "support/seed.hpp"
#include "vfix/fixtures/fixtures.hpp"

using namespace vfix;
using namespace vfix::reliability;

namespace {

int property_count() {
  if (const char* s = std::getenv("VFIX_PROPERTY_COUNT")) return std::atoi(s);
  return vfix::test::count(10000);
}

bool has_kind(const std::vector<Violation>& v, ViolationKind k) {
  for (const Violation& x : v)
    if (x.kind == k) return true;
  return false;
}

/// The retinal robot with one hard dot at the tip (ε = 1 µm, linear form), one ok cycle.
struct DotSetup {
  RobotModel model = rel_test::retinal();
  std::unique_ptr<CycleSolver> solver;
  VecX q;
  DotSetup() {
    q = VecX::Zero(model.dof());
    q[2] = 0.01;
    KinematicsWorkspace ws(model);
    forward_kinematics(model, ws, q);
    const Vec3 tip = ws.link_pose(static_cast<int>(model.links().size()) - 1).translation();
    std::vector<std::unique_ptr<Fixture>> fx;
    FixtureOptions o;
    o.label = "hold_here";
    fx.push_back(std::make_unique<DotFixture>(tip, 1e-6, o));
    CycleConfig cfg;
    solver = std::make_unique<CycleSolver>(model, std::move(fx), cfg);
  }
};

}  // namespace

TEST_CASE("property runner: random states, fixture stacks and inputs give no violation", "[property]") {
  const int count = property_count();
  const std::string seed = std::to_string(vfix::test::seed());
  const rel_test::Run r = rel_test::run(VFIX_PROPERTY_RUNNER_PATH, {"--seed", seed, "--count", std::to_string(count)});
  INFO(r.out << r.err);
  CHECK(r.exit_code == 0);
  CHECK(r.out.find("cases " + std::to_string(count)) != std::string::npos);
  CHECK(r.out.find("violations: 0\n") != std::string::npos);
}

TEST_CASE("property runner: a case replays alone, identically", "[property]") {
  RunnerOptions opt;
  opt.data_dir = rel_test::source_path("data");
  opt.seed = vfix::test::seed();
  opt.count = 40;
  std::ostringstream log;
  const RunSummary all = run_cases(opt, log);
  REQUIRE(all.cases == 40);
  // The same 40 cases in two halves: the same statuses (cases depend on (seed, index) alone).
  opt.count = 20;
  const RunSummary a = run_cases(opt, log);
  opt.first = 20;
  const RunSummary b = run_cases(opt, log);
  for (std::size_t k = 0; k < all.statuses.size(); ++k) CHECK(all.statuses[k] == a.statuses[k] + b.statuses[k]);
  CHECK(all.cycles == a.cycles + b.cycles);
  CHECK(all.violation_count == a.violation_count + b.violation_count);
  CHECK(all.stats.hard_checks == a.stats.hard_checks + b.stats.hard_checks);
  // Another seed draws other cases.
  opt.first = 0;
  opt.count = 40;
  opt.seed += 1;
  const RunSummary other = run_cases(opt, log);
  CHECK((other.cycles != all.cycles || other.statuses != all.statuses || other.fixtures != all.fixtures));
}

TEST_CASE("property runner: command line", "[property]") {
  const rel_test::Run bad = rel_test::run(VFIX_PROPERTY_RUNNER_PATH, {"--count", "many"});
  CHECK(bad.exit_code == 2);
  CHECK(bad.err.find("--count") != std::string::npos);
  const rel_test::Run unknown = rel_test::run(VFIX_PROPERTY_RUNNER_PATH, {"--frobnicate"});
  CHECK(unknown.exit_code == 2);
  const rel_test::Run nodata = rel_test::run(VFIX_PROPERTY_RUNNER_PATH, {"--data", "/nonexistent", "--count", "1"});
  CHECK(nodata.exit_code == 2);
  CHECK(nodata.err.find("/nonexistent") != std::string::npos);
  const rel_test::Run one = rel_test::run(VFIX_PROPERTY_RUNNER_PATH, {"--seed=7", "--case=3"});
  INFO(one.out);
  CHECK(one.exit_code == 0);
  CHECK(one.out.find("case 3: robot ") != std::string::npos);
  CHECK(one.out.find("cycle 0: input ") != std::string::npos);
  CHECK(one.out.find("cases 1 (first 3)") != std::string::npos);
}

TEST_CASE("property checker: detects every kind of violation in corrupted results", "[property]") {
  DotSetup s;
  CycleChecker checker(*s.solver);
  CycleChecker::Stats stats;
  std::vector<Violation> v;
  OperatorInput in;
  in.linear = Vec3(1e-6, 0.0, 0.0);
  const CycleResult good = s.solver->step(s.q, in);
  REQUIRE(good.status == CycleStatus::ok);
  CHECK(checker.check(s.q, true, good, 0, 0, v, stats) == 0);
  CHECK(stats.hard_checks == 1);
  CHECK(stats.worst_margin <= 0.0);

  const RobotModel& m = s.model;
  const double step0 = m.velocity_limits()[0] * s.solver->config().dt;
  auto expect = [&](CycleResult r, bool input_valid, ViolationKind kind) {
    v.clear();
    INFO(to_string(kind));
    CHECK(checker.check(s.q, input_valid, r, 1, 0, v, stats) > 0);
    CHECK(has_kind(v, kind));
  };
  CycleResult r = good;
  r.dq[1] = std::numeric_limits<double>::quiet_NaN();
  expect(r, true, ViolationKind::non_finite_command);
  r = good;
  r.dq = VecX::Zero(m.dof() + 1);
  expect(r, true, ViolationKind::wrong_size);
  r = good;
  r.dq[0] = 2.0 * step0;  // twice the increment limit, and it moves the tip off the dot
  expect(r, true, ViolationKind::increment_limit);
  expect(r, true, ViolationKind::hard_fixture);
  r = good;
  r.dq[0] = 0.9 * step0;  // within the limit, tip moves ~0.1 mm: far beyond ε = 1 µm
  expect(r, true, ViolationKind::hard_fixture);
  r = good;
  r.residuals[0] += 1e-3;
  expect(r, true, ViolationKind::residual_report);
  r = good;
  expect(r, false, ViolationKind::accepted_bad_input);
  r = good;
  r.status = CycleStatus::infeasible;
  r.conflicting.clear();
  expect(r, true, ViolationKind::hold_moves);  // a hold with the ok step's dq
  r.dq.setZero();
  expect(r, true, ViolationKind::hold_without_reason);
  r.conflicting = {5};
  expect(r, true, ViolationKind::hold_without_reason);
  r = good;
  r.dq.setZero();
  r.status = CycleStatus::not_run;
  expect(r, true, ViolationKind::hold_without_reason);
  r.status = CycleStatus::verification_failed;
  r.failed_fixture = 3;
  expect(r, true, ViolationKind::hold_without_reason);
}

TEST_CASE("property checker: the step-norm bound, the dead band and the position limits", "[property]") {
  RobotModel model = rel_test::three_link();
  CycleConfig cfg;
  cfg.step_norm_max = 1e-5;
  cfg.dead_band = 1e-7;
  CycleSolver solver(model, {}, cfg);
  CycleChecker checker(solver);
  CycleChecker::Stats stats;
  std::vector<Violation> v;
  const VecX q = VecX::Constant(model.dof(), 0.3);
  OperatorInput in;
  in.linear = Vec3(1e-3, 1e-3, 0.0);
  CycleResult good = solver.step(q, in);
  REQUIRE(good.status == CycleStatus::ok);
  REQUIRE(good.dq.norm() > 0.0);
  good.dq *= 0.5e-5 / good.dq.norm();  // a step of half the bound: every check passes
  CHECK(checker.check(q, true, good, 0, 0, v, stats) == 0);
  CycleResult r = good;
  r.dq *= 4.0;  // twice the bound
  CHECK(checker.check(q, true, r, 0, 0, v, stats) > 0);
  CHECK(has_kind(v, ViolationKind::step_norm));
  v.clear();
  r = good;
  r.dq *= 1e-3;  // 5e-9 < dead band
  CHECK(checker.check(q, true, r, 0, 0, v, stats) > 0);
  CHECK(has_kind(v, ViolationKind::dead_band));
  // A position beyond the limits: at the upper limit of joint 0, a step up.
  VecX at = q;
  at[0] = model.upper_limits()[0];
  r = good;
  r.dq.setZero();
  r.dq[0] = 1e-6;
  v.clear();
  checker.check(at, true, r, 2, 0, v, stats);
  CHECK(has_kind(v, ViolationKind::position_limit));
}

// ---- regressions found by the property runner (see docs/reliability.md)

TEST_CASE("regression: an ok step respects CycleConfig::step_norm_max", "[regression]") {
  // Found by vfix_property_runner (e.g. --seed 20181206 --case 7, at commit c2a8fd3): the
  // step-norm bound was enforced by cutting planes only, at most exact_max_rounds of them; when
  // they ran out the loop reported "solved" and verify() did not check the norm, so the step
  // was sent with ‖dq‖ > step_norm_max. Here: three_link, no fixture, default settings
  // (20 rounds): ‖dq‖ was 1.00002e-5 for a bound of 1e-5; with 3 rounds up to 30 % above it.
  // Fixed since in the problem layer (enforce_step_norm and a check in verify()).
  RobotModel model = rel_test::three_link();
  const VecX q = VecX::Constant(model.dof(), 0.3);
  OperatorInput in;
  in.linear = Vec3(1e-3, 1e-3, 0.0);
  for (int rounds : {20, 3}) {
    CycleConfig cfg;
    cfg.step_norm_max = 1e-5;
    cfg.exact_max_rounds = rounds;
    CycleSolver solver(model, {}, cfg);
    const CycleResult& r = solver.step(q, in);
    INFO("exact_max_rounds " << rounds << ": " << to_string(r.status) << ", |dq| = " << r.dq.norm());
    if (r.status == CycleStatus::ok)
      CHECK(r.dq.norm() <= cfg.step_norm_max * (1.0 + cfg.exact_tolerance) + 10.0 * cfg.qp_feasibility_tolerance);
  }
}
