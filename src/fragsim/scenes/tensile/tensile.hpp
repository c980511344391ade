// The tensile test (SPEC §4 "Tensile test", §5.1) and the calibration of the beam parameters
// against the study's macroscopic targets (SPEC §3). No I/O: the calibrate stage loads and saves.
//
// Scene: the spheres within `layer_thickness` of the bar's top and bottom faces (centre extremes
// in z) are Mobility::driven and move apart at +-rate L0/2 along z; everything else is free.
// Beams with breaking (P2)-(P5), Hertz contacts (P1) between unbonded spheres, no plate.
// Measured per record:
//   strain         = (L - L0)/L0, L = distance between the layers' inner boundaries (the lowest
//                    centre of the top layer, the highest of the bottom layer): the gauge.
//   stress         = -(sum of F_z on the top layer)/A, A = W x D of the bar (the carving box):
//                    the force the specimen exerts on the top clamp, tension positive.
//   local strains  = diagonal of the least-squares affine fit u = (F - I) x0 + b of the
//                    displacements of the free spheres in the middle third of the gauge
//                    (an extensometer): eps_xx, eps_yy, eps_zz; eps_lat = (eps_xx + eps_yy)/2.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "fragsim/engine/lattice.hpp"
#include "fragsim/engine/simulation.hpp"

namespace fragsim::scenes {

using TensileProgress = std::function<void(std::string_view phase, std::int64_t done, std::int64_t total)>;

/// A tensile test that would need more than kMaxRunSteps steps (timestep.hpp): its time step is
/// tiny against max_strain / rate (a mass scale or dt fraction far below 1, a stiff beam).
class TensileTooLong : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct TensileConfig {
  double strain_rate_1_s = 100.0;  ///< nominal d(strain)/dt of the gauge
  double layer_thickness_m = 0.5e-3;
  double cross_section_m2 = 0.0;  ///< A = W x D; > 0
  IntegratorKind integrator = IntegratorKind::velocity_verlet;
  double dt_fraction = 0.5;  ///< of the integrator's critical step (beams; contacts are softer)
  double mass_scale = 1.0;   ///< every mass and inertia times this (slower waves, larger dt)
  /// Free spheres start with the homogeneous stretching field v_z = rate (z - z_mid), so no
  /// release wave runs in from the layers at t = 0.
  bool affine_start = true;
  double stop_fraction = 0.3;   ///< stop once, after the peak, stress < fraction * peak ...
  double max_strain = 0.05;     ///< ... or at this strain
  double record_strain = 1e-4;  ///< strain between records
  bool contacts_between_bonded = false;  ///< Hertz (P1) between bonded spheres too (SPEC §1.1)
};

/// One run, sampled every `record_steps` steps (row 0: the unloaded state).
struct TensileCurve {
  std::vector<double> time_s, strain, stress_Pa;
  std::vector<double> stress_bottom_Pa;  ///< +(sum F_z on the bottom layer)/A: equals stress when quasi-static
  std::vector<double> strain_xx, strain_yy, strain_zz;  ///< local (middle third) affine fit
  std::vector<std::int64_t> broken_beams;
  double gauge_length_m = 0.0;  ///< L0
  double cross_section_m2 = 0.0;
  double dt_s = 0.0, dt_critical_s = 0.0;
  std::int64_t steps = 0, record_steps = 0;
  std::size_t n_top = 0, n_bottom = 0, n_middle = 0;
  bool failed = false;  ///< stopped by the stop fraction (false: reached max_strain)
  [[nodiscard]] std::size_t size() const { return strain.size(); }
  /// (eps_xx + eps_yy)/2
  [[nodiscard]] std::vector<double> strain_lateral() const {
    std::vector<double> out(strain_xx.size());
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = 0.5 * (strain_xx[i] + strain_yy[i]);
    return out;
  }
};

/// Runs the tensile test on `bar` (tensile axis z) with the given laws.
/// Throws std::invalid_argument if the layers are empty or overlap.
TensileCurve run_tensile(const BondedSpecimen& bar, const BeamLaw& beams, const HertzContactLaw& contacts,
                         const TensileConfig& config, const TensileProgress& progress = {});

// ---- Analysis -----------------------------------------------------------------------------

/// Ordinary least squares y = a + b x. Standard errors from the residual variance
/// s^2 = SSR/(n-2): se_b = s / sqrt(Sxx) (independent residuals assumed).
struct LinearFit {
  double slope = 0.0, slope_se = 0.0, intercept = 0.0, residual_rms = 0.0;
  std::size_t n = 0;
};
/// Fits the points with use[i] (all when `use` is empty). Needs >= 3 points and x not constant.
LinearFit fit_line(std::span<const double> x, std::span<const double> y, std::span<const std::uint8_t> use = {});

/// Index of the largest value (the first if several); throws on an empty series.
std::size_t peak_index(std::span<const double> y);

struct TensileWindow {
  double lower_fraction = 0.1;  ///< E and nu: records before the peak with stress in
  double upper_fraction = 0.5;  ///< [lower, upper] x peak stress
  std::size_t min_points = 5;
};

struct TensileResult {
  double youngs_modulus_Pa = 0.0, youngs_modulus_se_Pa = 0.0;  ///< slope of stress vs gauge strain
  double stress_intercept_Pa = 0.0;  ///< of that fit: sigma = intercept + E eps
  double youngs_modulus_local_Pa = 0.0;  ///< slope of stress vs local eps_zz (cross-check)
  double poisson_ratio = 0.0, poisson_ratio_se = 0.0;  ///< -slope of eps_lat vs local eps_zz
  double lateral_intercept = 0.0;  ///< of that fit: eps_lat = intercept - nu eps_zz
  double strength_Pa = 0.0;     ///< peak stress
  double strength_se_Pa = 0.0;  ///< one reading's noise: rms stress residual of the E fit
  double failure_strain = 0.0;  ///< gauge strain at the peak
  double failure_strain_se = 0.0;  ///< half the strain between records
  std::size_t peak = 0, window_points = 0;
  std::vector<std::uint8_t> in_window;  ///< per record: used by the E and nu fits
  bool failed = false;  ///< the curve fell below the stop fraction after its peak
  /// strength / (E x failure strain): 1 for a curve linear up to its peak (SPEC §3: "linear up to
  /// abrupt brittle failure").
  [[nodiscard]] double linearity() const { return strength_Pa / (youngs_modulus_Pa * failure_strain); }
};

/// E, nu, strength and failure strain (SPEC §5.1). Throws std::runtime_error when the window
/// holds fewer than min_points records (record_strain too coarse for the curve).
TensileResult analyse_tensile(const TensileCurve& curve, const TensileWindow& window);

// ---- Calibration -----------------------------------------------------------------------------

/// The micro parameters the calibration adjusts (and those it keeps, for the record).
struct MicroParams {
  BeamLaw beam;                  ///< E_b, G_b, d, bending variant
  double strain_threshold_scale;        ///< eps0 of (P6)
  double rotation_threshold_scale_rad;  ///< theta0 of (P6)
  double weibull_shape;                 ///< k of (P6), unchanged
};

struct CalibrationTargets {
  double youngs_modulus_Pa = 7.4e9, youngs_modulus_tol_Pa = 0.5e9;
  double strength_Pa = 110e6, strength_tol_Pa = 10e6;
  double poisson_ratio = 0.2, poisson_ratio_tol = 0.03;
  double failure_strain = 0.019, failure_strain_tol = 0.002;  ///< reported against, not fitted
  bool fit_poisson_ratio = true;  ///< move the beam diameter to reach nu (update_micro)
};

struct CalibrationConfig {
  TensileConfig test;              ///< strain_rate_1_s is overwritten by `strain_rates_1_s`
  std::vector<double> strain_rates_1_s;  ///< [0]: the calibration runs; the rest: the rate check
  TensileWindow window;
  CalibrationTargets targets;
  int max_iterations = 8;
  double quasi_static_tolerance = 0.05;  ///< |relative change| of E and strength between rates
};

struct CalibrationIteration {
  MicroParams micro;
  TensileResult result;
  double dt_s = 0.0;
  std::int64_t steps = 0;
  double wall_s = 0.0;
  bool within_targets = false;
};

struct RateRun {
  double strain_rate_1_s;
  TensileCurve curve;
  TensileResult result;
  double wall_s;
};

struct CalibrationResult {
  std::vector<CalibrationIteration> iterations;
  MicroParams calibrated;
  std::vector<RateRun> rates;  ///< the calibrated parameters at every rate; [0] = last iteration
  /// (X(rate k) - X(rate 0)) / X(rate 0) for k >= 1; the largest |.| over k.
  double rate_rel_change_youngs_modulus = 0.0, rate_rel_change_strength = 0.0;
  bool quasi_static = false;  ///< both within quasi_static_tolerance
};

class CalibrationNotConverged : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Scales the bar's drawn thresholds from `drawn` (the scales they were drawn with) to `micro`'s:
/// (P6) by inversion is x = x0 g(u), so this equals a redraw with the same seed and new x0.
/// Throws std::invalid_argument if the Weibull shapes differ.
BondedSpecimen with_thresholds(const BondedSpecimen& bar, const MicroParams& drawn, const MicroParams& micro);

/// The update rule.
/// nu (when fitted): the beam diameter d sets the ratio alpha of a beam's transverse to axial
/// stiffness (12EI/L^3 : EA/L ~ (d/L)^2). For a random isotropic lattice of normal and shear
/// springs nu = (1 - alpha)/(4 + alpha) and E ~ k_axial (2 + 3 alpha)/(4 + alpha) (Bazant et al.
/// 1990; Kawai 1978): alpha is read off the measured nu, d <- d sqrt(alpha_target/alpha) (a step
/// at most x2 or /2), and E is predicted at the new d. nu >= 1/4 needs alpha < 0: unreachable.
/// E: E_b, G_b <- * f_E, f_E = E_target/E_predicted. At fixed thresholds a linear lattice's failure
/// strain does not depend on E_b, so strength ~ E: predicted sigma' = sigma E_target/E. (P5) is a
/// function of lambda/f when eps0, theta0 scale by f and strains/angles by the load lambda, so
/// failure strain and strength scale with f: eps0, theta0 <- * f_s, f_s = sigma_target/sigma'.
MicroParams update_micro(const MicroParams& micro, const TensileResult& measured, const CalibrationTargets& targets);

/// alpha of the lattice model above for a Poisson ratio (1 - 4 nu)/(1 + nu).
double lattice_stiffness_ratio(double poisson_ratio);

/// Runs the tensile test from `start` (the scales the bar's thresholds were drawn with), updates,
/// repeats until E and strength are within their tolerances; then runs the calibrated parameters
/// at every further rate. Throws CalibrationNotConverged (listing every iteration) after
/// max_iterations runs outside the targets.
CalibrationResult calibrate(const BondedSpecimen& bar, const MicroParams& start, const HertzContactLaw& contacts,
                            const CalibrationConfig& config, const TensileProgress& progress = {},
                            const std::function<void(const CalibrationIteration&)>& on_iteration = {});

}  // namespace fragsim::scenes
