// RobotModel built from code: validation of the chain and the lookups.
#include <catch2/catch.hpp>

#include <limits>

#include "vfix/kinematics/kinematics.hpp"
#include "vfix/kinematics/robot_model.hpp"

using namespace vfix;

namespace {

Joint revolute(const std::string& name, const std::string& parent, const std::string& child) {
  Joint j;
  j.name = name;
  j.type = JointType::revolute;
  j.parent_link = parent;
  j.child_link = child;
  j.lower = -1;
  j.upper = 1;
  j.velocity = 1;
  return j;
}

std::vector<Joint> two() { return {revolute("j1", "base", "l1"), revolute("j2", "l1", "l2")}; }

}  // namespace

TEST_CASE("RobotModel from code: lookups") {
  std::vector<Joint> chain = two();
  Joint f = revolute("tcp_joint", "l2", "tcp");
  f.type = JointType::fixed;
  f.origin.translation() = Vec3(0, 0, 0.1);
  chain.push_back(f);
  const RobotModel m(chain, "arm");
  CHECK(m.dof() == 2);
  CHECK(m.base_link() == "base");
  CHECK(m.tip_link() == "tcp");
  CHECK(m.source() == "arm");
  CHECK(m.links() == std::vector<std::string>{"base", "l1", "l2", "tcp"});
  CHECK(m.find_link("l2") == 2);
  CHECK(m.find_link("nope") == -1);
  CHECK(m.find_joint("j2") == 1);
  CHECK(m.find_joint("tcp_joint") == -1);  // not a moving joint
  CHECK(m.moving_joints_before(0) == 0);
  CHECK(m.moving_joints_before(1) == 1);
  CHECK(m.moving_joints_before(3) == 2);
  CHECK(m.chain_index_of_moving(1) == 1);
  CHECK_THROWS_WITH(m.link_index("nope"), Catch::Contains("arm") && Catch::Contains("'nope' is not on the chain"));
  CHECK(to_string(JointType::continuous) == "continuous");
}

TEST_CASE("RobotModel from code: continuous joints get infinite position limits") {
  std::vector<Joint> chain = two();
  chain[0].type = JointType::continuous;
  chain[0].lower = chain[0].upper = 0;
  const RobotModel m(chain);
  CHECK(m.lower_limits()[0] == -std::numeric_limits<double>::infinity());
  CHECK(m.upper_limits()[0] == std::numeric_limits<double>::infinity());
}

TEST_CASE("RobotModel from code: invalid chains are rejected with the culprit named") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    const char* what;
    void (*edit)(std::vector<Joint>&);
    std::vector<std::string> expected;
  };
  static double s_nan, s_inf;
  s_nan = nan;
  s_inf = inf;
  const Case cases[] = {
      {"empty chain", [](std::vector<Joint>& c) { c.clear(); }, {"no joints"}},
      {"broken chain",
       [](std::vector<Joint>& c) { c[1].parent_link = "elsewhere"; },
       {"joint 'j2'", "'elsewhere'", "'l1'"}},
      {"repeated link",
       [](std::vector<Joint>& c) { c[1].child_link = "base"; },
       {"joint 'j2'", "'base' appears twice"}},
      {"duplicate joint name", [](std::vector<Joint>& c) { c[1].name = "j1"; }, {"joint 'j1'", "duplicate"}},
      {"empty joint name", [](std::vector<Joint>& c) { c[1].name = ""; }, {"empty name"}},
      {"empty link name", [](std::vector<Joint>& c) { c[1].child_link = ""; }, {"joint 'j2'", "empty link name"}},
      {"zero axis", [](std::vector<Joint>& c) { c[1].axis = Vec3::Zero(); }, {"joint 'j2'", "unit vector"}},
      {"NaN axis", [](std::vector<Joint>& c) { c[1].axis = Vec3(s_nan, 0, 1); }, {"joint 'j2'", "axis is not finite"}},
      {"lower above upper",
       [](std::vector<Joint>& c) {
         c[1].lower = 0.2;
         c[1].upper = 0.1;
       },
       {"joint 'j2'", "lower limit 0.2 is above upper limit 0.1"}},
      {"NaN limit", [](std::vector<Joint>& c) { c[0].lower = s_nan; }, {"joint 'j1'", "NaN"}},
      {"infinite limit on a revolute joint",
       [](std::vector<Joint>& c) { c[0].upper = s_inf; },
       {"joint 'j1'", "finite"}},
      {"zero velocity", [](std::vector<Joint>& c) { c[0].velocity = 0; }, {"joint 'j1'", "velocity limit"}},
      {"infinite velocity", [](std::vector<Joint>& c) { c[0].velocity = s_inf; }, {"joint 'j1'", "velocity limit"}},
      {"NaN origin",
       [](std::vector<Joint>& c) { c[1].origin.translation().x() = s_nan; },
       {"joint 'j2'", "origin is not finite"}},
      {"non-rigid origin",
       [](std::vector<Joint>& c) { c[1].origin.linear() *= 2.0; },
       {"joint 'j2'", "not a proper rotation"}},
      {"reflection",
       [](std::vector<Joint>& c) { c[1].origin.linear()(2, 2) = -1.0; },
       {"joint 'j2'", "not a proper rotation"}},
  };
  for (const Case& c : cases) {
    std::vector<Joint> chain = two();
    c.edit(chain);
    INFO(c.what);
    try {
      const RobotModel m(chain, "code");
      FAIL_CHECK("accepted");
    } catch (const std::invalid_argument& e) {
      const std::string msg = e.what();
      INFO(msg);
      CHECK(msg.rfind("code: ", 0) == 0);
      for (const auto& s : c.expected) CHECK_THAT(msg, Catch::Contains(s));
    }
  }
}
