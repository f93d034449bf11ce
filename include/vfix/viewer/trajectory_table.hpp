#pragma once
/// @file
/// A trajectory CSV of `vfix run --out` (docs/scenario-format.md) read back as columns: the
/// `phase` and `status` words as text, every other column as numbers (an empty cell, a
/// residual where its fixture is not active, is NaN). Fields may be RFC 4180 quoted.

#include <cstddef>
#include <string>
#include <vector>

namespace vfix {

/// One numeric column of a trajectory: its header name and one value per cycle.
struct TrajectoryColumn {
  std::string name;
  std::vector<double> values;
};

struct TrajectoryTable {
  std::vector<TrajectoryColumn> columns;  ///< numeric columns in file order
  std::vector<std::string> phase;         ///< per cycle
  std::vector<std::string> status;        ///< per cycle

  std::size_t cycles() const noexcept { return status.size(); }
  /// The column named `name`, or nullptr.
  const TrajectoryColumn* find(const std::string& name) const noexcept;
};

/// Splits one CSV record (no line end) into fields, undoing RFC 4180 quoting ("a,b" and
/// doubled quotes). @throws std::invalid_argument for a quote that is not closed or text after one.
std::vector<std::string> split_csv_record(const std::string& line);

/// Reads a trajectory CSV. @throws std::invalid_argument naming the file, line and column of a
/// cell that is not a number, a row whose width is not the header's, or a missing `phase`,
/// `status` or `cycle` column.
TrajectoryTable load_trajectory_csv(const std::string& path);

}  // namespace vfix
