// Fixtures on moving frames: the port RCM and the eye sphere on an eye that turns or
// translates, held against where the frame is when the step is reached (t + dt); operator
// input in the eye frame; a frame jump recovered at the configured rate. The oracle is
// independent of the fixtures: forward kinematics at the reached joint positions and the
// frame's pose computed here in closed form, then the shaft-to-port distance.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "problem_testing.hpp"
#include "vfix/problem/frames.hpp"

using namespace vfix;
using namespace vfix::ptest;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDt = 1e-3;
constexpr double kEps = 2e-6;  // port RCM tolerance

/// The eye through its port: the retinal robot with the RCM pitch at −20°, the port 8 mm up
/// the shaft, the eye centre 12 mm from the port at 30° from the shaft.
struct EyeSetup {
  RobotModel robot = retinal_robot();
  VecX q0 = VecX::Zero(6);
  ToolState s0;
  Vec3 port, centre, side, other;
  EyeSetup() {
    q0[3] = -20.0 * kPi / 180.0;
    s0 = state_at(robot, q0);
    port = s0.tip - 0.008 * s0.axis;
    side = s0.axis.unitOrthogonal();
    other = s0.axis.cross(side);
    centre = port + 0.012 * (std::cos(kPi / 6) * s0.axis + std::sin(kPi / 6) * side);
  }
  std::vector<std::unique_ptr<Fixture>> fixtures(double recovery_step = 0.0) const {
    FixtureOptions o;
    o.recovery_step = recovery_step;
    return list(std::make_unique<PortRcmFixture>(port, kEps, o),
                std::make_unique<SphereFixture>(
                    SphereSettings{.center = centre, .radius = 0.012, .offset = 0.001, .epsilon = 1e-5}));
  }
};

/// A frame's motion in closed form: the pose at time t and its twist.
struct Motion {
  enum Kind { rotate, translate } kind = rotate;
  Vec3 centre = Vec3::Zero(), axis = Vec3::UnitZ();
  double amplitude = 0.0, frequency = 0.25;
  FrameState at(double t) const {
    const double w = 2 * kPi * frequency;
    const double s = amplitude * std::sin(w * t), rate = amplitude * w * std::cos(w * t);
    FrameState f;
    if (kind == rotate) {
      const Mat3 r = Eigen::AngleAxisd(s, axis).toRotationMatrix();
      f.pose.linear() = r;
      f.pose.translation() = centre - r * centre;
      f.angular = rate * axis;
      f.linear = f.angular.cross(f.pose.translation() - centre);
    } else {
      f.pose.translation() = s * axis;
      f.linear = rate * axis;
    }
    return f;
  }
};

/// Distance from point p to the line through `tip` along the unit `axis`.
double line_distance(const Vec3& p, const Vec3& tip, const Vec3& axis) {
  const Vec3 d = p - tip;
  return (d - d.dot(axis) * axis).norm();
}

struct RunStats {
  int holds = 0, recovering = 0;
  double port_max = 0.0, sphere_max = -1.0;
};

/// Cycles of the circle input (1.5 mm in 4 s) with the frame moving; the port and the sphere
/// are measured against the frame at t + dt. on_frame false: the fixtures stay in the base.
RunStats run_moving(const EyeSetup& e, const Motion& m, SolveMode mode, bool on_frame, int cycles) {
  CycleConfig cfg;
  cfg.mode = mode;
  FrameSetup fs{.frames = 1, .fixture_frames = {on_frame ? 0 : kBaseFrame, on_frame ? 0 : kBaseFrame}};
  CycleSolver solver(e.robot, e.fixtures(), cfg, fs);
  VecX q = e.q0;
  Vec3 tip = e.s0.tip;
  RunStats st;
  for (int k = 0; k < cycles; ++k) {
    const double phase = 2 * kPi * (k + 1) * kDt / 4.0;
    OperatorInput in;
    in.linear = e.s0.tip + 0.0015 * (std::cos(phase) - 1.0) * e.side + 0.0015 * std::sin(phase) * e.other - tip;
    const FrameState f = m.at((k + 1) * kDt);
    const CycleResult& r = solver.step(q, in, std::span<const FrameState>(&f, 1));
    if (is_hold(r.status)) ++st.holds;
    if (r.recovering) ++st.recovering;
    q += r.dq;
    const ToolState s = state_at(e.robot, q);  // independent FK
    tip = s.tip;
    st.port_max = std::max(st.port_max, line_distance(f.pose * e.port, s.tip, s.axis));
    st.sphere_max = std::max(st.sphere_max, (s.tip - f.pose * e.centre).norm() - (0.011 + 1e-5));
  }
  return st;
}

}  // namespace

TEST_CASE("a port RCM and the eye sphere on a turning eye hold against the frame at t + dt", "[problem][frames]") {
  const EyeSetup e;
  // About the base y axis (`side`): the port then moves along `other`, a direction the
  // robot's joint speeds can follow (along `side` its whole reach at the port is 1.7 µm per
  // cycle, about what the port moves).
  const Motion turn{Motion::rotate, e.centre, e.side, 5.0 * kPi / 180.0, 0.25};
  const Motion shift{Motion::translate, Vec3::Zero(), e.side, 5e-4, 0.25};
  for (SolveMode mode : {SolveMode::exact, SolveMode::nonlinear}) {
    for (const Motion& m : {turn, shift}) {
      INFO(to_string(mode) << (m.kind == Motion::rotate ? ", rotating ±5°" : ", translating ±0.5 mm"));
      const RunStats st = run_moving(e, m, mode, true, mode == SolveMode::exact ? 4000 : 1500);
      CHECK(st.holds == 0);
      CHECK(st.recovering == 0);  // steady motion is followed, not mistaken for a violation
      CHECK(st.port_max <= kEps + 1e-7);
      CHECK(st.port_max > 0.5 * kEps);  // the port was pressed on
      CHECK(st.sphere_max <= 1e-7);
    }
  }
  // The oracle can fail: the same fixtures left in the base leave the moving port behind.
  const RunStats base = run_moving(e, turn, SolveMode::exact, false, 1000);
  CHECK(base.port_max > 100 * kEps);
}

TEST_CASE("a fixed frame at the identity changes nothing", "[problem][frames]") {
  const EyeSetup e;
  for (SolveMode mode : {SolveMode::linear, SolveMode::exact}) {
    CycleConfig cfg;
    cfg.mode = mode;
    CycleSolver plain(e.robot, e.fixtures(), cfg);
    CycleSolver framed(e.robot, e.fixtures(), cfg, FrameSetup{.frames = 1, .fixture_frames = {0, 0}});
    const FrameState still;
    VecX qa = e.q0, qb = e.q0;
    for (int k = 0; k < 800; ++k) {
      OperatorInput in;
      in.linear = 2e-6 * (std::cos(0.01 * k) * e.side + std::sin(0.01 * k) * e.other);
      const CycleResult& a = plain.step(qa, in);
      const CycleResult& b = framed.step(qb, in, std::span<const FrameState>(&still, 1));
      REQUIRE(a.status == b.status);
      REQUIRE((a.dq - b.dq).cwiseAbs().maxCoeff() <= 1e-12);
      for (int f = 0; f < 2; ++f) REQUIRE(std::abs(a.residuals[f] - b.residuals[f]) <= 1e-12);
      qa += a.dq;
      qb += b.dq;
    }
  }
}

TEST_CASE("an input in the eye frame: a still hand stays still in the eye, a motion is tracked there",
          "[problem][frames]") {
  const EyeSetup e;
  const Motion turn{Motion::rotate, e.centre, e.side, 5.0 * kPi / 180.0, 0.25};
  CycleConfig cfg;
  cfg.mode = SolveMode::exact;
  cfg.orientation_weight = 1e-8;  // the shaft pivots about the port: its rotation is the port's business
  CycleSolver solver(e.robot, e.fixtures(), cfg, FrameSetup{.frames = 1, .fixture_frames = {0, 0}});
  VecX q = e.q0;
  const Vec3 start = e.s0.tip;  // the frame coincides with the base at t = 0
  // 0.3 mm/s along `other` in eye coordinates, in the second half: the shaft turns with the
  // eye (up to 0.137 rad/s) and pivots for the motion (0.04 rad/s), within the pitch joint's
  // 0.209 rad/s (at 1 mm/s the pitch saturates and 84 % is tracked).
  const Vec3 wanted = 3e-4 * e.other;
  double drift = 0.0, along = 0.0, asked = 0.0;
  Vec3 last_in_eye = start;
  for (int k = 0; k < 2000; ++k) {
    const FrameState f = turn.at((k + 1) * kDt);
    OperatorInput in;
    in.frame = 0;
    if (k >= 1000) in.linear = wanted * kDt;
    const CycleResult& r = solver.step(q, in, std::span<const FrameState>(&f, 1));
    REQUIRE(r.status == CycleStatus::ok);
    q += r.dq;
    const Vec3 in_eye = f.pose.inverse(Eigen::Isometry) * state_at(e.robot, q).tip;
    if (k < 1000) {
      drift = std::max(drift, (in_eye - start).norm());
    } else {
      along += (in_eye - last_in_eye).dot(wanted.normalized());
      asked += wanted.norm() * kDt;
    }
    last_in_eye = in_eye;
  }
  CHECK(drift <= 2e-6);
  CHECK(along >= 0.95 * asked);
  CHECK(along <= 1.05 * asked);
}

TEST_CASE("a frame jump of 0.5 mm is recovered at the configured rate, never worse", "[problem][frames]") {
  const EyeSetup e;
  constexpr double kRate = 2e-6;  // recovery_step [m per cycle]
  for (SolveMode mode : {SolveMode::linear, SolveMode::exact}) {
    INFO(to_string(mode));
    CycleConfig cfg;
    cfg.mode = mode;
    cfg.orientation_weight = 1e-5;
    CycleSolver solver(e.robot, e.fixtures(kRate), cfg, FrameSetup{.frames = 1, .fixture_frames = {0, 0}});
    VecX q = e.q0;
    FrameState f;
    ToolState sq = e.s0;
    int recovered_at = -1;
    for (int k = 0; k < 400; ++k) {
      if (k == 50) f.pose.translation() = 5e-4 * e.other;  // re-registered 0.5 mm away
      const double port_before = line_distance(f.pose * e.port, sq.tip, sq.axis) - kEps;
      const CycleResult& r = solver.step(q, OperatorInput{}, std::span<const FrameState>(&f, 1));
      REQUIRE(r.status == CycleStatus::ok);
      q += r.dq;
      sq = state_at(e.robot, q);
      const double port = line_distance(f.pose * e.port, sq.tip, sq.axis) - kEps;
      const double sphere = (sq.tip - f.pose * e.centre).norm() - (0.011 + 1e-5);
      REQUIRE(sphere <= 1.1e-8);  // the sphere, satisfied, stays so
      if (k >= 50 && port_before > 1.1e-8) {
        INFO("cycle " << k << ": " << port_before << " -> " << port);
        REQUIRE(r.recovering);
        REQUIRE(port <= port_before + 1.1e-8);                          // never worse
        REQUIRE(port >= std::min(port_before - kRate, 0.0) - 1.1e-8);   // not faster than the rate
        REQUIRE(port <= std::max(port_before - 0.99 * kRate, 1.1e-8));  // at the rate
      }
      if (k >= 50 && recovered_at < 0 && port <= 1.1e-8) recovered_at = k;
    }
    // 0.5 mm at 2 µm per cycle: about 250 cycles
    CHECK(recovered_at > 50 + 200);
    CHECK(recovered_at < 50 + 300);
  }
}
