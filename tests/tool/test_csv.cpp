// The one CSV module (vfix/io/csv.hpp): RFC 4180 quoting on write, quoted fields on read,
// and the input files built on it (per-cycle increments, timestamped tip poses).
#include <catch2/catch.hpp>

#include <cmath>
#include <sstream>

#include "tool_runner.hpp"
#include "vfix/io/csv.hpp"
#include "vfix/io/scenario.hpp"

using vfix::test::temp_dir;
using vfix::test::write_text;

TEST_CASE("csv: a field is quoted exactly when it holds a comma, a quote, CR or LF (RFC 4180)") {
  const std::pair<std::string, std::string> cases[] = {{"plain", "plain"},
                                                       {"sp ace", "sp ace"},
                                                       {"el,bow", "\"el,bow\""},
                                                       {"qu\"ote", "\"qu\"\"ote\""},
                                                       {"two\nlines", "\"two\nlines\""},
                                                       {"cr\r", "\"cr\r\""},
                                                       {"", ""},
                                                       {"j\xc3\xa4", "j\xc3\xa4"},
                                                       {"<b>&", "<b>&"},
                                                       {" lead", "\" lead\""},
                                                       {"trail\t", "\"trail\t\""},
                                                       {"in side", "in side"}};
  for (const auto& [field, written] : cases) {
    std::string out;
    vfix::append_csv_field(out, field);
    CHECK(out == written);
  }
}

TEST_CASE("csv: what the writer writes the reader reads back, field for field") {
  const std::vector<std::string> fields = {"a", "el,bow", "qu\"ote", "multi\nline", "  kept  ", "", "x"};
  std::string line;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i) line += ',';
    vfix::append_csv_field(line, fields[i]);
  }
  std::istringstream in("# a comment\n\n" + line + "\n1,2\n");
  vfix::CsvReader reader(in);
  std::vector<std::string> got;
  REQUIRE(reader.next(got));
  CHECK(reader.line() == 3);
  CHECK(got == fields);  // "  kept  " was quoted, so its spaces are data
  REQUIRE(reader.next(got));
  CHECK(got == std::vector<std::string>{"1", "2"});
  CHECK(reader.line() == 5);  // the quoted line break counted
  CHECK_FALSE(reader.next(got));
}

TEST_CASE("csv: unquoted fields are trimmed, CRLF accepted, malformed quoting refused") {
  CHECK(vfix::split_csv_record(" 1 , 2\t,3\r") == std::vector<std::string>{"1", "2", "3"});
  CHECK(vfix::split_csv_record("\"a\" , b") == std::vector<std::string>{"a", "b"});
  CHECK(vfix::split_csv_record(",") == std::vector<std::string>{"", ""});
  CHECK_THROWS_WITH(vfix::split_csv_record("\"open"), "line 1: a quoted field is never closed");
  CHECK_THROWS_WITH(vfix::split_csv_record("\"a\"b"), "line 1: text after the closing quote of a field");
  CHECK_THROWS_WITH(vfix::split_csv_record("a\"b"), "line 1: a double quote inside an unquoted field");
}

TEST_CASE("input files: quoted increments read like plain ones") {
  const auto path = temp_dir() / "quoted_increments.csv";
  write_text(path, "\"dx\",dy,dz,rx,ry,\"rz\"\r\n\"1e-6\",0,0,0,0,0\r\n2e-6,0,0,0,0,\"0.5\"\r\n");
  const vfix::Matrix6X m = vfix::load_increments_csv(path.string());
  REQUIRE(m.cols() == 2);
  CHECK(m(0, 0) == 1e-6);
  CHECK(m(0, 1) == 2e-6);
  CHECK(m(5, 1) == 0.5);
}

TEST_CASE("input files: timestamped tip poses play at their own speed at any rate") {
  // A hand recorded at 100 Hz: 1 mm/s along x and 0.05 rad/s about z for 0.2 s. At any
  // control rate the increments are speed · dt, and they add up to the whole motion.
  const auto path = temp_dir() / "poses.csv";
  std::string text = "t,x,y,z,rx,ry,rz\n";
  for (int k = 0; k <= 20; ++k) {
    const double t = 1.0 + 0.01 * k;  // timestamps need not start at 0
    text += std::to_string(t) + "," + std::to_string(0.02 + 0.001 * (t - 1.0)) + ",0.1,-0.3,0,0," +
            std::to_string(0.05 * (t - 1.0)) + "\n";
  }
  write_text(path, text);
  for (const double rate : {1000.0, 250.0, 100.0, 333.0}) {
    INFO(rate);
    const double dt = 1.0 / rate;
    const vfix::Matrix6X m = vfix::load_input_csv(path.string(), dt);
    CHECK(m.cols() == static_cast<long>(std::floor(0.2 / dt + 1e-9)));
    for (long k = 0; k < m.cols(); ++k) {
      CHECK(m(0, k) == Approx(0.001 * dt).epsilon(1e-6));
      CHECK(std::abs(m(1, k)) + std::abs(m(2, k)) < 1e-15);
      CHECK(m(5, k) == Approx(0.05 * dt).epsilon(1e-6));
      CHECK(std::abs(m(3, k)) + std::abs(m(4, k)) < 1e-15);
    }
  }
  const auto bad = temp_dir() / "poses_bad.csv";
  write_text(bad, "t,x,y,z\n0,0,0,0\n0.01,0,0,0\n0.01,1,0,0\n");
  CHECK_THROWS_WITH(vfix::load_input_csv(bad.string(), 1e-3),
                    bad.string() + ": line 4, column 't': expected a time after the previous row's 0.01 s, got 0.01");
  write_text(bad, "t,x,y,z,rx\n0,0,0,0,0\n");
  CHECK_THROWS_WITH(vfix::load_input_csv(bad.string(), 1e-3),
                    bad.string() + ": line 1: the header names some of rx, ry, rz; give all three or none");
  write_text(bad, "t,x,y,z,dx\n0,0,0,0,0\n");
  CHECK_THROWS_WITH(vfix::load_input_csv(bad.string(), 1e-3), Catch::Contains("got 'dx'"));
}
