// The trajectory columns and the two sinks (CSV file, in-memory table).
#include "vfix/io/trajectory.hpp"

#include <limits>
#include <stdexcept>

namespace vfix {
namespace {

constexpr const char* kToolColumns[] = {"tip_x",  "tip_y",    "tip_z",    "axis_x",       "axis_y",
                                        "axis_z", "solve_us", "cycle_us", "qp_iterations"};
constexpr const char* kInputColumns[] = {"in_dx", "in_dy",    "in_dz",    "in_rx",   "in_ry",
                                         "in_rz", "tremor_x", "tremor_y", "tremor_z"};
constexpr const char* kTrackingColumns[] = {"achieved_dx", "achieved_dy", "achieved_dz", "sigma_min"};

/// The numeric values of a row, in the order of numeric_column_names().
template <class Put>
void for_each_number(const TrajectoryRow& r, Put&& put) {
  put(static_cast<double>(r.cycle));
  put(r.time_s);
  for (const double v : r.q) put(v);
  for (int j = 0; j < 3; ++j) put(r.tip[j]);
  for (int j = 0; j < 3; ++j) put(r.axis[j]);
  put(r.solve_us);
  put(r.cycle_us);
  put(static_cast<double>(r.qp_iterations));
  for (int j = 0; j < 3; ++j) put(r.input_linear[j]);
  for (int j = 0; j < 3; ++j) put(r.input_angular[j]);
  for (int j = 0; j < 3; ++j) put(r.tremor[j]);
  for (int j = 0; j < 3; ++j) put(r.achieved[j]);
  put(r.sigma_min);
  for (std::size_t c = 0; c < r.residuals.size(); ++c)
    put(r.residual_active[c] ? r.residuals[c] : std::numeric_limits<double>::quiet_NaN());
  for (const double v : r.frames) put(v);
}

}  // namespace

std::vector<std::string> TrajectoryLayout::numeric_column_names() const {
  std::vector<std::string> names = {"cycle", "t"};
  for (const auto& j : joint_names) names.push_back("q_" + j);
  names.insert(names.end(), std::begin(kToolColumns), std::end(kToolColumns));
  names.insert(names.end(), std::begin(kInputColumns), std::end(kInputColumns));
  names.insert(names.end(), std::begin(kTrackingColumns), std::end(kTrackingColumns));
  for (const auto& l : fixture_labels) names.push_back("res_" + l);
  for (const auto& f : frame_names)
    for (const char* c : {"_x", "_y", "_z", "_qw", "_qx", "_qy", "_qz"}) names.push_back("frame_" + f + c);
  return names;
}

std::vector<std::string> TrajectoryLayout::column_names() const {
  std::vector<std::string> names = numeric_column_names();
  names.insert(names.begin() + 2, {"phase", "status"});
  names.push_back("conflict");
  return names;
}

void CsvTrajectorySink::begin(const TrajectoryLayout& layout) {
  for (const auto& name : layout.column_names()) csv_.text(name);
  csv_.end_row();
}

void CsvTrajectorySink::row(const TrajectoryRow& r) {
  csv_.integer(r.cycle);
  csv_.number(r.time_s);
  csv_.text(r.phase);
  csv_.text(r.status);
  for (const double v : r.q) csv_.number(v);
  for (int j = 0; j < 3; ++j) csv_.number(r.tip[j]);
  for (int j = 0; j < 3; ++j) csv_.number(r.axis[j]);
  csv_.number(r.solve_us);
  csv_.number(r.cycle_us);
  csv_.integer(r.qp_iterations);
  for (int j = 0; j < 3; ++j) csv_.number(r.input_linear[j]);
  for (int j = 0; j < 3; ++j) csv_.number(r.input_angular[j]);
  for (int j = 0; j < 3; ++j) csv_.number(r.tremor[j]);
  for (int j = 0; j < 3; ++j) csv_.number(r.achieved[j]);
  csv_.number(r.sigma_min);
  for (std::size_t c = 0; c < r.residuals.size(); ++c) {
    if (r.residual_active[c])
      csv_.number(r.residuals[c]);
    else
      csv_.empty();
  }
  for (const double v : r.frames) csv_.number(v);
  csv_.text(r.conflict);
  csv_.end_row();
}

void TableTrajectorySink::begin(const TrajectoryLayout& layout) {
  table_ = TrajectoryTable{};
  table_.names = layout.numeric_column_names();
  table_.columns.assign(table_.names.size(), {});
}

void TableTrajectorySink::row(const TrajectoryRow& r) {
  std::size_t c = 0;
  for_each_number(r, [&](double v) { table_.columns[c++].push_back(v); });
  table_.phase.emplace_back(r.phase);
  table_.status.emplace_back(r.status);
  table_.conflict.emplace_back(r.conflict);
}

const std::vector<double>& TrajectoryTable::column(std::string_view name) const {
  for (std::size_t c = 0; c < names.size(); ++c)
    if (names[c] == name) return columns[c];
  throw std::out_of_range("no trajectory column '" + std::string(name) + "'");
}

}  // namespace vfix
