// Meridional cracks (SPEC §5.4): g(theta) of broken beams by the angular separation of their
// azimuths about the load axis, and the crack spacing 2 pi / n from the n significant peaks of the
// smoothed azimuthal distribution.
// Error budget: pair counts are exact integers (checked against an O(N^2) count); for uniformly
// scattered azimuths a bin's pair count has variance C(N,2) p (1-p) exactly (p = 1/G), so g's
// null standard error is sqrt((G-1)/C(N,2)) and the bounds below are a few of those. The peak
// threshold (6 null standard errors of the profile) gives a spurious crack in 1.1-1.5 % of uniform
// samples at any N (simulated with 10^4 samples each at N = 100, 300, 3000; 3000 at N = 20 000):
// checked on 1000 of them (Poisson bounds). The synthetic cracks below stand out by
// 9-36 standard errors, so their count does not depend on the seed or on a rotation (which moves
// azimuths across the 1-degree bins of the profile).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "fragsim/analysis/cracks.hpp"
#include "fragsim/engine/weibull.hpp"

using namespace fragsim;
using namespace fragsim::analysis;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

double normal(Rng& rng) {  // Box-Muller
  const double u = 1.0 - rng.uniform(), v = rng.uniform();
  return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * kPi * v);
}

/// A specimen of radius R about a vertical axis at (cx, cy), from z = -R (on the plate) to R, and
/// its broken beams.
struct Scene {
  double R = 8e-3, cx = 1.5e-3, cy = -2.0e-3, plate_z = -R;
  std::vector<double> mass, radius, time;
  std::vector<Vec3> initial, midpoint;

  Scene() {
    // eight equal spheres on a ring, alternately at z = +-(R - r): centre of mass on the axis,
    // R_h = R, height H = 2 R
    const double r = 0.25e-3;
    for (int k = 0; k < 8; ++k) {
      const double a = 2.0 * kPi * k / 8;
      mass.push_back(1e-6);
      radius.push_back(r);
      initial.emplace_back(cx + (R - r) * std::cos(a), cy + (R - r) * std::sin(a), (k % 2 ? -1.0 : 1.0) * (R - r));
    }
  }
  void add_break(double theta, double rho, double z, double t) {
    midpoint.emplace_back(cx + rho * std::cos(theta), cy + rho * std::sin(theta), z);
    time.push_back(t);
  }
  /// `on_planes` breaks on n meridional half-planes at phi + 2 pi k/n (azimuthal scatter sigma),
  /// `background` uniform over the annulus 0.3 R..R, both at least 0.4 R above the plate; and
  /// `crushed` ones to be excluded: half within 0.2 R of the axis (the cone), half at most
  /// 0.25 R above the plate (the contact zone; the exclusion height is 0.15 H = 0.3 R).
  void meridional(Rng& rng, int n, int on_planes, int background, int crushed, double sigma, double phi) {
    for (int j = 0; j < on_planes; ++j) {
      const int k = static_cast<int>(rng.uniform() * n) % n;
      add_break(phi + 2.0 * kPi * k / n + sigma * normal(rng), R * (0.3 + 0.7 * rng.uniform()),
                R * (1.6 * rng.uniform() - 0.6), 1e-5 * rng.uniform());
    }
    for (int j = 0; j < background; ++j)
      add_break(2.0 * kPi * rng.uniform(), R * std::sqrt(0.09 + 0.91 * rng.uniform()), 0.0, 1e-5 * rng.uniform());
    for (int j = 0; j < crushed; ++j) {
      if (j % 2 == 0)
        add_break(2.0 * kPi * rng.uniform(), 0.2 * R * rng.uniform(), R * (1.6 * rng.uniform() - 0.6), 1e-6 * rng.uniform());
      else
        add_break(2.0 * kPi * rng.uniform(), R * (0.3 + 0.7 * rng.uniform()), plate_z + 0.25 * R * rng.uniform(),
                  1e-6 * rng.uniform());
    }
  }
  [[nodiscard]] CrackInput input(double first_contact = 0.0, double contact = 1e-5, double end = 5e-5) const {
    return {{mass, initial, time, midpoint, first_contact, plate_z}, radius, contact, end};
  }
};

std::vector<double> uniform_azimuths(Rng& rng, std::size_t n) {
  std::vector<double> a(n);
  for (double& x : a) x = 2.0 * kPi * rng.uniform() - kPi;
  return a;
}

}  // namespace

TEST(CrackPairs, MatchTheDirectPairCount) {
  Rng rng(11);
  std::vector<double> a;
  for (int k = 0; k < 300; ++k) a.push_back(2.0 * kPi * rng.uniform() - 3.0);  // some outside [0, 2 pi)
  for (int k = 0; k < 200; ++k) a.push_back(1.0 + 0.05 * normal(rng));           // a cluster
  for (int k = 0; k < 5; ++k) a.push_back(a[static_cast<std::size_t>(k)] + 2.0 * kPi);  // coincident (mod 2 pi)
  for (int bins : {1, 7, 36}) {
    std::vector<std::int64_t> direct(static_cast<std::size_t>(bins), 0);
    for (std::size_t i = 0; i < a.size(); ++i)
      for (std::size_t j = i + 1; j < a.size(); ++j) {
        double d = std::fmod(std::abs(a[i] - a[j]), 2.0 * kPi);
        d = std::min(d, 2.0 * kPi - d);
        if (d < 1e-9) d = 0.0;  // the coincident copies
        auto c = static_cast<std::size_t>(std::ceil(d / (kPi / bins)));
        c = c == 0 ? 0 : c - 1;  // bins (e_c, e_c+1], the first one closed
        ++direct[std::min(c, direct.size() - 1)];
      }
    const AngularPairs p = angular_pairs(a, bins);
    EXPECT_EQ(p.pairs, direct) << bins << " bins";
    const auto n = static_cast<std::int64_t>(a.size());
    EXPECT_EQ(std::accumulate(p.pairs.begin(), p.pairs.end(), std::int64_t{0}), n * (n - 1) / 2);
    EXPECT_NEAR(std::accumulate(p.g.begin(), p.g.end(), 0.0) / bins, 1.0, 1e-12) << "mean g is 1";
  }
}

TEST(CrackPairs, UniformAzimuthsGiveOneWithinTheSamplingError) {
  // One sample: every bin within 4 null standard errors, chi^2 per bin near 1.
  Rng rng(2024);
  const AngularPairs p = angular_pairs(uniform_azimuths(rng, 3000), 36);
  double chi2 = 0.0, worst = 0.0;
  for (double g : p.g) {
    const double z = (g - 1.0) / p.null_se;
    chi2 += z * z;
    worst = std::max(worst, std::abs(z));
  }
  EXPECT_NEAR(p.null_se, std::sqrt(35.0 / (3000.0 * 2999.0 / 2.0)), 1e-15);
  EXPECT_LT(worst, 4.0);
  EXPECT_GT(chi2 / 36, 0.4);
  EXPECT_LT(chi2 / 36, 1.8);
  // Over 300 samples of 400 azimuths: the mean of g is 1 and its spread is null_se (the variance
  // C(N,2) p (1-p) of a degenerate U-statistic), to the Monte Carlo error (~4 % on the variance).
  double sum = 0.0, sum_z2 = 0.0;
  std::size_t count = 0;
  for (int s = 0; s < 300; ++s) {
    const AngularPairs q = angular_pairs(uniform_azimuths(rng, 400), 36);
    for (double g : q.g) {
      sum += g;
      sum_z2 += (g - 1.0) * (g - 1.0) / (q.null_se * q.null_se);
      ++count;
    }
  }
  EXPECT_NEAR(sum / count, 1.0, 1e-12);  // exact: every sample's mean is 1
  EXPECT_NEAR(sum_z2 / count, 1.0, 0.1);
}

TEST(CrackSpacing, UniformAzimuthsRarelyShowACrack) {
  // A spurious crack in ~1.4 % of uniform samples, at any N: 1000 samples of 300 and of 3000 give
  // ~14 each (Poisson, 4 sigma: 3..30). The profile's mean is exactly 1, its spread null_se.
  Rng rng(7);
  const CrackConfig c;
  for (std::size_t n : {300, 3000}) {
    int spurious = 0, none = 0, two = 0;
    double z2 = 0.0;
    for (int s = 0; s < 1000; ++s) {
      const std::vector<double> a = uniform_azimuths(rng, n);
      const AzimuthProfile p = azimuth_profile(a, c.peak_smoothing_deg, c.peak_prominence);
      const SpacingEstimate e = crack_spacing(p, static_cast<std::int64_t>(n), c);
      spurious += e.cracks > 0;
      none += e.status == SpacingStatus::no_crack && e.spacing_rad == 0.0;
      two += e.status == SpacingStatus::ok;
      const double mean = std::accumulate(p.density.begin(), p.density.end(), 0.0) / kAzimuthBins;
      ASSERT_NEAR(mean, 1.0, 1e-12);
      z2 += (p.density[static_cast<std::size_t>(s) % kAzimuthBins] - 1.0) * (p.density[static_cast<std::size_t>(s) % kAzimuthBins] - 1.0) /
            (p.null_se * p.null_se);
    }
    EXPECT_GE(spurious, 3) << n;
    EXPECT_LE(spurious, 30) << n;
    EXPECT_LE(two, 3) << n;  // two spurious cracks at once: ~1e-4 each
    EXPECT_EQ(none + spurious, 1000);
    EXPECT_NEAR(z2 / 1000, 1.0, 0.2) << n;  // (1000 values: +-0.09 at 2 sigma)
  }
}

TEST(CrackSpacing, MeridionalPlanesGiveTwoPiOverN) {
  for (int n = 3; n <= 12; ++n) {
    for (double sigma : {3.0 * kDeg, 0.2 * kDeg}) {  // scattered planes, and sharp ones
      Rng rng(100 + n);
      Scene s;
      const double phi = 0.3 + 0.1 * n;
      s.meridional(rng, n, 200 * n, 600, 400, sigma, phi);
      const CrackAnalysis a = analyze_cracks(s.input(), CrackConfig{});
      const SpacingEstimate& e = a.estimate();
      EXPECT_EQ(e.status, SpacingStatus::ok) << n;
      EXPECT_EQ(e.cracks, n) << "n = " << n << ", sigma = " << sigma / kDeg << " deg";
      EXPECT_NEAR(e.spacing_rad, 2.0 * kPi / n, 1e-12) << n;
      // the cracks' azimuths are the planes', to the 1-degree bins and the scatter
      const AzimuthProfile& p = a.profile.back();
      ASSERT_EQ(p.crack_azimuth_rad.size(), static_cast<std::size_t>(n));
      for (double t : p.crack_azimuth_rad) {
        const double k = std::round((t - phi) / (2.0 * kPi / n));
        EXPECT_NEAR(t, phi + k * 2.0 * kPi / n, 2.0 * kDeg) << n;
      }
      for (double pr : p.crack_prominence) EXPECT_GE(pr, 6.0);
      EXPECT_NEAR(a.axis_x_m, s.cx, 1e-15);
      EXPECT_NEAR(a.axis_y_m, s.cy, 1e-15);
      EXPECT_NEAR(a.horizontal_radius_m, s.R, 1e-15);
      EXPECT_NEAR(a.height_m, 2.0 * s.R, 1e-15);
      EXPECT_NEAR(a.exclusion_height_m, 0.3 * s.R, 1e-15);
      // the crushed breaks (within 0.2 R of the axis, or 0.25 R of the plate) are left out, the rest kept
      EXPECT_EQ(a.pairs.back().n, 200 * n + 600) << n;
      EXPECT_EQ(a.n_breaks.back(), 200 * n + 1000);
      // g peaks at the spacing, and is low half-way between planes
      const std::vector<double>& g = a.pairs.back().g;
      const auto bin = [&](double theta) { return std::min<std::size_t>(35, static_cast<std::size_t>(theta / (kPi / 36))); };
      EXPECT_GT(g[bin(2.0 * kPi / n)], 1.2) << n;
      EXPECT_LT(g[bin(kPi / n)], g[bin(2.0 * kPi / n)]) << n;
    }
  }
}

TEST(CrackSpacing, IrregularCracksGiveTheirMeanSpacing) {
  // Three cracks of unequal strength at 35, 160 and 240 degrees (gaps 125, 80, 155): n = 3 and
  // the mean spacing 120 degrees, where the dominant azimuthal Fourier mode would say 2.
  Rng rng(31);
  Scene s;
  const double at[] = {35.0 * kDeg, 160.0 * kDeg, 240.0 * kDeg};
  const int strength[] = {500, 300, 200};
  for (int c = 0; c < 3; ++c)
    for (int j = 0; j < strength[c]; ++j)
      s.add_break(at[c] + 3.0 * kDeg * normal(rng), s.R * (0.3 + 0.7 * rng.uniform()), 0.0, 1e-6);
  s.meridional(rng, 1, 0, 1500, 0, 0.0, 0.0);  // background only
  const CrackAnalysis a = analyze_cracks(s.input(), CrackConfig{});
  EXPECT_EQ(a.estimate().status, SpacingStatus::ok);
  EXPECT_EQ(a.estimate().cracks, 3);
  EXPECT_NEAR(a.estimate().spacing_rad, 120.0 * kDeg, 1e-12);
  const std::vector<double>& found = a.profile.back().crack_azimuth_rad;
  ASSERT_EQ(found.size(), 3u);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(found[static_cast<std::size_t>(c)], at[c], 2.0 * kDeg);
  // one crack alone is no spacing
  Scene one;
  for (int j = 0; j < 300; ++j) one.add_break(at[0] + 3.0 * kDeg * normal(rng), one.R * 0.6, 0.0, 1e-6);
  one.meridional(rng, 1, 0, 1500, 0, 0.0, 0.0);
  const SpacingEstimate e = analyze_cracks(one.input(), CrackConfig{}).estimate();
  EXPECT_EQ(e.status, SpacingStatus::single_crack);
  EXPECT_EQ(e.cracks, 1);
  EXPECT_EQ(e.spacing_rad, 0.0);
}

TEST(CrackSpacing, TooFewBreaksIsUndefined) {
  Scene s;
  const CrackAnalysis none = analyze_cracks(s.input(), CrackConfig{});
  ASSERT_EQ(none.time_s.size(), 5u);  // 0.25, 0.5, 1, 2 contact times, and the end
  for (const AngularPairs& p : none.pairs) {
    EXPECT_EQ(p.n, 0);
    EXPECT_EQ(std::accumulate(p.pairs.begin(), p.pairs.end(), std::int64_t{0}), 0);
    EXPECT_EQ(*std::max_element(p.g.begin(), p.g.end()), 0.0);
    EXPECT_EQ(p.null_se, 0.0);
  }
  EXPECT_EQ(none.estimate().status, SpacingStatus::too_few_breaks);
  EXPECT_EQ(none.estimate().cracks, 0);
  EXPECT_EQ(none.estimate().spacing_rad, 0.0);
  EXPECT_EQ(*std::max_element(none.profile.back().density.begin(), none.profile.back().density.end()), 0.0);

  Rng rng(5);
  s.meridional(rng, 4, 49, 0, 30, 1.0 * kDeg, 0.0);  // 49 kept: one short of min_breaks = 50
  const CrackAnalysis few = analyze_cracks(s.input(), CrackConfig{});
  EXPECT_EQ(few.pairs.back().n, 49);
  EXPECT_EQ(few.estimate().status, SpacingStatus::too_few_breaks);
  EXPECT_EQ(few.estimate().cracks, 0);
  s.meridional(rng, 4, 1, 0, 0, 1.0 * kDeg, 0.0);
  const SpacingEstimate enough = analyze_cracks(s.input(), CrackConfig{}).estimate();
  EXPECT_NE(enough.status, SpacingStatus::too_few_breaks);  // (12 breaks a plane: some may not stand out)
  EXPECT_GE(enough.cracks, 2);
  EXPECT_EQ(angular_pairs(std::vector<double>{1.0}, 10).g, std::vector<double>(10, 0.0));
}

TEST(CrackSpacing, InvariantToRotationAboutTheAxis) {
  Rng rng(99);
  Scene s;
  s.meridional(rng, 5, 1500, 900, 200, 4.0 * kDeg, 0.2);
  const CrackAnalysis a = analyze_cracks(s.input(), CrackConfig{});
  ASSERT_EQ(a.estimate().status, SpacingStatus::ok);
  for (double angle : {0.7, 2.1, -3.0}) {
    Scene r = s;
    const Eigen::AngleAxisd rot(angle, Vec3::UnitZ());
    const Vec3 axis(s.cx, s.cy, 0.0);  // (z unchanged: the plate stays where it is)
    for (Vec3& x : r.initial) x = axis + rot * (x - axis);
    for (Vec3& x : r.midpoint) x = axis + rot * (x - axis);
    const CrackAnalysis b = analyze_cracks(r.input(), CrackConfig{});
    EXPECT_NEAR(b.axis_x_m, a.axis_x_m, 1e-15);
    EXPECT_NEAR(b.axis_y_m, a.axis_y_m, 1e-15);
    ASSERT_EQ(b.time_s, a.time_s);
    for (std::size_t k = 0; k < a.time_s.size(); ++k) {
      EXPECT_EQ(b.pairs[k].n, a.pairs[k].n);
      // a pair exactly on a bin edge could move by rounding: none does with random positions
      EXPECT_EQ(b.pairs[k].pairs, a.pairs[k].pairs) << angle << " rad, time " << k;
      EXPECT_EQ(b.spacing[k].status, a.spacing[k].status);
      EXPECT_EQ(b.spacing[k].cracks, a.spacing[k].cracks);
      EXPECT_EQ(b.spacing[k].spacing_rad, a.spacing[k].spacing_rad);
    }
    // the cracks turn with the specimen (to the 1-degree bins)
    const std::vector<double>& before = a.profile.back().crack_azimuth_rad;
    const std::vector<double>& after = b.profile.back().crack_azimuth_rad;
    ASSERT_EQ(after.size(), 5u);
    for (double t : before) {
      double best = INFINITY;
      for (double u : after) best = std::min(best, std::abs(std::remainder(u - t - angle, 2.0 * kPi)));
      EXPECT_LT(best, 1.01 * kDeg) << angle;
    }
  }
}

TEST(CrackSpacing, TimesAreContactTimesAfterFirstContactThenTheEnd) {
  Rng rng(3);
  Scene s;
  s.meridional(rng, 3, 600, 200, 0, 3.0 * kDeg, 0.0);  // breaks in [0, 10] us
  const CrackAnalysis a = analyze_cracks(s.input(1e-6, 4e-6, 3e-5), CrackConfig{});
  const std::vector<double> want{2e-6, 3e-6, 5e-6, 9e-6, 3e-5};
  ASSERT_EQ(a.time_s.size(), want.size());
  for (std::size_t k = 0; k < want.size(); ++k) EXPECT_NEAR(a.time_s[k], want[k], 1e-18);
  for (std::size_t k = 1; k < want.size(); ++k) EXPECT_GE(a.n_breaks[k], a.n_breaks[k - 1]);
  std::int64_t by_2us = 0;
  for (double t : s.time) by_2us += t <= 2e-6;
  EXPECT_EQ(a.n_breaks[0], by_2us);
  EXPECT_EQ(a.n_breaks.back(), 800);
  // times at or after the end are dropped; an unmeasured contact time leaves the end alone
  EXPECT_EQ(analyze_cracks(s.input(1e-6, 4e-6, 4.5e-6), CrackConfig{}).time_s.size(), 3u);
  EXPECT_EQ(analyze_cracks(s.input(1e-6, -1.0, 3e-5), CrackConfig{}).time_s, std::vector<double>{3e-5});
  EXPECT_EQ(analyze_cracks(s.input(-1.0, 4e-6, 3e-5), CrackConfig{}).time_s, std::vector<double>{3e-5});
}

// Cracks over time: uniform damage first, meridional cracks from a known time on. The
// crack count per recorded time is 0 before it and n from the first recorded time after it: the
// onset, with the spacing 2 pi / n there and at the end.
TEST(CrackOnset, IsTheFirstRecordedTimeWithCracks) {
  // Uniform azimuths show a spurious crack in ~1.4 % of rows (the prominence rule's false-positive
  // rate): the early rows may hold one, never the onset_min_cracks = 2 that make an onset (a pair
  // of spurious peaks in one row: ~1e-4), so the test holds for any seed (15 has one at 1 us).
  Rng rng(15);
  Scene s;
  // 0-3 us: 400 breaks at uniform azimuths (no crack); 3.2-3.8 us: 1500 on 5 planes
  for (int j = 0; j < 400; ++j)
    s.add_break(2.0 * kPi * rng.uniform(), s.R * (0.3 + 0.7 * rng.uniform()), 0.0, 3e-6 * rng.uniform());
  for (int j = 0; j < 1500; ++j) {
    const int k = static_cast<int>(rng.uniform() * 5) % 5;
    s.add_break(0.4 + 2.0 * kPi * k / 5 + 2.0 * kDeg * normal(rng), s.R * (0.3 + 0.7 * rng.uniform()),
                s.R * (1.6 * rng.uniform() - 0.6), 3.2e-6 + 0.6e-6 * rng.uniform());
  }
  // first contact at 0, t_c = 4 us: times 1, 2, 4, 8 us and the end, 30 us
  const CrackAnalysis a = analyze_cracks(s.input(0.0, 4e-6, 3e-5), CrackConfig{});
  ASSERT_EQ(a.time_s.size(), 5u);
  for (std::size_t k = 0; k < a.time_s.size(); ++k) {
    if (k < 2) {
      EXPECT_LT(a.spacing[k].cracks, CrackConfig{}.onset_min_cracks) << "row " << k << ", t = " << a.time_s[k];
    } else {
      EXPECT_EQ(a.spacing[k].cracks, 5) << "row " << k << ", t = " << a.time_s[k];
      EXPECT_EQ(a.spacing[k].status, SpacingStatus::ok) << k;
    }
  }
  EXPECT_EQ(a.onset_row, 2);
  EXPECT_NEAR(a.time_s[2], 4e-6, 1e-18);
  EXPECT_NEAR(a.spacing[static_cast<std::size_t>(a.onset_row)].spacing_rad, 2.0 * kPi / 5, 1e-12);
  EXPECT_NEAR(a.estimate().spacing_rad, 2.0 * kPi / 5, 1e-12);
  // more cracks than ever stand out: no onset; a single crack suffices with onset_min_cracks = 1
  CrackConfig six;
  six.onset_min_cracks = 6;
  EXPECT_EQ(analyze_cracks(s.input(0.0, 4e-6, 3e-5), six).onset_row, -1);
  CrackConfig bad;
  bad.onset_min_cracks = 0;
  EXPECT_THROW((void)analyze_cracks(s.input(0.0, 4e-6, 3e-5), bad), std::invalid_argument);
}

TEST(CrackOnset, SkipsRowsWithTooFewBreaks) {
  using S = SpacingStatus;
  // (a row with too few breaks never counts, whatever its peaks)
  const std::vector<SpacingEstimate> rows{{S::too_few_breaks, 0, 0.0}, {S::single_crack, 1, 0.0},
                                          {S::ok, 3, 2.0 * kPi / 3}, {S::ok, 4, kPi / 2}};
  EXPECT_EQ(crack_onset_row(rows, 1), 1);
  EXPECT_EQ(crack_onset_row(rows, 2), 2);
  EXPECT_EQ(crack_onset_row(rows, 4), 3);
  EXPECT_EQ(crack_onset_row(rows, 5), -1);
  EXPECT_EQ(crack_onset_row({}, 2), -1);
  EXPECT_THROW((void)crack_onset_row(rows, 0), std::invalid_argument);
}

TEST(CrackSpacing, SummaryOverRealizationsSkipsUndefinedOnes) {
  const std::vector<std::int64_t> cracks{3, 0, 4, 1};  // the 0 and the single crack are undefined
  const std::vector<double> spacing{2.0 * kPi / 3, 0.0, 2.0 * kPi / 4, 0.0};
  const SpacingSummary s = summarize_spacing(cracks, spacing);
  EXPECT_EQ(s.n_defined, 2);
  EXPECT_NEAR(s.spacing_rad.mean, 105.0 * kDeg, 1e-12);
  EXPECT_NEAR(s.spacing_rad.se, 15.0 * kDeg, 1e-12);  // sd (n-1) / sqrt(2) of {120, 90} deg
  EXPECT_NEAR(s.cracks.mean, 3.5, 1e-12);
  EXPECT_NEAR(s.cracks.se, 0.5, 1e-12);
  const SpacingSummary none = summarize_spacing(std::vector<std::int64_t>{0, 0}, std::vector<double>{0.0, 0.0});
  EXPECT_EQ(none.n_defined, 0);
  EXPECT_EQ(none.spacing_rad.n, 0u);
}

TEST(CrackSpacing, RefusesBadSettings) {
  Scene s;
  CrackConfig c;
  c.peak_smoothing_deg = 0.0;
  EXPECT_THROW(analyze_cracks(s.input(), c), std::invalid_argument);
  c = {};
  c.times_contact_times = {1.0, 0.5};
  EXPECT_THROW(analyze_cracks(s.input(), c), std::invalid_argument);
  c = {};
  c.plate_exclusion_fraction = 1.0;
  EXPECT_THROW(analyze_cracks(s.input(), c), std::invalid_argument);
}
