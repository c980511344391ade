// A made-up impact for the tests of the scan's analysis and of the fit artifact: the fragments'
// masses are given, the rest of the specimen is singletons.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "fragsim/analysis/fits.hpp"

namespace fragsim::test {

/// An impact of N = 1000 spheres whose fragments have these masses (fractions; the rest, if any,
/// as singletons of 1/N).
inline analysis::ImpactFragments impact(double speed, std::uint64_t seed, std::vector<double> masses) {
  analysis::ImpactFragments f;
  f.speed_m_s = speed;
  f.realization_seed = seed;
  f.n_particles = 1000;
  double sum = 0.0;
  for (double m : masses) sum += m;
  const auto singles = static_cast<int>(std::lround((1.0 - sum) * 1000.0));
  for (int k = 0; k < singles; ++k) masses.push_back(1e-3);
  for (double m : masses) {
    f.mass_fraction.push_back(m);
    f.particles.push_back(std::max<std::int64_t>(1, std::lround(m * 1000.0)));
  }
  return f;
}

}  // namespace fragsim::test
