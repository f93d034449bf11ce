#pragma once
/// @file
/// QP problems and results as JSON (the format of `vfix qp` and of the controller's dumps
/// of a failing cycle). Not real-time: these functions allocate and throw.
///
/// Problem format: one object, row-major nested arrays, every key optional except that the
/// number of variables n must follow from H, g, A, E, lb or ub (in that order):
///     {"H": [[…n…] ×n], "g": [n], "A": [[…n…] ×m], "b": [m], "E": [[…n…] ×p], "f": [p],
///      "lb": [n], "ub": [n]}
/// An absent key means none: H = 0, g = 0, no rows, no equalities, unbounded. In lb and ub an
/// entry may be null (unbounded on that side) or one of the strings "-inf", "inf", "+inf".
/// A and b (and E and f) come together, with as many entries in b as rows in A. H must be
/// symmetric (to 1e-12 relative). Every other number must be finite. The keys "result"
/// (written by write_qp_json) and "comment" are ignored; any other key is an error.
///
/// Writing: non-finite numbers, which JSON cannot hold, are written as the strings "nan",
/// "inf" and "-inf" — so a dump of a cycle that failed on NaN input records what happened;
/// reading it back then fails with a message that names the entry.

#include <string>
#include <string_view>

#include "vfix/solvers/qp_problem.hpp"
#include "vfix/solvers/qp_result.hpp"

namespace vfix {

/// Parses a problem from JSON text.
/// @param source  name used in error messages, e.g. the file name.
/// @throws std::invalid_argument "SOURCE: KEY: expected …, got …" on anything malformed,
///         e.g. "p.json: A[2]: expected 6 numbers, got 5".
QpProblem parse_qp_json(std::string_view text, std::string_view source = "<json>");

/// Reads and parses a file (see parse_qp_json). @throws std::invalid_argument, also when the
/// file cannot be read ("p.json: cannot open file").
QpProblem read_qp_json(const std::string& path);

/// The problem as a JSON object (the leading n, m, p of its storage). indent < 0: one line.
std::string qp_problem_to_json(const QpProblem& problem, int indent = -1);

/// A result as JSON: {"status", "x", "objective", "iterations", "active": [{"kind", "index",
/// "multiplier"}], and for infeasible "conflict": [{"kind", "index", "weight"}]}. kind is
/// "inequality", "equality", "lower_bound" or "upper_bound".
std::string qp_result_to_json(const QpResult& result, int indent = -1);

/// Writes the problem, and the result under the key "result" if given, to a file that
/// read_qp_json and `vfix qp` accept. @throws std::invalid_argument if it cannot be written.
void write_qp_json(const std::string& path, const QpProblem& problem, const QpResult* result = nullptr);

}  // namespace vfix
