// Fits of the fragment statistics (SPEC §5.9–5.10) on synthetic samples with known parameters,
// the coverage of their intervals over repeated draws, the threshold rules (§5.8) and the
// not-fragmented case.
//
// Coverage: a 68.3 % interval (+-1 se, or the bootstrap's 16th–84th percentiles) covers the truth
// in X of 200 independent draws, X ~ Binomial(200, 0.683) when the interval is calibrated: mean
// 136.6, sd sqrt(200 * 0.683 * 0.317) = 6.6. We require 120 <= X <= 152 (fraction 0.60–0.76,
// -2.5 and +2.4 sd): a calibrated interval fails this with probability ~1.5 %; one whose true
// coverage is 0.55 or 0.80 passes with probability < 1 %. Seeds are fixed, so a run is repeatable.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "fragsim/analysis/fits.hpp"

using namespace fragsim;
using namespace fragsim::analysis;

namespace {

constexpr int kDraws = 200;
constexpr double kCoverLo = 0.60, kCoverHi = 0.76;

/// Truncated power law m^-tau on [a, b] (b may be inf for tau > 1), by inversion.
double power_law(Rng& rng, double tau, double a, double b) {
  const double u = rng.uniform();
  const double e = 1.0 - tau;
  if (std::isinf(b)) return a * std::pow(1.0 - u, 1.0 / e);
  return std::pow(std::pow(a, e) + u * (std::pow(b, e) - std::pow(a, e)), 1.0 / e);
}
/// m^-tau exp(-m/m_o) on [a, inf): the power law above a, accepted with exp(-(m-a)/m_o).
double power_law_cutoff(Rng& rng, double tau, double m_o, double a) {
  for (;;) {
    const double m = power_law(rng, tau, a, INFINITY);
    if (rng.uniform() < std::exp(-(m - a) / m_o)) return m;
  }
}
double weibull(Rng& rng, double scale, double shape) { return WeibullDistribution{scale, shape}.sample(rng); }

BinnedCounts bin(const std::vector<double>& m, const std::vector<double>& edges) {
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
  [[nodiscard]] double fraction() const { return static_cast<double>(covered) / n; }
  [[nodiscard]] double mean() const { return sum / n; }
  [[nodiscard]] double sd() const { return std::sqrt(std::max(sum2 / n - mean() * mean(), 0.0)); }
  /// |mean - truth| within 3 standard errors of the mean estimate (a 3-sigma test of bias).
  [[nodiscard]] bool unbiased(double truth) const { return std::abs(mean() - truth) <= 3.0 * sd() / std::sqrt(n); }
};

void report(const char* what, const Coverage& c, double truth) {
  std::printf("  %-34s coverage %.3f (%d/%d), mean %.5g (truth %.5g), sd %.3g\n", what, c.fraction(), c.covered, c.n,
              c.mean(), truth, c.sd());
}

}  // namespace

TEST(PowerLawMle, ClosedFormIsTheValidationFormula) {
  Rng rng(1);
  std::vector<double> m;
  for (int k = 0; k < 1000; ++k) m.push_back(power_law(rng, 2.5, 1e-3, INFINITY));
  double s = 0.0;
  for (double x : m) s += std::log(x / 1e-3);
  const FitResult f = power_law_mle(m, 1e-3, INFINITY, 20);
  ASSERT_EQ(f.status, FitStatus::ok);
  const double tau = 1.0 + 1000.0 / s;  // VALIDATION.md §Statistics
  EXPECT_DOUBLE_EQ(f.param("tau").value, tau);
  EXPECT_DOUBLE_EQ(f.param("tau").se, (tau - 1.0) / std::sqrt(1000.0));
  // The truncated likelihood tends to it as the upper end goes away (ln(1e30/1e-3) = 76, the
  // truncation correction ~ (hi/lo)^(1-tau) ~ 1e-50).
  const FitResult t = power_law_mle(m, 1e-3, 1e30, 20);
  ASSERT_EQ(t.status, FitStatus::ok);
  EXPECT_NEAR(t.param("tau").value, tau, 1e-9);
  EXPECT_NEAR(t.param("tau").se, (tau - 1.0) / std::sqrt(1000.0), 1e-9);
}

TEST(PowerLawMle, TruncatedLikelihoodCoversTheTruth) {
  // tau = 1.7 on [1e-3, 0.1] (two decades, as an intermediate range), n = 400.
  const double tau = 1.7, a = 1e-3, b = 0.1;
  Rng rng(2);
  Coverage trunc, naive;
  for (int d = 0; d < kDraws; ++d) {
    std::vector<double> m;
    for (int k = 0; k < 400; ++k) m.push_back(power_law(rng, tau, a, b));
    const FitResult f = power_law_mle(m, a, b, 20);
    ASSERT_EQ(f.status, FitStatus::ok);
    const Estimate& e = f.param("tau");
    trunc.add(e.value, e.value - e.se, e.value + e.se, tau);
    const Estimate& g = power_law_mle(m, a, INFINITY, 20).param("tau");
    naive.add(g.value, g.value - g.se, g.value + g.se, tau);
  }
  report("MLE truncated tau (Fisher se)", trunc, tau);
  report("MLE ignoring the cut-off", naive, tau);
  EXPECT_GE(trunc.fraction(), kCoverLo);
  EXPECT_LE(trunc.fraction(), kCoverHi);
  EXPECT_TRUE(trunc.unbiased(tau));
  // Ignoring the upper cut-off biases tau upwards (the sample lacks the large masses): by far
  // more than the estimates' spread.
  EXPECT_GT(naive.mean() - tau, 3.0 * naive.sd());
}

TEST(PowerLawBinned, RecoversTauWithCalibratedErrors) {
  // tau = 2 on [1e-4, 1] (bin edges at 10^(j/5) match the range), N = 3000, every bin fitted
  // (the upper ones mostly empty: the Poisson likelihood takes them as they are).
  const double tau = 2.0;
  const std::vector<double> edges = log_bin_edges(1e-4, 1.0, 5);
  ASSERT_EQ(edges.size(), 21u);
  Rng rng(3);
  Coverage binned, mle;
  for (int d = 0; d < kDraws; ++d) {
    std::vector<double> m;
    for (int k = 0; k < 3000; ++k) m.push_back(power_law(rng, tau, 1e-4, 1.0));
    const FitResult f = fit_power_law_binned(bin(m, edges), 1e-4, 1.0, 20, 1.5, 500);
    ASSERT_EQ(f.status, FitStatus::ok) << f.note;
    EXPECT_EQ(f.n_points, 20);
    const Estimate& e = f.param("tau");
    binned.add(e.value, e.value - e.se, e.value + e.se, tau);
    const Estimate& g = power_law_mle(m, 1e-4, 1.0, 20).param("tau");
    mle.add(g.value, g.value - g.se, g.value + g.se, tau);
  }
  report("binned tau (Fisher se)", binned, tau);
  report("MLE tau on the same samples", mle, tau);
  EXPECT_GE(binned.fraction(), kCoverLo);
  EXPECT_LE(binned.fraction(), kCoverHi);
  EXPECT_TRUE(binned.unbiased(tau));
  EXPECT_GE(mle.fraction(), kCoverLo);
  EXPECT_LE(mle.fraction(), kCoverHi);
  // Binning loses little information here: the binned spread within 20 % of the MLE's (with
  // 200 draws a standard deviation is known to ~5 %).
  EXPECT_LT(binned.sd(), 1.2 * mle.sd());
}

TEST(PowerLawBinned, RefusesTooLittleData) {
  const std::vector<double> edges = log_bin_edges(1e-3, 1.0, 5);
  const FitResult f = fit_power_law_binned(bin({0.01, 0.02, 0.5}, edges), 1e-3, 0.1, 20, 1.5, 500);
  EXPECT_EQ(f.status, FitStatus::insufficient_data);
  EXPECT_FALSE(f.has_values());
  EXPECT_FALSE(f.note.empty());
  EXPECT_EQ(power_law_mle(std::vector<double>{0.01, 0.02}, 1e-3, 0.1, 20).status, FitStatus::insufficient_data);
}

TEST(Q3Weibull, BootstrapOverRealizationsCoversTheTruth) {
  // 20 realizations of 25 fragments each, sizes Weibull(s_c = 0.3, k_s = 2.5), unit weights
  // (q3_curve's weights are what it accumulates: with weights 1 Q3 is the plain ECDF).
  const double sc = 0.3, ks = 2.5;
  const int R = 20, n = 25, B = 100;
  Rng rng(4);
  Coverage boot_sc, boot_ks, cov_sc, cov_ks;
  for (int d = 0; d < kDraws; ++d) {
    std::vector<std::vector<double>> s(R), w(R);
    for (int r = 0; r < R; ++r)
      for (int k = 0; k < n; ++k) {
        s[r].push_back(weibull(rng, sc, ks));
        w[r].push_back(1.0);
      }
    FitResult f = fit_q3_weibull(q3_curve(s, w), 1.0, 500);
    ASSERT_EQ(f.status, FitStatus::ok) << f.note;
    FitResult* targets[] = {&f};
    bootstrap_fits(targets, R, B, rng, 0.6827, [&](std::span<const std::size_t> pick) {
      std::vector<std::vector<double>> ps, pw;
      for (std::size_t i : pick) {
        ps.push_back(s[i]);
        pw.push_back(w[i]);
      }
      return std::vector<FitResult>{fit_q3_weibull(q3_curve(ps, pw), f.param("k_s").value, 500)};
    });
    EXPECT_EQ(f.boot_resamples, B);
    ASSERT_GE(f.boot_valid, B - 1);
    const Estimate &a = f.param("s_c"), &b = f.param("k_s");
    ASSERT_TRUE(a.bootstrapped);
    boot_sc.add(a.value, a.boot_lo, a.boot_hi, sc);
    boot_ks.add(b.value, b.boot_lo, b.boot_hi, ks);
    cov_sc.add(a.value, a.value - a.se, a.value + a.se, sc);
    cov_ks.add(b.value, b.value - b.se, b.value + b.se, ks);
  }
  report("Q3 s_c (bootstrap 68 %)", boot_sc, sc);
  report("Q3 k_s (bootstrap 68 %)", boot_ks, ks);
  report("Q3 s_c (least-squares se, not quoted)", cov_sc, sc);
  report("Q3 k_s (least-squares se, not quoted)", cov_ks, ks);
  EXPECT_GE(boot_sc.fraction(), kCoverLo);
  EXPECT_LE(boot_sc.fraction(), kCoverHi);
  EXPECT_GE(boot_ks.fraction(), kCoverLo);
  EXPECT_LE(boot_ks.fraction(), kCoverHi);
  EXPECT_TRUE(boot_sc.unbiased(sc));
  // The least-squares se treats the correlated points of a cumulative curve as independent: it
  // understates the error, which is why the bootstrap is the interval to quote.
  EXPECT_LT(cov_sc.fraction(), kCoverLo);
}

TEST(Q3Weibull, LimitsFlagASphereLeftWhole) {
  // One realization: a fragment of 95 % of the mass plus 50 fragments of about 0.1 %. Q3 rises to
  // 0.05 near s = 0.1 and jumps to 1 at s = 0.983 (mid-step 0.525). A Weibull through the step
  // needs (0.983/s_c)^k = -ln(1 - 0.525) = 0.74, so s_c > 0.983, and through Q3(0.1) ~ 0.025
  // k ln(0.1/s_c) = ln 0.025: about s_c = 1.1, k = 1.5. s_c > 1: out_of_limits.
  std::vector<std::vector<double>> s(1), w(1);
  s[0].push_back(std::cbrt(0.95));
  w[0].push_back(0.95);
  for (int k = 0; k < 50; ++k) {
    s[0].push_back(std::cbrt(0.001 * (1.0 + 0.01 * k)));  // distinct sizes
    w[0].push_back(0.001 * (1.0 + 0.01 * k));
  }
  const FitResult f = fit_q3_weibull(q3_curve(s, w), 1.0, 500);
  EXPECT_EQ(f.status, FitStatus::out_of_limits) << f.note;
  ASSERT_TRUE(f.has_values());
  EXPECT_GT(f.param("s_c").value, 1.0);
  Q3Limits wide;
  wide.s_c_max = 1e3;
  EXPECT_EQ(fit_q3_weibull(q3_curve(s, w), 1.0, 500, wide).status, FitStatus::ok);
}

TEST(Q3Weibull, WeightsAreMassWeights) {
  // Sizes drawn uniformly on (0, 1) with weights proportional to the Weibull density: the
  // weighted Q3 is that Weibull's CDF (importance sampling), so the fit recovers it.
  Rng rng(5);
  const WeibullDistribution target{0.4, 3.0};
  std::vector<std::vector<double>> s(1), w(1);
  for (int k = 0; k < 20000; ++k) {
    const double x = rng.uniform();
    const double z = std::pow(x / 0.4, 3.0);
    s[0].push_back(x);
    w[0].push_back(3.0 / 0.4 * std::pow(x / 0.4, 2.0) * std::exp(-z));
  }
  const FitResult f = fit_q3_weibull(q3_curve(s, w), 1.0, 500);
  ASSERT_EQ(f.status, FitStatus::ok);
  // Importance weights are noisy (effective sample ~ 20000 / E[w^2]/E[w]^2 ~ 8000): the scale to
  // a few 0.1 %, the shape to ~2 %; we allow 3x that.
  EXPECT_NEAR(f.param("s_c").value, target.scale, 0.01 * target.scale);
  EXPECT_NEAR(f.param("k_s").value, target.shape, 0.06 * target.shape);
}

TEST(Combined, RecoversParametersWithCalibratedErrors) {
  // SPEC §5.10 law: 70 % of N = 4000 fragments from m^-1.6 exp(-m/0.02) above 1e-3, 30 % from a
  // Weibull density (m_l = 0.3, k_l = 3); fitted on the bins of [1e-3, 1], 5 per decade. (The
  // Weibull mass below 1e-3 is 4e-8 and above 1 is e^-37: the model is exact on the range.)
  const double tau = 1.6, mo = 0.02, ml = 0.3, kl = 3.0, w = 0.3;
  const std::vector<double> edges = log_bin_edges(1e-3, 1.0, 5);
  Rng rng(6);
  Coverage c_tau, c_mo, c_ml, c_kl, c_w;
  int ok = 0;
  for (int d = 0; d < kDraws; ++d) {
    std::vector<double> m;
    for (int k = 0; k < 4000; ++k) m.push_back(rng.uniform() < w ? weibull(rng, ml, kl) : power_law_cutoff(rng, tau, mo, 1e-3));
    const FitResult f = fit_combined(bin(m, edges), 1e-3, 20, CombinedStart{}, CombinedLimits{}, 500);
    if (f.status != FitStatus::ok) continue;
    ++ok;
    const auto add = [&](Coverage& c, const char* name, double truth) {
      const Estimate& e = f.param(name);
      c.add(e.value, e.value - e.se, e.value + e.se, truth);
    };
    add(c_tau, "tau", tau);
    add(c_mo, "m_o", mo);
    add(c_ml, "m_l", ml);
    add(c_kl, "k_l", kl);
    // w's truth is the expected fraction: the draw's own fraction has a binomial spread that a
    // Poisson fit does not know about, so w is only checked for bias below.
    add(c_w, "weibull_weight", w);
  }
  std::printf("  combined fits ok: %d of %d\n", ok, kDraws);
  report("combined tau (Fisher se)", c_tau, tau);
  report("combined m_o (Fisher se)", c_mo, mo);
  report("combined m_l (Fisher se)", c_ml, ml);
  report("combined k_l (Fisher se)", c_kl, kl);
  report("combined weibull_weight", c_w, w);
  // The fit must succeed from the default start (params/analysis.toml values) nearly always:
  // at most 2 % failures.
  EXPECT_GE(ok, kDraws * 98 / 100);
  for (const Coverage* c : {&c_tau, &c_mo, &c_ml, &c_kl}) {
    EXPECT_GE(c->fraction(), kCoverLo);
    EXPECT_LE(c->fraction(), kCoverHi);
  }
  EXPECT_TRUE(c_tau.unbiased(tau));
  EXPECT_TRUE(c_ml.unbiased(ml));
  EXPECT_TRUE(c_w.unbiased(w));
}

TEST(Combined, LimitsAndInsufficientData) {
  const std::vector<double> edges = log_bin_edges(1e-3, 1.0, 5);
  EXPECT_EQ(fit_combined(bin({0.01, 0.2, 0.3}, edges), 1e-3, 20, {}, {}, 500).status, FitStatus::insufficient_data);
  // The mixture of the test above, once: ok with the default limits (k_l near 3), out_of_limits
  // with k_l limited to [10, 30], the values kept.
  Rng rng(7);
  std::vector<double> m;
  for (int k = 0; k < 4000; ++k) m.push_back(rng.uniform() < 0.3 ? weibull(rng, 0.3, 3.0) : power_law_cutoff(rng, 1.6, 0.02, 1e-3));
  const FitResult f = fit_combined(bin(m, edges), 1e-3, 20, {}, {}, 500);
  ASSERT_EQ(f.status, FitStatus::ok) << f.note;
  CombinedLimits lim;
  lim.k_l_min = 10.0;
  const FitResult g = fit_combined(bin(m, edges), 1e-3, 20, {}, lim, 500);
  EXPECT_EQ(g.status, FitStatus::out_of_limits);
  ASSERT_TRUE(g.has_values());
  EXPECT_EQ(g.param("k_l").value, f.param("k_l").value);  // the same fit, only judged differently
}

TEST(Statistics, BinsHistogramAndQ3) {
  const auto e = log_bin_edges(1e-3, 1.0, 5);
  ASSERT_EQ(e.size(), 16u);
  EXPECT_DOUBLE_EQ(e.front(), 1e-3);
  EXPECT_DOUBLE_EQ(e.back(), 1.0);
  for (std::size_t k = 1; k < e.size(); ++k) EXPECT_NEAR(e[k] / e[k - 1], std::pow(10.0, 0.2), 1e-12);
  const auto e2 = log_bin_edges(0.0042, 0.5, 5);
  EXPECT_LE(e2.front(), 0.0042);
  EXPECT_GE(e2.back(), 0.5);
  EXPECT_EQ(bin_index(e, 1.0), 14);  // the last bin is closed
  EXPECT_EQ(bin_index(e, 1e-3), 0);
  EXPECT_EQ(bin_index(e, 2.0), -1);
  const MassHistogram h = mass_histogram({{0.5, 0.3, 0.1, 0.1}, {1.0}}, e);
  EXPECT_EQ(h.n_fragments, 5);
  double integral = 0.0;
  for (std::size_t k = 0; k + 1 < e.size(); ++k) integral += h.density[k] * (e[k + 1] - e[k]);
  EXPECT_NEAR(integral, 1.0, 1e-12);  // a probability density
  const Q3Curve q = q3_curve({{0.5, 0.2}, {0.5, 0.9}}, {{1.0, 1.0}, {1.0, 1.0}});
  EXPECT_EQ(q.size, (std::vector<double>{0.2, 0.5, 0.9}));
  EXPECT_EQ(q.q3, (std::vector<double>{0.25, 0.75, 1.0}));
  EXPECT_EQ(q.mid, (std::vector<double>{0.125, 0.5, 0.875}));
}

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

namespace {
/// An impact of N = 1000 spheres whose fragments have these masses (fractions; the rest, if any,
/// as singletons of 1/N).
ImpactFragments impact(double speed, std::uint64_t seed, std::vector<double> masses) {
  ImpactFragments f;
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
}  // namespace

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
