// QP problems and results as JSON (see include/vfix/solvers/qp_json.hpp).
#include "vfix/solvers/qp_json.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "vfix/core/one_line.hpp"

namespace vfix {

namespace {

using json = nlohmann::json;

/// Error messages "SOURCE: KEY: what".
class Reader {
 public:
  explicit Reader(std::string_view source) : source_(source) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw std::invalid_argument(detail::one_line(source_ + ": " + (key.empty() ? "" : key + ": ") + what));
  }

  static std::string describe(const json& v) {
    std::string s = v.dump();
    if (s.size() > 40) s = s.substr(0, 37) + "...";
    const char* type = v.is_string()    ? "a string "
                       : v.is_array()   ? "an array "
                       : v.is_object()  ? "an object "
                       : v.is_boolean() ? "a boolean "
                       : v.is_null()    ? ""
                                        : "";
    return std::string(type) + s;
  }

  double number(const json& v, const std::string& key) const {
    if (!v.is_number()) fail(key, "expected a number, got " + describe(v));
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(key, "expected a finite number, got " + v.dump());
    return d;
  }

  /// A bound: number, null, "-inf", "inf", "+inf". `lower` selects what null means.
  double bound(const json& v, const std::string& key, bool lower) const {
    const double inf = std::numeric_limits<double>::infinity();
    if (v.is_null()) return lower ? -inf : inf;
    if (v.is_string()) {
      const std::string s = v.get<std::string>();
      if (s == "-inf") {
        if (!lower) fail(key, "-inf is not an upper bound (use \"inf\" or null for none)");
        return -inf;
      }
      if (s == "inf" || s == "+inf") {
        if (lower) fail(key, "+inf is not a lower bound (use \"-inf\" or null for none)");
        return inf;
      }
      fail(key, std::string("expected a number, null, \"") + (lower ? "-inf" : "inf") + "\", got " + describe(v));
    }
    return number(v, key);
  }

  std::vector<double> vector(const json& v, const std::string& key, long expected, const std::string& why) const {
    if (!v.is_array()) fail(key, "expected an array of numbers, got " + describe(v));
    if (expected >= 0 && static_cast<long>(v.size()) != expected)
      fail(key, "expected " + std::to_string(expected) + " numbers" + why + ", got " + std::to_string(v.size()));
    std::vector<double> out;
    out.reserve(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) out.push_back(number(v[i], key + "[" + std::to_string(i) + "]"));
    return out;
  }

  /// Rows of `cols` numbers; `rows` < 0: any number of rows.
  MatX matrix(const json& v, const std::string& key, long rows, long cols) const {
    if (!v.is_array()) fail(key, "expected an array of rows (arrays of numbers), got " + describe(v));
    if (rows >= 0 && static_cast<long>(v.size()) != rows)
      fail(key, "expected " + std::to_string(rows) + " rows, got " + std::to_string(v.size()));
    MatX M(static_cast<Eigen::Index>(v.size()), cols);
    for (std::size_t i = 0; i < v.size(); ++i) {
      const std::string rk = key + "[" + std::to_string(i) + "]";
      const json& row = v[i];
      if (!row.is_array()) fail(rk, "expected an array of " + std::to_string(cols) + " numbers, got " + describe(row));
      if (static_cast<long>(row.size()) != cols)
        fail(rk, "expected " + std::to_string(cols) + " numbers, got " + std::to_string(row.size()));
      for (std::size_t j = 0; j < row.size(); ++j)
        M(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
            number(row[j], rk + "[" + std::to_string(j) + "]");
    }
    return M;
  }

  /// Number of columns of the first row of a matrix value (for telling n).
  long first_row_size(const json& v, const std::string& key) const {
    if (!v.is_array()) fail(key, "expected an array of rows (arrays of numbers), got " + describe(v));
    if (v.empty()) return -1;
    if (!v[0].is_array()) fail(key + "[0]", "expected an array of numbers, got " + describe(v[0]));
    return static_cast<long>(v[0].size());
  }

 private:
  std::string source_;
};

json number_json(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}

template <class Vec>
json vector_json(const Vec& v, Eigen::Index size) {
  json a = json::array();
  for (Eigen::Index i = 0; i < size; ++i) a.push_back(number_json(v[i]));
  return a;
}

json matrix_json(const MatX& M, Eigen::Index rows, Eigen::Index cols) {
  json a = json::array();
  for (Eigen::Index i = 0; i < rows; ++i) {
    json r = json::array();
    for (Eigen::Index j = 0; j < cols; ++j) r.push_back(number_json(M(i, j)));
    a.push_back(std::move(r));
  }
  return a;
}

json problem_json(const QpProblem& pb) {
  const int n = pb.n;
  json j = json::object();
  j["H"] = matrix_json(pb.H, n, n);
  j["g"] = vector_json(pb.g, n);
  if (pb.m > 0) {
    j["A"] = matrix_json(pb.A, pb.m, n);
    j["b"] = vector_json(pb.b, pb.m);
  }
  if (pb.p > 0) {
    j["E"] = matrix_json(pb.E, pb.p, n);
    j["f"] = vector_json(pb.f, pb.p);
  }
  bool any_lb = false, any_ub = false;
  for (int k = 0; k < n && k < pb.lb.size(); ++k) any_lb |= pb.lb[k] != -std::numeric_limits<double>::infinity();
  for (int k = 0; k < n && k < pb.ub.size(); ++k) any_ub |= pb.ub[k] != std::numeric_limits<double>::infinity();
  if (any_lb) j["lb"] = vector_json(pb.lb, n);
  if (any_ub) j["ub"] = vector_json(pb.ub, n);
  return j;
}

json result_json(const QpResult& r) {
  json j = json::object();
  j["status"] = std::string(to_string(r.status));
  j["x"] = vector_json(r.x, r.x.size());
  j["objective"] = number_json(r.objective);
  j["iterations"] = r.iterations;
  json act = json::array();
  for (std::size_t k = 0; k < r.active.size(); ++k) {
    const auto idx = static_cast<Eigen::Index>(k);
    act.push_back({{"kind", std::string(to_string(r.active[k].kind))},
                   {"index", r.active[k].index},
                   {"multiplier", number_json(idx < r.multipliers.size() ? r.multipliers[idx] : 0.0)}});
  }
  j["active"] = std::move(act);
  if (r.status == QpStatus::infeasible) {
    json con = json::array();
    for (std::size_t k = 0; k < r.conflict.size(); ++k) {
      const auto idx = static_cast<Eigen::Index>(k);
      con.push_back({{"kind", std::string(to_string(r.conflict[k].kind))},
                     {"index", r.conflict[k].index},
                     {"weight", number_json(idx < r.conflict_weights.size() ? r.conflict_weights[idx] : 0.0)}});
    }
    j["conflict"] = std::move(con);
  }
  return j;
}

/// The document: a JSON object with known keys only.
json parse_document(std::string_view text, const Reader& rd) {
  json doc;
  try {
    doc = json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {  // parse_error, out_of_range (number overflow)
    std::string what = e.what();
    if (auto pos = what.find("] "); pos != std::string::npos) what = what.substr(pos + 2);
    rd.fail("", "not valid JSON: " + what);
  }
  if (!doc.is_object()) rd.fail("", "expected a JSON object {\"H\": ..., \"g\": ...}, got " + Reader::describe(doc));
  static const char* known[] = {"H", "g", "A", "b", "E", "f", "lb", "ub", "result", "comment"};
  for (const auto& item : doc.items()) {
    bool ok = false;
    for (const char* k : known) ok |= item.key() == k;
    if (!ok) rd.fail(item.key(), "unknown key (expected H, g, A, b, E, f, lb, ub)");
  }
  return doc;
}

/// n from the first key that tells it.
long variable_count(const json& doc, const Reader& rd) {
  long n = -1;
  if (doc.contains("H")) {
    if (!doc.at("H").is_array())
      rd.fail("H", "expected an array of rows (arrays of numbers), got " + Reader::describe(doc.at("H")));
    n = static_cast<long>(doc.at("H").size());
  } else if (doc.contains("g")) {
    if (!doc.at("g").is_array()) rd.fail("g", "expected an array of numbers, got " + Reader::describe(doc.at("g")));
    n = static_cast<long>(doc.at("g").size());
  } else if (doc.contains("A")) {
    n = rd.first_row_size(doc.at("A"), "A");
  } else if (doc.contains("E")) {
    n = rd.first_row_size(doc.at("E"), "E");
  } else if (doc.contains("lb") && doc.at("lb").is_array()) {
    n = static_cast<long>(doc.at("lb").size());
  } else if (doc.contains("ub") && doc.at("ub").is_array()) {
    n = static_cast<long>(doc.at("ub").size());
  }
  if (n < 1) rd.fail("", "cannot tell the number of variables: expected a non-empty \"H\" or \"g\"");
  return n;
}

/// H, checked symmetric.
void read_hessian(const json& doc, const Reader& rd, long n, QpProblem& pb) {
  // Relative to 1 + max|H|: what a round trip through 17-digit JSON numbers may leave.
  constexpr double kSymmetryTolerance = 1e-12;
  pb.H = rd.matrix(doc["H"], "H", n, n);
  const double scale = 1.0 + pb.H.cwiseAbs().maxCoeff();
  for (long i = 0; i < n; ++i)
    for (long j = i + 1; j < n; ++j)
      if (std::abs(pb.H(i, j) - pb.H(j, i)) > kSymmetryTolerance * scale) {
        std::ostringstream s;
        s.precision(17);
        s << "expected a symmetric matrix, H[" << i << "][" << j << "] = " << pb.H(i, j) << " but H[" << j << "][" << i
          << "] = " << pb.H(j, i);
        rd.fail("H", s.str());
      }
}

/// lb, ub (null, "-inf", "inf" allowed), checked lb ≤ ub.
void read_bounds(const json& doc, const Reader& rd, long n, QpProblem& pb) {
  for (const char* key : {"lb", "ub"}) {
    if (!doc.contains(key)) continue;
    const bool lower = key[0] == 'l';
    const json& v = doc.at(key);
    if (!v.is_array())
      rd.fail(key, "expected an array of numbers (or null, \"-inf\", \"inf\"), got " + Reader::describe(v));
    if (static_cast<long>(v.size()) != n)
      rd.fail(key, "expected " + std::to_string(n) + " entries (one per variable), got " + std::to_string(v.size()));
    for (long k = 0; k < n; ++k)
      (lower ? pb.lb : pb.ub)[k] =
          rd.bound(v[static_cast<std::size_t>(k)], std::string(key) + "[" + std::to_string(k) + "]", lower);
  }
  for (long k = 0; k < n; ++k)
    if (pb.lb[k] > pb.ub[k]) {
      std::ostringstream s;
      s.precision(17);
      s << pb.lb[k] << " is above ub[" << k << "] = " << pb.ub[k];
      rd.fail("lb[" + std::to_string(k) + "]", s.str());
    }
}

}  // namespace

QpProblem parse_qp_json(std::string_view text, std::string_view source) {
  const Reader rd(source);
  json doc = parse_document(text, rd);
  const long n = variable_count(doc, rd);
  const auto rows_of = [&](const char* key) -> long {
    if (!doc.contains(key)) return 0;
    if (!doc[key].is_array())
      rd.fail(key, "expected an array of rows (arrays of numbers), got " + Reader::describe(doc[key]));
    return static_cast<long>(doc[key].size());
  };
  const long m = rows_of("A"), p = rows_of("E");
  if (doc.contains("b") && !doc.contains("A")) rd.fail("A", "missing (\"b\" is given)");
  if (doc.contains("A") && !doc.contains("b")) rd.fail("b", "missing (\"A\" has " + std::to_string(m) + " rows)");
  if (doc.contains("f") && !doc.contains("E")) rd.fail("E", "missing (\"f\" is given)");
  if (doc.contains("E") && !doc.contains("f")) rd.fail("f", "missing (\"E\" has " + std::to_string(p) + " rows)");

  QpProblem pb(static_cast<int>(n), static_cast<int>(m), static_cast<int>(p));
  pb.n = static_cast<int>(n);
  if (doc.contains("H")) read_hessian(doc, rd, n, pb);
  if (doc.contains("g")) {
    const auto g = rd.vector(doc["g"], "g", n, " (one per variable)");
    for (long k = 0; k < n; ++k) pb.g[k] = g[static_cast<std::size_t>(k)];
  }
  if (m > 0 || doc.contains("A")) {
    if (m > 0) pb.A = rd.matrix(doc["A"], "A", m, n);
    const auto b = rd.vector(doc["b"], "b", m, " (one per row of A)");
    for (long i = 0; i < m; ++i) pb.b[i] = b[static_cast<std::size_t>(i)];
    pb.m = static_cast<int>(m);
  }
  if (p > 0 || doc.contains("E")) {
    if (p > 0) pb.E = rd.matrix(doc["E"], "E", p, n);
    const auto f = rd.vector(doc["f"], "f", p, " (one per row of E)");
    for (long i = 0; i < p; ++i) pb.f[i] = f[static_cast<std::size_t>(i)];
    pb.p = static_cast<int>(p);
  }
  read_bounds(doc, rd, n, pb);
  return pb;
}

QpProblem read_qp_json(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(detail::one_line(path + ": cannot open file"));
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw std::invalid_argument(detail::one_line(path + ": cannot read file"));
  return parse_qp_json(s.str(), path);
}

std::string qp_problem_to_json(const QpProblem& problem, int indent) { return problem_json(problem).dump(indent); }

std::string qp_result_to_json(const QpResult& result, int indent) { return result_json(result).dump(indent); }

void write_qp_json(const std::string& path, const QpProblem& problem, const QpResult* result) {
  json j = problem_json(problem);
  if (result) j["result"] = result_json(*result);
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::invalid_argument(detail::one_line(path + ": cannot open file for writing"));
  out << j.dump(1) << "\n";
  if (!out) throw std::invalid_argument(detail::one_line(path + ": cannot write file"));
}

}  // namespace vfix
