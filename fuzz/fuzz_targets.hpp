#pragma once
// The bodies of the fuzz targets, shared by the libFuzzer entry points
// (fuzz/fuzz_*.cpp, clang only) and by the corpus replay test that every build runs
// (tests/reliability/test_fuzz_corpus.cpp), so that each corpus and regression file is
// checked by the ordinary test suite as well.
//
// Contract checked: the parser either returns a value or throws std::invalid_argument (or a
// subclass such as ScenarioError) with a one-line message; any other exception escapes (and
// libFuzzer reports it as a crash), and so does anything the sanitizers catch. When parsing
// succeeds, the result is exercised further (kinematics of the model; a solve and a JSON round
// trip of the QP) and checked with cheap invariants; a broken invariant aborts.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

#include "vfix/io/scenario.hpp"
#include "vfix/kinematics/kinematics.hpp"
#include "vfix/kinematics/urdf.hpp"
#include "vfix/solvers/active_set_qp.hpp"
#include "vfix/solvers/qp_json.hpp"

namespace vfix::fuzz {

/// Aborts with a message when an invariant does not hold (a finding).
inline void require(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "vfix fuzz invariant broken: %s\n", what);
    std::abort();
  }
}

/// An error message must be one line and must not be empty.
inline void check_message(const std::exception& e) {
  const std::string_view m = e.what();
  require(!m.empty(), "empty error message");
  require(m.find('\n') == std::string_view::npos, "error message spans several lines");
}

/// URDF text → load_urdf_string (tip: the unique leaf), then FK and the Jacobian at q = 0
/// clamped into the limits.
inline int urdf_one(const std::uint8_t* data, std::size_t size) {
  const std::string xml(reinterpret_cast<const char*>(data), size);
  try {
    const RobotModel model = load_urdf_string(xml, "", "", "fuzz.urdf");
    require(model.dof() >= 0, "negative dof");
    require(model.links().size() == model.chain().size() + 1, "links != joints + 1");
    for (int k = 0; k < model.dof(); ++k) {
      require(!(model.lower_limits()[k] > model.upper_limits()[k]), "lower > upper after validation");
      require(model.velocity_limits()[k] > 0.0, "velocity limit <= 0 after validation");
      require(std::abs(model.joint(k).axis.norm() - 1.0) < 1e-9, "axis not unit after validation");
    }
    KinematicsWorkspace ws(model);
    VecX q = VecX::Zero(model.dof());
    for (int k = 0; k < model.dof(); ++k)
      if (std::isfinite(model.lower_limits()[k]))
        q[k] = std::min(std::max(0.0, model.lower_limits()[k]), model.upper_limits()[k]);
    forward_kinematics(model, ws, q);
    Matrix6X jac(6, model.dof());
    point_jacobian(model, ws, static_cast<int>(model.links().size()) - 1, Vec3::Zero(), jac);
  } catch (const std::invalid_argument& e) {
    check_message(e);
  }
  return 0;
}

/// Scenario YAML → parse_scenario (relative paths against data/scenarios), then the robot (only
/// when its file is one of the shipped URDFs: the fuzzer must not make us read /dev/zero), the
/// fixtures of every phase, the cycle configuration and the controller settings.
inline int scenario_one(const std::uint8_t* data, std::size_t size, const std::string& scenario_dir) {
  const std::string yaml(reinterpret_cast<const char*>(data), size);
  try {
    const Scenario s = parse_scenario(yaml, "fuzz.yaml", scenario_dir);
    require(!s.phases.empty(), "a scenario without phases");
    for (const PhaseSpec& p : s.phases) require(p.cycles >= 1, "a phase without cycles");
    (void)make_cycle_config(s);
    (void)make_controller_settings(s);
    for (const PhaseSpec& p : s.phases) (void)make_fixtures(s, p);
    std::error_code ec;
    const std::filesystem::path urdf = std::filesystem::weakly_canonical(s.robot.urdf, ec);
    const std::filesystem::path shipped = std::filesystem::weakly_canonical(scenario_dir + "/../urdf", ec);
    if (!ec && urdf.parent_path() == shipped && std::filesystem::is_regular_file(urdf, ec)) {
      const RobotModel model = load_robot(s);
      const VecX q0 = initial_positions(s, model);
      require(q0.size() == model.dof(), "initial positions of the wrong size");
    }
  } catch (const std::invalid_argument& e) {
    check_message(e);
  }
  return 0;
}

/// QP JSON → parse_qp_json; when it parses (and is small): a JSON round trip must give the
/// same problem, and the solver must answer with a status (solved ⇒ finite x within the bounds).
inline int qp_json_one(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  QpProblem pb;
  try {
    pb = parse_qp_json(text, "fuzz.json");
  } catch (const std::invalid_argument& e) {
    check_message(e);
    return 0;
  }
  require(pb.n >= 0 && pb.m >= 0 && pb.p >= 0, "negative sizes");
  const std::string again = qp_problem_to_json(pb);
  QpProblem back;
  try {
    back = parse_qp_json(again, "roundtrip.json");
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "round trip failed: %s\n", e.what());
    require(false, "the written JSON of a parsed problem does not parse");
  }
  require(back.n == pb.n && back.m == pb.m && back.p == pb.p, "round trip changed the sizes");
  const int n = pb.n, m = pb.m, p = pb.p;
  require(back.H.topLeftCorner(n, n) == pb.H.topLeftCorner(n, n) && back.g.head(n) == pb.g.head(n) &&
              back.A.topLeftCorner(m, n) == pb.A.topLeftCorner(m, n) && back.b.head(m) == pb.b.head(m) &&
              back.E.topLeftCorner(p, n) == pb.E.topLeftCorner(p, n) && back.f.head(p) == pb.f.head(p) &&
              back.lb.head(n) == pb.lb.head(n) && back.ub.head(n) == pb.ub.head(n),
          "round trip changed a number");
  if (n < 1 || n > 32 || m > 128 || p > 32) return 0;
  ActiveSetQp solver(n, m, p);
  const QpResult& r = solver.solve(pb);
  if (r.status == QpStatus::solved) {
    require(r.x.size() >= n && r.x.head(n).allFinite(), "solved with a non-finite x");
    for (int k = 0; k < n; ++k) {
      const double tol = 1e-8 * (1.0 + std::abs(r.x[k]));
      require(!(r.x[k] < pb.lb[k] - tol) && !(r.x[k] > pb.ub[k] + tol), "solved outside the bounds");
    }
  }
  return 0;
}

}  // namespace vfix::fuzz
