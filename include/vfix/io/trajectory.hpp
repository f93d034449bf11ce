#pragma once
/// @file
/// The trajectory of a scenario run, one row per recorded control cycle, and the sinks that
/// receive it: a CSV file (the format of docs/scenario-format.md) or an in-memory table
/// (column-major, for the Python bindings and for tests). Not real-time: sinks allocate.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "vfix/core/types.hpp"
#include "vfix/io/csv.hpp"

namespace vfix {

/// What the columns of a trajectory are, fixed before the first row.
struct TrajectoryLayout {
  std::vector<std::string> joint_names;     ///< moving joints, chain order (URDF names)
  std::vector<std::string> fixture_labels;  ///< every phase's fixtures, order of first appearance
  std::vector<std::string> frame_names;     ///< moving frames (scenario `frames:`), file order

  /// Every column in CSV order: cycle, t, phase, status, q_<joint>…, tip_x…z, axis_x…z,
  /// solve_us, cycle_us, qp_iterations, in_dx…in_rz, tremor_x…z, achieved_dx…dz, sigma_min,
  /// res_<label>…, frame_<name>_x, _y, _z, _qw, _qx, _qy, _qz…, conflict.
  std::vector<std::string> column_names() const;
  /// The numeric columns (all but phase, status and conflict), in the same order.
  std::vector<std::string> numeric_column_names() const;
};

/// One recorded cycle. Views are valid during TrajectorySink::row() only.
struct TrajectoryRow {
  std::int64_t cycle = 0;  ///< index from 0
  double time_s = 0.0;     ///< controller time at the start of the cycle [s]
  std::string_view phase;
  std::string_view status;    ///< one word (to_string(ControlStatus))
  std::span<const double> q;  ///< joints after the cycle [m or rad], chain order
  Vec3 tip = Vec3::Zero();    ///< tool tip at q [m]
  Vec3 axis = Vec3::UnitZ();  ///< unit shaft direction at q
  double solve_us = 0.0;      ///< solver alone [µs]
  double cycle_us = 0.0;      ///< whole controller cycle [µs]
  int qp_iterations = 0;
  Vec3 input_linear = Vec3::Zero();   ///< operator's wanted increment [m] (tremor included)
  Vec3 input_angular = Vec3::Zero();  ///< [rad]
  Vec3 tremor = Vec3::Zero();         ///< tremor displacement p_k [m]
  /// Per TrajectoryLayout::fixture_labels: the true residual at q [m or rad]; meaningful only
  /// where `residual_active` is non-zero (the fixture belongs to this phase).
  std::span<const double> residuals;
  std::span<const std::uint8_t> residual_active;
  /// Per TrajectoryLayout::frame_names: x, y, z [m], qw, qx, qy, qz of its pose at t + dt.
  std::span<const double> frames;
  /// Labels of the conflicting fixtures joined by '+', scenario order; empty when none.
  std::string_view conflict;
  Vec3 achieved = Vec3::Zero();  ///< the tip's displacement this cycle [m]
  /// Smallest singular value of the translational Jacobian at the cycle's start (NaN when the
  /// solver did not run) [m/s]; see TaskConditioning.
  double sigma_min = 0.0;
};

/// Receives the trajectory: begin() once, row() per recorded cycle, end() after the last.
class TrajectorySink {
 public:
  virtual ~TrajectorySink() = default;
  virtual void begin(const TrajectoryLayout& layout) { (void)layout; }
  virtual void row(const TrajectoryRow& row) = 0;
  virtual void end() {}
};

/// Writes the trajectory CSV (RFC 4180 quoting of names, see csv.hpp).
class CsvTrajectorySink final : public TrajectorySink {
 public:
  /// @throws std::runtime_error if `path` cannot be written.
  explicit CsvTrajectorySink(const std::string& path) : csv_(path) {}
  void begin(const TrajectoryLayout& layout) override;
  void row(const TrajectoryRow& row) override;
  /// @throws std::runtime_error on a write error.
  void end() override { csv_.close(); }

 private:
  CsvWriter csv_;
};

/// A trajectory in memory, column-major.
struct TrajectoryTable {
  std::vector<std::string> names;                    ///< TrajectoryLayout::numeric_column_names()
  std::vector<std::vector<double>> columns;          ///< columns[c][row]; NaN for an inactive residual
  std::vector<std::string> phase, status, conflict;  ///< the text columns, one entry per row

  std::size_t rows() const noexcept { return phase.size(); }
  /// The column called `name`. @throws std::out_of_range if there is none.
  const std::vector<double>& column(std::string_view name) const;
};

/// Appends every row to a TrajectoryTable (which must outlive the sink).
class TableTrajectorySink final : public TrajectorySink {
 public:
  explicit TableTrajectorySink(TrajectoryTable& table) : table_(table) {}
  void begin(const TrajectoryLayout& layout) override;
  void row(const TrajectoryRow& row) override;

 private:
  TrajectoryTable& table_;
};

}  // namespace vfix
