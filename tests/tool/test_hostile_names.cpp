// Names from a URDF are XML attribute values: commas, double quotes, spaces, non-ASCII
// letters and markup are legal. Every output of `vfix info`, `vfix fk` and `vfix run` must
// carry them intact: the trajectory CSV is read back by Python's csv module (an independent
// RFC 4180 reader), the JSON by nlohmann::json.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "tool_runner.hpp"

using vfix::test::run_tool;
using vfix::test::temp_dir;
using vfix::test::write_text;

namespace {

const std::vector<std::string>& hostile_names() {
  static const std::vector<std::string> names = {
      "el,bow", "qu\"ote", "sp ace", "j\xc3\xa4", "elbow</script><img src=x onerror=alert(1)>", std::string(200, 'n')};
  return names;
}

std::string xml_escaped(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (c == '"')
      out += "&quot;";
    else if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else
      out += c;
  }
  return out;
}

/// Six revolute joints with the hostile names, a planar-ish arm 0.1 m per link.
std::string hostile_urdf() {
  std::string x = "<?xml version=\"1.0\"?>\n<robot name=\"hostile\">\n  <link name=\"base\"/>\n";
  const auto& names = hostile_names();
  for (std::size_t i = 0; i < names.size(); ++i) x += "  <link name=\"l" + std::to_string(i) + "\"/>\n";
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string parent = i == 0 ? "base" : "l" + std::to_string(i - 1);
    const char* axis = i % 2 == 0 ? "0 0 1" : "0 1 0";
    x += "  <joint name=\"" + xml_escaped(names[i]) + "\" type=\"revolute\"><parent link=\"" + parent +
         "\"/><child link=\"l" + std::to_string(i) + "\"/><origin xyz=\"0.1 0 0\"/><axis xyz=\"" + axis +
         "\"/><limit lower=\"-2\" upper=\"2\" velocity=\"1\" effort=\"1\"/></joint>\n";
  }
  return x + "</robot>\n";
}

std::string write_urdf() {
  const auto path = temp_dir() / "hostile.urdf";
  write_text(path, hostile_urdf());
  return path.string();
}

/// Python's csv module reads the file; prints {"header": […], "widths": […], "rows": n}.
nlohmann::json python_csv(const std::string& csv_path) {
  const auto script = temp_dir() / "read_csv.py";
  write_text(
      script,
      "import csv, json, sys\n"
      "with open(sys.argv[1], newline='', encoding='utf-8') as f:\n"
      "    rows = list(csv.reader(f, strict=True))\n"
      "print(json.dumps({'header': rows[0], 'widths': sorted({len(r) for r in rows}), 'rows': len(rows) - 1}))\n");
  const auto out = temp_dir() / "read_csv.json";
  const std::string cmd = "python3 " + vfix::test::shell_quote(script.string()) + " " +
                          vfix::test::shell_quote(csv_path) + " > " + vfix::test::shell_quote(out.string());
  REQUIRE(std::system(cmd.c_str()) == 0);
  return nlohmann::json::parse(vfix::test::read_text(out));
}

}  // namespace

TEST_CASE("hostile joint names: vfix info and vfix fk keep them exactly", "[regression]") {
  const std::string urdf = write_urdf();
  const auto info = run_tool({"info", urdf, "--tip", "l5", "--json"});
  INFO(info.err);
  REQUIRE(info.exit_code == 0);
  const auto j = nlohmann::json::parse(info.out);
  REQUIRE(j.at("joints").size() == hostile_names().size());
  for (std::size_t i = 0; i < hostile_names().size(); ++i) CHECK(j["joints"][i]["name"] == hostile_names()[i]);
  const auto table = run_tool({"info", urdf, "--tip", "l5"});
  CHECK(table.exit_code == 0);
  for (const auto& name : hostile_names()) CHECK(table.out.find(name) != std::string::npos);

  const auto fk = run_tool({"fk", urdf, "--tip", "l5", "--q", "0.1,0.2,0.3,0.4,0.5,0.6", "--json"});
  INFO(fk.err);
  REQUIRE(fk.exit_code == 0);
  CHECK(nlohmann::json::parse(fk.out).at("jacobian").size() == 6);
  const auto warn = run_tool({"fk", urdf, "--tip", "l5", "--q", "0,0,3,0,0,0"});
  CHECK(warn.exit_code == 0);
  CHECK(warn.err.find("joint 'sp ace' = 3 is outside its limits [-2, 2]") != std::string::npos);
}

TEST_CASE("hostile joint names: vfix run writes an RFC 4180 CSV with the exact names", "[regression]") {
  const std::string urdf = write_urdf();
  const auto scenario = temp_dir() / "hostile.yaml";
  write_text(scenario,
             "vfix_scenario: 1\nrobot:\n  urdf: " + urdf +
                 "\n  tip: l5\n  q0: {'qu\"ote': 0.3, \"el,bow\": 0.2}\n"
                 "phases:\n  - name: hold\n    duration: 0.05\n    fixtures:\n"
                 "      - {type: plane, label: floor, point: [0, 0, -0.5], normal: [0, 0, -1], epsilon: 1.0e-4}\n"
                 "    input: {kind: velocity, linear: [0, 0.01, 0]}\n");
  const auto csv = temp_dir() / "hostile.csv";
  const auto r = run_tool({"run", scenario.string(), "--out", csv.string(), "--json"});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(nlohmann::json::parse(r.out).at("cycles") == 50);
  const auto parsed = python_csv(csv.string());
  CHECK(parsed["rows"] == 50);
  CHECK(parsed["widths"].size() == 1);  // every row as wide as the header
  const std::vector<std::string> header = parsed["header"];
  CHECK(parsed["widths"][0] == header.size());
  for (std::size_t i = 0; i < hostile_names().size(); ++i) {
    INFO(hostile_names()[i]);
    CHECK(header.at(4 + i) == "q_" + hostile_names()[i]);
  }
  CHECK(header.back() == "conflict");
}
