#pragma once
/// Sensor models for the simulated iCub: additive Gaussian noise, a constant offset, a slow
/// drift (a linear rate plus a random walk), saturation and quantisation, with deterministic
/// seeded random numbers (a private generator, so the same seed gives the same numbers on every
/// platform). Cycle-safe after construction.

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "wbe/core/spatial.hpp"

namespace wbe::sim {

/// Deterministic normal random numbers: SplitMix64 + xoshiro256** with Box-Muller.
class Rng {
 public:
  explicit Rng(std::uint64_t seed = 1);
  std::uint64_t NextU64();
  double Uniform();  ///< in (0, 1)
  double Normal();   ///< N(0, 1)

 private:
  std::uint64_t s_[4] = {};
  bool has_spare_ = false;
  double spare_ = 0.0;
};

/// Per-channel errors of one sensor (each field broadcast from a scalar or given per channel).
struct NoiseSpec {
  core::VecX offset;       ///< constant bias
  core::VecX stddev;       ///< white Gaussian noise standard deviation
  core::VecX drift;        ///< linear drift rate [unit/s]
  core::VecX random_walk;  ///< bias random walk density [unit/sqrt(s)]
  core::VecX saturation;   ///< |reading| clamped to this; 0 = none
  core::VecX resolution;   ///< quantisation step; 0 = none
  /// A spec of n channels, all zero (an ideal sensor).
  static NoiseSpec Ideal(int n);
  [[nodiscard]] int size() const { return static_cast<int>(offset.size()); }
  [[nodiscard]] bool ideal() const;
};

/// One sensor's error process.
class NoisyChannel {
 public:
  NoisyChannel() = default;
  NoisyChannel(const NoiseSpec& spec, std::uint64_t seed);
  /// Cycle: the reading at time t [s] of a true value, advancing the random walk by dt.
  void Apply(double t, double dt, const Eigen::Ref<const core::VecX>& truth,
             Eigen::Ref<core::VecX> reading);
  [[nodiscard]] int size() const { return spec_.size(); }
  /// The last Apply's bias per channel: offset + drift t + random walk (no white noise, before
  /// quantisation and saturation).
  [[nodiscard]] const core::VecX& bias() const { return bias_; }

 private:
  NoiseSpec spec_;
  core::VecX walk_;
  core::VecX bias_;
  Rng rng_;
};

/// Quantises x to the nearest multiple of step (step <= 0: unchanged).
inline double Quantise(double x, double step) {
  return step > 0.0 ? step * std::nearbyint(x / step) : x;
}

}  // namespace wbe::sim
