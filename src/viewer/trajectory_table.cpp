#include "vfix/viewer/trajectory_table.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>

namespace vfix {
namespace {

/// A number as the run writes it (shortest round trip, nan/inf spelled out); empty → NaN.
bool parse_cell(const std::string& s, double& v) {
  if (s.empty() || s == "nan") {
    v = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  if (s == "inf" || s == "-inf") {
    v = s[0] == '-' ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
    return true;
  }
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

void strip_cr(std::string& line) {
  if (!line.empty() && line.back() == '\r') line.pop_back();
}

}  // namespace

const TrajectoryColumn* TrajectoryTable::find(const std::string& name) const noexcept {
  for (const auto& c : columns)
    if (c.name == name) return &c;
  return nullptr;
}

std::vector<std::string> split_csv_record(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false, was_quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c != '"') fields.back().push_back(c);
      else if (i + 1 < line.size() && line[i + 1] == '"') fields.back().push_back(line[++i]);
      else quoted = false;
    } else if (c == ',') {
      fields.emplace_back();
      was_quoted = false;
    } else if (c == '"' && fields.back().empty() && !was_quoted) {
      quoted = was_quoted = true;
    } else if (was_quoted) {
      throw std::invalid_argument("text after a closing quote at character " + std::to_string(i + 1));
    } else {
      fields.back().push_back(c);
    }
  }
  if (quoted) throw std::invalid_argument("a quoted field is not closed");
  return fields;
}

TrajectoryTable load_trajectory_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot read the file");
  const auto where = [&](std::size_t line) { return path + ": line " + std::to_string(line) + ": "; };
  std::string line;
  if (!std::getline(in, line)) throw std::invalid_argument(path + ": empty file, expected a header row");
  strip_cr(line);
  const std::vector<std::string> header = split_csv_record(line);
  TrajectoryTable t;
  constexpr int phase_col = -1, status_col = -2;
  std::vector<int> slot(header.size());
  for (std::size_t c = 0; c < header.size(); ++c) {
    if (header[c] == "phase") slot[c] = phase_col;
    else if (header[c] == "status") slot[c] = status_col;
    else {
      slot[c] = static_cast<int>(t.columns.size());
      t.columns.push_back({header[c], {}});
    }
  }
  for (const char* need : {"phase", "status"})
    if (std::find(header.begin(), header.end(), need) == header.end())
      throw std::invalid_argument(path + ": no '" + need + "' column in the header");
  if (!t.find("cycle")) throw std::invalid_argument(path + ": no 'cycle' column in the header");
  for (std::size_t n = 2; std::getline(in, line); ++n) {
    strip_cr(line);
    if (line.empty()) continue;
    std::vector<std::string> f;
    try {
      f = split_csv_record(line);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(where(n) + e.what());
    }
    if (f.size() != header.size())
      throw std::invalid_argument(where(n) + std::to_string(f.size()) + " fields, the header has " +
                                  std::to_string(header.size()));
    for (std::size_t c = 0; c < f.size(); ++c) {
      if (slot[c] == phase_col) t.phase.push_back(f[c]);
      else if (slot[c] == status_col) t.status.push_back(f[c]);
      else {
        double v = 0.0;
        if (!parse_cell(f[c], v))
          throw std::invalid_argument(where(n) + "column '" + header[c] + "': expected a number, got '" + f[c] + "'");
        t.columns[static_cast<std::size_t>(slot[c])].values.push_back(v);
      }
    }
  }
  return t;
}

}  // namespace vfix
