// Loading under a decimal-comma locale gives the same numbers (urdfdom parses with the classic
// locale; vfix must not regress that). The test sets the process locale with std::setlocale and
// the C++ global locale, and restores both.
#include <catch2/catch.hpp>

#include <clocale>
#include <cstdio>
#include <locale>
#include <string>

#include "kin_helpers.hpp"
#include "vfix/kinematics/urdf.hpp"

using namespace vfix;
using namespace vfix::kin_test;

namespace {

/// Sets a decimal-comma locale for LC_ALL and the C++ global locale; returns its name or "".
std::string set_decimal_comma_locale() {
  for (const char* name : {"de_DE.UTF-8", "de_DE.utf8", "de_DE", "fr_FR.UTF-8", "fr_FR.utf8", "nl_NL.UTF-8"}) {
    if (!std::setlocale(LC_ALL, name)) continue;
    char buf[16];
    std::snprintf(buf, sizeof buf, "%.1f", 0.5);
    if (std::string(buf) != "0,5") continue;
    try {
      std::locale::global(std::locale(name));
    } catch (const std::runtime_error&) {
      continue;
    }
    return name;
  }
  std::setlocale(LC_ALL, "C");
  return "";
}

}  // namespace

TEST_CASE("a decimal-comma locale gives the same models and numbers") {
  struct Robot {
    const char* file;
    const char* tip;
  };
  const Robot robots[] = {{"retinal_robot.urdf", "tool_tip"}, {"three_link.urdf", "tip"}, {"panda.urdf", "tool_tip"}};
  std::vector<RobotModel> reference;
  for (const Robot& r : robots) reference.push_back(load_urdf_file(shipped(r.file), r.tip));

  const std::string old_c = std::setlocale(LC_ALL, nullptr);
  const std::locale old_cpp;
  const std::string name = set_decimal_comma_locale();
  if (name.empty()) {
    WARN("no decimal-comma locale (de_DE.UTF-8) is installed: skipped (scripts/install-deps.sh generates it)");
    return;
  }
  std::vector<RobotModel> localized;
  std::string error;
  try {
    for (const Robot& r : robots) localized.push_back(load_urdf_file(shipped(r.file), r.tip));
    // An error message prints numbers the C way too.
    (void)load_urdf_file(std::string(VFIX_SOURCE_DIR) + "/tests/data/urdf/lower_above_upper.urdf", "forearm");
  } catch (const std::exception& e) {
    error = e.what();
  }
  std::setlocale(LC_ALL, old_c.c_str());
  std::locale::global(old_cpp);

  INFO("locale " << name);
  CHECK_THAT(error, Catch::Contains("lower limit 0.2 is above upper limit 0.1"));
  REQUIRE(localized.size() == reference.size());
  for (std::size_t i = 0; i < reference.size(); ++i) {
    const RobotModel& a = reference[i];
    const RobotModel& b = localized[i];
    REQUIRE(a.dof() == b.dof());
    CHECK(a.lower_limits() == b.lower_limits());
    CHECK(a.upper_limits() == b.upper_limits());
    CHECK(a.velocity_limits() == b.velocity_limits());
    for (std::size_t j = 0; j < a.chain().size(); ++j) {
      CHECK(a.chain()[j].origin.matrix() == b.chain()[j].origin.matrix());
      CHECK(a.chain()[j].axis == b.chain()[j].axis);
    }
    // A number with a fractional part really was read (not truncated at the '.').
    KinematicsWorkspace wa(a), wb(b);
    const VecX q = VecX::Constant(a.dof(), 0.1);
    forward_kinematics(a, wa, q);
    forward_kinematics(b, wb, q);
    CHECK(wa.link_pose(static_cast<int>(a.links().size()) - 1).matrix() ==
          wb.link_pose(static_cast<int>(b.links().size()) - 1).matrix());
  }
  CHECK(localized[0].velocity_limits()[3] == 0.209);
}
