// Shared by the fit tests (test_fits.cpp, test_fits_study.cpp): samplers of the laws with known
// parameters, binning, and the coverage count of intervals over repeated draws.
//
// Coverage: a 68.3 % interval (+-1 se, or the bootstrap's 16th–84th percentiles) covers the truth
// in X of 200 independent draws, X ~ Binomial(200, 0.683) when the interval is calibrated: mean
// 136.6, sd sqrt(200 * 0.683 * 0.317) = 6.6. We require 120 <= X <= 152 (fraction 0.60–0.76,
// -2.5 and +2.4 sd): a calibrated interval fails this with probability ~1.5 %; one whose true
// coverage is 0.55 or 0.80 passes with probability < 1 %. Seeds are fixed, so a run is repeatable.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "fragsim/analysis/fits.hpp"

namespace fit_test {

using namespace fragsim;
using namespace fragsim::analysis;

inline constexpr int kDraws = 200;
inline constexpr double kCoverLo = 0.60, kCoverHi = 0.76;

/// Truncated power law m^-tau on [a, b] (b may be inf for tau > 1), by inversion.
inline double power_law(Rng& rng, double tau, double a, double b) {
  const double u = rng.uniform();
  const double e = 1.0 - tau;
  if (std::isinf(b)) return a * std::pow(1.0 - u, 1.0 / e);
  return std::pow(std::pow(a, e) + u * (std::pow(b, e) - std::pow(a, e)), 1.0 / e);
}
/// m^-tau exp(-m/m_o) on [a, inf): the power law above a, accepted with exp(-(m-a)/m_o).
inline double power_law_cutoff(Rng& rng, double tau, double m_o, double a) {
  for (;;) {
    const double m = power_law(rng, tau, a, INFINITY);
    if (rng.uniform() < std::exp(-(m - a) / m_o)) return m;
  }
}
inline double weibull(Rng& rng, double scale, double shape) { return WeibullDistribution{scale, shape}.sample(rng); }

inline BinnedCounts bin(const std::vector<double>& m, const std::vector<double>& edges) {
  BinnedCounts c{edges, std::vector<std::int64_t>(edges.size() - 1, 0), static_cast<std::int64_t>(m.size())};
  for (double x : m) {
    const auto k = bin_index(edges, x);
    if (k >= 0) ++c.counts[static_cast<std::size_t>(k)];
  }
  return c;
}

struct Coverage {
  int covered = 0, n = 0;
  double sum = 0.0, sum2 = 0.0;  // of the estimates
  void add(double estimate, double lo, double hi, double truth) {
    covered += lo <= truth && truth <= hi;
    ++n;
    sum += estimate;
    sum2 += estimate * estimate;
  }
  /// A fit's estimate with its +-1 standard-error (Fisher) interval.
  void add(const Estimate& e, double truth) { add(e.value, e.value - e.se, e.value + e.se, truth); }
  [[nodiscard]] double fraction() const { return static_cast<double>(covered) / n; }
  [[nodiscard]] double mean() const { return sum / n; }
  [[nodiscard]] double sd() const { return std::sqrt(std::max(sum2 / n - mean() * mean(), 0.0)); }
  /// |mean - truth| within 3 standard errors of the mean estimate (a 3-sigma test of bias).
  [[nodiscard]] bool unbiased(double truth) const { return std::abs(mean() - truth) <= 3.0 * sd() / std::sqrt(n); }
};

/// The interval is calibrated: its coverage within [kCoverLo, kCoverHi] (the header).
inline ::testing::AssertionResult Calibrated(const Coverage& c) {
  if (kCoverLo <= c.fraction() && c.fraction() <= kCoverHi) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "coverage " << c.fraction() << " (" << c.covered << "/" << c.n
                                       << ") outside [" << kCoverLo << ", " << kCoverHi << "]";
}

inline void report(const char* what, const Coverage& c, double truth) {
  std::printf("  %-34s coverage %.3f (%d/%d), mean %.5g (truth %.5g), sd %.3g\n", what, c.fraction(), c.covered, c.n,
              c.mean(), truth, c.sd());
}

}  // namespace fit_test
