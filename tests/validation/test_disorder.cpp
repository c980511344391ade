// Seeded disorder (P6): Weibull thresholds per beam, P(x) = (k/x0)(x/x0)^(k-1) exp(-(x/x0)^k),
// sampled by inversion x = x0 (-ln(1-u))^(1/k) (VALIDATION.md "Statistics") from std::mt19937_64,
// whose output sequence the C++ standard fixes ([rand.predef]: the 10000th output of a default-
// constructed mt19937_64 is 9981545732273789042).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <random>
#include <vector>

#include "fragsim/engine/beams.hpp"
#include "fragsim/engine/weibull.hpp"
#include "support/study_constants.hpp"

using namespace fragsim;
using namespace fragsim::test;  // the study's constants (support/study_constants.hpp)

namespace {

constexpr std::size_t kBeams = 100000;
// eps0 and theta0 of the study (SPEC §3): kStrainScale, kRotationScale_rad (support/study_constants.hpp).

/// A store of n beams (only the threshold arrays matter to draw_thresholds).
BeamStore beams_for_thresholds(std::size_t n) {
  BeamStore b;
  b.end_i.assign(n, 0);
  b.end_j.assign(n, 1);
  b.rest_length_m.assign(n, 1.0);
  b.rest_frame_i.assign(n, Quat::Identity());
  b.rest_frame_j.assign(n, Quat::Identity());
  b.strain_threshold.assign(n, 0.0);
  b.rotation_threshold_rad.assign(n, 0.0);
  b.intact.assign(n, 1);
  return b;
}

/// Kolmogorov–Smirnov statistic D_n = sup |F_n(x) - F(x)| of a sample against a continuous cdf.
template <class Cdf>
double ks_statistic(std::vector<double> x, Cdf cdf) {
  std::sort(x.begin(), x.end());
  const double n = static_cast<double>(x.size());
  double d = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double f = cdf(x[i]);
    d = std::max({d, (i + 1) / n - f, f - i / n});
  }
  return d;
}

// Asymptotic Kolmogorov critical values: P(sqrt(n) D_n > c) = alpha for c = 1.3581 (5 %) and
// 1.6276 (1 %). KS tests are made below for 2 quantities x 2 seeds x 2 shapes; since the two shapes
// map the same uniforms through monotone maps, D_n is the same for k = 3 and k = 10 (KS is invariant
// under monotone transforms), so there are 4 independent tests. Each is held at 1 %: a correct
// generator fails one with probability <= 4 % (Bonferroni). At n = 1e5 the asymptotic value is
// exact to < 1e-3 of itself.
constexpr double kKsCritical1pc = 1.6276;

double weibull_variance(const WeibullDistribution& w) {
  const double g1 = std::tgamma(1.0 + 1.0 / w.shape), g2 = std::tgamma(1.0 + 2.0 / w.shape);
  return w.scale * w.scale * (g2 - g1 * g1);
}

void check_sample(const char* what, const std::vector<double>& x, const WeibullDistribution& w,
                  std::uint64_t seed) {
  const double n = static_cast<double>(x.size());
  const double d = ks_statistic(x, [&](double v) { return w.cdf(v); });
  const double critical = kKsCritical1pc / std::sqrt(n);
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= n;
  const double expected = w.scale * std::tgamma(1.0 + 1.0 / w.shape);
  const double se = std::sqrt(weibull_variance(w) / n);
  // Power check: the same sample against a Weibull with a 2 % larger scale must be rejected (the cdf
  // moves by up to ~0.02 k/e ~ 0.02 at these shapes, 4-10x the critical value).
  const WeibullDistribution wrong{1.02 * w.scale, w.shape};
  const double d_wrong = ks_statistic(x, [&](double v) { return wrong.cdf(v); });
  std::printf("[Disorder %s k=%g seed=%llu] n = %.0f: KS D = %.5f (critical 1%% %.5f; vs scale x1.02: %.5f); "
              "mean %.6g vs x0 Gamma(1+1/k) = %.6g (%.2f standard errors)\n",
              what, w.shape, static_cast<unsigned long long>(seed), n, d, critical, d_wrong, mean,
              expected, (mean - expected) / se);
  EXPECT_LT(d, critical) << what << " k=" << w.shape << " seed=" << seed;
  EXPECT_GT(d_wrong, critical) << "the KS test must be able to reject";
  // Mean within 4 standard errors (two-sided false-alarm probability 6e-5 per check).
  EXPECT_LT(std::abs(mean - expected), 4.0 * se) << what << " k=" << w.shape;
  EXPECT_DOUBLE_EQ(w.mean(), expected);
}

}  // namespace

TEST(DisorderWeibull, ThresholdsPassKolmogorovSmirnovAndMean) {
  for (double k : {3.0, 10.0}) {
    const WeibullDistribution strain{kStrainScale, k}, rotation{kRotationScale_rad, k};
    for (std::uint64_t seed : {20080101ull, 987654321ull}) {
      BeamStore b = beams_for_thresholds(kBeams);
      draw_thresholds(b, strain, rotation, seed);
      check_sample("eps_th", b.strain_threshold, strain, seed);
      check_sample("theta_th", b.rotation_threshold_rad, rotation, seed);
    }
  }
}

// The cdf used above is (P6) integrated: F(x) = 1 - exp(-(x/x0)^k); check it against a numerical
// integral of the density so that the KS test is against (P6) and not only against itself.
TEST(DisorderWeibull, CdfIsTheIntegralOfP6) {
  for (double k : {3.0, 10.0}) {
    const WeibullDistribution w{kStrainScale, k};
    auto pdf = [&](double x) { return (k / kStrainScale) * std::pow(x / kStrainScale, k - 1.0) * std::exp(-std::pow(x / kStrainScale, k)); };
    for (double x : {0.5 * kStrainScale, kStrainScale, 1.5 * kStrainScale}) {
      const int m = 20000;  // Simpson on [0, x]
      double s = pdf(0.0) + pdf(x);
      for (int i = 1; i < m; ++i) s += (i % 2 ? 4.0 : 2.0) * pdf(x * i / m);
      s *= x / (3.0 * m);
      EXPECT_NEAR(w.cdf(x), s, 1e-9) << "k=" << k << " x=" << x;
    }
  }
}

TEST(DisorderWeibull, SameSeedSameSequenceDifferentSeedsDiffer) {
  const WeibullDistribution strain{kStrainScale, 3.0}, rotation{kRotationScale_rad, 3.0};
  BeamStore a = beams_for_thresholds(kBeams), b = beams_for_thresholds(kBeams), c = beams_for_thresholds(kBeams);
  draw_thresholds(a, strain, rotation, 42);
  draw_thresholds(b, strain, rotation, 42);
  draw_thresholds(c, strain, rotation, 43);
  EXPECT_EQ(0, std::memcmp(a.strain_threshold.data(), b.strain_threshold.data(), kBeams * sizeof(double)));
  EXPECT_EQ(0, std::memcmp(a.rotation_threshold_rad.data(), b.rotation_threshold_rad.data(), kBeams * sizeof(double)));
  std::size_t equal = 0;
  for (std::size_t k = 0; k < kBeams; ++k)
    equal += (a.strain_threshold[k] == c.strain_threshold[k]) + (a.rotation_threshold_rad[k] == c.rotation_threshold_rad[k]);
  std::printf("[Disorder seeds] seeds 42 and 43: %zu of %zu thresholds coincide\n", equal, 2 * kBeams);
  // Two independent 53-bit streams coincide at a given position with probability ~2^-53.
  EXPECT_EQ(equal, 0u);
}

// The sequence for a fixed seed is pinned to std::mt19937_64 and the documented inversion, not to
// any std:: distribution (whose algorithms the standard leaves to the library): beam k takes the
// (2k)-th uniform for eps_th and the (2k+1)-th for theta_th, u = (next >> 11) 2^-53.
TEST(DisorderWeibull, FixedSeedSequenceIsPinnedToMt19937_64) {
  {  // The engine's generator is the standard's.
    std::mt19937_64 e;
    e.discard(9999);
    EXPECT_EQ(e(), 9981545732273789042ull);
    Rng r(5489u);  // mt19937_64's default seed
    for (int i = 0; i < 9999; ++i) r.next_u64();
    EXPECT_EQ(r.next_u64(), 9981545732273789042ull);
  }
  const std::uint64_t seed = 20080101;
  const WeibullDistribution strain{kStrainScale, 3.0}, rotation{kRotationScale_rad, 10.0};
  BeamStore b = beams_for_thresholds(16);
  draw_thresholds(b, strain, rotation, seed);
  std::mt19937_64 e(seed);
  auto uniform = [&] { return static_cast<double>(e() >> 11) * 0x1.0p-53; };
  for (std::size_t k = 0; k < b.size(); ++k) {
    const double u1 = uniform(), u2 = uniform();
    const double eps = kStrainScale * std::pow(-std::log1p(-u1), 1.0 / 3.0);
    const double theta = kRotationScale_rad * std::pow(-std::log1p(-u2), 1.0 / 10.0);
    if (k < 4) std::printf("[Disorder pinned] beam %zu: eps_th %.17g theta_th %.17g\n", k, b.strain_threshold[k], b.rotation_threshold_rad[k]);
    EXPECT_EQ(b.strain_threshold[k], eps) << k;
    EXPECT_EQ(b.rotation_threshold_rad[k], theta) << k;
    // Same values with a naive 1 - u (no log1p): equal to ~1e-15 relative (cancellation for u ~ 0).
    EXPECT_NEAR(b.strain_threshold[k], kStrainScale * std::pow(-std::log(1.0 - u1), 1.0 / 3.0), 1e-12 * eps);
  }
  // And the first uniform of this seed as a literal (the standard fixes mt19937_64's output).
  std::mt19937_64 first(seed);
  const std::uint64_t raw = first();
  std::printf("[Disorder pinned] first raw output of mt19937_64(%llu) = %llu\n",
              static_cast<unsigned long long>(seed), static_cast<unsigned long long>(raw));
  Rng rng(seed);
  EXPECT_EQ(rng.next_u64(), raw);
  EXPECT_EQ(raw, 9978848914309963771ull);  // recorded when this test was written
  // Recorded thresholds of beams 0..3 (k = 3 strain, k = 10 rotation). pow/log1p are not required to
  // be correctly rounded, so a different libm may move the last bits: 1e-14 relative.
  const double eps_rec[4] = {0.0183993533921013, 0.02278909985317823, 0.028907962403417701, 0.012271078757108107};
  const double theta_rec[4] = {0.045235844998323685, 0.048903425448973206, 0.042619162934165643,
                               0.055881640360126578};
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(b.strain_threshold[k], eps_rec[k], 1e-14 * eps_rec[k]) << k;
    EXPECT_NEAR(b.rotation_threshold_rad[k], theta_rec[k], 1e-14 * theta_rec[k]) << k;
  }
}
