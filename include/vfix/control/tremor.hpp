#pragma once
/// @file
/// Simulated physiological hand tremor: band-limited Gaussian noise around a centre frequency
/// with a given RMS, seeded and reproducible on every platform.
///
/// Model: on each of the three base-frame axes, white Gaussian noise w_k passes through a
/// second-order band-pass resonator (bilinear transform, 0 dB peak gain at f₀, quality
/// factor Q = f₀ / bandwidth):
///     H(z) = α (1 − z⁻²) / ((1 + α) − 2 cos ω₀ z⁻¹ + (1 − α) z⁻²),
///     ω₀ = 2π f₀ dt,  α = sin ω₀ / (2Q).
/// The output is scaled so that the stationary RMS of the 3-D displacement magnitude,
/// sqrt(E‖p‖²), equals the requested amplitude (each axis amplitude/√3). The gain comes from
/// the filter's impulse-response energy Σ h_k², summed at setup. The filter is run through its
/// transient at setup, so the first sample is already stationary.
///
/// Physiological tremor is 50–200 µm RMS with a peak at 6–12 Hz (see
/// docs/scenario-format.md and the project's eye-and-robot notes).

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "vfix/core/types.hpp"

namespace vfix {

/// A small, portable random source: xoshiro256** seeded by splitmix64, with Box–Muller normals.
/// (std::normal_distribution is not reproducible across standard libraries.)
class GaussianRng {
 public:
  explicit GaussianRng(std::uint64_t seed) noexcept {
    std::uint64_t x = seed;
    for (auto& s : state_) s = splitmix64(x);
  }
  /// Uniform 64-bit integer. Real-time.
  std::uint64_t next_u64() noexcept {
    const std::uint64_t result = rotl(state_[1] * 5, 7) * 9;
    const std::uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = rotl(state_[3], 45);
    return result;
  }
  /// Uniform in (0, 1). Real-time.
  double uniform() noexcept { return (static_cast<double>(next_u64() >> 11) + 0.5) * 0x1.0p-53; }
  /// Standard normal sample. Real-time.
  double normal() noexcept {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double r = std::sqrt(-2.0 * std::log(uniform()));
    const double phi = 2.0 * std::numbers::pi * uniform();
    spare_ = r * std::sin(phi);
    has_spare_ = true;
    return r * std::cos(phi);
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) noexcept { return (x << k) | (x >> (64 - k)); }
  static std::uint64_t splitmix64(std::uint64_t& x) noexcept {
    std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  std::uint64_t state_[4]{};
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// Parameters of the simulated tremor.
struct TremorSettings {
  double amplitude = 0.0;   ///< RMS of the 3-D displacement magnitude [m]; 0: no tremor
  double frequency = 10.0;  ///< centre (peak) frequency f₀ [Hz]; 0 < f₀ < rate/2
  double bandwidth = 0.0;   ///< −3 dB bandwidth [Hz]; ≤ 0: f₀/2 (Q = 2)
  std::uint64_t seed = 1;   ///< random seed; the same seed gives the same tremor
};

/// Generates the tremor displacement p_k, one sample per control cycle.
class TremorGenerator {
 public:
  /// Setup (allocates nothing, but sums the impulse response and runs the transient).
  /// @param dt control period [s].
  /// @throws std::invalid_argument on a negative or non-finite amplitude, a frequency outside
  ///         (0, 1/(2 dt)), or a bandwidth that is not finite.
  TremorGenerator(const TremorSettings& settings, double dt) : settings_(settings), rng_(settings.seed) {
    const double nyquist = 0.5 / dt;
    auto fail = [](const std::string& what) { throw std::invalid_argument("tremor: " + what); };
    if (!(std::isfinite(dt) && dt > 0.0)) fail("the control period must be positive");
    if (!(std::isfinite(settings.amplitude) && settings.amplitude >= 0.0))
      fail("amplitude must be a non-negative RMS in metres");
    if (!(std::isfinite(settings.frequency) && settings.frequency > 0.0 && settings.frequency < nyquist)) {
      std::ostringstream os;
      os << "frequency must be in (0, " << nyquist << ") Hz (below half the control rate), got " << settings.frequency;
      fail(os.str());
    }
    if (!std::isfinite(settings.bandwidth)) fail("bandwidth must be finite");
    const double bw = settings.bandwidth > 0.0 ? settings.bandwidth : 0.5 * settings.frequency;
    settings_.bandwidth = bw;
    const double w0 = 2.0 * std::numbers::pi * settings.frequency * dt;
    const double q = settings.frequency / bw;
    const double alpha = std::sin(w0) / (2.0 * q);
    const double a0 = 1.0 + alpha;
    b0_ = alpha / a0;
    a1_ = -2.0 * std::cos(w0) / a0;
    a2_ = (1.0 - alpha) / a0;
    // Impulse-response energy, summed until the tail is negligible; also the transient length.
    double energy = 0.0;
    long steps = 0;
    {
      double s1 = 0.0, s2 = 0.0;
      double x = 1.0;
      double tail = 0.0;
      for (; steps < 100'000'000; ++steps) {
        const double y = filter_scalar(x, s1, s2);
        x = 0.0;
        energy += y * y;
        tail = 0.999 * tail + y * y;
        if (steps > 16 && tail < 1e-16 * energy) break;
      }
    }
    gain_ = energy > 0.0 ? settings.amplitude / std::sqrt(3.0 * energy) : 0.0;
    // Run the filter through its start-up transient so that p_0 is already stationary.
    for (long k = 0; k < steps; ++k) sample();
    previous_ = position_;
  }

  /// Advances one cycle and returns the tremor displacement p_k [m]. Real-time.
  const Vec3& sample() noexcept {
    previous_ = position_;
    for (int i = 0; i < 3; ++i) position_[i] = gain_ * filter_scalar(rng_.normal(), s1_[i], s2_[i]);
    return position_;
  }
  /// Advances one cycle and returns the increment p_k − p_{k−1} [m] (what is added to the
  /// operator's wanted tip displacement). Real-time.
  Vec3 increment() noexcept {
    sample();
    return position_ - previous_;
  }
  /// The current displacement p_k [m].
  const Vec3& position() const noexcept { return position_; }
  /// The settings, with the bandwidth resolved.
  const TremorSettings& settings() const noexcept { return settings_; }

 private:
  // Transposed direct form II of the band-pass biquad (b1 = 0, b2 = −b0).
  double filter_scalar(double x, double& s1, double& s2) const noexcept {
    const double y = b0_ * x + s1;
    s1 = -a1_ * y + s2;
    s2 = -b0_ * x - a2_ * y;
    return y;
  }

  TremorSettings settings_;
  GaussianRng rng_;
  double b0_ = 0.0, a1_ = 0.0, a2_ = 0.0, gain_ = 0.0;
  Vec3 s1_ = Vec3::Zero(), s2_ = Vec3::Zero();
  Vec3 position_ = Vec3::Zero(), previous_ = Vec3::Zero();
};

}  // namespace vfix
