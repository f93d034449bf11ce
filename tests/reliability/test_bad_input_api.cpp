// Bad input at the API boundary: arguments of the fixtures, CycleConfig/CycleSolver,
// user-written fixtures that break the ConstraintBlock contract, the Controller and the
// LoopbackDriver. Each case: std::invalid_argument with a message naming the culprit, no crash,
// and no partial state left behind (the object keeps working as before the bad call).
// The owners' tables (tests/fixtures/test_validation.cpp, tests/control/*) are not repeated:
// these are the gaps (huge finite directions, out-of-range config fields, contract breaches).
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "reliability_helpers.hpp"
#include "vfix/control/clock.hpp"
#include "vfix/control/controller.hpp"
#include "vfix/fixtures/fixtures.hpp"
#include "vfix/hardware/loopback_driver.hpp"
#include "vfix/problem/cycle_solver.hpp"

using namespace vfix;
using rel_test::BadCall;

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

void check_table(const std::vector<BadCall>& table) {
  for (const BadCall& c : table) {
    INFO("case: " << c.name);
    try {
      c.call();
      FAIL_CHECK("accepted: " << c.name);
    } catch (const std::invalid_argument& e) {
      const std::string msg = e.what();
      INFO("message: " << msg);
      CHECK(msg.find('\n') == std::string::npos);
      for (const std::string& s : c.expected) CHECK_THAT(msg, Catch::Contains(s));
    } catch (const std::exception& e) {
      FAIL_CHECK("threw something other than std::invalid_argument: " << e.what());
    }
  }
}

std::vector<std::unique_ptr<Fixture>> none() { return {}; }

/// A user-written fixture that breaks the contract in a chosen way.
class RogueFixture final : public Fixture {
 public:
  enum class Fault {
    none,
    blocks_17,
    blocks_negative,
    dim_0,
    dim_4,
    b_columns,
    halfspace_dim_2,
    facet_dim,
    nan_when_moved,
    nan_residual_when_moved
  };
  RogueFixture(Fault f, FixtureOptions o = {}) : Fixture(std::move(o)), fault_(f), circle_(make_circle_facets(8)) {}
  std::string_view type_name() const noexcept override { return "rogue"; }
  int block_count() const noexcept override {
    if (fault_ == Fault::blocks_17) return 17;
    if (fault_ == Fault::blocks_negative) return -1;
    return 1;
  }
  void linearize(const ToolState& s, std::span<ConstraintBlock> out) const noexcept override {
    ConstraintBlock& b = out[0];
    b.dim = 3;
    b.shape = BlockShape::ball;
    b.radius = 1.0;  // never binding: the tool stays within 1 m of the target
    b.facets = nullptr;
    b.a = s.tip - target_;
    b.B = s.jacobian.topRows<3>();
    switch (fault_) {
      case Fault::dim_0:
        b.dim = 0;
        break;
      case Fault::dim_4:
        b.dim = 4;
        break;
      case Fault::b_columns:
        break;  // see below (setup only: resizing B allocates)
      case Fault::halfspace_dim_2:
        b.shape = BlockShape::halfspace;
        b.dim = 2;
        break;
      case Fault::facet_dim:
        b.facets = &circle_;
        break;  // dim-2 facets on a dim-3 ball
      case Fault::nan_when_moved:
        if (moved(s)) b.a[1] = kNan;
        break;
      default:
        break;
    }
  }
  double residual(const ToolState& s) const noexcept override {
    if (fault_ == Fault::nan_residual_when_moved && moved(s)) return kNan;
    return (s.tip - target_).norm() - 1.0;
  }
  Vec3 target_ = Vec3::Zero();
  Vec3 start_ = Vec3::Constant(kNan);  // tip at which the fixture turns rogue when left

 private:
  bool moved(const ToolState& s) const noexcept { return start_.allFinite() && (s.tip - start_).norm() > 1e-12; }
  Fault fault_;
  FacetSet circle_;
};

/// Wraps a block that the constructor resizes: B with the wrong number of columns.
class WrongColumnsFixture final : public Fixture {
 public:
  WrongColumnsFixture() : Fixture(FixtureOptions{}) {}
  std::string_view type_name() const noexcept override { return "wrong_columns"; }
  int block_count() const noexcept override { return 1; }
  void linearize(const ToolState&, std::span<ConstraintBlock> out) const noexcept override {
    out[0].dim = 1;
    out[0].shape = BlockShape::halfspace;
    if (out[0].B.cols() != 2) out[0].B = Matrix3X::Zero(3, 2);  // the contract says: never resize
  }
  double residual(const ToolState&) const noexcept override { return -1.0; }
};

/// A call that builds a CycleSolver without fixtures from the default config changed by `change`.
template <class Change>
auto constructs_with(const RobotModel& model, Change change) {
  return [&model, change] {
    CycleConfig c;
    change(c);
    CycleSolver s(model, none(), c);
  };
}

std::vector<std::unique_ptr<Fixture>> one(std::unique_ptr<Fixture> f) {
  std::vector<std::unique_ptr<Fixture>> v;
  v.push_back(std::move(f));
  return v;
}

}  // namespace

TEST_CASE("bad input, fixtures: huge finite directions are rejected or normalized, never zeroed", "[regression]") {
  // A direction whose norm overflows (‖v‖ = inf) or underflows must not become zero.
  const Vec3 p = Vec3::Zero();
  for (const Vec3& huge : {Vec3(1e200, 1e200, 0.0), Vec3(1e-200, 0.0, 1e-200), Vec3(0.0, 4.9e-324, 0.0)}) {
    INFO("direction " << huge.transpose());
    auto unit_or_throws = [](const char* what, auto make, auto get) {
      INFO(what);
      try {
        const auto f = make();
        const Vec3 d = get(f);
        CHECK(d.allFinite());
        CHECK(std::abs(d.norm() - 1.0) < 1e-12);
      } catch (const std::invalid_argument& e) {
        CHECK_THAT(std::string(e.what()),
                   Catch::Contains("direction") || Catch::Contains("normal") || Catch::Contains("axis"));
      }
    };
    unit_or_throws(
        "line", [&] { return LineFixture(p, huge, 1e-3); }, [](const LineFixture& f) { return f.direction(); });
    unit_or_throws(
        "direction", [&] { return DirectionFixture(huge, 1e-3); },
        [](const DirectionFixture& f) { return f.direction(); });
    unit_or_throws(
        "spin", [&] { return SpinFixture(huge, 1e-3); }, [](const SpinFixture& f) { return f.direction(); });
    unit_or_throws(
        "plane", [&] { return PlaneFixture(p, huge, PlaneSide::on, 1e-3); },
        [](const PlaneFixture& f) { return f.normal(); });
    unit_or_throws(
        "rcm_cone",
        [&] {
          return RcmConeFixture(
              RcmConeSettings{.apex = p, .axis = huge, .half_angle = 0.5, .epsilon = 1e-3, .angle_epsilon = 0.1});
        },
        [](const RcmConeFixture& f) { return f.axis(); });
  }
}

TEST_CASE("bad input, fixtures: option gaps (weights, recovery steps, facet counts)") {
  auto opts = [](auto change) {
    FixtureOptions o;
    o.label = "g";
    change(o);
    return o;
  };
  const Vec3 p = Vec3::Zero(), z = Vec3::UnitZ();
  check_table({
      {"soft weight inf",
       [&] {
         DotFixture(p, 1e-3, opts([](FixtureOptions& o) {
                      o.role = FixtureRole::soft;
                      o.weight = kInf;
                    }));
       },
       {"dot fixture 'g'", "weight"}},
      {"soft weight negative",
       [&] {
         LineFixture(p, z, 1e-3, opts([](FixtureOptions& o) {
                       o.role = FixtureRole::soft;
                       o.weight = -2.0;
                     }));
       },
       {"line fixture 'g'", "weight"}},
      {"recovery_step inf",
       [&] { PlaneFixture(p, z, PlaneSide::below, 1e-3, opts([](FixtureOptions& o) { o.recovery_step = kInf; })); },
       {"plane fixture 'g'", "recovery_step"}},
      {"recovery_step -inf",
       [&] { SpinFixture(z, 0.1, opts([](FixtureOptions& o) { o.recovery_step = -kInf; })); },
       {"spin fixture 'g'", "recovery_step"}},
      {"sphere facets n negative",
       [&] {
         SphereFixture(
             SphereSettings{.center = p, .radius = 0.01, .mode = SphereMode::inside, .offset = 0.0, .epsilon = 1e-4},
             opts([](FixtureOptions& o) { o.facets_n = -12; }));
       },
       {"sphere fixture 'g'", "facets n"}},
      {"port facets n INT_MIN",
       [&] { PortRcmFixture(p, 1e-4, opts([](FixtureOptions& o) { o.facets_n = std::numeric_limits<int>::min(); })); },
       {"port_rcm fixture 'g'", "facets n"}},
      {"sphere offset inf",
       [&] {
         SphereFixture(
             SphereSettings{.center = p, .radius = 0.01, .mode = SphereMode::surface, .offset = kInf, .epsilon = 1e-4},
             opts([](FixtureOptions&) {}));
       },
       {"sphere fixture 'g'", "offset"}},
      {"cone half_angle -0",
       [&] {
         RcmConeFixture(
             RcmConeSettings{.apex = p, .axis = z, .half_angle = -0.0, .epsilon = 1e-3, .angle_epsilon = 0.1},
             opts([](FixtureOptions&) {}));
       },
       {"rcm_cone fixture 'g'", "half_angle"}},
      {"direction eps just above pi",
       [&] { DirectionFixture(z, std::nextafter(std::numbers::pi, 4.0), opts([](FixtureOptions&) {})); },
       {"direction fixture 'g'", "epsilon"}},
  });
}

TEST_CASE("bad input, fixtures: facet counts have an upper bound", "[regression]") {
  // The scenario format caps facets at 360; the API did not: a typo (facets_n = 120000)
  // built 180000 normals and ran the coverage computation for minutes instead of failing.
  // Now FixtureOptions::max_facets bounds both counts.
  FixtureOptions o;
  o.label = "typo";
  o.facets_n = 120000;
  o.facets_m = 3;
  CHECK_THROWS_WITH(DotFixture(Vec3::Zero(), 1e-3, o), Catch::Contains("facets"));
}

TEST_CASE("bad input, CycleConfig: every field out of range is rejected with its name") {
  const RobotModel model = rel_test::retinal();
  auto with = [&model](auto change) { return constructs_with(model, change); };
  check_table({
      {"dt 0", with([](CycleConfig& c) { c.dt = 0.0; }), {"CycleConfig.dt"}},
      {"dt NaN", with([](CycleConfig& c) { c.dt = kNan; }), {"CycleConfig.dt"}},
      {"dt inf", with([](CycleConfig& c) { c.dt = kInf; }), {"CycleConfig.dt"}},
      {"position_weight -1", with([](CycleConfig& c) { c.position_weight = -1.0; }), {"CycleConfig.position_weight"}},
      {"orientation_weight NaN",
       with([](CycleConfig& c) { c.orientation_weight = kNan; }),
       {"CycleConfig.orientation_weight"}},
      {"damping inf", with([](CycleConfig& c) { c.damping = kInf; }), {"CycleConfig.damping"}},
      {"damping negative", with([](CycleConfig& c) { c.damping = -1e-8; }), {"CycleConfig.damping"}},
      {"velocity_scale 0", with([](CycleConfig& c) { c.velocity_scale = 0.0; }), {"CycleConfig.velocity_scale"}},
      {"velocity_scale NaN", with([](CycleConfig& c) { c.velocity_scale = kNan; }), {"CycleConfig.velocity_scale"}},
      {"step_norm_max NaN", with([](CycleConfig& c) { c.step_norm_max = kNan; }), {"CycleConfig.step_norm_max"}},
      {"step_norm_max inf", with([](CycleConfig& c) { c.step_norm_max = kInf; }), {"CycleConfig.step_norm_max"}},
      {"dead_band negative", with([](CycleConfig& c) { c.dead_band = -1.0; }), {"CycleConfig.dead_band"}},
      {"tip_link too large", with([](CycleConfig& c) { c.tip_link = 99; }), {"CycleConfig.tip_link"}},
      {"tip_point NaN", with([](CycleConfig& c) { c.tip_point = Vec3(0, kNan, 0); }), {"CycleConfig.tip_point"}},
      {"tool_axis zero", with([](CycleConfig& c) { c.tool_axis = Vec3::Zero(); }), {"CycleConfig.tool_axis"}},
      {"tool_axis inf", with([](CycleConfig& c) { c.tool_axis = Vec3(kInf, 0, 0); }), {"CycleConfig.tool_axis"}},
      {"verify_tolerance 0", with([](CycleConfig& c) { c.verify_tolerance = 0.0; }), {"CycleConfig.verify_tolerance"}},
      {"exact_max_rounds 0", with([](CycleConfig& c) { c.exact_max_rounds = 0; }), {"CycleConfig.exact_max_rounds"}},
      {"exact_tolerance 1", with([](CycleConfig& c) { c.exact_tolerance = 1.0; }), {"CycleConfig.exact_tolerance"}},
      {"exact_tolerance 0", with([](CycleConfig& c) { c.exact_tolerance = 0.0; }), {"CycleConfig.exact_tolerance"}},
      {"second_order_tolerance NaN",
       with([](CycleConfig& c) { c.second_order_tolerance = kNan; }),
       {"CycleConfig.second_order_tolerance"}},
      {"recovery_min_progress 2",
       with([](CycleConfig& c) { c.recovery_min_progress = 2.0; }),
       {"CycleConfig.recovery_min_progress"}},
      {"max_rounds 0", with([](CycleConfig& c) { c.max_rounds = 0; }), {"CycleConfig.max_rounds"}},
      {"verify_halvings -1", with([](CycleConfig& c) { c.verify_halvings = -1; }), {"CycleConfig.verify_halvings"}},
      {"verify_halvings 61", with([](CycleConfig& c) { c.verify_halvings = 61; }), {"CycleConfig.verify_halvings"}},
      {"qp_feasibility_tolerance 0",
       with([](CycleConfig& c) { c.qp_feasibility_tolerance = 0.0; }),
       {"CycleConfig.qp_feasibility_tolerance"}},
      {"nlopt_xtol_rel negative",
       with([](CycleConfig& c) { c.nlopt_xtol_rel = -1.0; }),
       {"CycleConfig.nlopt_xtol_rel"}},
      {"nlopt_max_evaluations 0",
       with([](CycleConfig& c) { c.nlopt_max_evaluations = 0; }),
       {"CycleConfig.nlopt_max_evaluations"}},
  });
}

TEST_CASE("bad input, CycleConfig: values the header rules out are not accepted silently", "[regression]") {
  const RobotModel model = rel_test::retinal();
  auto with = [&model](auto change) { return constructs_with(model, change); };
  check_table({
      // "fraction of the URDF velocity limits used": 5 would command 5x the URDF limits
      // (ControllerSettings and the scenario format both require (0, 1]).
      {"velocity_scale 5", with([](CycleConfig& c) { c.velocity_scale = 5.0; }), {"CycleConfig.velocity_scale"}},
      // "−1: the chain's tip": −5 is silently read as −1.
      {"tip_link -5", with([](CycleConfig& c) { c.tip_link = -5; }), {"CycleConfig.tip_link"}},
      {"mode out of the enum", with([](CycleConfig& c) { c.mode = static_cast<SolveMode>(7); }), {"CycleConfig.mode"}},
  });
}

TEST_CASE("bad input, CycleConfig: a huge or tiny tool axis is normalized, never zeroed", "[regression]") {
  // ‖(1e200, 1e200, 0)‖ overflows: normalized() gave the zero vector, and every axis-based
  // fixture then saw a zero shaft axis. Scaled first, it is the same axis as (1, 1, 0).
  const RobotModel model = rel_test::retinal();
  const int n = model.dof();
  auto run = [&](const Vec3& axis) {
    CycleConfig c;
    c.tool_axis = axis;
    CycleSolver s(model, one(std::make_unique<DirectionFixture>(Vec3(0.3, 0.2, 1.0), 0.05)), c);
    OperatorInput in;
    in.angular = Vec3(0.0, 1e-3, 0.0);
    const CycleResult& r = s.step(VecX::Zero(n), in);
    return std::pair{r.dq, r.after.axis};
  };
  const auto [dq_ref, axis_ref] = run(Vec3(1.0, 1.0, 0.0));
  REQUIRE(std::abs(axis_ref.norm() - 1.0) < 1e-12);
  for (const Vec3& axis : {Vec3(1e200, 1e200, 0.0), Vec3(1e-200, 1e-200, 0.0), Vec3(-0.0, 0.0, 1e-310)}) {
    INFO("axis " << axis.transpose());
    const auto [dq, after_axis] = run(axis);
    CHECK(dq.allFinite());
    CHECK(std::abs(after_axis.norm() - 1.0) < 1e-12);
    if (axis.x() > 0.0) CHECK((dq - dq_ref).cwiseAbs().maxCoeff() <= 1e-15);
  }
}

TEST_CASE("bad input, CycleSolver: user fixtures that break the block contract are rejected at setup") {
  const RobotModel model = rel_test::retinal();
  using F = RogueFixture::Fault;
  auto build = [&](F f) { return [&model, f] { CycleSolver s(model, one(std::make_unique<RogueFixture>(f)), {}); }; };
  std::vector<std::unique_ptr<Fixture>> with_null;
  with_null.push_back(nullptr);
  check_table({
      {"17 blocks", build(F::blocks_17), {"fixture 0", "17 blocks"}},
      {"-1 blocks", build(F::blocks_negative), {"fixture 0", "-1 blocks"}},
      {"dim 0", build(F::dim_0), {"fixture 0", "rogue", "dim"}},
      {"dim 4", build(F::dim_4), {"fixture 0", "rogue", "dim"}},
      {"halfspace of dim 2", build(F::halfspace_dim_2), {"fixture 0", "halfspace", "dim 1"}},
      {"facet set of another dim", build(F::facet_dim), {"fixture 0", "facet set of dim 2"}},
      {"B with 2 columns",
       [&] { CycleSolver s(model, one(std::make_unique<WrongColumnsFixture>()), {}); },
       {"fixture 0", "columns"}},
      {"null fixture", [&] { CycleSolver s(model, std::move(with_null), {}); }, {"fixture 0", "null"}},
  });
}

TEST_CASE("bad input, CycleSolver: a fixture that turns non-finite at run time gives a hold, never motion") {
  const RobotModel model = rel_test::retinal();
  const int n = model.dof();
  const VecX q0 = VecX::Zero(n);
  OperatorInput in;
  in.linear = Vec3(1e-5, 0.0, 0.0);
  for (auto fault : {RogueFixture::Fault::nan_when_moved, RogueFixture::Fault::nan_residual_when_moved}) {
    auto f = std::make_unique<RogueFixture>(fault);
    RogueFixture* rogue = f.get();
    CycleSolver s(model, one(std::move(f)), {});
    const CycleResult& first = s.step(q0, in);
    REQUIRE(first.status == CycleStatus::ok);
    REQUIRE(first.dq.norm() > 0.0);
    rogue->start_ = first.before.tip;  // from now on, any other tip position is "rogue"
    const VecX q1 = q0 + first.dq;
    const CycleResult& r = s.step(q1, in);
    INFO(to_string(r.status));
    CHECK(is_hold(r.status));
    CHECK(r.dq.isZero(0.0));
    if (fault == RogueFixture::Fault::nan_when_moved)
      CHECK(r.status == CycleStatus::invalid_input);
    else
      CHECK((r.status == CycleStatus::verification_failed && r.failed_fixture == 0));
  }
}

TEST_CASE("bad input, CycleSolver::step: wrong sizes, NaN and Inf hold and leave no state behind") {
  const RobotModel model = rel_test::panda();
  const int n = model.dof();
  VecX q = VecX::Zero(n);
  q[3] = -1.5;
  q[5] = 1.5;
  KinematicsWorkspace ws(model);
  forward_kinematics(model, ws, q);
  const Vec3 tip = ws.link_pose(static_cast<int>(model.links().size()) - 1).translation();
  auto make = [&] {
    std::vector<std::unique_ptr<Fixture>> fx;
    fx.push_back(std::make_unique<SphereFixture>(SphereSettings{
        .center = tip + Vec3(0.05, 0.0, 0.0), .radius = 0.2, .mode = SphereMode::inside, .epsilon = 1e-4}));
    return CycleSolver(model, std::move(fx), {});
  };
  CycleSolver dirty = make(), clean = make();
  OperatorInput in;
  in.linear = Vec3(1e-5, -2e-5, 1e-5);
  OperatorInput nan_in = in;
  nan_in.angular[2] = kNan;
  OperatorInput inf_in = in;
  inf_in.linear[0] = -kInf;
  VecX q_nan = q, q_inf = q;
  q_nan[1] = kNan;
  q_inf[6] = kInf;
  const VecX sizes[] = {VecX::Zero(0), VecX::Zero(n - 1), VecX::Zero(n + 1), q_nan, q_inf};
  for (const VecX& bad : sizes) {
    const CycleResult& r = dirty.step(bad, in);
    CHECK(r.status == CycleStatus::invalid_input);
    CHECK(r.dq.size() == n);
    CHECK(r.dq.isZero(0.0));
  }
  for (const OperatorInput& bad : {nan_in, inf_in}) {
    const CycleResult& r = dirty.step(q, bad);
    CHECK(r.status == CycleStatus::invalid_input);
    CHECK(r.dq.isZero(0.0));
  }
  // After all that, the same step as a fresh solver's first step.
  const VecX dq_dirty = dirty.step(q, in).dq;
  const CycleResult& rc = clean.step(q, in);
  REQUIRE(rc.status == CycleStatus::ok);
  CHECK(dirty.step(q, in).status == CycleStatus::ok);
  CHECK((dq_dirty - rc.dq).norm() <= 1e-15 * (1.0 + rc.dq.norm()));
  CHECK_THROWS_AS(dirty.fixture(1), std::out_of_range);
  CHECK_THROWS_AS(dirty.fixture(-1), std::out_of_range);
}

TEST_CASE("bad input, Controller: gaps in the settings table, and a failed switch keeps the old cycle") {
  const RobotModel model = rel_test::three_link();
  const int n = model.dof();
  LoopbackDriver driver(VecX::Zero(n));
  SimulatedClock clock;
  CycleConfig cfg;
  CycleSolver cycle(model, none(), cfg);
  auto settings = [](auto change) {
    ControllerSettings s;
    change(s);
    return s;
  };
  auto build = [&](ControllerSettings s) { return [&, s] { Controller c(driver, clock, cycle, s); }; };
  auto build_limits = [&](JointLimits l) {
    return [&, l] { Controller c(driver, clock, cycle, l, ControllerSettings{}); };
  };
  JointLimits nan_lower = JointLimits::from(model), inf_velocity = JointLimits::from(model),
              neg_velocity = JointLimits::from(model);
  nan_lower.lower[0] = kNan;
  inf_velocity.velocity[2] = kInf;
  neg_velocity.velocity[1] = -1.0;
  check_table({
      {"limit_tolerance negative",
       build(settings([](ControllerSettings& s) { s.limit_tolerance = -1e-9; })),
       {"limit_tolerance"}},
      {"limit_tolerance NaN",
       build(settings([](ControllerSettings& s) { s.limit_tolerance = kNan; })),
       {"limit_tolerance"}},
      {"timing_capacity -1",
       build(settings([](ControllerSettings& s) { s.timing_capacity = -1; })),
       {"timing_capacity"}},
      {"period differs from the cycle's dt",
       build(settings([](ControllerSettings& s) { s.period_s = 2e-3; })),
       {"dt", "period"}},
      {"velocity_scale NaN",
       build(settings([](ControllerSettings& s) { s.velocity_scale = kNan; })),
       {"velocity_scale"}},
      {"input_timeout inf",
       build(settings([](ControllerSettings& s) { s.input_timeout_s = kInf; })),
       {"input_timeout_s"}},
      {"NaN lower limit", build_limits(nan_lower), {"joint 0", "lower limit"}},
      {"infinite velocity limit", build_limits(inf_velocity), {"joint 2", "velocity"}},
      {"negative velocity limit", build_limits(neg_velocity), {"joint 1", "velocity"}},
  });

  Controller controller(driver, clock, cycle, ControllerSettings{});
  CycleConfig slow = cfg;
  slow.dt = 2e-3;
  CycleSolver other_dt(model, none(), slow);
  const RobotModel small = rel_test::retinal();
  CycleSolver other_robot(small, none(), cfg);
  CHECK_THROWS_WITH(controller.set_cycle_solver(&other_dt), Catch::Contains("dt"));
  CHECK_THROWS_WITH(controller.set_cycle_solver(&other_robot), Catch::Contains("joints"));
  CHECK_THROWS_WITH(controller.set_cycle_solver(nullptr), Catch::Contains("null"));
  CHECK(&controller.cycle_solver() == &cycle);  // unchanged
  // And it still runs.
  controller.start();
  const CycleTelemetry& t = controller.cycle(OperatorInput{}, clock.now());
  CHECK(t.measured.allFinite());
}

TEST_CASE("bad input, LoopbackDriver: gaps in the settings table, failed calls change nothing") {
  auto settings = [](auto change) {
    LoopbackSettings s;
    change(s);
    return s;
  };
  auto build = [](LoopbackSettings s) { return [s] { LoopbackDriver d(VecX::Zero(2), s); }; };
  check_table({
      {"read_error_rate NaN",
       build(settings([](LoopbackSettings& s) { s.read_error_rate = kNan; })),
       {"read_error_rate"}},
      {"write_error_rate -0.1",
       build(settings([](LoopbackSettings& s) { s.write_error_rate = -0.1; })),
       {"write_error_rate"}},
      {"stall_rate inf", build(settings([](LoopbackSettings& s) { s.stall_rate = kInf; })), {"stall_rate"}},
      {"stall_duration inf",
       build(settings([](LoopbackSettings& s) {
         s.stall_rate = 0.1;
         s.stall_duration_s = kInf;
       })),
       {"stall_duration_s"}},
      {"fault at NaN",
       build(settings([](LoopbackSettings& s) {
         s.faults = {{kNan, FaultKind::drop, 0.0}};
       })),
       {"faults[0].at"}},
      {"second fault at inf",
       build(settings([](LoopbackSettings& s) {
         s.faults = {{0.1, FaultKind::drop, 0.0}, {kInf, FaultKind::read_error, 0.0}};
       })),
       {"faults[1].at"}},
      {"stall of NaN duration",
       build(settings([](LoopbackSettings& s) {
         s.faults = {{0.1, FaultKind::stall, kNan}};
       })),
       {"faults[0].duration"}},
      {"lag inf", build(settings([](LoopbackSettings& s) { s.lag_s = kInf; })), {"lag_s"}},
      {"latency too large",
       build(settings([](LoopbackSettings& s) { s.latency_cycles = 1 << 30; })),
       {"latency_cycles"}},
      {"record_capacity negative",
       build(settings([](LoopbackSettings& s) { s.record_capacity = -5; })),
       {"record_capacity"}},
      {"initial inf", [] { LoopbackDriver d(VecX::Constant(3, kInf)); }, {"initial"}},
  });

  LoopbackSettings s;
  s.record_capacity = 8;
  LoopbackDriver d(VecX::Zero(2), s);
  // Lifecycle calls in the wrong state return error and change nothing.
  CHECK(d.activate() == DriverReturn::error);
  CHECK(d.deactivate() == DriverReturn::error);
  CHECK(d.state() == LifecycleState::unconfigured);
  JointState st(2);
  CHECK(d.read(0.0, st) == DriverReturn::error);
  REQUIRE(d.configure() == DriverReturn::ok);
  REQUIRE(d.activate() == DriverReturn::ok);
  CHECK(d.configure() == DriverReturn::error);
  CHECK(d.state() == LifecycleState::active);
  // Wrong-size buffers: error, nothing written out of bounds, and the driver carries on.
  JointState wrong(3);
  CHECK(d.read(0.0, wrong) == DriverReturn::error);
  JointCommand short_cmd(1);
  CHECK(d.write(short_cmd) == DriverReturn::error);
  CHECK(d.state() == LifecycleState::active);
  if (d.error_latched()) {  // (whether a refused call latches is the driver's choice)
    REQUIRE(d.deactivate() == DriverReturn::ok);
    REQUIRE(d.activate() == DriverReturn::ok);
  }
  REQUIRE(d.read(1e-3, st) == DriverReturn::ok);
  CHECK(st.position.allFinite());
  // Bad set_actual_position and replay throw and leave the driver as it was.
  VecX two(2);
  two << 0.1, 0.2;
  d.set_actual_position(two);
  CHECK_THROWS_WITH(d.set_actual_position(VecX::Zero(3)), Catch::Contains("set_actual_position"));
  CHECK_THROWS_WITH(d.set_actual_position(VecX::Constant(2, kNan)), Catch::Contains("set_actual_position"));
  CHECK(d.actual_position() == two);
  LoopbackRecording rec;
  rec.reserve(3, 4);
  rec.size = 2;
  CHECK_THROWS_WITH(d.replay(rec), Catch::Contains("joints"));
  rec.reserve(2, 4);
  rec.size = 9;
  CHECK_THROWS_WITH(d.replay(rec), Catch::Contains("capacity"));
  CHECK_FALSE(d.replaying());
}
