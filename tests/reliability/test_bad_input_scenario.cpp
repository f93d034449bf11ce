// Bad input at the scenario boundary, through the API (io/scenario.hpp), for what the CLI table
// of tests/tool/test_run_errors.cpp (key-level mutations of one good scenario) does not reach:
// whole documents that are not scenarios (binary, NUL bytes, other YAML roots, deep nesting,
// alias bombs, absurd numbers), paths that are not files, and the increments CSV. Each case:
// a ScenarioError / std::invalid_argument with ONE line naming the file, no crash, and quickly.
#include <catch2/catch.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "reliability_helpers.hpp"
#include "vfix/io/scenario.hpp"

using namespace vfix;

namespace {

std::string good() {
  return "vfix_scenario: 1\nrobot:\n  urdf: " + rel_test::source_path("data/urdf/retinal_robot.urdf") +
         "\n  tip: tool_tip\nphases:\n  - name: p\n    duration: 0.01\n    fixtures:\n      - type: dot\n"
         "        point: [0, -0.699, -0.015]\n        epsilon: 1.0e-4\n";
}

std::string repeat(const std::string& s, int n) {
  std::string out;
  out.reserve(s.size() * static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) out += s;
  return out;
}

struct DocCase {
  std::string name;
  std::string yaml;
  std::string expected;  ///< in the message, after "bad.yaml: "
};

/// A YAML "billion laughs": each alias doubles the previous list, 2^k references at depth k.
std::string alias_bomb(int levels) {
  std::string y = "a0: &a0 [x, x]\n";
  for (int i = 1; i < levels; ++i)
    y += rel_test::numbered("a", i) + ": &a" + std::to_string(i) + " [*a" + std::to_string(i - 1) + ", *a" +
         std::to_string(i - 1) + "]\n";
  return y;
}

}  // namespace

TEST_CASE("bad input, scenario: the good document parses (so no case passes by accident)") {
  const Scenario s = parse_scenario(good(), "good.yaml", rel_test::source_path("data/scenarios"));
  CHECK(s.phases.size() == 1);
}

TEST_CASE("bad input, scenario: documents that are not scenarios are rejected in one line") {
  std::string nul_inside = good();
  nul_inside.insert(20, std::string("\0\0\0", 3));
  std::string bad_utf8 = good();
  bad_utf8.insert(0, "\xff\xfe\xfd");
  const std::vector<DocCase> cases = {
      {"empty", "", ""},
      {"only a comment", "# nothing\n", ""},
      {"a list", "- 1\n- 2\n", ""},
      {"a scalar", "42\n", ""},
      {"null", "~\n", ""},
      {"binary garbage",
       std::string("\x7f"
                   "ELF\x02\x01\x01\0\0\0\0\0\x03\0>\0",
                   16),
       ""},
      {"NUL bytes inside", nul_inside, ""},
      {"invalid UTF-8 before the document", bad_utf8, ""},
      {"deeply nested lists", repeat("[", 5000) + repeat("]", 5000) + "\n", ""},
      {"deeply nested maps", repeat("{a: ", 3000) + "1" + repeat("}", 3000) + "\n", ""},
      {"alias bomb at the top level", alias_bomb(40), ""},
      {"alias bomb inside a fixture", good() + "        label: x\n        extra: &e [*e]\n", ""},
      {"epsilon 1e999",
       [] {
         std::string y = good();
         y.replace(y.find("1.0e-4"), 6, "1e999");
         return y;
       }(),
       "epsilon"},
      {"epsilon hex",
       [] {
         std::string y = good();
         y.replace(y.find("1.0e-4"), 6, "0x10");
         return y;
       }(),
       "epsilon"},
      {"duration 1e300",
       [] {
         std::string y = good();
         y.replace(y.find("0.01"), 4, "1e300");
         return y;
       }(),
       "duration"},
      {"duration denormal",
       [] {
         std::string y = good();
         y.replace(y.find("0.01"), 4, "4.9e-324");
         return y;
       }(),
       "duration"},
      {"point with 1e400",
       [] {
         std::string y = good();
         y.replace(y.find("-0.699"), 6, "1e400");
         return y;
       }(),
       "point"},
      {"version huge",
       [] {
         std::string y = good();
         y.replace(y.find("vfix_scenario: 1"), 16, "vfix_scenario: 99999999999999999999");
         return y;
       }(),
       "vfix_scenario"},
      {"a tab for indentation",
       [] {
         std::string y = good();
         y.replace(y.find("  tip"), 2, "\t");
         return y;
       }(),
       ""},
      {"a very long key (YAML caps simple keys at 1024 characters)", good() + repeat("k", 100000) + ": 1\n", ""},
      {"an unknown key of 1000 characters", good() + repeat("k", 1000) + ": 1\n", "unknown key"},
      {"two documents", good() + "---\n" + good(), ""},
  };
  for (const DocCase& c : cases) {
    INFO("case: " << c.name);
    const auto t0 = std::chrono::steady_clock::now();
    try {
      (void)parse_scenario(c.yaml, "bad.yaml", rel_test::source_path("data/scenarios"));
      // Two documents: a parser may read the first only; every other case must fail.
      if (c.name != "two documents") FAIL_CHECK("accepted");
    } catch (const ScenarioError& e) {
      const std::string msg = e.what();
      INFO("message: " << msg.substr(0, 300));
      CHECK(msg.rfind("bad.yaml: ", 0) == 0);
      CHECK(msg.find('\n') == std::string::npos);
      CHECK(msg.size() < 2000);  // one readable line, not the document echoed back
      if (!c.expected.empty()) CHECK_THAT(msg, Catch::Contains(c.expected));
    } catch (const std::exception& e) {
      FAIL_CHECK("not a ScenarioError: " << e.what());
    }
    CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 5.0);
  }
}

TEST_CASE("bad input, scenario: paths that are not scenario files") {
  namespace fs = std::filesystem;
  const fs::path dir = rel_test::temp_dir();
  const fs::path empty_file = dir / "empty.yaml";
  std::ofstream(empty_file).close();
  const fs::path urdf_dir_scenario = dir / "urdf_is_dir.yaml";
  std::ofstream(urdf_dir_scenario) << "vfix_scenario: 1\nrobot:\n  urdf: " << dir.string()
                                   << "\n  tip: tool_tip\nphases:\n  - name: p\n    duration: 0.01\n";
  for (const std::string& path : {std::string(""), dir.string(), (dir / "missing.yaml").string(), empty_file.string(),
                                  std::string("/dev/null")}) {
    INFO("path '" << path << "'");
    try {
      (void)load_scenario(path);
      FAIL_CHECK("accepted");
    } catch (const ScenarioError& e) {
      const std::string msg = e.what();
      INFO(msg);
      CHECK(msg.rfind(path + ": ", 0) == 0);
      CHECK(msg.find('\n') == std::string::npos);
    }
  }
  // A directory given as the URDF: rejected by load_scenario or at the latest by load_robot.
  try {
    const Scenario s = load_scenario(urdf_dir_scenario.string());
    (void)load_robot(s);
    FAIL_CHECK("a directory loaded as a URDF");
  } catch (const ScenarioError& e) {
    CHECK_THAT(std::string(e.what()), Catch::Contains("robot.urdf"));
  }
}

TEST_CASE("bad input, scenario: input CSV edge cases (increments, quoting, timestamped poses) name the line") {
  namespace fs = std::filesystem;
  const fs::path dir = rel_test::temp_dir();
  struct CsvCase {
    std::string name, text, expected;
  };
  const std::vector<CsvCase> cases = {
      {"empty", "", "header"},
      {"header only is fine? no rows", "dx,dy,dz,rx,ry,rz\n", ""},
      {"NaN value", "dx,dy,dz,rx,ry,rz\n0,0,nan,0,0,0\n", "line 2"},
      {"inf value", "dx,dy,dz,rx,ry,rz\n0,0,0,0,inf,0\n", "line 2"},
      {"1e999", "dx,dy,dz,rx,ry,rz\n0,0,0,0,1e999,0\n", "line 2"},
      {"too few columns", "dx,dy,dz,rx,ry,rz\n0,0,0\n", "line 2"},
      {"too many columns", "dx,dy,dz,rx,ry,rz\n0,0,0,0,0,0,0\n", "line 2"},
      {"text", "dx,dy,dz,rx,ry,rz\n0,0,zero,0,0,0\n", "line 2"},
      {"trailing garbage", "dx,dy,dz,rx,ry,rz\n0,0,0.1abc,0,0,0\n", "line 2"},
      {"unknown column", "dx,dy,dz,rx,ry,rw\n", "line 1"},
      {"binary", std::string("\0\1\2\3", 4), "line 1"},
      {"quote never closed", "dx,dy,dz,rx,ry,rz\n0,0,\"0,0,0,0\n", "line 2: a quoted field is never closed"},
      {"quote inside a field", "dx,dy,dz,rx,ry,rz\n0,0,1\"2,0,0,0\n", "line 2: a double quote inside"},
      {"text after a quote", "dx,dy,dz,rx,ry,rz\n0,0,\"1\"2,0,0,0\n", "line 2: text after the closing quote"},
      {"poses: time going back", "t,x,y,z\n0,0,0,0\n0.1,0,0,0\n0.05,0,0,0\n", "line 4, column 't'"},
      {"poses: one sample", "t,x,y,z\n0,0,0,0\n", "at least one control cycle"},
      {"poses: NaN time", "t,x,y,z\nnan,0,0,0\n", "line 2, column 't'"},
      {"poses: missing z", "t,x,y\n0,0,0\n1,0,0\n", "no column 'z'"},
      {"poses and increments mixed", "t,x,y,z,dx\n0,0,0,0,0\n", "got 'dx'"},
  };
  int i = 0;
  for (const CsvCase& c : cases) {
    INFO("case: " << c.name);
    const fs::path p = dir / (rel_test::numbered("inc", i++) + ".csv");
    std::ofstream(p, std::ios::binary) << c.text;
    try {
      const Matrix6X m = load_input_csv(p.string(), 1e-3);
      if (!c.expected.empty()) FAIL_CHECK("accepted, " << m.cols() << " rows");
      CHECK(m.allFinite());
    } catch (const std::invalid_argument& e) {
      const std::string msg = e.what();
      INFO(msg);
      CHECK(msg.rfind(p.string() + ": ", 0) == 0);
      if (!c.expected.empty()) CHECK_THAT(msg, Catch::Contains(c.expected));
    }
  }
}
