// The paper's simulations (§4.1–4.2, Figs. 6–16) as regression tests, with our own, tighter
// tolerances (the examples/NN_*.cpp print the full tables). Paper: dot nonlinear < 1e-4 mm,
// linear (12×12) < 0.2 mm; direction nonlinear ≈ 0.0057°, linear < 3°; the other figures
// have no figure of merit (the motion stays on the line / plane / sphere / cone).
#include <catch2/catch.hpp>

#include <numbers>

#include "problem_testing.hpp"

using namespace vfix;
using namespace vfix::ptest;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Run {
  std::vector<Vec3> tip, axis;
  std::vector<double> residual;
  int holds = 0;
  VecX q;
};

template <class Input>
Run run(CycleSolver& solver, VecX q, int cycles, Input input) {
  Run r;
  ToolState s = state_at(solver.model(), q);
  for (int k = 0; k < cycles; ++k) {
    const CycleResult& c = solver.step(q, input(s));
    q += c.dq;
    s = c.after;
    r.tip.push_back(c.after.tip);
    r.axis.push_back(c.after.axis);
    r.residual.push_back(c.residuals[0]);
    r.holds += is_hold(c.status);
  }
  r.q = q;
  return r;
}

VecX position_ik(const RobotModel& m, VecX q, const Vec3& target) {
  for (int it = 0; it < 200; ++it) {
    const ToolState s = state_at(m, q);
    const Vec3 e = target - s.tip;
    if (e.norm() < 1e-13) break;
    const MatX J = s.jacobian.topRows<3>();
    q += J.transpose() * (J * J.transpose() + 1e-14 * Mat3::Identity()).ldlt().solve(e);
    for (int k = 0; k < m.dof(); ++k) q[k] = std::clamp(q[k], m.lower_limits()[k], m.upper_limits()[k]);
  }
  return q;
}

const SolveMode kModes[] = {SolveMode::nonlinear, SolveMode::linear, SolveMode::exact};

/// The form's stated accuracy on a ball of radius r with facet coverage θ, + numerical floor.
double form_error(SolveMode mode, double r, double theta) {
  if (mode == SolveMode::linear) return r / std::cos(theta) - r + 1e-12;
  if (mode == SolveMode::exact) return 1e-6 * r + 1e-12;
  return 1e-10;  // SLSQP's feasibility test
}

}  // namespace

TEST_CASE("paper Figs. 6-7: dot VF from 0.5, 3 and 7 mm", "[problem][paper]") {
  const RobotModel robot = retinal_robot();
  VecX q_nom(6);
  q_nom << 0.3, -0.6, 0.0, 0.1, 0.1, 0.0;
  const Vec3 target = state_at(robot, q_nom).tip;
  const double eps = 1e-7;  // the paper's 1e-4 mm
  for (SolveMode mode : kModes) {
    for (double start_mm : {0.5, 3.0, 7.0}) {
      const Vec3 u = Vec3(1, -2, 2).normalized();
      const VecX q0 = position_ik(robot, q_nom, target + start_mm * 1e-3 * u);
      CycleConfig cfg;
      cfg.mode = mode;
      CycleSolver solver(robot, list(std::make_unique<DotFixture>(target, eps)), cfg);
      const double theta = static_cast<const DotFixture&>(solver.fixture(0)).facets().coverage_angle;
      const Run a = run(solver, q0, 2500, [](const ToolState&) { return OperatorInput{}; });
      INFO(to_string(mode).data() << " start " << start_mm << " mm");
      CHECK(a.holds == 0);
      // arrival: inside the form; the error is never more than the form allows (paper: 1e-4 mm
      // nonlinear, 0.2 mm linear; ours: ε(1 + 1e-6) exact/nonlinear, ε/cos θ linear)
      int arrive = -1;
      for (std::size_t k = 0; k < a.residual.size(); ++k)
        if (arrive < 0 && a.residual[k] <= form_error(mode, eps, theta)) arrive = static_cast<int>(k);
      REQUIRE(arrive >= 0);
      for (std::size_t k = static_cast<std::size_t>(arrive); k < a.residual.size(); ++k)
        REQUIRE(a.residual[k] <= form_error(mode, eps, theta) + 1.1e-8);
      CHECK((a.tip.back() - target).norm() <= eps + form_error(mode, eps, theta));
      // pushed outward at 1 mm/s: it rests on the form's boundary, never beyond it
      const Run h = run(solver, a.q, 200, [&](const ToolState&) {
        OperatorInput in;
        in.linear = 1e-6 * u;
        return in;
      });
      CHECK(h.holds == 0);
      double worst = 0.0;
      for (const Vec3& t : h.tip) worst = std::max(worst, (t - target).norm());
      CHECK(worst <= eps + form_error(mode, eps, theta) + 1.1e-8);
      CHECK(worst >= eps * (1.0 - 1e-6));
    }
  }
}

TEST_CASE("paper Figs. 9-10: direction VF from 20, 60 and 120 degrees", "[problem][paper]") {
  const RobotModel robot = cartesian_tool(0.01, 1.0);
  const Vec3 target = Vec3(1, 1, 0).normalized();
  const double eps = 1e-4;  // the paper's 0.0057°
  for (SolveMode mode : kModes) {
    for (double start_deg : {20.0, 60.0, 120.0}) {
      const Vec3 perp = Eigen::AngleAxisd(start_deg * kDeg, target) * Vec3::UnitZ();
      const Vec3 axis0 = std::cos(start_deg * kDeg) * target + std::sin(start_deg * kDeg) * perp;
      VecX q0 = VecX::Zero(6);
      q0[3] = std::atan2(axis0.y(), axis0.x());
      q0[4] = std::acos(axis0.z());
      CycleConfig cfg;
      cfg.mode = mode;
      CycleSolver solver(robot, list(std::make_unique<DirectionFixture>(target, eps)), cfg);
      const double theta = static_cast<const DirectionFixture&>(solver.fixture(0)).facets().coverage_angle;
      const Run a = run(solver, q0, 2500, [](const ToolState&) { return OperatorInput{}; });
      INFO(to_string(mode).data() << " start " << start_deg << " deg");
      CHECK(a.holds == 0);
      // turning at 1 rad/s: start angle / 1 mrad per cycle, to within a few cycles
      const double expected = (start_deg * kDeg - eps) / 1e-3;
      int arrive = -1;
      for (std::size_t k = 0; k < a.residual.size(); ++k)
        if (arrive < 0 && a.residual[k] <= form_error(mode, eps, theta)) arrive = static_cast<int>(k) + 1;
      REQUIRE(arrive >= 0);
      CHECK(arrive <= expected * 1.5 + 5);
      const double err = angle_between(a.axis.back(), target);
      CHECK(err <= eps + form_error(mode, eps, theta));
      CHECK(err / kDeg <= 0.0058);  // the paper's nonlinear figure, for every form here
    }
  }
}

TEST_CASE("paper Fig. 11: line VF on the three-link arm", "[problem][paper]") {
  const RobotModel robot = three_link_arm();
  const Vec3 p0(0.45, 0.15, 0.0), dir = Vec3(1.0, -0.5, 0.0).normalized();
  const double eps = 1e-5;
  VecX seed(3);
  seed << 0.2, 0.6, -0.9;
  const VecX q0 = position_ik(robot, seed, p0 + 0.002 * Vec3::UnitZ().cross(dir));
  const Vec3 wanted = 2e-5 * Vec3(1, 1, 0).normalized();
  for (SolveMode mode : kModes) {
    CycleConfig cfg;
    cfg.mode = mode;
    cfg.orientation_weight = 0.0;
    CycleSolver solver(robot, list(std::make_unique<LineFixture>(p0, dir, eps)), cfg);
    const Run r = run(solver, q0, 1000, [&](const ToolState&) {
      OperatorInput in;
      in.linear = wanted;
      return in;
    });
    INFO(to_string(mode).data());
    CHECK(r.holds == 0);
    for (std::size_t k = 10; k < r.tip.size(); ++k) REQUIRE(r.residual[k] <= 0.04 * eps + 1.1e-8);
    // the tip moves along the line at the input's component along it
    const double travel = (r.tip.back() - r.tip[9]).dot(dir);
    CHECK(travel == Approx(990 * wanted.dot(dir)).epsilon(1e-3));
  }
}

TEST_CASE("paper Fig. 12: spin VF at 2 degrees per cycle", "[problem][paper]") {
  const RobotModel robot = cartesian_tool(0.01, 50.0);
  const double eps = 1e-3;
  VecX q0 = VecX::Zero(6);
  q0[4] = 70.0 * kDeg;  // 20° off the plane ⊥ z
  for (SolveMode mode : kModes) {
    CycleConfig cfg;
    cfg.mode = mode;
    CycleSolver solver(robot, list(std::make_unique<SpinFixture>(Vec3::UnitZ(), eps)), cfg);
    const Run r = run(solver, q0, 200, [&](const ToolState&) {
      OperatorInput in;
      in.angular = 2.0 * kDeg * Vec3::UnitZ();
      return in;
    });
    INFO(to_string(mode).data());
    CHECK(r.holds == 0);
    for (std::size_t k = 10; k < r.axis.size(); ++k) {
      REQUIRE(std::abs(std::asin(r.axis[k].z())) <= eps + 1e-9);  // perpendicular to L within ε
      const double turn = std::atan2(r.axis[k - 1].cross(r.axis[k]).z(), r.axis[k - 1].dot(r.axis[k]));
      REQUIRE(turn == Approx(2.0 * kDeg).epsilon(1e-3));
    }
  }
}

TEST_CASE("paper Fig. 14: plane VF, the motion's normal component vanishes", "[problem][paper]") {
  const RobotModel robot = retinal_robot();
  VecX q0(6);
  q0 << 0.3, -0.6, 0.0, 0.1, 0.1, 0.0;
  const Vec3 p0 = state_at(robot, q0).tip, nrm = Vec3(0, 1, 1).normalized();
  const double eps = 1e-5;
  const Vec3 wanted = 3.5e-6 * Vec3(1, 1, 0), in_plane = wanted - wanted.dot(nrm) * nrm;
  for (SolveMode mode : kModes) {
    CycleConfig cfg;
    cfg.mode = mode;
    CycleSolver solver(robot, list(std::make_unique<PlaneFixture>(p0, nrm, PlaneSide::on, eps)), cfg);
    const Run r = run(solver, q0, 600, [&](const ToolState&) {
      OperatorInput in;
      in.linear = wanted;
      return in;
    });
    INFO(to_string(mode).data());
    CHECK(r.holds == 0);
    for (const Vec3& t : r.tip) REQUIRE(std::abs(nrm.dot(t - p0)) <= eps + 1.1e-8);
    // once on the boundary (ε/|normal part| ≈ 4 cycles), every step is the in-plane part
    const Vec3 step = r.tip[599] - r.tip[99];
    CHECK(std::abs(step.dot(nrm)) <= 1e-9);
    CHECK((step - 500 * in_plane).norm() <= 1e-3 * 500 * in_plane.norm());
  }
}

TEST_CASE("paper Fig. 15: sphere VF on the surface (eps6 = 0)", "[problem][paper]") {
  const RobotModel robot = retinal_robot();
  VecX q0(6);
  q0 << 0.3, -0.6, 0.0, 0.1, 0.1, 0.0;
  const Vec3 tip0 = state_at(robot, q0).tip;
  const double R = 0.012, eps = 1e-5;
  const Vec3 c = tip0 + Vec3(0, 0, R);
  for (SolveMode mode : kModes) {
    CycleConfig cfg;
    cfg.mode = mode;
    CycleSolver solver(robot,
                       list(std::make_unique<SphereFixture>(
                           SphereSettings{.center = c, .radius = R, .mode = SphereMode::surface, .epsilon = eps})),
                       cfg);
    const Run r = run(solver, q0, 1000, [&](const ToolState&) {
      OperatorInput in;
      in.linear = Vec3(5e-6, 0, 0);
      return in;
    });
    INFO(to_string(mode).data());
    CHECK(r.holds == 0);
    // on the surface within ε (+ the cutting planes' 1e-6 R in exact mode, + slack)
    for (const Vec3& t : r.tip) REQUIRE(std::abs((t - c).norm() - R) <= eps + 1e-6 * R + 1.1e-8);
    const Vec3 d = r.tip.back() - c;
    CHECK(std::atan2(d.x(), -d.z()) / kDeg > 20.0);  // it slid (≈ 5 mm of arc)
  }
}

TEST_CASE("paper Fig. 16: RCM cone VF, tip fixed while the axis sweeps the cone", "[problem][paper]") {
  const RobotModel robot = retinal_robot();
  VecX q0(6);
  q0 << 0.3, -0.6, 0.0, 15.0 * kDeg, 0.0, 0.0;
  const ToolState s0 = state_at(robot, q0);
  const double gamma = 15.0 * kDeg, eps = 1e-6, delta = 1e-3;
  const Vec3 ld = -Vec3::UnitZ();
  for (SolveMode mode : kModes) {
    CycleConfig cfg;
    cfg.mode = mode;
    CycleSolver solver(robot, list(std::make_unique<RcmConeFixture>(s0.tip, ld, gamma, eps, delta)), cfg);
    const Run r = run(solver, q0, 2000, [&](const ToolState& s) {
      OperatorInput in;
      in.angular = 0.2e-3 * (ld - ld.dot(s.axis) * s.axis);
      return in;
    });
    INFO(to_string(mode).data());
    CHECK(r.holds == 0);
    const double apex_allow = mode == SolveMode::linear ? eps / std::cos(0.3) : eps * (1 + 1e-6);
    for (std::size_t k = 0; k < r.tip.size(); ++k) {
      REQUIRE((r.tip[k] - s0.tip).norm() <= apex_allow + 1.1e-8);
      REQUIRE(std::abs(angle_between(r.axis[k], ld) - gamma) <= delta + 1e-8);
    }
    // swept ≈ 0.2 mrad per cycle about the cone axis
    const Vec3 a0 = s0.axis - s0.axis.dot(ld) * ld, a1 = r.axis.back() - r.axis.back().dot(ld) * ld;
    const double swept = std::atan2(a0.cross(a1).dot(ld), a0.dot(a1));
    CHECK(swept == Approx(2000 * 0.2e-3).epsilon(0.05));
  }
}
