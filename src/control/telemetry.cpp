#include "vfix/control/telemetry.hpp"

#include <algorithm>
#include <cmath>

namespace vfix {

std::string_view to_string(ControlStatus s) noexcept {
  switch (s) {
    case ControlStatus::not_run:
      return "not_run";
    case ControlStatus::ok:
      return "ok";
    case ControlStatus::dead_band:
      return "dead_band";
    case ControlStatus::hold:
      return "hold";
    case ControlStatus::infeasible:
      return "infeasible";
    case ControlStatus::verification_failed:
      return "verification_failed";
    case ControlStatus::solver_failure:
      return "solver_failure";
    case ControlStatus::invalid_input:
      return "invalid_input";
    case ControlStatus::rejected:
      return "rejected";
    case ControlStatus::fault:
      return "fault";
    case ControlStatus::inactive:
      return "inactive";
  }
  return "unknown";
}

ControlStatus to_control_status(CycleStatus s) noexcept {
  switch (s) {
    case CycleStatus::not_run:
      return ControlStatus::not_run;
    case CycleStatus::ok:
      return ControlStatus::ok;
    case CycleStatus::dead_band:
      return ControlStatus::dead_band;
    case CycleStatus::infeasible:
      return ControlStatus::infeasible;
    case CycleStatus::verification_failed:
      return ControlStatus::verification_failed;
    case CycleStatus::solver_failure:
      return ControlStatus::solver_failure;
    case CycleStatus::invalid_input:
      return ControlStatus::invalid_input;
  }
  return ControlStatus::solver_failure;  // an unknown status never counts as motion
}

TimingStats timing_stats(std::span<const double> samples) {
  TimingStats st;
  if (samples.empty()) return st;
  std::vector<double> v(samples.begin(), samples.end());
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  // Nearest rank: the ⌈p·N⌉-th smallest (1-based), i.e. index ⌈p·N⌉ − 1.
  const auto rank = [n, &v](double p) {
    // (the small offset keeps 0.99·100 = 99.000…01 at rank 99)
    auto r = static_cast<std::size_t>(std::ceil(p * static_cast<double>(n) - 1e-9));
    r = std::clamp<std::size_t>(r, 1, n);
    return v[r - 1];
  };
  st.count = n;
  st.median = rank(0.5);
  st.p99 = rank(0.99);
  st.p999 = rank(0.999);
  st.max = v.back();
  double sum = 0.0;
  for (double x : v) sum += x;
  st.mean = sum / static_cast<double>(n);
  return st;
}

}  // namespace vfix
