// Screening: a hard fixture the tool cannot reach in one cycle is left out of the cycle's
// problem (Fixture::clearance). The oracle is the same stack with screening impossible (the
// same planes behind a wrapper that reports no clearance): every result must be identical,
// bit for bit, while the screened cycles linearize the planes far less often.
#include <catch2/catch.hpp>

#include <random>

#include "problem_testing.hpp"
#include "support/seed.hpp"

using namespace vfix;
using namespace vfix::ptest;

namespace {

/// A plane that counts its linearizations; `screenable` false hides its clearance.
class CountedPlane final : public Fixture {
 public:
  CountedPlane(const Vec3& point, const Vec3& normal, bool screenable, long& linearizations)
      : Fixture({}), plane_(point, normal, PlaneSide::below, 1e-6), screenable_(screenable), count_(&linearizations) {}
  std::string_view type_name() const noexcept override { return "plane"; }
  int block_count() const noexcept override { return 1; }
  void linearize(const ToolState& s, std::span<ConstraintBlock> out) const noexcept override {
    ++*count_;
    plane_.linearize(s, out);
  }
  double residual(const ToolState& s) const noexcept override { return plane_.residual(s); }
  double clearance(const ToolState& s) const noexcept override { return screenable_ ? plane_.clearance(s) : 0.0; }

 private:
  PlaneFixture plane_;
  bool screenable_;
  long* count_;
};

struct Stack {
  std::vector<std::unique_ptr<Fixture>> fixtures;
  long linearizations = 0;
};

/// Port RCM behind the tip and `planes` planes in random directions: the even ones at
/// 20 µm … 3 mm from the tip, which the wandering tip reaches or leaves behind, the odd ones at
/// 40 … 80 mm, which it never comes near.
void build(Stack& st, const ToolState& s, bool screenable, std::uint64_t seed, int planes) {
  std::mt19937_64 rng(seed);
  st.fixtures.push_back(std::make_unique<PortRcmFixture>(s.tip - 0.01 * s.axis, 1e-5));
  for (int i = 0; i < planes; ++i) {
    const Vec3 n = random_unit(rng);
    const double distance = i % 2 ? uniform(rng, 0.04, 0.08) : std::exp(uniform(rng, std::log(2e-5), std::log(3e-3)));
    st.fixtures.push_back(std::make_unique<CountedPlane>(s.tip + distance * n, n, screenable, st.linearizations));
  }
}

void require_same(const CycleResult& a, const CycleResult& b) {
  REQUIRE(a.status == b.status);
  REQUIRE(a.dq == b.dq);  // bit for bit
  REQUIRE(a.residuals == b.residuals);
  REQUIRE(a.residuals_before == b.residuals_before);
  REQUIRE(a.qp_iterations == b.qp_iterations);
  REQUIRE(a.rounds == b.rounds);
  REQUIRE(a.solves == b.solves);
  REQUIRE(a.rows == b.rows);
  REQUIRE(a.corrections == b.corrections);
  REQUIRE(a.halvings == b.halvings);
  REQUIRE(a.conflicting == b.conflicting);
}

}  // namespace

TEST_CASE("leaving out the fixtures the tool cannot reach changes no result", "[problem][screen]") {
  const RobotModel robot = retinal_robot();
  VecX q0(6);
  q0 << 0.3, -0.6, 0.0, 0.1, 0.1, 0.0;
  const ToolState s = state_at(robot, q0);
  const int cycles = vfix::test::count(4000);
  for (SolveMode mode : {SolveMode::linear, SolveMode::exact}) {
    const std::uint64_t seed = vfix::test::seed() + 17;
    Stack screened, oracle;
    build(screened, s, true, seed, 24);
    build(oracle, s, false, seed, 24);
    CycleConfig cfg;
    cfg.mode = mode;
    CycleSolver a(robot, std::move(screened.fixtures), cfg), b(robot, std::move(oracle.fixtures), cfg);
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> N(0.0, 1.0);
    VecX q = q0;
    Vec3 push = Vec3::Zero();
    int moved = 0;
    for (int k = 0; k < cycles; ++k) {
      if (k % 50 == 0) push = 2e-5 * Vec3(N(rng), N(rng), N(rng));  // a new direction now and then
      OperatorInput in;
      in.linear = push;
      const CycleResult& ra = a.step(q, in);
      const CycleResult& rb = b.step(q, in);
      INFO(to_string(mode) << ", cycle " << k);
      require_same(ra, rb);
      if (ra.status == CycleStatus::ok && ra.dq.norm() > 0.0) ++moved;
      q += ra.dq;
    }
    INFO(to_string(mode) << ": moved " << moved << " cycles; linearizations " << screened.linearizations
                         << " screened, " << oracle.linearizations << " not");
    CHECK(moved > cycles / 2);
    CHECK(screened.linearizations < oracle.linearizations / 2);  // the far half, and some near ones, left out
    CHECK(screened.linearizations > 0);                          // not the nearest
  }
}

TEST_CASE("a plane's clearance bounds its row over every step that moves the tip less", "[problem][screen]") {
  const RobotModel robot = retinal_robot();
  std::mt19937_64 rng(vfix::test::seed() + 18);
  ConstraintBlock block(robot.dof());
  const int cases = vfix::test::count(2000);
  int inside = 0;
  for (int c = 0; c < cases; ++c) {
    const ToolState s = state_at(robot, random_q(rng, robot));
    const Vec3 n = random_unit(rng);
    const PlaneSide side = c % 2 ? PlaneSide::below : PlaneSide::on;
    const PlaneFixture plane(s.tip + uniform(rng, -2e-3, 2e-3) * n, n, side, 1e-3);
    const double clearance = plane.clearance(s);
    REQUIRE(clearance >= 0.0);
    if (clearance == 0.0) {
      CHECK(plane.residual(s) >= -1e-18);
      continue;
    }
    ++inside;
    plane.linearize(s, std::span<ConstraintBlock>(&block, 1));
    VecX dq = VecX::NullaryExpr(robot.dof(), [&] { return uniform(rng, -1.0, 1.0); });
    const double tip_move = (s.jacobian.topRows<3>() * dq).norm();
    dq *= uniform(rng, 0.0, 0.999) * clearance / tip_move;  // ‖J_v Δq‖ < clearance
    const double v = block.a[0] + (block.B.row(0) * dq).value();
    if (side == PlaneSide::below)
      CHECK(v < block.radius);
    else
      CHECK(std::abs(v) < block.radius);
    // It falls by at most the distance the tip moves.
    const ToolState t = state_at(robot, random_q(rng, robot));
    CHECK(plane.clearance(s) - plane.clearance(t) <= (t.tip - s.tip).norm() + 1e-15);
  }
  CHECK(inside > cases / 4);
}

TEST_CASE("a plane on a moving frame is never screened out as it closes in on a still tip", "[problem][screen]") {
  // The plane starts 1.5 mm ahead of the tip, far beyond the screening margin, and its frame
  // drives it toward the tip at 3 mm/s: the tip does not travel, so a clearance measured once
  // would never be asked again. The plane must push the tip back from the cycle it arrives.
  const RobotModel robot = retinal_robot();
  VecX q0(6);
  q0 << 0.3, -0.6, 0.0, 0.1, 0.1, 0.0;
  const ToolState s0 = state_at(robot, q0);
  const Vec3 n = s0.axis.unitOrthogonal();
  const double eps = 1e-6, speed = 3e-3, dt = 1e-3;
  const Vec3 point = s0.tip + 1.5e-3 * n;
  for (SolveMode mode : {SolveMode::linear, SolveMode::exact}) {
    CycleConfig cfg;
    cfg.mode = mode;
    CycleSolver solver(robot, list(std::make_unique<PlaneFixture>(point, n, PlaneSide::below, eps)), cfg,
                       FrameSetup{.frames = 1, .fixture_frames = {0}});
    VecX q = q0;
    double worst = -1.0, pushed = 0.0;
    int holds = 0;
    for (int k = 0; k < 1000; ++k) {
      FrameState f;
      f.pose.translation() = -speed * (k + 1) * dt * n;
      f.linear = -speed * n;
      const CycleResult& r = solver.step(q, OperatorInput{}, std::span<const FrameState>(&f, 1));
      if (is_hold(r.status)) ++holds;
      q += r.dq;
      const ToolState s = state_at(robot, q);  // independent FK, the plane where the frame put it
      worst = std::max(worst, n.dot(s.tip - f.pose * point) - eps);
      pushed = (s.tip - s0.tip).dot(-n);
    }
    INFO(to_string(mode) << ": worst " << worst << " m, pushed " << pushed << " m, holds " << holds);
    CHECK(holds == 0);
    CHECK(worst <= 1e-9);
    CHECK(pushed > 1.4e-3);  // 3 mm of frame travel, 1.5 mm of it through the tip's place
  }
}
