// FK and Jacobians allocate nothing after the workspace is built (the real-time promise).
#include <catch2/catch.hpp>

#include <random>

#include "kin_helpers.hpp"
#include "support/alloc_counter.hpp"
#include "support/seed.hpp"
#include "vfix/kinematics/urdf.hpp"

using namespace vfix;
using namespace vfix::kin_test;

TEST_CASE("forward_kinematics, point_position and point_jacobian do not allocate") {
  if (!test::allocation_counting_enabled()) {
    WARN("allocation counting is off in this build (sanitizers): skipped");
    return;
  }
  for (const char* file : {"retinal_robot.urdf", "panda.urdf", "three_link.urdf"}) {
    const RobotModel model = load_urdf_file(shipped(file), "");
    KinematicsWorkspace ws(model);
    Matrix6X jac(6, model.dof());
    std::mt19937_64 rng(test::seed());
    std::vector<VecX> qs;
    for (int i = 0; i < 100; ++i) qs.push_back(random_q(model, rng));
    const int tip = static_cast<int>(model.links().size()) - 1;
    const Vec3 point(0.001, -0.002, 0.003);
    double sink = 0.0;
    const int n = test::count(10000);
    const test::AllocationScope scope;
    for (int i = 0; i < n; ++i) {
      const VecX& q = qs[static_cast<std::size_t>(i) % qs.size()];
      forward_kinematics(model, ws, q);
      sink += point_position(ws, tip, point).x();
      point_jacobian(model, ws, tip, point, jac);
      point_jacobian(model, ws, i % (tip + 1), point, jac);
      sink += jac(0, 0);
      sink += ws.link_pose(tip).translation().z();
    }
    const std::size_t allocations = scope.count();  // before INFO, which allocates
    INFO(file);
    CHECK(allocations == 0);
    CHECK(std::isfinite(sink));
  }
}
