// The analysis of a whole scan (SPEC §5.8–5.10): the threshold rules, analyze_study (the
// not-fragmented case, determinism, input order), the study's threshold definitions and its
// large-fragment Q3 fit, with the coverage of their bootstrap intervals (fit_samples.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "fit_samples.hpp"
#include "fragsim/analysis/fits.hpp"
#include "support/impact_fragments.hpp"

using namespace fragsim;
using namespace fragsim::analysis;
using namespace fit_test;
using fragsim::test::impact;

TEST(Threshold, Rules) {
  const std::vector<double> v{80, 90, 100, 110, 120, 130, 140, 160};
  std::vector<double> L, M;
  for (double x : v) {
    M.push_back(1.0 - (x - 112.0) * (x - 112.0) / 1e4);  // a parabola: its vertex exactly
    L.push_back(std::clamp(1.0 - (x - 80.0) / 50.0, 0.0, 1.0));  // crosses 0.5 at 105
  }
  const auto p = threshold_velocity(v, L, M, ThresholdRule::m2m1_peak, 0.5);
  EXPECT_EQ(p.status, ThresholdStatus::ok);
  EXPECT_NEAR(p.speed_m_s, 112.0, 1e-9);
  const auto c = threshold_velocity(v, L, M, ThresholdRule::largest_level, 0.5);
  EXPECT_EQ(c.status, ThresholdStatus::ok);
  EXPECT_NEAR(c.speed_m_s, 105.0, 1e-9);
  // Peak at the end of the scan; the level never crossed; crossed before the scan; flat.
  std::vector<double> rising(v.begin(), v.end()), ones(v.size(), 1.0), low(v.size(), 0.2), zero(v.size(), 0.0);
  EXPECT_EQ(threshold_velocity(v, L, rising, ThresholdRule::m2m1_peak, 0.5).status, ThresholdStatus::at_upper_edge);
  EXPECT_EQ(threshold_velocity(v, ones, M, ThresholdRule::largest_level, 0.5).status, ThresholdStatus::at_upper_edge);
  EXPECT_EQ(threshold_velocity(v, low, M, ThresholdRule::largest_level, 0.5).status, ThresholdStatus::at_lower_edge);
  EXPECT_EQ(threshold_velocity(v, L, zero, ThresholdRule::m2m1_peak, 0.5).status, ThresholdStatus::undefined);
  const std::vector<double> one{120};
  EXPECT_EQ(threshold_velocity(one, std::vector<double>{1.0}, std::vector<double>{0.1}, ThresholdRule::m2m1_peak, 0.5).status,
            ThresholdStatus::undefined);
}

TEST(Study, NotFragmentedIsAResultNotACrash) {
  AnalysisConfig c;
  c.bootstrap_resamples = 50;
  c.bootstrap_min_realizations = 3;
  std::vector<ImpactFragments> in;
  for (std::uint64_t r = 0; r < 3; ++r) in.push_back(impact(100, r, {1.0}));
  // Only whole spheres: every fit "not_fragmented", v_th by the M2/M1 peak undefined (flat 0),
  // the largest never below the level.
  const StudyAnalysis a = analyze_study(in, c);
  ASSERT_EQ(a.velocities.size(), 1u);
  const VelocityAnalysis& v = a.velocities[0];
  for (const FitResult* f : {&v.power_law, &v.power_law_mle, &v.q3_weibull, &v.combined}) {
    EXPECT_EQ(f->status, FitStatus::not_fragmented);
    EXPECT_FALSE(f->has_values());
  }
  EXPECT_EQ(v.regimes.n_not_fragmented, 3);
  EXPECT_EQ(v.regimes.largest.mean, 1.0);
  EXPECT_EQ(v.regimes.second.mean, 0.0);
  EXPECT_EQ(v.regimes.m2_over_m1.mean, 0.0);
  EXPECT_EQ(v.histogram.n_fragments, 3);
  EXPECT_EQ(v.histogram.counts.back(), 3);
  EXPECT_EQ(a.threshold.estimate.status, ThresholdStatus::undefined);
  EXPECT_FALSE(a.threshold.bootstrapped);
  EXPECT_EQ(a.threshold_other.estimate.status, ThresholdStatus::at_upper_edge);
  // With a fragmented speed above it: that speed is fitted (or refused for too little data),
  // the whole speed still "not_fragmented"; the level 0.5 crossed between them.
  for (std::uint64_t r = 0; r < 3; ++r) in.push_back(impact(150, 10 + r, {0.4, 0.2, 0.1, 0.05, 0.02, 0.01}));
  const StudyAnalysis b = analyze_study(in, c);
  ASSERT_EQ(b.velocities.size(), 2u);
  EXPECT_EQ(b.velocities[0].combined.status, FitStatus::not_fragmented);
  EXPECT_NE(b.velocities[1].combined.status, FitStatus::not_fragmented);
  EXPECT_NE(b.velocities[1].power_law_mle.status, FitStatus::not_fragmented);
  EXPECT_EQ(b.threshold_other.estimate.status, ThresholdStatus::ok);
  EXPECT_NEAR(b.threshold_other.estimate.speed_m_s, 100.0 + 50.0 * (1.0 - 0.5) / (1.0 - 0.4), 1e-9);
  // Identical realizations: a bootstrap interval of zero width at the estimate.
  EXPECT_TRUE(b.threshold_other.bootstrapped);
  EXPECT_DOUBLE_EQ(b.threshold_other.boot.lo, b.threshold_other.estimate.speed_m_s);
  EXPECT_DOUBLE_EQ(b.threshold_other.boot.hi, b.threshold_other.estimate.speed_m_s);
  // Fewer realizations than bootstrap_min_realizations: no bootstrap at all.
  c.bootstrap_min_realizations = 4;
  const StudyAnalysis d = analyze_study(in, c);
  EXPECT_FALSE(d.threshold_other.bootstrapped);
  EXPECT_EQ(d.threshold_other.boot_resamples, 0);
  for (const FitResult* f : {&d.velocities[1].power_law, &d.velocities[1].q3_weibull, &d.velocities[1].combined})
    for (const Estimate& e : f->params) EXPECT_FALSE(e.bootstrapped);
}

TEST(Study, DeterministicAndIndependentOfInputOrder) {
  AnalysisConfig c;
  c.bootstrap_resamples = 100;
  Rng rng(8);
  std::vector<ImpactFragments> in;
  // A scan whose M2/M1 peaks inside it: a few fragments of random sizes, more at higher speed.
  for (double v : {80.0, 100.0, 120.0, 140.0}) {
    for (std::uint64_t r = 0; r < 5; ++r) {
      std::vector<double> m;
      const double big = std::clamp(1.0 - (v - 70.0) / 80.0 + 0.05 * (rng.uniform() - 0.5), 0.05, 0.99);
      m.push_back(big);
      double left = 1.0 - big;
      while (left > 0.02) {
        const double x = std::min(left, 0.02 + rng.uniform() * std::min(0.3, left) * (v == 120.0 ? 1.0 : 0.3));
        m.push_back(x);
        left -= x;
      }
      in.push_back(impact(v, 100 * static_cast<std::uint64_t>(v) + r, m));
    }
  }
  const StudyAnalysis a = analyze_study(in, c);
  std::reverse(in.begin(), in.end());
  const StudyAnalysis b = analyze_study(in, c);
  ASSERT_EQ(a.velocities.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(a.velocities[k].regimes.m2_over_m1.mean, b.velocities[k].regimes.m2_over_m1.mean);
    EXPECT_EQ(a.velocities[k].q3_weibull.status, b.velocities[k].q3_weibull.status);
    if (a.velocities[k].q3_weibull.has_values()) {
      EXPECT_EQ(a.velocities[k].q3_weibull.param("s_c").value, b.velocities[k].q3_weibull.param("s_c").value);
      EXPECT_EQ(a.velocities[k].q3_weibull.param("s_c").boot_lo, b.velocities[k].q3_weibull.param("s_c").boot_lo);
    }
  }
  EXPECT_EQ(a.threshold.estimate.speed_m_s, b.threshold.estimate.speed_m_s);
  EXPECT_EQ(a.threshold.boot.lo, b.threshold.boot.lo);
  EXPECT_EQ(a.threshold.boot.hi, b.threshold.boot.hi);
  ASSERT_EQ(a.threshold.estimate.status, ThresholdStatus::ok);
  EXPECT_GT(a.threshold.estimate.speed_m_s, 100.0);
  EXPECT_LT(a.threshold.estimate.speed_m_s, 140.0);
  ASSERT_TRUE(a.threshold.bootstrapped);
  EXPECT_LE(a.threshold.boot.lo, a.threshold.boot.hi);
  EXPECT_LE(a.threshold.boot_valid, a.threshold.boot_resamples);
  // Specimens of different sizes are refused.
  in.back().n_particles = 999;
  EXPECT_THROW(analyze_study(in, c), std::invalid_argument);
}

// ---- the study's definitions ----------------------------------------------------------------

namespace {
double normal(Rng& rng) {  // Box–Muller
  const double u = 1.0 - rng.uniform(), v = rng.uniform();
  return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * std::numbers::pi * v);
}
const std::vector<double> kScan{80, 90, 100, 110, 120, 130, 140, 160};
/// The study's curves of a synthetic scan: m_1 linear, 0.9 at 104 m/s (slope -0.0025 per m/s);
/// m_2 a parabola peaking at 117.5 m/s.
double onset_m1(double v) { return 0.9 - 0.0025 * (v - 104.0); }
double peak_m2(double v) { return 0.1 - 2e-5 * (v - 117.5) * (v - 117.5); }
}  // namespace

TEST(StudyThreshold, LevelCrossingAndPeakOnKnownCurves) {
  std::vector<double> m1, m2, mm;
  for (double v : kScan) {
    m1.push_back(onset_m1(v));
    m2.push_back(peak_m2(v));
    mm.push_back(0.02 - 1e-6 * (v - 131.0) * (v - 131.0));
  }
  // Linear m_1: the interpolated crossing is exact; a parabola: the vertex through three of its
  // points is exact.
  const ThresholdEstimate onset = level_crossing_speed(kScan, m1, 0.9);
  EXPECT_EQ(onset.status, ThresholdStatus::ok);
  EXPECT_NEAR(onset.speed_m_s, 104.0, 1e-9);
  const ThresholdEstimate level = level_crossing_speed(kScan, m1, 0.8);  // another level: 144 m/s
  EXPECT_NEAR(level.speed_m_s, 144.0, 1e-9);
  EXPECT_NEAR(peak_speed(kScan, m2).speed_m_s, 117.5, 1e-9);
  EXPECT_NEAR(peak_speed(kScan, mm).speed_m_s, 131.0, 1e-9);  // between unequal steps (130, 140)
  // The level-0.5 rule of v_th is the same crossing at another level.
  EXPECT_EQ(threshold_velocity(kScan, m1, mm, ThresholdRule::largest_level, 0.8).speed_m_s, level.speed_m_s);
  EXPECT_EQ(threshold_velocity(kScan, m1, mm, ThresholdRule::m2m1_peak, 0.5).speed_m_s, peak_speed(kScan, mm).speed_m_s);
  // Edges: above the level at every speed; below it already at the first; a rising curve.
  EXPECT_EQ(level_crossing_speed(kScan, m1, 0.5).status, ThresholdStatus::at_upper_edge);
  EXPECT_EQ(level_crossing_speed(kScan, m1, 0.99).status, ThresholdStatus::at_lower_edge);
  EXPECT_EQ(peak_speed(kScan, kScan).status, ThresholdStatus::at_upper_edge);
  EXPECT_THROW(peak_speed(kScan, std::vector<double>{1.0}), std::invalid_argument);
}

namespace {
/// An impact of the synthetic scan: largest m1, second m2, the rest singletons of 1/N (N = 1000).
ImpactFragments two_fragment_impact(double v, std::uint64_t seed, double m1, double m2) {
  return impact(v, seed, {m1, m2});
}
}  // namespace

TEST(StudyThreshold, AnalyzeStudyFindsTheKnownOnsetAndPeaks) {
  AnalysisConfig c;
  c.bootstrap_resamples = 200;
  // Identical realizations: the means are the curves, the estimates exact, the bootstrap intervals
  // of zero width at them.
  std::vector<ImpactFragments> in;
  for (double v : kScan)
    for (std::uint64_t r = 0; r < 5; ++r) in.push_back(two_fragment_impact(v, r, onset_m1(v), peak_m2(v)));
  const StudyAnalysis a = analyze_study(in, c);
  const ThresholdDefinitions& d = a.definitions;
  ASSERT_EQ(d.onset.estimate.status, ThresholdStatus::ok);
  EXPECT_NEAR(d.onset.estimate.speed_m_s, 104.0, 1e-9);
  ASSERT_EQ(d.second_peak.estimate.status, ThresholdStatus::ok);
  EXPECT_NEAR(d.second_peak.estimate.speed_m_s, 117.5, 1e-9);
  // M2/M1's own peak is the rule of v_th (the default m2m1_peak): the same number, same interval.
  EXPECT_EQ(d.m2m1_peak.estimate.speed_m_s, a.threshold.estimate.speed_m_s);
  for (const ScanSpeed* s : {&d.onset, &d.second_peak, &d.m2m1_peak}) {
    ASSERT_TRUE(s->bootstrapped);
    EXPECT_EQ(s->boot_valid, 200);
    EXPECT_NEAR(s->boot.lo, s->estimate.speed_m_s, 1e-9);
    EXPECT_NEAR(s->boot.hi, s->estimate.speed_m_s, 1e-9);
  }
  // Another level moves only the onset; the level-0.5 rule (\vthAlt) is untouched by it.
  AnalysisConfig c8 = c;
  c8.onset_level = 0.8;
  const StudyAnalysis b = analyze_study(in, c8);
  EXPECT_NEAR(b.definitions.onset.estimate.speed_m_s, 144.0, 1e-9);
  EXPECT_EQ(b.threshold_other.estimate.speed_m_s, a.threshold_other.estimate.speed_m_s);
  EXPECT_EQ(b.definitions.second_peak.estimate.speed_m_s, a.definitions.second_peak.estimate.speed_m_s);
}

TEST(StudyThreshold, OnsetWithinItsSamplingErrorAndBootstrapCalibrated) {
  // R = 36 realizations per speed (the study's), m_1 = onset_m1(v) + N(0, 0.01): the mean at a
  // speed has se s = 0.01/6. The crossing between 100 and 110 m/s, v = 100 + 10 (a - L)/(a - b)
  // with a = 0.91, b = 0.885 the true means there, has the linearised se
  // s * 10 sqrt((L - b)^2 + (a - L)^2) / (a - b)^2 = 0.48 m/s. Over 40 scans the estimates must
  // be unbiased within 3 se of their mean, their sd within 25 % of 0.48 (40 draws know an sd to
  // ~11 %), and the bootstrap se of a scan within a factor 1.5 of it.
  const int R = 36, scans = 40;
  const double a = onset_m1(100), b = onset_m1(110), L = 0.9, s = 0.01 / 6.0;
  const double predicted = s * 10.0 * std::hypot(L - b, a - L) / ((a - b) * (a - b));
  ASSERT_NEAR(predicted, 0.48, 0.005);
  AnalysisConfig c;
  c.bootstrap_resamples = 200;
  Rng rng(15);
  Coverage onset;
  double boot_se_sum = 0.0;
  for (int k = 0; k < scans; ++k) {
    std::vector<ImpactFragments> in;
    for (double v : kScan)
      for (int r = 0; r < R; ++r)
        in.push_back(two_fragment_impact(v, static_cast<std::uint64_t>(r), onset_m1(v) + 0.01 * normal(rng), peak_m2(v)));
    const ScanSpeed o = analyze_study(in, c).definitions.onset;
    ASSERT_EQ(o.estimate.status, ThresholdStatus::ok);
    ASSERT_TRUE(o.bootstrapped);
    onset.add(o.estimate.speed_m_s, o.boot.lo, o.boot.hi, 104.0);
    boot_se_sum += o.boot.se;
  }
  report("v_onset (bootstrap 68 %)", onset, 104.0);
  std::printf("  v_onset: predicted se %.3f m/s, mean bootstrap se %.3f\n", predicted, boot_se_sum / scans);
  EXPECT_TRUE(onset.unbiased(104.0));
  EXPECT_NEAR(onset.sd(), predicted, 0.25 * predicted);
  EXPECT_NEAR(boot_se_sum / scans, predicted, 0.5 * predicted);
}

TEST(StudyQ3, LargeFragmentFitRecoversTheWeibullOfTheLargeSizes) {
  // Exact data: Q3 = 1 - exp(-(s/0.5)^3) at every size above s = 0.2924 and anything below it
  // (here a straight line to Q3(0.2924)). The large-fragment fit recovers s_c and k_s to solver
  // precision; the whole-curve fit, pulled by the small sizes, does not.
  const double sc = 0.5, ks = 3.0, lo = 0.2924;
  const auto W = [&](double s) { return 1.0 - std::exp(-std::pow(s / sc, ks)); };
  Q3Curve q;
  for (int j = 1; j <= 60; ++j) {
    const double s = 0.02 * j;  // 0.02 ... 1.2
    q.size.push_back(s);
    q.mid.push_back(s >= lo ? W(s) : W(lo) * s / lo);
    q.q3.push_back(q.mid.back());
  }
  const FitResult large = fit_q3_weibull(q, 1.0, 500, {0.001, 2.0, 0.3, 30.0}, lo, 2.0);
  ASSERT_EQ(large.status, FitStatus::ok) << large.note;
  EXPECT_NEAR(large.param("s_c").value, sc, 1e-7);
  EXPECT_NEAR(large.param("k_s").value, ks, 1e-6);
  EXPECT_NEAR(large.range_lo, 0.3, 1e-12);  // the first size in the range
  EXPECT_NEAR(large.objective, 0.0, 1e-14);
  const FitResult whole = fit_q3_weibull(q, 1.0, 500, {0.001, 2.0, 0.3, 30.0});
  ASSERT_EQ(whole.status, FitStatus::ok);
  EXPECT_GT(std::abs(whole.param("k_s").value - ks), 0.1);
  // Fewer than 4 sizes in the range: refused.
  EXPECT_EQ(fit_q3_weibull(q, 1.0, 500, {}, 1.15, 1.2).status, FitStatus::insufficient_data);  // 3 sizes
}

TEST(StudyQ3, LargeFragmentFitUnbiasedOnSampledFragments) {
  // 40 draws of a Q3 that is the Weibull (s_c = 0.5, k_s = 3) above s = 0.2924 in expectation
  // and not below: 2000 large fragments of unit mass with sizes from the Weibull above 0.2924, and
  // 8000 small ones, sizes uniform on (0.02, 0.2924), carrying together the Weibull's mass below
  // it, W(0.2924) = 17.7 % (as in fragment data: most fragments small, most mass large). The
  // large-fragment fit's mean is within 3 se of the truth; the whole-curve fit, whose points are
  // mostly the small fragments', is biased by more than 10 se.
  const double sc = 0.5, ks = 3.0, lo = 0.2924;
  const double W_lo = 1.0 - std::exp(-std::pow(lo / sc, ks));
  const int n_large = 2000, n_small = 8000;
  const double small_weight = n_large * W_lo / (1.0 - W_lo) / n_small;
  Rng rng(16);
  Coverage large_k, large_s, whole_k;
  for (int d = 0; d < 40; ++d) {
    std::vector<std::vector<double>> s(1), w(1);
    for (int k = 0; k < n_large; ++k) {
      double x = 0.0;
      do x = weibull(rng, sc, ks);
      while (x < lo);
      s[0].push_back(x);
      w[0].push_back(1.0);
    }
    for (int k = 0; k < n_small; ++k) {
      s[0].push_back(0.02 + (lo - 0.02) * rng.uniform());
      w[0].push_back(small_weight);
    }
    const Q3Curve q = q3_curve(s, w);
    const Q3Limits lim{0.001, 2.0, 0.3, 30.0};
    const FitResult large = fit_q3_weibull(q, 1.0, 500, lim, lo, 2.0);
    const FitResult whole = fit_q3_weibull(q, 1.0, 500, lim);
    ASSERT_EQ(large.status, FitStatus::ok) << large.note;
    ASSERT_EQ(whole.status, FitStatus::ok) << whole.note;
    large_k.add(large.param("k_s").value, 0, 0, ks);
    large_s.add(large.param("s_c").value, 0, 0, sc);
    whole_k.add(whole.param("k_s").value, 0, 0, ks);
  }
  report("Q3 large-fragment k_s", large_k, ks);
  report("Q3 large-fragment s_c", large_s, sc);
  report("Q3 whole-curve k_s", whole_k, ks);
  EXPECT_TRUE(large_k.unbiased(ks));
  EXPECT_TRUE(large_s.unbiased(sc));
  EXPECT_GT(std::abs(whole_k.mean() - ks), 10.0 * whole_k.sd() / std::sqrt(40.0));
}
