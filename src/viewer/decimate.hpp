#pragma once
// Which cycles of a run reach the viewer page, and what a kept row holds for the cycles it
// stands for (private to src/viewer).
#include <cstdint>
#include <string>
#include <vector>

#include "vfix/io/trajectory.hpp"

namespace vfix::viewer_detail {

/// Kept rows, ascending: every stride-th, the first of each phase and of each run of one
/// status word (so a jump to a hold lands on its first cycle), and the last.
std::vector<std::size_t> kept_rows(const TrajectoryTable& t, std::size_t stride);

/// A column over the kept rows. `worst`: the largest finite value from each kept row up to
/// the next (NaN when none is finite), so a short violation or a slow cycle is not dropped;
/// otherwise the value at the kept row.
std::vector<double> decimate(const std::vector<double>& v, const std::vector<std::size_t>& kept, bool worst);

/// Runs of one status word other than "ok" and "dead_band": {first cycle, cycles, index into
/// names}. `cycles` is the cycle of each row; `total` the run's cycle count (rows may skip cycles).
struct StatusRun {
  std::int64_t first = 0, count = 0;
  int status = 0;
};
std::vector<StatusRun> status_runs(const std::vector<std::string>& status, const std::vector<double>& cycles,
                                   std::int64_t total, const std::vector<std::string>& names);

/// Little-endian IEEE single precision of (v − offset), base64.
std::string pack_float32(const std::vector<double>& v, double offset);
std::string base64(const std::string& bytes);

}  // namespace vfix::viewer_detail
