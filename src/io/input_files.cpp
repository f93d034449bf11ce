// Input files of the operator input (`input.kind: file`): per-cycle increments
// (dx,dy,dz,rx,ry,rz), or timestamped tip poses (t,x,y,z[,rx,ry,rz]) resampled to the cycle
// rate. Both are read with the one CSV reader (csv.hpp), so quoted fields are accepted.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "vfix/io/csv.hpp"
#include "vfix/io/scenario.hpp"
#include "yaml_reader.hpp"

namespace vfix {
namespace {

/// A CSV with a header row of known column names and rows of finite numbers.
struct NumericCsv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;  // in header order
  std::vector<int> lines;                 // the line of each row
  int header_line = 1;
};

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::invalid_argument(path + ": " + what);
}

std::string at_line(int line) { return "line " + std::to_string(line); }

void check_header(const std::string& path, const std::vector<std::string>& header, int line,
                  const std::vector<std::string_view>& allowed, const std::string& expected) {
  for (std::size_t c = 0; c < header.size(); ++c) {
    if (std::find(allowed.begin(), allowed.end(), header[c]) == allowed.end())
      fail(path, at_line(line) + ": expected a header row of the columns " + expected + ", got '" + header[c] + "'");
    if (std::find(header.begin(), header.begin() + static_cast<long>(c), header[c]) !=
        header.begin() + static_cast<long>(c))
      fail(path, at_line(line) + ": column '" + header[c] + "' appears twice");
  }
}

NumericCsv read_numeric_csv(const std::string& path, const std::vector<std::string_view>& allowed,
                            const std::string& expected) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) fail(path, "file not found");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open the file");
  CsvReader reader(in);
  NumericCsv csv;
  std::vector<std::string> cells;
  try {
    if (!reader.next(csv.header)) fail(path, "expected a header row " + expected + ", got an empty file");
    csv.header_line = reader.line();
    check_header(path, csv.header, csv.header_line, allowed, expected);
    while (reader.next(cells)) {
      if (cells.size() != csv.header.size())
        fail(path, at_line(reader.line()) + ": expected " + std::to_string(csv.header.size()) + " values, got " +
                       std::to_string(cells.size()));
      std::vector<double> row(cells.size());
      for (std::size_t c = 0; c < cells.size(); ++c) {
        const auto x = detail::parse_double(cells[c]);
        if (!x || !std::isfinite(*x))
          fail(path, at_line(reader.line()) + ", column '" + csv.header[c] + "': expected a finite number, got '" +
                         cells[c] + "'");
        row[c] = *x;
      }
      csv.rows.push_back(std::move(row));
      csv.lines.push_back(reader.line());
    }
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    if (what.rfind(path + ": ", 0) == 0) throw;
    fail(path, what);  // the reader's own "line N: …"
  }
  if (csv.rows.empty()) fail(path, "expected at least one row of values after the header");
  return csv;
}

/// The index of `name` in the header, or −1.
int column(const NumericCsv& csv, std::string_view name) {
  const auto it = std::find(csv.header.begin(), csv.header.end(), name);
  return it == csv.header.end() ? -1 : static_cast<int>(it - csv.header.begin());
}

constexpr std::string_view kIncrementColumns[6] = {"dx", "dy", "dz", "rx", "ry", "rz"};
constexpr std::string_view kPoseColumns[7] = {"t", "x", "y", "z", "rx", "ry", "rz"};

Matrix6X increments(const std::string& path, const NumericCsv& csv) {
  Matrix6X out(6, static_cast<Eigen::Index>(csv.rows.size()));
  for (int k = 0; k < 6; ++k) {
    const int c = column(csv, kIncrementColumns[k]);
    if (c < 0)
      fail(path, at_line(csv.header_line) + ": the header has no column '" + std::string(kIncrementColumns[k]) + "'");
    for (std::size_t i = 0; i < csv.rows.size(); ++i)
      out(k, static_cast<Eigen::Index>(i)) = csv.rows[i][static_cast<std::size_t>(c)];
  }
  return out;
}

/// The pose (position, rotation vector) at time t, linear between the samples around it.
Vec6 pose_at(const std::vector<double>& times, const std::vector<Vec6>& poses, double t) {
  const auto hi = std::upper_bound(times.begin(), times.end(), t);
  if (hi == times.end()) return poses.back();
  const auto k = static_cast<std::size_t>(hi - times.begin());
  if (k == 0) return poses.front();
  const double w = (t - times[k - 1]) / (times[k] - times[k - 1]);
  return (1.0 - w) * poses[k - 1] + w * poses[k];
}

Mat3 rotation_of(const Vec3& rv) {
  const double angle = rv.norm();
  return angle > 0.0 ? Mat3(Eigen::AngleAxisd(angle, rv / angle)) : Mat3::Identity();
}

/// The tip poses, resampled at t0 + k·dt, as per-cycle increments: positions differenced,
/// rotations as the rotation vector of R_{k+1}·R_kᵀ (base frame).
Matrix6X resampled_poses(const std::string& path, const NumericCsv& csv, double dt) {
  int cols[7];
  for (int k = 0; k < 7; ++k) cols[k] = column(csv, kPoseColumns[k]);
  for (int k = 0; k < 4; ++k)
    if (cols[k] < 0)
      fail(path, at_line(csv.header_line) + ": the header has no column '" + std::string(kPoseColumns[k]) + "'");
  const bool rotation = cols[4] >= 0 || cols[5] >= 0 || cols[6] >= 0;
  if (rotation && (cols[4] < 0 || cols[5] < 0 || cols[6] < 0))
    fail(path, at_line(csv.header_line) + ": the header names some of rx, ry, rz; give all three or none");
  std::vector<double> times;
  std::vector<Vec6> poses;
  for (std::size_t i = 0; i < csv.rows.size(); ++i) {
    const auto& row = csv.rows[i];
    const double t = row[static_cast<std::size_t>(cols[0])];
    if (!times.empty() && !(t > times.back()))
      fail(path, at_line(csv.lines[i]) + ", column 't': expected a time after the previous row's " +
                     detail::fmt(times.back()) + " s, got " + detail::fmt(t));
    Vec6 p = Vec6::Zero();
    for (int k = 1; k < 7; ++k)
      if (cols[k] >= 0) p[k - 1] = row[static_cast<std::size_t>(cols[k])];
    times.push_back(t);
    poses.push_back(p);
  }
  const auto cycles = static_cast<Eigen::Index>(std::floor((times.back() - times.front()) / dt + 1e-9));
  if (cycles < 1)
    fail(path, "expected timestamps spanning at least one control cycle (" + detail::fmt(dt) + " s), got " +
                   detail::fmt(times.back() - times.front()) + " s");
  Matrix6X out(6, cycles);
  Vec6 prev = poses.front();
  for (Eigen::Index k = 0; k < cycles; ++k) {
    const Vec6 next = pose_at(times, poses, times.front() + static_cast<double>(k + 1) * dt);
    out.col(k).head<3>() = next.head<3>() - prev.head<3>();
    const Eigen::AngleAxisd step(rotation_of(next.tail<3>()) * rotation_of(prev.tail<3>()).transpose());
    out.col(k).tail<3>() = step.angle() * step.axis();
    prev = next;
  }
  return out;
}

}  // namespace

void load_frame_poses_csv(const std::string& path, std::vector<double>& times, std::vector<Pose>& poses) {
  static constexpr std::string_view kColumns[8] = {"t", "x", "y", "z", "qw", "qx", "qy", "qz"};
  const NumericCsv csv =
      read_numeric_csv(path, {std::begin(kColumns), std::end(kColumns)}, "t, x, y, z, qw, qx, qy, qz");
  int c[8];
  for (int k = 0; k < 8; ++k)
    if ((c[k] = column(csv, kColumns[k])) < 0)
      fail(path, at_line(csv.header_line) + ": the header has no column '" + std::string(kColumns[k]) + "'");
  for (std::size_t i = 0; i < csv.rows.size(); ++i) {
    const auto& row = csv.rows[i];
    auto at = [&](int k) { return row[static_cast<std::size_t>(c[k])]; };
    if (!times.empty() && !(at(0) > times.back()))
      fail(path, at_line(csv.lines[i]) + ", column 't': expected times strictly increasing");
    const Eigen::Quaterniond q(at(4), at(5), at(6), at(7));
    if (!(q.norm() > 0.5 && q.norm() < 2.0))
      fail(path, at_line(csv.lines[i]) + ": expected a unit quaternion qw, qx, qy, qz");
    Pose p = Pose::Identity();
    p.linear() = q.normalized().toRotationMatrix();
    p.translation() = Vec3(at(1), at(2), at(3));
    times.push_back(at(0));
    poses.push_back(p);
  }
}

Matrix6X load_increments_csv(const std::string& path) {
  const NumericCsv csv =
      read_numeric_csv(path, {std::begin(kIncrementColumns), std::end(kIncrementColumns)}, "dx, dy, dz, rx, ry, rz");
  return increments(path, csv);
}

Matrix6X load_input_csv(const std::string& path, double dt) {
  std::vector<std::string_view> allowed(std::begin(kIncrementColumns), std::end(kIncrementColumns));
  allowed.insert(allowed.end(), std::begin(kPoseColumns), std::end(kPoseColumns));
  const NumericCsv csv = read_numeric_csv(path, allowed, "dx, dy, dz, rx, ry, rz (or t, x, y, z[, rx, ry, rz])");
  if (column(csv, "t") >= 0) {
    check_header(path, csv.header, csv.header_line, {std::begin(kPoseColumns), std::end(kPoseColumns)},
                 "t, x, y, z[, rx, ry, rz] (a 't' column makes the file timestamped poses)");
    return resampled_poses(path, csv, dt);
  }
  check_header(path, csv.header, csv.header_line, {std::begin(kIncrementColumns), std::end(kIncrementColumns)},
               "dx, dy, dz, rx, ry, rz");
  return increments(path, csv);
}

}  // namespace vfix
