#include "vfix/viewer/trajectory_csv.hpp"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <limits>
#include <stdexcept>

namespace vfix {
namespace {

/// A cell as the run writes it (shortest round trip; nan, inf, -inf spelled out); empty → NaN.
bool parse_cell(const std::string& s, double& v) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (s.empty() || s == "nan")
    v = std::numeric_limits<double>::quiet_NaN();
  else if (s == "inf")
    v = inf;
  else if (s == "-inf")
    v = -inf;
  else {
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    return r.ec == std::errc() && r.ptr == s.data() + s.size();
  }
  return true;
}

/// Where each header column goes: a text column, or the index of a numeric one.
enum Slot : int { phase_slot = -1, status_slot = -2, conflict_slot = -3 };

std::vector<int> slots(const std::string& path, const std::vector<std::string>& header, TrajectoryTable& t) {
  std::vector<int> slot;
  for (const auto& h : header) {
    if (h == "phase")
      slot.push_back(phase_slot);
    else if (h == "status")
      slot.push_back(status_slot);
    else if (h == "conflict")
      slot.push_back(conflict_slot);
    else {
      slot.push_back(static_cast<int>(t.names.size()));
      t.names.push_back(h);
    }
  }
  for (const char* need : {"cycle", "phase", "status"})
    if (std::find(header.begin(), header.end(), need) == header.end())
      throw std::invalid_argument(path + ": no '" + need + "' column in the header");
  t.columns.resize(t.names.size());
  return slot;
}

}  // namespace

TrajectoryTable load_trajectory_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot read the file");
  CsvReader reader(in);
  std::vector<std::string> header, f;
  try {
    if (!reader.next(header)) throw std::invalid_argument("empty file, expected a header row");
    TrajectoryTable t;
    const std::vector<int> slot = slots(path, header, t);
    while (reader.next(f)) {
      const std::string at = "line " + std::to_string(reader.line()) + ": ";
      if (f.size() != header.size())
        throw std::invalid_argument(at + std::to_string(f.size()) + " fields, the header has " +
                                    std::to_string(header.size()));
      for (std::size_t c = 0; c < f.size(); ++c) {
        double v = 0.0;
        if (slot[c] == phase_slot)
          t.phase.push_back(f[c]);
        else if (slot[c] == status_slot)
          t.status.push_back(f[c]);
        else if (slot[c] == conflict_slot)
          t.conflict.push_back(f[c]);
        else if (parse_cell(f[c], v))
          t.columns[static_cast<std::size_t>(slot[c])].push_back(v);
        else
          throw std::invalid_argument(at + "column '" + header[c] + "': expected a number, got '" + f[c] + "'");
      }
    }
    return t;
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    throw std::invalid_argument(what.rfind(path, 0) == 0 ? what : path + ": " + what);
  }
}

}  // namespace vfix
