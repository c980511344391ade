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

// ---- the study's definitions (issue 15) -----------------------------------------------------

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

namespace {
/// The two-part law of the tests: below e_s (the bin edge nearest 1/40) m^-1.6 exp(-m/0.01)
/// from 1e-3, above it the Weibull density (m_l = 0.3, k_l = 3); 70 % of N fragments below.
constexpr double kTau = 1.6, kMo = 0.01, kMl = 0.3, kKl = 3.0, kSmallFraction = 0.7;
double two_part_sample(Rng& rng, double es) {
  if (rng.uniform() < kSmallFraction) {
    for (;;) {
      const double m = power_law_cutoff(rng, kTau, kMo, 1e-3);
      if (m < es) return m;
    }
  }
  for (;;) {
    const double m = weibull(rng, kMl, kKl);
    if (m >= es && m <= 1.0) return m;
  }
}
}  // namespace

TEST(TwoPart, SplitsAtTheNearestBinEdgeAndRecoversExactData) {
  const std::vector<double> edges = log_bin_edges(1e-3, 1.0, 5);
  const double es = split_edge(edges, 1.0 / 40.0);
  EXPECT_NEAR(es, std::pow(10.0, -1.6), 1e-15);
  EXPECT_EQ(split_edge(edges, 0.03), es);
  EXPECT_NEAR(split_edge(edges, 0.035), std::pow(10.0, -1.4), 1e-15);
  // Expected counts of the two-part law for N = 1e10 (rounded to integers: relative 1e-10), on
  // 20 bins per decade (the fit's 4-point Gauss–Legendre integral over a bin is then exact to
  // ~1e-7 in the Weibull tail, against ~1 % over 5-per-decade bins there), so the fit must
  // return the law's parameters to ~1e-5.
  const std::vector<double> fine = log_bin_edges(1e-3, 1.0, 20);
  ASSERT_EQ(split_edge(fine, 1.0 / 40.0), es);
  const double N = 1e10, A_norm = [&] {  // normalisations: 70 % of N below e_s, 30 % above
    double small = 0.0;
    for (int q = 0; q < 200000; ++q) {  // integral of m^-tau exp(-m/m_o) on [1e-3, e_s], midpoint in ln m
      const double lm = std::log(1e-3) + (q + 0.5) * std::log(es / 1e-3) / 200000;
      const double m = std::exp(lm);
      small += std::pow(m, -kTau) * std::exp(-m / kMo) * m * std::log(es / 1e-3) / 200000;
    }
    return kSmallFraction / small;
  }();
  const double W_in = std::exp(-std::pow(es / kMl, kKl)) - std::exp(-std::pow(1.0 / kMl, kKl));
  const double w = (1.0 - kSmallFraction) / W_in;
  BinnedCounts counts{fine, std::vector<std::int64_t>(fine.size() - 1, 0), static_cast<std::int64_t>(N)};
  for (std::size_t k = 0; k + 1 < fine.size(); ++k) {
    double mu = 0.0;
    const double a = fine[k], b = fine[k + 1];
    if (b <= es * (1 + 1e-12)) {
      for (int q = 0; q < 20000; ++q) {
        const double lm = std::log(a) + (q + 0.5) * std::log(b / a) / 20000;
        const double m = std::exp(lm);
        mu += A_norm * std::pow(m, -kTau) * std::exp(-m / kMo) * m * std::log(b / a) / 20000;
      }
    } else {
      mu = w * (std::exp(-std::pow(a / kMl, kKl)) - std::exp(-std::pow(b / kMl, kKl)));
    }
    counts.counts[k] = std::llround(N * mu);
  }
  const FitResult f = fit_two_part(counts, 1e-3, 1.0 / 40.0, 20, 10, CombinedStart{}, CombinedLimits{}, 500);
  ASSERT_EQ(f.status, FitStatus::ok) << f.note;
  EXPECT_EQ(f.range_split, es);
  EXPECT_NEAR(f.param("tau").value, kTau, 1e-5);
  EXPECT_NEAR(f.param("m_o").value / kMo, 1.0, 1e-5);
  EXPECT_NEAR(f.param("m_l").value / kMl, 1.0, 1e-5);
  EXPECT_NEAR(f.param("k_l").value / kKl, 1.0, 1e-5);
  EXPECT_NEAR(f.param("weibull_weight").value / w, 1.0, 1e-5);
  EXPECT_NEAR(f.param("amplitude").value / A_norm, 1.0, 1e-5);
  EXPECT_EQ(f.dof, f.n_points - 6);
  // The density is the cut-off power law below e_s and the Weibull density above.
  EXPECT_NEAR(two_part_density(f, 0.005) / (A_norm * std::pow(0.005, -kTau) * std::exp(-0.5)), 1.0, 1e-4);
  const double m = 0.2;
  EXPECT_NEAR(two_part_density(f, m) / (w * kKl / kMl * std::pow(m / kMl, kKl - 1) * std::exp(-std::pow(m / kMl, kKl))),
              1.0, 1e-4);
}

TEST(TwoPart, RecoversParametersWithCalibratedErrors) {
  // N = 4000 fragments of the two-part law per draw, 200 draws: the Fisher se of tau, m_o, m_l
  // and k_l cover the truth in 60–76 % of the draws (the test's header) and tau, m_l are unbiased.
  const std::vector<double> edges = log_bin_edges(1e-3, 1.0, 5);
  const double es = split_edge(edges, 1.0 / 40.0);
  Rng rng(17);
  Coverage c_tau, c_mo, c_ml, c_kl;
  int ok = 0;
  for (int d = 0; d < kDraws; ++d) {
    std::vector<double> m;
    for (int k = 0; k < 4000; ++k) m.push_back(two_part_sample(rng, es));
    const FitResult f = fit_two_part(bin(m, edges), 1e-3, 1.0 / 40.0, 20, 10, CombinedStart{}, CombinedLimits{}, 500);
    if (f.status != FitStatus::ok) continue;
    ++ok;
    const auto add = [&](Coverage& c, const char* name, double truth) {
      const Estimate& e = f.param(name);
      c.add(e.value, e.value - e.se, e.value + e.se, truth);
    };
    add(c_tau, "tau", kTau);
    add(c_mo, "m_o", kMo);
    add(c_ml, "m_l", kMl);
    add(c_kl, "k_l", kKl);
  }
  std::printf("  two-part fits ok: %d of %d\n", ok, kDraws);
  report("two-part tau (Fisher se)", c_tau, kTau);
  report("two-part m_o (Fisher se)", c_mo, kMo);
  report("two-part m_l (Fisher se)", c_ml, kMl);
  report("two-part k_l (Fisher se)", c_kl, kKl);
  EXPECT_GE(ok, kDraws * 98 / 100);
  for (const Coverage* c : {&c_tau, &c_mo, &c_ml, &c_kl}) {
    EXPECT_GE(c->fraction(), kCoverLo);
    EXPECT_LE(c->fraction(), kCoverHi);
  }
  EXPECT_TRUE(c_tau.unbiased(kTau));
  EXPECT_TRUE(c_ml.unbiased(kMl));
}

TEST(TwoPart, RefusesTooFewLargeFragmentsAndJudgesLimits) {
  const std::vector<double> edges = log_bin_edges(1e-3, 1.0, 5);
  const double es = split_edge(edges, 1.0 / 40.0);
  Rng rng(18);
  std::vector<double> m;
  for (int k = 0; k < 4000; ++k) m.push_back(two_part_sample(rng, es));
  const FitResult f = fit_two_part(bin(m, edges), 1e-3, 1.0 / 40.0, 20, 10, {}, {}, 500);
  ASSERT_EQ(f.status, FitStatus::ok) << f.note;
  // The same data judged with k_l limited to [10, 30]: out_of_limits, the values kept.
  CombinedLimits lim;
  lim.k_l_min = 10.0;
  const FitResult g = fit_two_part(bin(m, edges), 1e-3, 1.0 / 40.0, 20, 10, {}, lim, 500);
  EXPECT_EQ(g.status, FitStatus::out_of_limits);
  EXPECT_EQ(g.param("k_l").value, f.param("k_l").value);
  // Only small fragments: the part above the split refused, named in the note.
  std::vector<double> small;
  for (double x : m)
    if (x < es) small.push_back(x);
  const FitResult h = fit_two_part(bin(small, edges), 1e-3, 1.0 / 40.0, 20, 10, {}, {}, 500);
  EXPECT_EQ(h.status, FitStatus::insufficient_data);
  EXPECT_NE(h.note.find("above the split"), std::string::npos) << h.note;
  EXPECT_FALSE(h.has_values());
}
