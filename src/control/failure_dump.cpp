#include "vfix/control/failure_dump.hpp"

#include <cmath>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "vfix/solvers/qp_json.hpp"

namespace vfix {

namespace {
using json = nlohmann::json;

json number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}
template <class V>
json vector(const V& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(number(v[i]));
  return a;
}
}  // namespace

std::string failure_dump_to_json(const FailureDump& dump, int indent) {
  json j = json::parse(qp_problem_to_json(dump.problem));
  json c;
  c["cycle"] = dump.cycle;
  c["time_s"] = number(dump.time_s);
  c["status"] = std::string(to_string(dump.status));
  c["complete"] = dump.complete;
  c["qp_status"] = std::string(to_string(dump.qp_status));
  c["conflicting"] = dump.conflicting;
  c["q"] = vector(dump.q);
  c["input"] = {{"linear", vector(dump.input.linear)}, {"angular", vector(dump.input.angular)}};
  j["comment"] = std::move(c);
  return j.dump(indent);
}

void write_failure_dump(const std::string& path, const FailureDump& dump) {
  const std::string text = failure_dump_to_json(dump);
  std::ofstream out(path);
  if (!out) throw std::invalid_argument(path + ": cannot open file for writing");
  out << text << '\n';
  if (!out) throw std::invalid_argument(path + ": write failed");
}

std::vector<std::string> write_failure_dumps(const std::string& prefix, std::span<const FailureDump> dumps) {
  std::vector<std::string> paths;
  for (const FailureDump& d : dumps) {
    paths.push_back(prefix + std::to_string(d.cycle) + ".json");
    write_failure_dump(paths.back(), d);
  }
  return paths;
}

}  // namespace vfix
