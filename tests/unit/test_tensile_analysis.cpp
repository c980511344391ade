// The tensile analysis (SPEC §5.1): least-squares slope and its standard error, peak detection,
// the fit window, the calibration update rule and the threshold rescaling.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "fragsim/scenes/tensile/tensile.hpp"
#include "support/study_constants.hpp"

using namespace fragsim;
using namespace fragsim::scenes;
using namespace fragsim::test;  // the study's constants (support/study_constants.hpp)

namespace {
/// Standard normal from a fixed engine by Box–Muller (independent of the library's distributions).
class Normal {
 public:
  explicit Normal(std::uint64_t seed) : engine_(seed) {}
  double operator()() {
    const double u1 = (static_cast<double>(engine_() >> 11) + 0.5) * 0x1.0p-53;
    const double u2 = static_cast<double>(engine_() >> 11) * 0x1.0p-53;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  std::mt19937_64 engine_;
};
}  // namespace

TEST(FitLine, ExactLineHasZeroError) {
  const std::vector<double> x{0.0, 1.0, 2.0, 3.0, 4.0};
  std::vector<double> y;
  for (double v : x) y.push_back(2.5 + 7.0 * v);
  const LinearFit f = fit_line(x, y);
  EXPECT_NEAR(f.slope, 7.0, 1e-12);
  EXPECT_NEAR(f.intercept, 2.5, 1e-12);
  EXPECT_NEAR(f.slope_se, 0.0, 1e-12);
  EXPECT_EQ(f.n, 5u);
}

// y = E x + noise, sigma known: the fitted slope lies within 3 standard errors of E in each of
// many independent curves about 99.7 % of the time; the reported se matches sigma/sqrt(Sxx).
TEST(FitLine, NoisySlopeWithinItsStandardError) {
  const double E = 7.4e9, sigma = 2e6;
  const int n = 60, trials = 400;
  Normal noise(12345);
  int outside3 = 0, outside1 = 0;
  double se_ratio_sum = 0.0;
  for (int t = 0; t < trials; ++t) {
    std::vector<double> x(n), y(n);
    for (int i = 0; i < n; ++i) {
      x[i] = 1e-4 * i;
      y[i] = 1e6 + E * x[i] + sigma * noise();
    }
    const LinearFit f = fit_line(x, y);
    double mx = 0.0, sxx = 0.0;
    for (double v : x) mx += v / n;
    for (double v : x) sxx += (v - mx) * (v - mx);
    se_ratio_sum += f.slope_se / (sigma / std::sqrt(sxx));
    const double z = std::abs(f.slope - E) / f.slope_se;
    outside3 += z > 3.0;
    outside1 += z > 1.0;
  }
  // Student t with 58 dof: P(|t| > 3) = 0.4 %, P(|t| > 1) = 32 %.
  EXPECT_LE(outside3, 8) << "slope outside 3 se too often";
  EXPECT_NEAR(static_cast<double>(outside1) / trials, 0.32, 0.07);
  EXPECT_NEAR(se_ratio_sum / trials, 1.0, 0.03);  // E[s]/sigma = 0.996 for 58 dof
}

TEST(FitLine, UsesOnlyMarkedPoints) {
  const std::vector<double> x{0, 1, 2, 3, 4, 5};
  const std::vector<double> y{0, 1, 2, 3, 100, -50};
  const std::vector<std::uint8_t> use{1, 1, 1, 1, 0, 0};
  const LinearFit f = fit_line(x, y, use);
  EXPECT_NEAR(f.slope, 1.0, 1e-12);
  EXPECT_EQ(f.n, 4u);
  EXPECT_THROW(fit_line(std::vector<double>{1, 1, 1}, std::vector<double>{1, 2, 3}), std::runtime_error);
  EXPECT_THROW(fit_line(std::vector<double>{1, 2}, std::vector<double>{1, 2}), std::runtime_error);
}

TEST(Peak, FindsTheMaximumAndTheFirstOfTies) {
  EXPECT_EQ(peak_index(std::vector<double>{0, 1, 3, 2, 3, -1}), 2u);
  EXPECT_EQ(peak_index(std::vector<double>{5}), 0u);
  EXPECT_EQ(peak_index(std::vector<double>{-3, -1, -2}), 1u);
  EXPECT_THROW(peak_index(std::vector<double>{}), std::invalid_argument);
}

namespace {
/// Linear to a peak at eps_f, then a brittle drop; noise on the stress; lateral -nu eps.
TensileCurve synthetic_curve(double E, double nu, double eps_f, double noise_Pa, std::uint64_t seed) {
  TensileCurve c;
  Normal noise(seed);
  const double d = 1e-4;
  for (int i = 0;; ++i) {
    const double eps = d * i;
    double s = E * eps;
    if (eps > eps_f) s = E * eps_f * std::max(0.0, 1.0 - (eps - eps_f) / (5 * d));
    if (i > 0) s += noise_Pa * noise();
    c.time_s.push_back(i * 1e-6);
    c.strain.push_back(eps);
    c.stress_Pa.push_back(s);
    c.stress_bottom_Pa.push_back(s);
    c.strain_zz.push_back(0.9 * eps);  // the local strain of the middle third
    c.strain_xx.push_back(-nu * 0.9 * eps);
    c.strain_yy.push_back(-nu * 0.9 * eps);
    c.broken_beams.push_back(eps > eps_f);
    if (eps > eps_f + 6 * d) break;
  }
  c.failed = true;
  return c;
}
}  // namespace

TEST(AnalyseTensile, RecoversModulusStrengthAndPoisson) {
  const double E = 7.4e9, nu = 0.2, eps_f = 0.015, noise = 5e5;
  const TensileCurve c = synthetic_curve(E, nu, eps_f, noise, 7);
  const TensileResult r = analyse_tensile(c, TensileWindow{});
  EXPECT_LE(std::abs(r.youngs_modulus_Pa - E), 4.0 * r.youngs_modulus_se_Pa);
  EXPECT_GT(r.youngs_modulus_se_Pa, 0.0);
  EXPECT_NEAR(r.youngs_modulus_local_Pa, E / 0.9, 0.01 * E);
  EXPECT_NEAR(r.poisson_ratio, nu, 1e-9);
  // Peak: the noisy maximum, at or next to the record at eps_f.
  EXPECT_NEAR(r.failure_strain, eps_f, 1.5e-4);
  EXPECT_NEAR(r.strength_Pa, E * eps_f, 3.0 * noise);
  EXPECT_NEAR(r.strength_se_Pa, noise, 0.3 * noise);
  // Window: records before the peak with stress in [0.1, 0.5] x peak (~ 0.0015 .. 0.0075).
  EXPECT_GE(r.window_points, 55u);
  EXPECT_LE(r.window_points, 65u);
  for (std::size_t i = 0; i < c.size(); ++i)
    if (r.in_window[i]) {
      EXPECT_LE(i, r.peak);
      EXPECT_GE(c.stress_Pa[i], 0.1 * r.strength_Pa);
      EXPECT_LE(c.stress_Pa[i], 0.5 * r.strength_Pa);
    }
}

TEST(AnalyseTensile, TooFewWindowPointsIsAnError) {
  TensileCurve c = synthetic_curve(7.4e9, 0.2, 0.0004, 0.0, 1);  // peak after 4 records
  EXPECT_THROW(analyse_tensile(c, TensileWindow{}), std::runtime_error);
}

// A linear lattice: E ~ E_b; failure strain ~ threshold scale. One update from any start reaches
// the targets exactly.
TEST(UpdateMicro, ReachesTargetsOfAScalingModel) {
  MicroParams micro{BeamLaw{kBeamYoungsModulus_Pa, kBeamShearModulus_Pa, BeamSection{kBeamDiameter_m}}, kStrainScale,
                    kRotationScale_rad, kWeibullShapeStrong};
  auto measure = [](const MicroParams& m) {
    TensileResult r;
    r.youngs_modulus_Pa = 0.8 * m.beam.youngs_modulus_Pa;
    r.failure_strain = 0.6 * m.strain_threshold_scale;
    r.strength_Pa = 0.7 * r.youngs_modulus_Pa * r.failure_strain;  // some pre-peak damage
    return r;
  };
  CalibrationTargets t;
  t.fit_poisson_ratio = false;  // nu: the next test
  const MicroParams next = update_micro(micro, measure(micro), t);
  EXPECT_EQ(next.beam.section.diameter_m, micro.beam.section.diameter_m);
  EXPECT_NEAR(next.beam.shear_modulus_Pa / next.beam.youngs_modulus_Pa, 1.0, 1e-12);
  EXPECT_NEAR(next.rotation_threshold_scale_rad / next.strain_threshold_scale,
              micro.rotation_threshold_scale_rad / micro.strain_threshold_scale, 1e-12);
  const TensileResult after = measure(next);
  EXPECT_NEAR(after.youngs_modulus_Pa, t.youngs_modulus_Pa, 1e-3 * t.youngs_modulus_Pa);
  EXPECT_NEAR(after.strength_Pa, t.strength_Pa, 1e-3 * t.strength_Pa);
}

// A lattice that follows the update's own model (tensile.hpp): alpha = alpha0 (d/d0)^2,
// nu = (1 - alpha)/(4 + alpha), E = c E_b d^2 (2 + 3 alpha)/(4 + alpha). One update from a start
// within the x2 step reaches E, nu and the strength exactly (to rounding); a start further away
// takes the clamped step and gets closer.
TEST(UpdateMicro, FitsPoissonRatioThroughTheBeamDiameter) {
  const double d0 = kBeamLength_m, alpha0 = 0.375;  // the printed law's alpha at d = L
  auto measure = [&](const MicroParams& m) {
    const double a = alpha0 * std::pow(m.beam.section.diameter_m / d0, 2);
    TensileResult r;
    r.poisson_ratio = (1.0 - a) / (4.0 + a);
    r.youngs_modulus_Pa = 0.4 * m.beam.youngs_modulus_Pa * std::pow(m.beam.section.diameter_m / d0, 2) *
                          (2.0 + 3.0 * a) / (4.0 + a);
    r.failure_strain = 0.6 * m.strain_threshold_scale;
    r.strength_Pa = 0.8 * r.youngs_modulus_Pa * r.failure_strain;
    return r;
  };
  const CalibrationTargets t;
  EXPECT_NEAR(lattice_stiffness_ratio((1.0 - alpha0) / (4.0 + alpha0)), alpha0, 1e-14);
  const MicroParams start{BeamLaw{kBeamYoungsModulus_Pa, kBeamShearModulus_Pa, BeamSection{d0}, BendingVariant::printed},
                               kStrainScale, 0.05, kWeibullShapeStrong};
  const MicroParams next = update_micro(start, measure(start), t);
  const TensileResult after = measure(next);
  EXPECT_NEAR(after.poisson_ratio, t.poisson_ratio, 1e-12);
  EXPECT_NEAR(after.youngs_modulus_Pa, t.youngs_modulus_Pa, 1e-9 * t.youngs_modulus_Pa);
  EXPECT_NEAR(after.strength_Pa, t.strength_Pa, 1e-9 * t.strength_Pa);
  EXPECT_LT(next.beam.section.diameter_m, d0);  // a higher nu needs thinner beams
  // The frame element's alpha (0.75 at d = L) needs d / 2.12: the first step is clamped at 1/2.
  const auto frame = [&](const MicroParams& m) {
    TensileResult r = measure(m);
    const double a = 0.75 * std::pow(m.beam.section.diameter_m / d0, 2);
    r.poisson_ratio = (1.0 - a) / (4.0 + a);
    return r;
  };
  const MicroParams clamped = update_micro(start, frame(start), t);
  EXPECT_DOUBLE_EQ(clamped.beam.section.diameter_m, 0.5 * d0);
  EXPECT_LT(std::abs(frame(clamped).poisson_ratio - t.poisson_ratio), std::abs(frame(start).poisson_ratio - t.poisson_ratio));
  // nu >= 1/4 needs a lattice without shear stiffness: refused at once, naming nu.
  CalibrationTargets unreachable;
  unreachable.poisson_ratio = 0.3;
  try {
    (void)update_micro(start, measure(start), unreachable);
    ADD_FAILURE() << "nu = 0.3 accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("nu = 0.3"), std::string::npos) << e.what();
  }
}

TEST(WithThresholds, ScalesEveryDrawnThreshold) {
  BondedSpecimen s = straight_chain(4, 1e-3, 0.5e-3, kDensity_kg_m3, 0.01, 0.05);
  s.beams.strain_threshold = {0.01, 0.02, 0.03};
  const MicroParams drawn{BeamLaw{kBeamYoungsModulus_Pa, kBeamShearModulus_Pa, BeamSection{kBeamDiameter_m}}, kStrainScale,
                          0.05, kWeibullShapeStrong};
  MicroParams next = drawn;
  next.strain_threshold_scale = 0.03;
  next.rotation_threshold_scale_rad = 0.025;
  const BondedSpecimen out = with_thresholds(s, drawn, next);
  EXPECT_NEAR(out.beams.strain_threshold[2], 0.045, 1e-15);
  EXPECT_NEAR(out.beams.rotation_threshold_rad[0], 0.025, 1e-15);
  next.weibull_shape = 10.0;
  EXPECT_THROW(with_thresholds(s, drawn, next), std::invalid_argument);
}
