// QP JSON: parsing, round trip, malformed input; the `vfix qp` subcommand.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>
#include <random>

#include "solvers/qp_testing.hpp"
#include "support/seed.hpp"
#include "tool/tool_runner.hpp"
#include "vfix/solvers/active_set_qp.hpp"
#include "vfix/solvers/qp_json.hpp"

using namespace vfix;

namespace {
const char* kValid = R"({
  "H": [[2, 0], [0, 2]],
  "g": [-2, -5],
  "A": [[1, 2], [-1, 2], [-1, -2]],
  "b": [6, 2, 2],
  "lb": [0, null],
  "ub": ["inf", 10],
  "comment": "Nocedal & Wright example 16.4 with H = 2I"
})";
}  // namespace

TEST_CASE("qp json: a valid problem parses with every key") {
  const QpProblem pb = parse_qp_json(kValid, "p.json");
  REQUIRE(pb.n == 2);
  REQUIRE(pb.m == 3);
  REQUIRE(pb.p == 0);
  CHECK(pb.H(1, 1) == 2.0);
  CHECK(pb.g[1] == -5.0);
  CHECK(pb.A(1, 0) == -1.0);
  CHECK(pb.b[2] == 2.0);
  CHECK(pb.lb[0] == 0.0);
  CHECK(std::isinf(pb.lb[1]));
  CHECK(pb.lb[1] < 0);
  CHECK(std::isinf(pb.ub[0]));
  CHECK(pb.ub[1] == 10.0);
  // min (x−1)² + (y−2.5)² s.t. the rows: x = (1.4, 1.7) (Nocedal & Wright, Ex. 16.4).
  ActiveSetQp qp(2, 3);
  const QpResult& r = qp.solve(pb);
  REQUIRE(r.status == QpStatus::solved);
  CHECK(r.x[0] == Approx(1.4));
  CHECK(r.x[1] == Approx(1.7));
}

TEST_CASE("qp json: write then parse gives the same problem and solution") {
  std::mt19937_64 rng(test::seed() + 20);
  QpProblem pb(8, 30, 2);
  ActiveSetQp qp(8, 30, 2);
  test::RandomQpOptions opt;
  opt.max_vars = 8;
  opt.max_rows = 30;
  for (int c = 0; c < 50; ++c) {
    test::random_feasible_qp(rng, pb, opt);
    const std::string text = qp_problem_to_json(pb);
    const QpProblem back = parse_qp_json(text, "roundtrip");
    REQUIRE(back.n == pb.n);
    REQUIRE(back.m == pb.m);
    REQUIRE(back.p == pb.p);
    CHECK(back.H.topLeftCorner(pb.n, pb.n) == pb.H.topLeftCorner(pb.n, pb.n));
    CHECK(back.A.topLeftCorner(pb.m, pb.n) == pb.A.topLeftCorner(pb.m, pb.n));
    CHECK(back.b.head(pb.m) == pb.b.head(pb.m));
    CHECK(back.lb.head(pb.n) == pb.lb.head(pb.n));
    CHECK(back.ub.head(pb.n) == pb.ub.head(pb.n));
    const QpResult& r1 = qp.solve(pb);
    const double f1 = r1.objective;
    const QpResult& r2 = qp.solve(back);
    CHECK(r2.status == r1.status);
    CHECK(r2.objective == f1);  // exact: the numbers round-trip bit for bit
  }
  // A dump with its result reads back (the "result" key is ignored).
  const auto path = (test::temp_dir() / "dump.json").string();
  write_qp_json(path, pb, &qp.result());
  const QpProblem again = read_qp_json(path);
  CHECK(again.m == pb.m);
  // Non-finite numbers are written as strings, and reading them back names the entry.
  pb.g[1] = std::numeric_limits<double>::quiet_NaN();
  const std::string text = qp_problem_to_json(pb);
  CHECK(text.find("\"nan\"") != std::string::npos);
  CHECK_THROWS_WITH(parse_qp_json(text, "d.json"), Catch::Contains("d.json: g[1]: expected a number"));
}

TEST_CASE("qp json: malformed problems name the source, the key and what was expected") {
  struct Case {
    const char* text;
    const char* message;
  };
  const Case cases[] = {
      {"", "p.json: not valid JSON"},
      {"{\"H\": [[1, 0], [0, 1]]", "p.json: not valid JSON"},
      {"[1, 2]", "p.json: expected a JSON object"},
      {"{}", "p.json: cannot tell the number of variables"},
      {"{\"H\": []}", "p.json: cannot tell the number of variables"},
      {"{\"H\": [[1, 0], [0, 1]], \"q\": [1, 2]}", "p.json: q: unknown key"},
      {"{\"H\": 3}", "p.json: H: expected an array of rows"},
      {"{\"H\": [[1, 0], [0]]}", "p.json: H[1]: expected 2 numbers, got 1"},
      {"{\"H\": [[1, 0], 5]}", "p.json: H[1]: expected an array of 2 numbers, got 5"},
      {"{\"H\": [[1, \"a\"], [0, 1]]}", "p.json: H[0][1]: expected a number, got a string \"a\""},
      {"{\"H\": [[1, 2], [0, 1]]}", "p.json: H: expected a symmetric matrix"},
      {"{\"H\": [[1, 0], [0, 1]], \"g\": [1]}", "p.json: g: expected 2 numbers (one per variable), got 1"},
      {"{\"g\": [1, 2], \"A\": [[1, 2], [1, 2, 3]], \"b\": [1, 2]}", "p.json: A[1]: expected 2 numbers, got 3"},
      {"{\"g\": [1, 2], \"A\": [[1, 2]], \"b\": [1, 2]}", "p.json: b: expected 1 numbers (one per row of A), got 2"},
      {"{\"g\": [1, 2], \"A\": [[1, 2]]}", "p.json: b: missing"},
      {"{\"g\": [1, 2], \"b\": [1]}", "p.json: A: missing"},
      {"{\"g\": [1, 2], \"E\": [[1, 2]]}", "p.json: f: missing"},
      {"{\"g\": [1, 2], \"E\": [[1, 2]], \"f\": [true]}", "p.json: f[0]: expected a number, got a boolean true"},
      {"{\"g\": [1, 2], \"lb\": [0]}", "p.json: lb: expected 2 entries (one per variable), got 1"},
      {"{\"g\": [1, 2], \"lb\": [0, \"inf\"]}", "p.json: lb[1]: +inf is not a lower bound"},
      {"{\"g\": [1, 2], \"ub\": [\"-inf\", 0]}", "p.json: ub[0]: -inf is not an upper bound"},
      {"{\"g\": [1, 2], \"ub\": [\"big\", 0]}", "p.json: ub[0]: expected a number, null, \"inf\""},
      {"{\"g\": [1, 2], \"lb\": [2, 0], \"ub\": [1, 1]}", "p.json: lb[0]: 2 is above ub[0] = 1"},
      {"{\"g\": [1, 1e999]}", "p.json"},
  };
  for (const Case& c : cases) {
    INFO(c.text);
    CHECK_THROWS_AS(parse_qp_json(c.text, "p.json"), std::invalid_argument);
    CHECK_THROWS_WITH(parse_qp_json(c.text, "p.json"), Catch::Contains(c.message));
  }
  CHECK_THROWS_WITH(read_qp_json("/nonexistent/q.json"), Catch::Contains("/nonexistent/q.json: cannot open file"));
}

TEST_CASE("qp json: a message stays one line when the file's text has control characters") {
  // A key with an escaped newline (a fuzzer's find) and a raw one where JSON allows none.
  for (const char* text : {"{\"H\": [[1]], \"a\\nb\": [1]}", "{\"H\": [[1]], \"a\nb\": [1]}"}) {
    INFO(text);
    try {
      (void)parse_qp_json(text, "p.json");
      FAIL("no error");
    } catch (const std::invalid_argument& e) {
      const std::string m = e.what();
      CHECK(m.find('\n') == std::string::npos);
      CHECK(m.find("p.json") == 0);
    }
  }
  CHECK_THROWS_WITH(parse_qp_json("{\"H\": [[1]], \"a\\nb\": [1]}", "p.json"),
                    Catch::Contains("p.json: a\\nb: unknown key"));
}

TEST_CASE("vfix qp: solves a valid file with either solver") {
  const auto path = (test::temp_dir() / "valid_qp.json").string();
  test::write_text(path, kValid);
  for (const char* solver : {"active-set", "nlopt"}) {
    INFO(solver);
    const test::ToolRun run = test::run_tool({"qp", path, "--solver", solver});
    INFO(run.err);
    REQUIRE(run.exit_code == 0);
    const nlohmann::json out = nlohmann::json::parse(run.out);
    CHECK(out["status"] == "solved");
    REQUIRE(out["x"].size() == 2);
    CHECK(out["x"][0].get<double>() == Approx(1.4).margin(1e-7));
    CHECK(out["x"][1].get<double>() == Approx(1.7).margin(1e-7));
    CHECK(out["objective"].get<double>() == Approx(0.8 - 7.25).margin(1e-7));
    CHECK(out["iterations"].get<int>() >= 1);
    REQUIRE(out["active"].size() == 1);
    CHECK(out["active"][0]["kind"] == "inequality");
    CHECK(out["active"][0]["index"] == 1);  // −x + 2y ≤ 2
    CHECK(out["active"][0]["multiplier"].get<double>() == Approx(0.8).margin(1e-6));
  }
  // Default solver, and an infeasible problem: exit 0, status infeasible, the conflict.
  const auto bad = (test::temp_dir() / "infeasible_qp.json").string();
  test::write_text(bad, R"({"H": [[1]], "A": [[1], [-1]], "b": [1, -2]})");
  const test::ToolRun run = test::run_tool({"qp", bad});
  REQUIRE(run.exit_code == 0);
  const nlohmann::json out = nlohmann::json::parse(run.out);
  CHECK(out["status"] == "infeasible");
  CHECK(out["conflict"].size() == 2);
}

TEST_CASE("vfix qp: malformed files and arguments exit 2 with one line") {
  struct Case {
    const char* text;  // nullptr: no file written
    std::vector<std::string> extra;
    const char* message;
  };
  const Case cases[] = {
      {"{\"H\": [[1, 0], [0]]}", {}, "H[1]: expected 2 numbers, got 1"},
      {"not json", {}, "not valid JSON"},
      {"{\"g\": [1, 2], \"A\": [[1, 2, 3]], \"b\": [1]}", {}, "A[0]: expected 2 numbers, got 3"},
      {"{\"g\": [1], \"x\": 1}", {}, "x: unknown key"},
      {"{\"g\": [1]}", {"--solver", "quadprog"}, "--solver: expected active-set or nlopt"},
      {"{\"g\": [1]}", {"--tolerance", "1"}, "unknown option --tolerance"},
      {nullptr, {}, "cannot open file"},
  };
  int k = 0;
  for (const Case& c : cases) {
    const auto path = (test::temp_dir() / ("malformed_" + std::to_string(k++) + ".json")).string();
    if (c.text) test::write_text(path, c.text);
    INFO(path << " " << (c.text ? c.text : "(missing)"));
    test::ToolRun run;
    if (c.extra.empty())
      run = test::run_tool({"qp", path});
    else if (c.extra.size() == 2)
      run = test::run_tool({"qp", path, c.extra[0], c.extra[1]});
    CHECK(run.exit_code == 2);
    CHECK(run.out.empty());
    CHECK_THAT(run.err, Catch::Contains(c.message));
    CHECK(std::count(run.err.begin(), run.err.end(), '\n') == 1);
    if (std::string(c.message).find("--") == std::string::npos) CHECK_THAT(run.err, Catch::Contains(path));
  }
  const test::ToolRun none = test::run_tool({"qp"});
  CHECK(none.exit_code == 2);
  CHECK_THAT(none.err, Catch::Contains("expected one PROBLEM.json"));
}
