// Invalid models are rejected at load time with a message naming the source, the joint or link,
// and what is wrong. The table covers what urdfdom rejects itself (its reason must reach the
// message, its console output must not reach the console) and what only vfix rejects.
#include <catch2/catch.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include <unistd.h>

#include "kin_helpers.hpp"
#include "vfix/kinematics/urdf.hpp"

using namespace vfix;

namespace {

struct J2 {
  std::string type = "revolute";
  std::string xyz = "0 0 0.1";
  std::string rpy = "0 0 0";
  std::string axis = "<axis xyz=\"0 1 0\"/>";
  std::string limit = "<limit lower=\"-1\" upper=\"1\" velocity=\"1\" effort=\"1\"/>";
  std::string extra;
};

/// A two-joint chain a -j1-> b -j2-> c; the second joint is the one under test.
std::string chain(const J2& j2, const std::string& more_links = "", const std::string& more_joints = "") {
  return "<robot name=\"r\">\n <link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>" + more_links +
         "\n <joint name=\"j1\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>"
         "<origin xyz=\"0 0 0.1\"/><axis xyz=\"0 0 1\"/>"
         "<limit lower=\"-1\" upper=\"1\" velocity=\"1\" effort=\"1\"/></joint>\n"
         " <joint name=\"j2\" type=\"" +
         j2.type +
         "\"><parent link=\"b\"/><child link=\"c\"/>"
         "<origin xyz=\"" +
         j2.xyz + "\" rpy=\"" + j2.rpy + "\"/>" + j2.axis + j2.limit + j2.extra + "</joint>\n" + more_joints +
         "</robot>\n";
}

J2 with(void (*edit)(J2&)) {
  J2 j;
  edit(j);
  return j;
}

/// A joint whose parent is its child, below the chain's tip.
const std::string kLoop = "<joint name=\"loop\" type=\"fixed\"><parent link=\"c\"/><child link=\"c\"/></joint>";

struct Case {
  const char* what;
  std::string xml;
  std::string tip, base;
  std::vector<std::string> expected;  // substrings of the message, besides the source name
};

std::vector<Case> cases() {
  return {
      // --- what only vfix rejects (urdfdom accepts these models) ---
      {"lower above upper",
       chain(with([](J2& j) { j.limit = "<limit lower=\"0.2\" upper=\"0.1\" velocity=\"1\" effort=\"1\"/>"; })),
       "c",
       "",
       {"joint 'j2'", "lower limit 0.2 is above upper limit 0.1"}},
      {"zero axis",
       chain(with([](J2& j) { j.axis = "<axis xyz=\"0 0 0\"/>"; })),
       "c",
       "",
       {"joint 'j2'", "axis", "zero length"}},
      {"tiny axis",
       chain(with([](J2& j) { j.axis = "<axis xyz=\"1e-12 0 0\"/>"; })),
       "c",
       "",
       {"joint 'j2'", "zero length"}},
      {"zero velocity",
       chain(with([](J2& j) { j.limit = "<limit lower=\"-1\" upper=\"1\" velocity=\"0\" effort=\"1\"/>"; })),
       "c",
       "",
       {"joint 'j2'", "velocity limit must be a positive finite number, got 0"}},
      {"negative velocity",
       chain(with([](J2& j) { j.limit = "<limit lower=\"-1\" upper=\"1\" velocity=\"-2\" effort=\"1\"/>"; })),
       "c",
       "",
       {"joint 'j2'", "velocity", "got -2"}},
      {"missing lower/upper (empty range)",
       chain(with([](J2& j) { j.limit = "<limit velocity=\"1\" effort=\"1\"/>"; })),
       "c",
       "",
       {"joint 'j2'", "lower limit equals upper limit", "fixed"}},
      {"prismatic with an empty range",
       chain(with([](J2& j) {
         j.type = "prismatic";
         j.limit = "<limit lower=\"0.5\" upper=\"0.5\" velocity=\"1\" effort=\"1\"/>";
       })),
       "c",
       "",
       {"joint 'j2'", "range is empty"}},
      {"continuous without a limit",
       chain(with([](J2& j) {
         j.type = "continuous";
         j.limit = "";
       })),
       "c",
       "",
       {"joint 'j2'", "no <limit>", "velocity"}},
      {"floating joint on the chain",
       chain(with([](J2& j) { j.type = "floating"; })),
       "c",
       "",
       {"joint 'j2'", "floating", "not supported on the chain"}},
      {"planar joint on the chain",
       chain(with([](J2& j) { j.type = "planar"; })),
       "c",
       "",
       {"joint 'j2'", "planar", "not supported"}},
      {"mimic joint on the chain",
       chain(with([](J2& j) { j.extra = "<mimic joint=\"j1\" multiplier=\"2\"/>"; })),
       "c",
       "",
       {"joint 'j2'", "mimics joint 'j1'", "not supported"}},
      // --- what urdfdom rejects: its reason, naming the joint, is in the message ---
      {"NaN in the origin xyz",
       chain(with([](J2& j) { j.xyz = "nan 0 0"; })),
       "c",
       "",
       {"not a valid URDF", "nan", "j2"}},
      {"infinite rpy", chain(with([](J2& j) { j.rpy = "0 inf 0"; })), "c", "", {"not a valid URDF", "inf", "j2"}},
      {"overflowing xyz",
       chain(with([](J2& j) { j.xyz = "1e400 0 0"; })),
       "c",
       "",
       {"not a valid URDF", "1e400", "j2"}},
      {"NaN axis", chain(with([](J2& j) { j.axis = "<axis xyz=\"0 nan 1\"/>"; })), "c", "", {"axis", "j2"}},
      {"axis with two numbers", chain(with([](J2& j) { j.axis = "<axis xyz=\"0 1\"/>"; })), "c", "", {"axis", "j2"}},
      {"NaN limit",
       chain(with([](J2& j) { j.limit = "<limit lower=\"nan\" upper=\"1\" velocity=\"1\" effort=\"1\"/>"; })),
       "c",
       "",
       {"lower", "nan", "j2"}},
      {"infinite velocity",
       chain(with([](J2& j) { j.limit = "<limit lower=\"-1\" upper=\"1\" velocity=\"inf\" effort=\"1\"/>"; })),
       "c",
       "",
       {"velocity", "inf", "j2"}},
      {"velocity not a number",
       chain(with([](J2& j) { j.limit = "<limit lower=\"-1\" upper=\"1\" velocity=\"fast\" effort=\"1\"/>"; })),
       "c",
       "",
       {"velocity", "fast", "j2"}},
      {"no velocity attribute",
       chain(with([](J2& j) { j.limit = "<limit lower=\"-1\" upper=\"1\" effort=\"1\"/>"; })),
       "c",
       "",
       {"no velocity", "j2"}},
      {"revolute without limits", chain(with([](J2& j) { j.limit = ""; })), "c", "", {"does not specify limits", "j2"}},
      {"decimal comma", chain(with([](J2& j) { j.xyz = "0,1 0 0"; })), "c", "", {"0,1", "j2"}},
      {"unknown joint type", chain(with([](J2& j) { j.type = "spherical"; })), "c", "", {"spherical", "j2"}},
      {"duplicate joint name",
       [] {
         std::string x = chain(J2{});
         x.replace(x.find("name=\"j2\""), 9, "name=\"j1\"");
         return x;
       }(),
       "c",
       "",
       {"joint 'j1' is not unique"}},
      {"duplicate link name", chain(J2{}, "<link name=\"b\"/>"), "c", "", {"link 'b' is not unique"}},
      {"child link missing",
       [] {
         std::string x = chain(J2{});
         x.replace(x.find("<child link=\"c\"/>"), 17, "<child link=\"zz\"/>");
         return x;
       }(),
       "c",
       "",
       {"zz", "j2"}},
      {"two roots", chain(J2{}, "<link name=\"stray\"/>"), "c", "", {"root", "stray"}},
      {"not XML", "this is not < a URDF", "c", "", {"not a valid URDF"}},
      {"no robot element", "<foo/>", "c", "", {"robot"}},
      {"empty text", "  \n", "c", "", {"empty"}},
      // --- graphs that are not trees (urdfdom accepts these; a walk of them never ends) ---
      {"self-loop joint",
       chain(J2{}, "", kLoop),
       "",
       "",
       {"not a tree", "joint 'loop'", "link 'c' as both its parent and its child"}},
      {"self-loop joint, tip and base given", chain(J2{}, "", kLoop), "c", "a", {"not a tree", "joint 'loop'"}},
      {"two-link cycle (a link with two parents)",
       chain(J2{}, "", "<joint name=\"back\" type=\"fixed\"><parent link=\"c\"/><child link=\"b\"/></joint>"),
       "",
       "",
       {"not a tree", "link 'b' is the child of two joints, 'back' and 'j1'"}},
      {"second parent from the side",
       chain(J2{}, "<link name=\"d\"/>",
             "<joint name=\"jd\" type=\"fixed\"><parent link=\"a\"/><child link=\"d\"/></joint>"
             "<joint name=\"side\" type=\"fixed\"><parent link=\"d\"/><child link=\"c\"/></joint>"),
       "c",
       "",
       {"not a tree", "link 'c' is the child of two joints, 'j2' and 'side'"}},
      {"a cycle the root does not reach, a link hanging below it",
       chain(J2{}, "<link name=\"w\"/><link name=\"x\"/><link name=\"y\"/>",
             "<joint name=\"jx\" type=\"fixed\"><parent link=\"x\"/><child link=\"y\"/></joint>"
             "<joint name=\"jy\" type=\"fixed\"><parent link=\"y\"/><child link=\"x\"/></joint>"
             "<joint name=\"jw\" type=\"fixed\"><parent link=\"x\"/><child link=\"w\"/></joint>"),
       "c",
       "",
       {"not a tree", "joints jy, jx form a cycle through link 'x'", "root link 'a' does not reach"}},
      {"every link has a parent (no root)",
       chain(J2{}, "", "<joint name=\"back\" type=\"fixed\"><parent link=\"c\"/><child link=\"a\"/></joint>"),
       "c",
       "",
       {"not a valid URDF", "root"}},
      // --- the chain asked for ---
      {"tip does not exist", chain(J2{}), "nowhere", "", {"tip link 'nowhere' does not exist", "a, b, c"}},
      {"base does not exist", chain(J2{}), "c", "nowhere", {"base link 'nowhere' does not exist"}},
      {"tip not downstream of the base",
       chain(J2{}),
       "b",
       "c",
       {"tip link 'b' is not downstream of base link 'c'", "a -> b"}},
      {"tip = base", chain(J2{}), "b", "b", {"same link 'b'"}},
      {"no tip and several leaves",
       chain(J2{}, "<link name=\"d\"/>",
             "<joint name=\"j3\" type=\"fixed\"><parent link=\"a\"/><child link=\"d\"/></joint>"),
       "",
       "",
       {"several leaves", "c, d"}},
      {"no tip and the base is a leaf", chain(J2{}), "", "c", {"no links below"}},
      // --- off the chain, anything goes; on it, not ---
      {"a chain made of one floating joint",
       chain(with([](J2& j) { j.type = "floating"; })),
       "c",
       "b",
       {"joint 'j2'", "floating"}},
  };
}

}  // namespace

TEST_CASE("invalid URDFs are rejected with a message naming the source, the culprit and the problem") {
  for (const Case& c : cases()) {
    INFO(c.what << "\n" << c.xml);
    try {
      (void)load_urdf_string(c.xml, c.tip, c.base, "case.urdf");
      FAIL_CHECK("accepted: " << c.what);
    } catch (const std::invalid_argument& e) {
      const std::string msg = e.what();
      INFO("message: " << msg);
      CHECK(msg.rfind("case.urdf: ", 0) == 0);
      CHECK(msg.find('\n') == std::string::npos);
      for (const auto& s : c.expected) CHECK_THAT(msg, Catch::Contains(s));
    }
  }
}

TEST_CASE("valid neighbours of the invalid cases load") {
  // The same template is valid as written; joints off the chain may be of any type.
  CHECK(load_urdf_string(chain(J2{}), "c").dof() == 2);
  CHECK(load_urdf_string(chain(J2{}), "").tip_link() == "c");  // unique leaf
  CHECK(load_urdf_string(chain(with([](J2& j) { j.type = "floating"; })), "b").dof() == 1);
  CHECK(load_urdf_string(chain(with([](J2& j) {
                           j.type = "continuous";
                           j.limit = "<limit velocity=\"3\" effort=\"1\"/>";
                         })),
                         "c")
            .dof() == 2);
  // A mimic joint is fine as long as it is off the chain.
  CHECK(load_urdf_string(chain(with([](J2& j) { j.extra = "<mimic joint=\"j1\"/>"; })), "b").dof() == 1);
  // A non-unit axis is normalized.
  const RobotModel m = load_urdf_string(chain(with([](J2& j) { j.axis = "<axis xyz=\"0 3 4\"/>"; })), "c");
  CHECK((m.joint(1).axis - Vec3(0, 0.6, 0.8)).norm() < 1e-15);
  // Base below the root.
  const RobotModel sub = load_urdf_string(chain(J2{}), "c", "b");
  CHECK(sub.base_link() == "b");
  CHECK(sub.dof() == 1);
  CHECK(sub.joint(0).name == "j2");
}

TEST_CASE("invalid URDF files name the file") {
  const std::string dir = std::string(VFIX_SOURCE_DIR) + "/tests/data/urdf/";
  struct FileCase {
    std::string file, tip, base;
    std::vector<std::string> expected;
  };
  const std::vector<FileCase> files = {
      {"lower_above_upper.urdf", "forearm", "", {"joint 'elbow'", "lower limit 0.2 is above upper limit 0.1"}},
      {"zero_axis.urdf", "carriage", "", {"joint 'slide'", "zero length"}},
      {"floating_on_chain.urdf", "tool", "", {"joint 'mount'", "floating"}},
      {"not_xml.urdf", "tool", "", {"not a valid URDF"}},
      {"does_not_exist.urdf", "tool", "", {"cannot open", "No such file"}},
      {"", "tool", "", {"directory"}},
  };
  for (const auto& f : files) {
    const std::string path = dir + f.file;
    INFO(path);
    try {
      (void)load_urdf_file(path, f.tip, f.base);
      FAIL_CHECK("accepted");
    } catch (const std::invalid_argument& e) {
      const std::string msg = e.what();
      INFO(msg);
      CHECK(msg.rfind(path + ": ", 0) == 0);
      for (const auto& s : f.expected) CHECK_THAT(msg, Catch::Contains(s));
    }
  }
  // The valid part of floating_on_chain.urdf loads.
  CHECK(load_urdf_file(dir + "floating_on_chain.urdf", "tool", "mount_plate").dof() == 1);
}

TEST_CASE("urdfdom's console output is captured, not printed") {
  // Redirect stderr and stdout to a file while loading a model that urdfdom rejects verbosely.
  std::fflush(stderr);
  std::fflush(stdout);
  char name[] = "/tmp/vfix_kin_console_XXXXXX";
  const int fd = ::mkstemp(name);
  REQUIRE(fd >= 0);
  const int saved_err = ::dup(2), saved_out = ::dup(1);
  ::dup2(fd, 2);
  ::dup2(fd, 1);
  bool threw = false;
  try {
    (void)load_urdf_string(chain(with([](J2& j) { j.xyz = "nan 0 0"; })), "c");
  } catch (const std::invalid_argument&) {
    threw = true;
  }
  std::fflush(stderr);
  std::fflush(stdout);
  ::dup2(saved_err, 2);
  ::dup2(saved_out, 1);
  ::close(saved_err);
  ::close(saved_out);
  const off_t size = ::lseek(fd, 0, SEEK_END);
  ::close(fd);
  ::unlink(name);
  CHECK(threw);
  CHECK(size == 0);
}

TEST_CASE("values urdfdom would pass to printf as a format neither crash nor hide the reason") {
  // urdfdom formats some unparsable values as the printf format itself: each "%s" then reads a
  // pointer that was never passed. Enough of them crash an unguarded parse.
  std::string directives;
  for (int i = 0; i < 40; ++i) directives += "%s";
  const std::string as_references = "&#37;s&#x25;s&#37;n";
  SECTION("an unparsable joint limit is rejected with urdfdom's reason") {
    for (const std::string& value : {directives + "%n", as_references}) {
      INFO(value);
      try {
        J2 j2;
        j2.limit = "<limit lower=\"" + value + "\" upper=\"1\" velocity=\"1\" effort=\"1\"/>";
        (void)load_urdf_string(chain(j2), "c", "", "case.urdf");
        FAIL_CHECK("accepted");
      } catch (const std::invalid_argument& e) {
        const std::string msg = e.what();
        INFO(msg);
        CHECK(msg.rfind("case.urdf: not a valid URDF: ", 0) == 0);
        CHECK_THAT(msg, Catch::Contains("is not a valid float"));
        CHECK_THAT(msg, Catch::Contains("read with '%' and '&#' as '?'"));
      }
    }
  }
  SECTION("an unparsable inertial or visual off the kinematics loads") {
    for (const std::string& value : {directives, as_references}) {
      INFO(value);
      const std::string body = "<inertial><mass value=\"" + value + "\"/></inertial><visual><origin xyz=\"" + value +
                               " 0 0\"/><geometry><box size=\"1 1 1\"/></geometry></visual>";
      const std::string links = "<link name=\"d\">" + body + "</link>";
      const std::string joints = "<joint name=\"j3\" type=\"fixed\"><parent link=\"c\"/><child link=\"d\"/></joint>";
      CHECK(load_urdf_string(chain(J2{}, links, joints), "d").dof() == 2);
    }
  }
  SECTION("a name with '%' is a name") {
    const RobotModel m = load_urdf_string(chain(J2{}, "<link name=\"tip 100%s\"/>",
                                                "<joint name=\"j%n\" type=\"fixed\"><parent link=\"c\"/>"
                                                "<child link=\"tip 100%s\"/></joint>"),
                                          "tip 100%s");
    CHECK(m.tip_link() == "tip 100%s");
  }
}
