#include "wbe/sim/sensors.hpp"

#include <cmath>
#include <limits>

namespace wbe::sim {

namespace {

std::uint64_t SplitMix64(std::uint64_t* x) {
  std::uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::uint64_t Rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

}  // namespace

Rng::Rng(std::uint64_t seed) {
  std::uint64_t x = seed;
  for (auto& s : s_) {
    s = SplitMix64(&x);
  }
}

std::uint64_t Rng::NextU64() {
  const std::uint64_t result = Rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = Rotl(s_[3], 45);
  return result;
}

double Rng::Uniform() {
  // 53 random bits, shifted off zero.
  return (static_cast<double>(NextU64() >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

double Rng::Normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double u1 = Uniform();
  const double u2 = Uniform();
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double a = 2.0 * M_PI * u2;
  spare_ = r * std::sin(a);
  has_spare_ = true;
  return r * std::cos(a);
}

NoiseSpec NoiseSpec::Ideal(int n) {
  NoiseSpec s;
  s.offset = core::VecX::Zero(n);
  s.stddev = core::VecX::Zero(n);
  s.drift = core::VecX::Zero(n);
  s.random_walk = core::VecX::Zero(n);
  s.saturation = core::VecX::Zero(n);
  s.resolution = core::VecX::Zero(n);
  return s;
}

bool NoiseSpec::ideal() const {
  return offset.isZero(0.0) && stddev.isZero(0.0) && drift.isZero(0.0) && random_walk.isZero(0.0) &&
         saturation.isZero(0.0) && resolution.isZero(0.0);
}

NoisyChannel::NoisyChannel(const NoiseSpec& spec, std::uint64_t seed)
    : spec_(spec),
      walk_(core::VecX::Zero(spec.size())),
      bias_(core::VecX::Zero(spec.size())),
      rng_(seed) {}

void NoisyChannel::Apply(double t, double dt, const Eigen::Ref<const core::VecX>& truth,
                         Eigen::Ref<core::VecX> reading) {
  const int n = spec_.size();
  for (int i = 0; i < n; ++i) {
    bias_[i] = spec_.offset[i] + spec_.drift[i] * t + walk_[i];
    double x = truth[i] + bias_[i];
    if (spec_.stddev[i] > 0.0) {
      x += spec_.stddev[i] * rng_.Normal();
    }
    if (spec_.random_walk[i] > 0.0) {
      walk_[i] += spec_.random_walk[i] * std::sqrt(dt) * rng_.Normal();
    }
    x = Quantise(x, spec_.resolution[i]);
    if (spec_.saturation[i] > 0.0) {
      x = std::clamp(x, -spec_.saturation[i], spec_.saturation[i]);
    }
    reading[i] = x;
  }
}

}  // namespace wbe::sim
