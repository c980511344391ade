// Seeded disorder (P6). The sequence depends only on std::mt19937_64 (whose output the C++
// standard fixes) and on the inversion below, never on a library's distribution implementation.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

#include "fragsim/engine/beams.hpp"

namespace fragsim {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  /// Uniform on [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  std::uint64_t next_u64() { return engine_(); }

 private:
  std::mt19937_64 engine_;
};

/// Independent seeds for the streams of one base seed: splitmix64 (Steele, Lea & Flood 2014) of
/// seed + golden-ratio multiples of the stream index.
inline std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// (P6): P(x) = (k/x0)(x/x0)^(k-1) exp(-(x/x0)^k).
struct WeibullDistribution {
  double scale;  ///< x0
  double shape;  ///< k
  /// Inversion: x = x0 (-ln(1-u))^(1/k).
  double sample(Rng& rng) const { return scale * std::pow(-std::log1p(-rng.uniform()), 1.0 / shape); }
  [[nodiscard]] double cdf(double x) const { return x <= 0.0 ? 0.0 : -std::expm1(-std::pow(x / scale, shape)); }
  [[nodiscard]] double mean() const { return scale * std::tgamma(1.0 + 1.0 / shape); }
};

/// Draws (eps_th, theta_th) for every beam in beam order from one stream seeded with `seed`:
/// beam k takes the (2k)-th and (2k+1)-th uniforms.
void draw_thresholds(BeamStore& beams, const WeibullDistribution& strain,
                     const WeibullDistribution& rotation_rad, std::uint64_t seed);

}  // namespace fragsim
