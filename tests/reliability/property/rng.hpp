#pragma once
// The property runner's random numbers: a portable generator and our own mappings, so that a
// case is the same on every standard library (the <random> distributions are
// implementation-defined).
#include <cmath>
#include <cstdint>

#include "vfix/control/tremor.hpp"
#include "vfix/core/types.hpp"

namespace vfix::reliability {

/// The case's random stream: the library's xoshiro256** (GaussianRng) with our own mappings,
/// one independent stream per (seed, stream).
class Rng {
 public:
  Rng(std::uint64_t seed, std::uint64_t stream) : bits_(seed ^ (0xd1b54a32d192ed03ULL * (stream + 1))) {}
  std::uint64_t next() { return bits_.next_u64(); }
  /// Uniform in [0, 1).
  double u01() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uni(double a, double b) { return a + (b - a) * u01(); }
  /// Log-uniform in [a, b], a, b > 0.
  double log_uni(double a, double b) { return std::exp(uni(std::log(a), std::log(b))); }
  bool chance(double p) { return u01() < p; }
  /// Integer in [lo, hi].
  int pick(int lo, int hi) { return lo + static_cast<int>(next() % static_cast<std::uint64_t>(hi - lo + 1)); }
  double sign() { return chance(0.5) ? 1.0 : -1.0; }
  /// Uniform unit vector.
  Vec3 unit() {
    for (;;) {
      const Vec3 v(uni(-1, 1), uni(-1, 1), uni(-1, 1));
      const double n = v.norm();
      if (n > 1e-3 && n <= 1.0) return v / n;
    }
  }
  /// A unit vector perpendicular to the unit vector v.
  Vec3 perp(const Vec3& v) {
    for (;;) {
      const Vec3 w = unit();
      const Vec3 p = w - w.dot(v) * v;
      if (p.norm() > 1e-3) return p.normalized();
    }
  }

 private:
  GaussianRng bits_;
};

}  // namespace vfix::reliability
