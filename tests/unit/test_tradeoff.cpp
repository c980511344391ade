// The speed-accuracy map's measures (analysis/tradeoff) on synthetic data with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "fragsim/analysis/tradeoff.hpp"

using namespace fragsim::analysis;

namespace {
/// A pulse F(t) = sin(pi t / T) on [0, T] sampled every dt, plus an error c h^2 (a method of
/// order 2 at step h); the centre of mass and energy alike.
ElasticRun synthetic_run(double h, double c, double dt = 1e-3, double T = 1.0) {
  ElasticRun r;
  for (double t = 0.0; t <= T + 1e-12; t += dt) {
    const double f = std::sin(std::numbers::pi * t / T) * (1.0 + c * h * h);
    r.time_s.push_back(t);
    r.plate_force_N.push_back(f);
    r.center_of_mass_z_m.push_back(-t + c * h * h * t);
    r.elastic_J.push_back(f * f);
  }
  r.peak_elastic_J = 1.0 + 2.0 * c * h * h;  // (1 + c h^2)^2 to first order: exactly extrapolable below
  r.contact_time_s = T * (1.0 + c * h * h);
  r.diameter_m = 1.0;
  return r;
}
}  // namespace

TEST(Tradeoff, InterpolatesLinearlyAndRefusesOutside) {
  const std::vector<double> t = {0.0, 1.0, 3.0}, y = {0.0, 2.0, 6.0};
  EXPECT_DOUBLE_EQ(interpolate(t, y, 0.5), 1.0);
  EXPECT_DOUBLE_EQ(interpolate(t, y, 2.0), 4.0);
  EXPECT_DOUBLE_EQ(interpolate(t, y, 3.0), 6.0);
  EXPECT_TRUE(std::isnan(interpolate(t, y, 3.5)));
  EXPECT_TRUE(std::isnan(interpolate(t, y, -0.1)));
}

TEST(Tradeoff, RichardsonRemovesTheLeadingErrorExactly) {
  // f(h) = 3 + 5 h^2: two steps give 3 exactly; an order-4 term is reduced, not removed.
  const auto f = [](double h) { return 3.0 + 5.0 * h * h; };
  EXPECT_NEAR(richardson(f(0.1), f(0.05), 2), 3.0, 1e-14);
  const auto g = [](double h) { return 3.0 + 5.0 * h * h + 7.0 * std::pow(h, 4); };
  const double left = richardson(g(0.1), g(0.05), 2) - 3.0;
  EXPECT_NEAR(left, -7.0 * 4.0 * std::pow(0.05, 4), 1e-14);  // (16 g4 h^4/16 ... ) = -4 * 7 * (h/2)^4
}

TEST(Tradeoff, ElasticErrorsOfAnOrderTwoMethodAgainstItsExtrapolation) {
  const double c = 0.5;
  const ElasticReference ref = richardson_reference(synthetic_run(0.2, c), synthetic_run(0.1, c), 2);
  // The synthetic error is exactly c h^2: the extrapolation is the exact pulse, its floor the fine run's.
  EXPECT_NEAR(ref.floor_force_rms, c * 0.01, 1e-12);
  EXPECT_NEAR(ref.floor_contact_time, c * 0.01, 1e-12);
  EXPECT_NEAR(ref.run.contact_time_s, 1.0, 1e-12);
  const ElasticErrors e = elastic_errors(synthetic_run(0.4, c), ref.run);
  EXPECT_NEAR(e.force_rms, c * 0.16, 1e-12);
  EXPECT_NEAR(e.contact_time, c * 0.16, 1e-12);
  EXPECT_NEAR(e.com_max_D, c * 0.16 * 1.0, 1e-9);  // max over t of c h^2 t at t = 1
  EXPECT_NEAR(e.peak_elastic, 2.0 * c * 0.16, 1e-12);
  // Error ratio between steps 0.4 and 0.2 is 4: the measured order is 2.
  const ElasticErrors e2 = elastic_errors(synthetic_run(0.2, c), ref.run);
  EXPECT_NEAR(e.force_rms / e2.force_rms, 4.0, 1e-9);
}

TEST(Tradeoff, ErrorsOnCoarserSamplesUseTheInterpolatedReference) {
  const ElasticReference ref = richardson_reference(synthetic_run(0.2, 0.0), synthetic_run(0.1, 0.0), 2);
  // The exact pulse sampled 10x coarser: only the reference's interpolation error remains,
  // (dt pi / T)^2 / 8 = 1.2e-6 at most for dt = 1e-3.
  const ElasticErrors e = elastic_errors(synthetic_run(0.0, 0.0, 1e-2), ref.run);
  EXPECT_LT(e.force_rms, 1.3e-6);
  EXPECT_EQ(e.contact_time, 0.0);
}

TEST(Tradeoff, MeanStandardErrorAndWelch) {
  const std::vector<double> v = {1.0, 2.0, 3.0, 4.0};
  const MeanSe s = mean_and_se(v);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_NEAR(s.se, std::sqrt((2.25 + 0.25 + 0.25 + 2.25) / 3.0 / 4.0), 1e-15);
  EXPECT_NEAR(difference_in_se({1.0, 0.3, 4}, {0.0, 0.4, 4}), 2.0, 1e-15);
  EXPECT_EQ(difference_in_se({1.0, 0.0, 4}, {1.0, 0.0, 4}), 0.0);
  EXPECT_TRUE(std::isinf(difference_in_se({1.0, 0.0, 4}, {0.5, 0.0, 4})));
}

TEST(Tradeoff, MassHistogramBinsByDecadeFraction) {
  // 2 bins per decade from m_min = 0.01: [0.01, 0.0316), [0.0316, 0.1), [0.1, 0.316), [0.316, 1]
  const std::vector<double> m = {0.005, 0.01, 0.02, 0.05, 0.5, 1.0};
  const std::vector<double> h = mass_histogram(m, 0.01, 2);
  ASSERT_EQ(h.size(), 5u);  // the last bin holds m = 1 alone
  EXPECT_EQ(h[0], 2.0);     // 0.01 and 0.02 (0.005 is below m_min)
  EXPECT_EQ(h[1], 1.0);
  EXPECT_EQ(h[2], 0.0);
  EXPECT_EQ(h[3], 1.0);
  EXPECT_EQ(h[4], 1.0);
}

TEST(Tradeoff, EnsemblesOfOneSettingDoNotDifferAndShiftedOnesDo) {
  std::vector<EnsembleMember> a, b, shifted;
  for (int r = 0; r < 8; ++r) {
    const double noise = 0.01 * ((r * 37) % 8 - 3.5);  // a fixed spread, mean 0
    EnsembleMember m{0.5 + noise, 0.3 + noise, 100.0 + 10.0 * noise, 0.1 + noise, {0.5 + noise, 0.2, 0.01, 0.001}};
    a.push_back(m);
    b.push_back(m);
    m.largest += 0.2;  // 0.2 / (sd sqrt(2/8)) standard errors
    shifted.push_back(m);
  }
  const EnsembleComparison same = compare_ensembles(a, b, 1e-3, 3);
  EXPECT_EQ(same.max_abs_z, 0.0);
  EXPECT_EQ(same.histogram_distance, 0.0);
  const EnsembleComparison moved = compare_ensembles(shifted, a, 1e-3, 3);
  const double sd = std::sqrt(8.0) * mean_and_se(std::vector<double>{-0.035, -0.025, -0.015, -0.005, 0.005, 0.015, 0.025, 0.035}).se;
  EXPECT_NEAR(moved.z_largest, 0.2 / (sd * std::sqrt(2.0 / 8.0)), 1e-9);
  EXPECT_EQ(moved.z_broken_fraction, 0.0);
  EXPECT_GT(moved.max_abs_z, 10.0);
  // Counts that differ in a bin where neither ensemble spreads: an infinite distance, not a
  // large stand-in number.
  const std::vector<EnsembleMember> one_fragment(3, EnsembleMember{1.0, 0.0, 1.0, 0.0, {1.0}});
  const std::vector<EnsembleMember> two_halves(3, EnsembleMember{0.5, 0.0, 2.0, 0.0, {0.5, 0.5}});
  EXPECT_TRUE(std::isinf(histogram_distance(one_fragment, two_halves, 1e-3, 3)));
  EXPECT_EQ(histogram_distance(one_fragment, one_fragment, 1e-3, 3), 0.0);
}

TEST(Tradeoff, RealizationCurveAndRealizationsNeeded) {
  std::vector<EnsembleMember> e;
  for (int r = 0; r < 8; ++r) e.push_back({r % 2 ? 0.6 : 0.4, 0.0, 0.0, 0.0, {}});
  const std::vector<RealizationRow> rows = realization_curve(e);
  ASSERT_EQ(rows.size(), 3u);  // 2, 4, 8
  EXPECT_EQ(rows[0].realizations, 2u);
  EXPECT_EQ(rows[2].realizations, 8u);
  EXPECT_NEAR(rows[2].largest.mean, 0.5, 1e-15);
  // Alternating 0.4/0.6: sd = 0.1 sqrt(n/(n-1)), se = sd/sqrt(n).
  EXPECT_NEAR(rows[2].largest.se, 0.1 * std::sqrt(8.0 / 7.0) / std::sqrt(8.0), 1e-15);
  EXPECT_EQ(realizations_for(0.1, 0.01), 100);
  EXPECT_EQ(realizations_for(0.1, 0.5), 2);
}

TEST(Tradeoff, ParetoFrontKeepsOnlyUndominatedPoints) {
  const std::vector<double> cost = {1.0, 2.0, 3.0, 4.0, 2.5}, err = {1.0, 0.5, 0.6, 0.1, 0.5};
  const std::vector<std::size_t> front = pareto_front(cost, err);
  EXPECT_EQ(front, (std::vector<std::size_t>{0, 1, 3}));
}

TEST(Tradeoff, ReleaseTimeInterpolatesTheCrossingWhateverTheSampling) {
  // A triangle pulse: up to 10 N at t = 1, down to 0 at t = 3; 1 % of the peak is crossed at
  // t = 3 - 0.1 * 2 / 10 = 2.98 on the way down, whatever the samples.
  const auto pulse = [](double t) { return t < 1.0 ? 10.0 * t : std::max(0.0, 10.0 * (3.0 - t) / 2.0); };
  for (double dt : {0.1, 0.013, 0.0007}) {
    std::vector<double> t, f;
    for (double x = 0.0; x <= 4.0; x += dt) t.push_back(x), f.push_back(pulse(x));
    // the sampled peak may miss 10 N by up to 5 dt; the crossing of 1 % of it moves by as much / 500
    EXPECT_NEAR(release_time_s(t, f, 0.01), 2.98, 0.1 * dt + 1e-12) << "dt " << dt;
  }
  const std::vector<double> t = {0.0, 1.0}, f = {0.0, 1.0};
  EXPECT_TRUE(std::isnan(release_time_s(t, f, 0.01)));  // never released
}
