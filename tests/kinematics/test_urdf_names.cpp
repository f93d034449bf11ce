// Joint and link names: what every output can carry loads intact, what none can carry is
// refused at load time with the name escaped in a one-line message.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "vfix/kinematics/names.hpp"
#include "vfix/kinematics/urdf.hpp"

using namespace vfix;

namespace {

/// a -j1-> b -j2-> c with the given names (XML attribute text, so entities work).
std::string named(const std::string& link_b, const std::string& joint_2) {
  return "<robot name=\"r\"><link name=\"a\"/><link name=\"" + link_b +
         "\"/><link name=\"c\"/>"
         "<joint name=\"j1\" type=\"revolute\"><parent link=\"a\"/><child link=\"" +
         link_b +
         "\"/>"
         "<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" velocity=\"1\" effort=\"1\"/></joint>"
         "<joint name=\"" +
         joint_2 + "\" type=\"revolute\"><parent link=\"" + link_b +
         "\"/><child link=\"c\"/>"
         "<origin xyz=\"0 0 0.1\"/><axis xyz=\"0 1 0\"/><limit lower=\"-1\" upper=\"1\" velocity=\"1\" "
         "effort=\"1\"/></joint></robot>";
}

std::string long_name() {
  std::string s = "a200_";
  for (int i = 0; i < 19; ++i) s += "0123456789";
  return s + "abcde";
}

}  // namespace

TEST_CASE("names no output can carry are refused at load, named and escaped") {
  struct Bad {
    const char* what;
    std::string link_b, joint_2;
    std::string expected;  // the escaped name as the message shows it
    std::string_view problem;
  };
  const std::vector<Bad> bad = {
      {"tab in a link name (character reference)", "b&#9;x", "j2", "link 'b\\tx'", "holds a control character"},
      {"raw tab in a joint name", "b", "j\t2", "joint 'j\\t2'", "holds a control character"},
      {"line feed", "b&#10;x", "j2", "link 'b\\nx'", "holds a control character"},
      {"carriage return", "b", "j&#13;2", "joint 'j\\r2'", "holds a control character"},
      {"DEL", "b&#127;", "j2", "link 'b\\x7f'", "holds a control character"},
      {"C1 control (NEL, U+0085)", "b", "j\xC2\x85", "joint 'j\\xc2\\x85'", "holds a control character"},
      {"C1 control as a character reference", "b", "j&#x9B;", "joint 'j\\xc2\\x9b'", "holds a control character"},
      {"invalid UTF-8 (lone 0xFF)", "b\xFF", "j2", "link 'b\\xff'", "is not valid UTF-8"},
      {"overlong UTF-8 for '/'", "b", "j\xC0\xAF", "joint 'j\\xc0\\xaf'", "is not valid UTF-8"},
      {"UTF-8 surrogate", "b", "j\xED\xA0\x80", "joint 'j\\xed\\xa0\\x80'", "is not valid UTF-8"},
      {"truncated UTF-8 sequence", "b\xC3x", "j2", "link 'b\\xc3x'", "is not valid UTF-8"},
      {"empty joint name", "b", "", "joint ''", "is empty"},
  };
  for (const Bad& b : bad) {
    INFO(b.what);
    try {
      (void)load_urdf_string(named(b.link_b, b.joint_2), "c", "", "names.urdf");
      FAIL_CHECK("accepted");
    } catch (const std::invalid_argument& e) {
      const std::string msg = e.what();
      INFO("message: " << msg);
      CHECK(msg.rfind("names.urdf: ", 0) == 0);
      CHECK_THAT(msg, Catch::Contains(b.expected + ": the name " + std::string(b.problem)));
      CHECK(name_problem(escape_for_message(msg)).empty());  // one line of printable UTF-8
    }
  }
}

TEST_CASE("hostile but legal names reach the RobotModel intact") {
  const RobotModel m = load_urdf_file(std::string(VFIX_SOURCE_DIR) + "/tests/data/urdf/hostile_names.urdf", "");
  const std::vector<std::string> joints = {
      "sh oulder", "el,bow", "wr\"ist", "gelenk_\xC3\xA4", "elbow</script><img src=x onerror=alert(1)>", long_name()};
  const std::vector<std::string> links = {"base_link",   "link 1, upper", "link \"2\"", "unterarm_\xC3\xB6",
                                          "<b>hand</b>", "flansch & co",  "tip"};
  REQUIRE(m.dof() == 6);
  CHECK(long_name().size() == 200);
  for (int k = 0; k < m.dof(); ++k) CHECK(m.joint(k).name == joints[static_cast<std::size_t>(k)]);
  CHECK(m.links() == links);
  CHECK(m.find_joint("el,bow") == 1);
  // A name made of a non-ASCII letter only, and one given as a character reference.
  CHECK(load_urdf_string(named("&#xE4;", "\xE2\x82\xAC"), "c").joint(1).name == "\xE2\x82\xAC");
  CHECK(load_urdf_string(named("&#xE4;", "j2"), "c").links()[1] == "\xC3\xA4");
}

TEST_CASE("name_problem and escape_for_message") {
  CHECK(name_problem("el,bow").empty());
  CHECK(name_problem("\xF0\x9F\xA4\x96").empty());                  // U+1F916, four bytes
  CHECK(name_problem("\xF4\x90\x80\x80") == "is not valid UTF-8");  // above U+10FFFF
  CHECK(name_problem("\xE0\x80\xAF") == "is not valid UTF-8");      // overlong, three bytes
  CHECK(name_problem(std::string("a\0b", 3)) == "holds a control character");
  CHECK(name_problem("\xC2\xA0").empty());               // no-break space: printable
  CHECK(name_problem("b\xC3") == "is not valid UTF-8");  // truncated at the end
  CHECK(escape_for_message("a\tb\nc\rd\x01\x7f\xC2\x80\xFF\\n") == "a\\tb\\nc\\rd\\x01\\x7f\\xc2\\x80\\xff\\n");
  CHECK(escape_for_message("gelenk_\xC3\xA4") == "gelenk_\xC3\xA4");
  const std::string once = escape_for_message("x\ty\xFF");
  CHECK(escape_for_message(once) == once);
}
