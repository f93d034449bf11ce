#pragma once
/// @file
/// A trajectory CSV of `vfix run --out` (docs/scenario-format.md) read back into the
/// TrajectoryTable that run_scenario() fills in memory: the text columns phase, status and
/// conflict as text, every other column as numbers (an empty cell, a residual where its
/// fixture is not active, is NaN). Fields may be RFC 4180 quoted (csv.hpp reads them).

#include <string>

#include "vfix/io/trajectory.hpp"

namespace vfix {

/// @throws std::invalid_argument naming the file, line and column of a cell that is not a
///         number, a row whose width is not the header's, or a missing cycle, phase or status
///         column.
TrajectoryTable load_trajectory_csv(const std::string& path);

}  // namespace vfix
