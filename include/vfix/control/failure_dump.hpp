#pragma once
/// @file
/// Writing the failing cycles the controller captured (controller.hpp, FailureDump) as JSON
/// files that `vfix qp` and read_qp_json() accept: the QP in the format of
/// solvers/qp_json.hpp, plus the cycle under the key "comment" (which readers ignore):
///     {"H": …, …, "comment": {"cycle": 1234, "time_s": 1.234, "status": "infeasible",
///      "complete": true, "qp_status": "solved", "conflicting": [fixture indices],
///      "q": [n], "input": {"linear": [3], "angular": [3]}}}
/// (conflicting uses the CycleResult convention: −1 joint limits, −2 the step-norm bound.)
/// Non-finite numbers in q and the input are written as "nan", "inf", "-inf".
/// Not real-time: call after the run (or from a non-real-time thread between runs).

#include <span>
#include <string>
#include <vector>

#include "vfix/control/controller.hpp"

namespace vfix {

/// The dump as one JSON object (text). indent < 0: one line.
std::string failure_dump_to_json(const FailureDump& dump, int indent = 1);

/// Writes one dump to `path`. @throws std::invalid_argument if the file cannot be written.
void write_failure_dump(const std::string& path, const FailureDump& dump);

/// Writes every dump to "<prefix><cycle>.json" and returns the paths written.
/// @throws std::invalid_argument if a file cannot be written.
std::vector<std::string> write_failure_dumps(const std::string& prefix, std::span<const FailureDump> dumps);

}  // namespace vfix
