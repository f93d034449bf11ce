#include "decimate.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

namespace vfix::viewer_detail {

std::vector<std::size_t> kept_rows(const TrajectoryTable& t, std::size_t stride) {
  std::vector<std::size_t> kept;
  const std::size_t n = t.rows();
  for (std::size_t k = 0; k < n; ++k) {
    const bool change = k == 0 || t.status[k] != t.status[k - 1] || t.phase[k] != t.phase[k - 1];
    if (change || k % stride == 0 || k + 1 == n) kept.push_back(k);
  }
  return kept;
}

std::vector<double> decimate(const std::vector<double>& v, const std::vector<std::size_t>& kept, bool worst) {
  std::vector<double> out(kept.size());
  for (std::size_t i = 0; i < kept.size(); ++i) {
    if (!worst) {
      out[i] = v[kept[i]];
      continue;
    }
    const std::size_t end = i + 1 < kept.size() ? kept[i + 1] : v.size();
    double m = -std::numeric_limits<double>::infinity();
    for (std::size_t k = kept[i]; k < end; ++k)
      if (std::isfinite(v[k])) m = std::max(m, v[k]);
    out[i] = std::isfinite(m) ? m : std::numeric_limits<double>::quiet_NaN();
  }
  return out;
}

std::vector<StatusRun> status_runs(const std::vector<std::string>& status, const std::vector<double>& cycles,
                                   std::int64_t total, const std::vector<std::string>& names) {
  std::vector<StatusRun> runs;
  for (std::size_t k = 0; k < status.size(); ++k) {
    if (status[k] == "ok" || status[k] == "dead_band") continue;
    const auto first = static_cast<std::int64_t>(cycles[k]);
    const std::int64_t end = k + 1 < status.size() ? static_cast<std::int64_t>(cycles[k + 1]) : total;
    if (k > 0 && status[k - 1] == status[k]) {
      runs.back().count = end - runs.back().first;
      continue;
    }
    const auto it = std::find(names.begin(), names.end(), status[k]);
    runs.push_back({first, end - first, static_cast<int>(it - names.begin())});
  }
  return runs;
}

std::string pack_float32(const std::vector<double>& v, double offset) {
  std::string bytes(v.size() * 4, '\0');
  for (std::size_t i = 0; i < v.size(); ++i) {
    auto bits = std::bit_cast<std::uint32_t>(static_cast<float>(v[i] - offset));
    for (int b = 0; b < 4; ++b)
      bytes[4 * i + static_cast<std::size_t>(b)] = static_cast<char>((bits >> (8 * b)) & 0xffu);
  }
  return base64(bytes);
}

std::string base64(const std::string& bytes) {
  static constexpr char alphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::size_t left = std::min<std::size_t>(3, bytes.size() - i);
    std::uint32_t chunk = 0;
    for (std::size_t b = 0; b < 3; ++b)
      chunk = (chunk << 8) | (b < left ? static_cast<unsigned char>(bytes[i + b]) : 0u);
    for (std::size_t c = 0; c < 4; ++c) out.push_back(c <= left ? alphabet[(chunk >> (18 - 6 * c)) & 63u] : '=');
  }
  return out;
}

}  // namespace vfix::viewer_detail
