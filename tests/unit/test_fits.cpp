// Fits of the fragment statistics (SPEC §5.9–5.10) on synthetic samples with known parameters and
// the coverage of their intervals over repeated draws (fit_samples.hpp): the power law (MLE and
// binned), Q3 Weibull, the combined law, the two-part fit, and the binning they share.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "fit_samples.hpp"
#include "fragsim/analysis/fits.hpp"

using namespace fragsim;
using namespace fragsim::analysis;
using namespace fit_test;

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
    trunc.add(e, tau);
    const Estimate& g = power_law_mle(m, a, INFINITY, 20).param("tau");
    naive.add(g, tau);
  }
  report("MLE truncated tau (Fisher se)", trunc, tau);
  report("MLE ignoring the cut-off", naive, tau);
  EXPECT_TRUE(Calibrated(trunc));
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
    binned.add(e, tau);
    const Estimate& g = power_law_mle(m, 1e-4, 1.0, 20).param("tau");
    mle.add(g, tau);
  }
  report("binned tau (Fisher se)", binned, tau);
  report("MLE tau on the same samples", mle, tau);
  EXPECT_TRUE(Calibrated(binned));
  EXPECT_TRUE(binned.unbiased(tau));
  EXPECT_TRUE(Calibrated(mle));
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
    cov_sc.add(a, sc);
    cov_ks.add(b, ks);
  }
  report("Q3 s_c (bootstrap 68 %)", boot_sc, sc);
  report("Q3 k_s (bootstrap 68 %)", boot_ks, ks);
  report("Q3 s_c (least-squares se, not quoted)", cov_sc, sc);
  report("Q3 k_s (least-squares se, not quoted)", cov_ks, ks);
  EXPECT_TRUE(Calibrated(boot_sc));
  EXPECT_TRUE(Calibrated(boot_ks));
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

namespace {

/// A fitted parameter followed over the draws: its +-1 Fisher se interval's coverage of the truth,
/// and which of the calibration checks it must pass.
struct Tracked {
  const char* name;
  double truth;
  const char* label;  // as reported
  bool interval_checked;
  bool bias_checked;
  Coverage coverage{};
};

/// kDraws fits, each to 4000 fragments drawn by `draw`; adds every successful fit's estimates of
/// the tracked parameters to their coverage, reports them and returns the successful fits' count.
template <class Draw, class Fit>
int track_fits(const char* what, Rng& rng, Draw draw, Fit fit, std::vector<Tracked>& tracked) {
  int ok = 0;
  for (int d = 0; d < kDraws; ++d) {
    std::vector<double> m;
    for (int k = 0; k < 4000; ++k) m.push_back(draw(rng));
    const FitResult f = fit(m);
    if (f.status != FitStatus::ok) continue;
    ++ok;
    for (Tracked& p : tracked) {
      const Estimate& e = f.param(p.name);
      p.coverage.add(e, p.truth);
    }
  }
  std::printf("  %s fits ok: %d of %d\n", what, ok, kDraws);
  for (const Tracked& p : tracked) report(p.label, p.coverage, p.truth);
  return ok;
}

/// At most 2 % of the fits fail; the checked intervals cover the truth in [kCoverLo, kCoverHi] of
/// the draws; the checked estimates are unbiased.
void expect_calibrated(int ok, const std::vector<Tracked>& tracked) {
  EXPECT_GE(ok, kDraws * 98 / 100);
  for (const Tracked& p : tracked) {
    if (p.interval_checked) {
      EXPECT_TRUE(Calibrated(p.coverage)) << p.name;
    }
    if (p.bias_checked) {
      EXPECT_TRUE(p.coverage.unbiased(p.truth)) << p.name;
    }
  }
}

}  // namespace

TEST(Combined, RecoversParametersWithCalibratedErrors) {
  // SPEC §5.10 law: 70 % of N = 4000 fragments from m^-1.6 exp(-m/0.02) above 1e-3, 30 % from a
  // Weibull density (m_l = 0.3, k_l = 3); fitted on the bins of [1e-3, 1], 5 per decade. (The
  // Weibull mass below 1e-3 is 4e-8 and above 1 is e^-37: the model is exact on the range.)
  const double tau = 1.6, mo = 0.02, ml = 0.3, kl = 3.0, w = 0.3;
  const std::vector<double> edges = log_bin_edges(1e-3, 1.0, 5);
  Rng rng(6);
  // w's truth is the expected fraction: the draw's own fraction has a binomial spread that a
  // Poisson fit does not know about, so w is only checked for bias.
  std::vector<Tracked> tracked = {{"tau", tau, "combined tau (Fisher se)", true, true},
                                  {"m_o", mo, "combined m_o (Fisher se)", true, false},
                                  {"m_l", ml, "combined m_l (Fisher se)", true, true},
                                  {"k_l", kl, "combined k_l (Fisher se)", true, false},
                                  {"weibull_weight", w, "combined weibull_weight", false, true}};
  const int ok = track_fits(
      "combined", rng,
      [&](Rng& r) { return r.uniform() < w ? weibull(r, ml, kl) : power_law_cutoff(r, tau, mo, 1e-3); },
      [&](const std::vector<double>& m) {
        return fit_combined(bin(m, edges), 1e-3, 20, CombinedStart{}, CombinedLimits{}, 500);
      },
      tracked);
  // The fit must succeed from the default start (params/analysis.toml values) nearly always.
  expect_calibrated(ok, tracked);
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
  std::vector<Tracked> tracked = {{"tau", kTau, "two-part tau (Fisher se)", true, true},
                                  {"m_o", kMo, "two-part m_o (Fisher se)", true, false},
                                  {"m_l", kMl, "two-part m_l (Fisher se)", true, true},
                                  {"k_l", kKl, "two-part k_l (Fisher se)", true, false}};
  const int ok = track_fits(
      "two-part", rng, [&](Rng& r) { return two_part_sample(r, es); },
      [&](const std::vector<double>& m) {
        return fit_two_part(bin(m, edges), 1e-3, 1.0 / 40.0, 20, 10, CombinedStart{}, CombinedLimits{}, 500);
      },
      tracked);
  expect_calibrated(ok, tracked);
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
