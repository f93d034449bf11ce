// Bad input at the URDF boundary, beyond the owners' table (tests/kinematics/
// test_invalid_urdf.cpp covers the semantic checks joint by joint): hostile documents (entity
// bombs, NUL bytes, deep nesting), absurd but finite numbers that load and must then be handled
// by the cycle without a crash, and models the cycle cannot use.
#include <catch2/catch.hpp>

#include <chrono>
#include <iomanip>
#include <string>

#include "reliability_helpers.hpp"
#include "vfix/problem/cycle_solver.hpp"

using namespace vfix;

namespace {

std::string two_joints(const std::string& origin1, const std::string& limit1, const std::string& limit2) {
  return "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>"
         "<joint name=\"j1\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>" +
         origin1 + "<axis xyz=\"0 0 1\"/>" + limit1 +
         "</joint>"
         "<joint name=\"j2\" type=\"prismatic\"><parent link=\"b\"/><child link=\"c\"/><origin xyz=\"0.1 0 0\"/>"
         "<axis xyz=\"1 0 0\"/>" +
         limit2 + "</joint></robot>";
}

/// Links a and b with `depth` nested unknown elements between them.
std::string nested(int depth) {
  std::string xml = "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/>";
  for (int i = 0; i < depth; ++i) xml += "<x>";
  for (int i = 0; i < depth; ++i) xml += "</x>";
  return xml + "</robot>";
}

/// A chain root -> l0 -> l1 -> ... -> l<n> (joint "first" fixed, then n revolute joints);
/// `cyclic`: l<n> is also the parent of l0, and root's only child is a link "side", so that
/// l0..l<n> form a cycle the root does not reach.
std::string long_chain(int n, bool cyclic) {
  // Built with += only: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string.
  std::string xml = "<robot name=\"r\"><link name=\"root\"/>";
  xml.reserve(static_cast<std::size_t>(n) * 130);
  auto link = [](long long i) { return rel_test::numbered("l", i); };
  for (int i = 0; i <= n; ++i) ((xml += "<link name=\"") += link(i)) += "\"/>";
  if (cyclic) {
    xml +=
        "<link name=\"side\"/><joint name=\"to_side\" type=\"fixed\"><parent link=\"root\"/>"
        "<child link=\"side\"/></joint><joint name=\"back\" type=\"fixed\"><parent link=\"";
    (xml += link(n)) += "\"/><child link=\"l0\"/></joint>";
  } else {
    xml += "<joint name=\"first\" type=\"fixed\"><parent link=\"root\"/><child link=\"l0\"/></joint>";
  }
  for (int i = 0; i < n; ++i) {
    ((xml += "<joint name=\"") += rel_test::numbered("j", i)) += "\" type=\"revolute\"><parent link=\"";
    ((xml += link(i)) += "\"/><child link=\"") += link(i + 1);
    xml += "\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" velocity=\"1\" effort=\"1\"/></joint>";
  }
  return xml + "</robot>";
}

const std::string kLimit = "<limit lower=\"-1\" upper=\"1\" velocity=\"1\" effort=\"1\"/>";

void expect_rejected(const std::string& what, const std::string& xml, const std::string& tip,
                     double max_seconds = 5.0) {
  INFO(what);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    (void)load_urdf_string(xml, tip, {}, "hostile.urdf");
    FAIL_CHECK("accepted");
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    INFO("message: " << msg.substr(0, 300));
    CHECK(msg.rfind("hostile.urdf: ", 0) == 0);
    CHECK(msg.find('\n') == std::string::npos);
  } catch (const std::exception& e) {
    FAIL_CHECK("not std::invalid_argument: " << e.what());
  }
  CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < max_seconds);
}

}  // namespace

TEST_CASE("bad input, URDF: hostile documents are rejected quickly in one line") {
  std::string laughs = "<?xml version=\"1.0\"?><!DOCTYPE r [<!ENTITY l \"lol\">";
  std::string prev = "l";
  for (int i = 1; i < 10; ++i) {
    const std::string name = rel_test::numbered("l", i);
    laughs += "<!ENTITY " + name + " \"" + std::string();
    for (int k = 0; k < 10; ++k) laughs += "&" + prev + ";";
    laughs += "\">";
    prev = name;
  }
  laughs += "]><robot name=\"&" + prev + ";\"><link name=\"a\"/></robot>";
  expect_rejected("entity expansion bomb", laughs, "a");
  expect_rejected(
      "external entity",
      "<?xml version=\"1.0\"?><!DOCTYPE r [<!ENTITY x SYSTEM \"file:///etc/passwd\">]><robot name=\"&x;\"/>", "a");
  static const char nul[] = "<robot name=\"r\">\0<link name=\"a\"/></robot>";
  expect_rejected("NUL bytes", std::string(nul, sizeof nul - 1), "a");
  expect_rejected("unterminated", "<robot name=\"r\"><link name=\"a\">", "a");
  expect_rejected("only a BOM", "\xEF\xBB\xBF", "a");
  expect_rejected("50 nested unknown elements, no joint between a and b", nested(50), "b");
  // TinyXML parses and frees nested elements recursively: 10^5 levels overflowed the stack.
  expect_rejected("100 000 nested unknown elements", nested(100000), "b");
}

TEST_CASE("bad input, URDF: 100 000-link graphs load or fail in bounded time and stack") {
  // Every walk of the graph iterates: a valid chain this long loads (the tip found as the
  // unique leaf), a cycle this long is named, and freeing either does not recurse. Each load
  // takes a few seconds, nearly all of it urdfdom's parse; a quadratic check would take hours.
  const auto seconds_since = [](std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  const std::string chain = long_chain(100000, false);
  auto t0 = std::chrono::steady_clock::now();
  const RobotModel m = load_urdf_string(chain, "");
  CHECK(m.dof() == 100000);
  CHECK(m.tip_link() == "l100000");
  CHECK(seconds_since(t0) < 60.0);
  t0 = std::chrono::steady_clock::now();
  try {
    (void)load_urdf_string(chain, "l99999", "l100000");
    FAIL_CHECK("a tip above the base accepted");
  } catch (const std::invalid_argument& e) {
    CHECK_THAT(e.what(), Catch::Contains("is not downstream") && Catch::Contains("root -> ... -> l99989 ->"));
    CHECK(std::string(e.what()).size() < 1000);
  }
  CHECK(seconds_since(t0) < 60.0);
  t0 = std::chrono::steady_clock::now();
  try {
    (void)load_urdf_string(long_chain(100000, true), "");
    FAIL_CHECK("a 100 001-link cycle accepted");
  } catch (const std::invalid_argument& e) {
    CHECK_THAT(e.what(), Catch::Contains("not a tree: joints back, j99999, j99998") &&
                             Catch::Contains("(100001 in all) form a cycle through link 'l0'"));
    CHECK(std::string(e.what()).size() < 1000);
  }
  CHECK(seconds_since(t0) < 60.0);
}

TEST_CASE("bad input, URDF: a UTF-8 byte-order mark and a 300-joint chain are fine") {
  const std::string bom = "\xEF\xBB\xBF" + two_joints("", kLimit, kLimit);
  CHECK(load_urdf_string(bom, "c").dof() == 2);
  std::string chain = "<robot name=\"r\"><link name=\"l0\"/>";
  for (int i = 0; i < 300; ++i)
    chain += "<link name=\"l" + std::to_string(i + 1) + "\"/><joint name=\"j" + std::to_string(i) +
             "\" type=\"revolute\"><parent link=\"l" + std::to_string(i) + "\"/><child link=\"l" +
             std::to_string(i + 1) + "\"/><origin xyz=\"0.01 0 0\"/><axis xyz=\"0 0 1\"/>" + kLimit + "</joint>";
  chain += "</robot>";
  const RobotModel m = load_urdf_string(chain, "l300");
  REQUIRE(m.dof() == 300);
  CycleSolver s(m, {}, {});
  OperatorInput in;
  in.linear = Vec3(0.0, 1e-4, 0.0);
  const CycleResult& r = s.step(VecX::Constant(300, 0.001), in);
  CHECK(r.status == CycleStatus::ok);
  CHECK(r.dq.allFinite());
}

TEST_CASE("bad input, URDF: absurd finite numbers load, and the cycle holds instead of misbehaving") {
  // Origins near DBL_MAX: forward kinematics overflows to Inf/NaN. Velocity limits of 1e-300
  // and 1e300, position limits of ±1e308.
  const std::string xml = two_joints("<origin xyz=\"1e308 1e308 0\" rpy=\"1e308 0 0\"/>",
                                     "<limit lower=\"-1e308\" upper=\"1e308\" velocity=\"1e300\" effort=\"1\"/>",
                                     "<limit lower=\"-1e308\" upper=\"1e308\" velocity=\"1e-300\" effort=\"1\"/>");
  const RobotModel m = load_urdf_string(xml, "c");
  CycleSolver s(m, {}, {});
  for (double q0 : {0.0, 1.0, 1e300}) {
    VecX q(2);
    q << q0, 0.0;
    OperatorInput in;
    in.linear = Vec3(1.0, 1.0, 1.0);
    const CycleResult& r = s.step(q, in);
    INFO("q0 " << q0 << ": " << to_string(r.status) << ", dq " << std::setprecision(17) << r.dq.transpose());
    CHECK(r.dq.allFinite());
    if (r.status == CycleStatus::ok) {
      CHECK(std::abs(r.dq[1]) <= 1e-300 * 1e-3 * (1 + 1e-9));
      CHECK((q + r.dq).allFinite());
    } else {
      CHECK(r.dq.isZero(0.0));
    }
  }
}

TEST_CASE("bad input, URDF: models the cycle cannot use are rejected at setup") {
  const std::string fixed_only =
      "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/><joint name=\"f\" type=\"fixed\"><parent link=\"a\"/>"
      "<child link=\"b\"/></joint></robot>";
  const RobotModel m = load_urdf_string(fixed_only, "b");
  CHECK(m.dof() == 0);
  CHECK_THROWS_WITH(CycleSolver(m, {}, {}), Catch::Contains("no moving joint"));
}
