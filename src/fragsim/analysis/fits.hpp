// Fits of the fragment statistics (SPEC §5.9–5.10) and the analysis of a whole velocity scan.
// Masses are fractions m = M/M_tot and sizes s = m^(1/3) (fragments.hpp).
//
//   power law      F(m) = A m^-tau on the intermediate range (binned Poisson likelihood, GSL)
//   power-law MLE  p(m) = m^-tau / Z(tau) on the same range, truncated at both ends
//   Q3 Weibull     Q3(s) = 1 - exp(-(s/s_c)^k_s) (least squares on the mid-steps of Q3, GSL), on the
//                  whole curve and on the large fragments' sizes only (the study's)
//   combined       F(m) = A m^-tau exp(-m/m_o) + w (k_l/m_l) (m/m_l)^(k_l-1) exp(-(m/m_l)^k_l)
//                  (binned Poisson likelihood, GSL)
//   two-part       the study's fit of §5.10: A m^-tau exp(-m/m_o) on the bins below a split
//                  mass, w (k_l/m_l) (m/m_l)^(k_l-1) exp(-(m/m_l)^k_l) on those above, fitted apart
//                  (binned Poisson likelihood, GSL)
//
// Binned fits minimise the Poisson deviance 2 sum_k [n_k ln(n_k/mu_k) - n_k + mu_k] (empty bins
// included) as the sum of squared deviance residuals with gsl_multifit_nlinear (trust region,
// Levenberg–Marquardt); mu_k = N * integral of F over bin k (4-point Gauss–Legendre in ln m).
// Their covariance is the inverse expected Fisher information sum_k grad mu_k grad mu_k^T / mu_k.
// Positive parameters are fitted as logarithms; their errors are carried over by the delta method.
// Every parameter also gets a bootstrap over realizations (the unit of independent data).
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "fragsim/analysis/fragments.hpp"
#include "fragsim/analysis/statistics.hpp"

namespace fragsim::analysis {

enum class FitStatus {
  ok,
  not_fragmented,     ///< no realization of the velocity broke into two or more fragments
  insufficient_data,  ///< too few fragments, bins or sizes in the fit range for the model
  failed,             ///< the solver did not converge, or a singular Fisher matrix
  out_of_limits,      ///< converged outside the configured plausible limits (values kept)
};
std::string_view to_string(FitStatus status);

/// One fitted parameter. `se`: from the covariance (Fisher information or least squares);
/// boot_*: bootstrap over realizations (when `bootstrapped`).
struct Estimate {
  std::string name;
  double value = 0.0;
  double se = 0.0;
  bool bootstrapped = false;
  double boot_se = 0.0, boot_lo = 0.0, boot_hi = 0.0;
};

struct FitResult {
  FitStatus status = FitStatus::insufficient_data;
  std::string note;              ///< why, when status != ok
  std::vector<Estimate> params;  ///< present when status is ok or out_of_limits
  double range_lo = 0.0, range_hi = 0.0;  ///< fit range in m (or s for Q3)
  double range_split = 0.0;      ///< two-part fit: the bin edge between its parts (0 for the others)
  std::int64_t n_points = 0;     ///< bins (binned fits), sizes (Q3) or fragments (MLE) used
  std::int64_t n_fragments = 0;  ///< fragments in the range
  double objective = 0.0;        ///< deviance (binned), SSR (Q3), -log-likelihood (MLE)
  std::int64_t dof = 0;          ///< n_points - parameters (binned, Q3)
  std::int64_t boot_valid = 0, boot_resamples = 0;  ///< bootstrap replicates that gave ok / drawn
  [[nodiscard]] bool has_values() const { return status == FitStatus::ok || status == FitStatus::out_of_limits; }
  [[nodiscard]] const Estimate& param(std::string_view name) const;
};

/// Maximum-likelihood power law (VALIDATION.md §Statistics) for the masses in [lo, hi]
/// (others ignored). hi = +inf: the closed form tau = 1 + n / sum ln(m_i/lo), se (tau-1)/sqrt(n).
/// Finite hi: the truncated law's likelihood, solved for tau (E_tau[ln m] = mean ln m_i), se
/// 1/sqrt(n Var_tau[ln m]). Needs `min_fragments` in range. Parameter: "tau".
FitResult power_law_mle(std::span<const double> masses, double lo, double hi, std::int64_t min_fragments);

/// Counts in bins and their edges, and the number of fragments they are a density of.
struct BinnedCounts {
  std::vector<double> edges;
  std::vector<std::int64_t> counts;
  std::int64_t n_total = 0;  ///< N of F(m) = n_k / (N dm_k): all fragments, also those outside the range
};
/// Bins whose both edges lie in [lo, hi] (within 1e-9 relative): [first, last).
std::pair<std::size_t, std::size_t> bins_within(std::span<const double> edges, double lo, double hi);

/// Power law F = A m^-tau on the bins within [lo, hi]. Needs 3 non-empty bins and `min_fragments`
/// in range. Parameters: "tau", "amplitude" (A).
FitResult fit_power_law_binned(const BinnedCounts& data, double lo, double hi, std::int64_t min_fragments,
                               double tau_start, int max_iterations);

struct CombinedStart {
  double tau = 1.5, m_o = 0.01, m_l = 0.2, k_l = 2.0;
};
struct CombinedLimits {
  double tau_min = 0.0, tau_max = 4.0;
  double m_o_min = 1e-6, m_o_max = 10.0;
  double m_l_min = 1e-4, m_l_max = 1.0;
  double k_l_min = 0.3, k_l_max = 30.0;
};
/// The combined law of SPEC §5.10 on the bins within [lo, 1]. Needs 8 bins (6 parameters, 2 dof),
/// 4 of them non-empty, and `min_fragments` in range. Started from `start` and from m_o x 0.1
/// and x 10 (the least deviance kept) unless `single_start`. Parameters: "tau", "m_o", "m_l",
/// "k_l", "amplitude" (A), "weibull_weight" (w).
FitResult fit_combined(const BinnedCounts& data, double lo, std::int64_t min_fragments, const CombinedStart& start,
                       const CombinedLimits& limits, int max_iterations, bool single_start = false);
/// The combined density at m for the parameters of a fit (has_values()).
double combined_density(const FitResult& fit, double m);

/// The bin edge nearest `split_mass` in ln m: where the two-part fit splits the bins.
double split_edge(std::span<const double> edges, double split_mass);
/// The study's two-part fit of F(m) (SPEC §5.10): on the bins within [lo, e_s] (e_s =
/// split_edge(data.edges, split_mass)) the power law with exponential cut-off A m^-tau exp(-m/m_o),
/// on those within [e_s, 1] the Weibull density w (k_l/m_l)(m/m_l)^(k_l-1) exp(-(m/m_l)^k_l), the
/// two fitted apart by the binned Poisson likelihood (w: the fraction of all N fragments the
/// Weibull part carries, so the part above e_s keeps its share of F). Each part needs 4 bins (3
/// parameters, 1 dof) and 3 non-empty; the small-mass part `min_fragments_small` fragments, the
/// large-mass one `min_fragments_large`. The small part is started from `start` and from m_o x 0.1
/// and x 10 (the least deviance kept) unless `single_start`. One result: status ok only when both
/// parts are (otherwise the first part's failure, named in the note); out_of_limits outside
/// `limits` (the combined fit's); the covariance is block diagonal (the parts share no data);
/// range_split = e_s. Parameters as fit_combined's: "tau", "m_o", "m_l", "k_l", "amplitude" (A),
/// "weibull_weight" (w).
FitResult fit_two_part(const BinnedCounts& data, double lo, double split_mass, std::int64_t min_fragments_small,
                       std::int64_t min_fragments_large, const CombinedStart& start, const CombinedLimits& limits,
                       int max_iterations, bool single_start = false);
/// The two-part density at m (the cut-off power law below the fit's range_split, the Weibull
/// density above it) for the parameters of a fit (has_values()).
double two_part_density(const FitResult& fit, double m);

struct Q3Limits {
  double s_c_min = 1e-3, s_c_max = 1.0;  ///< s <= 1: a larger scale means the law does not describe Q3
  double k_s_min = 0.3, k_s_max = 30.0;
};
/// Two-parameter Weibull Q3 = 1 - exp(-(s/s_c)^k_s), least squares on (size, mid) of the curve's
/// points with size in [size_lo, size_hi] (the whole curve by default; the large fragments' sizes
/// for the study's fit: the same law, constrained by the large sizes only).
/// The least-squares covariance (scaled by SSR/dof) treats the points as independent, which the
/// points of a cumulative curve are not: the bootstrap interval is the one to quote. Needs 4 sizes
/// in the range. Started at s_c = the size where Q3 crosses 1 - 1/e, k_s = `shape_start`; outside
/// `limits`: out_of_limits. range_lo, range_hi: the first and last size fitted. Parameters: "s_c", "k_s".
FitResult fit_q3_weibull(const Q3Curve& curve, double shape_start, int max_iterations, const Q3Limits& limits = {},
                         double size_lo = 0.0, double size_hi = std::numeric_limits<double>::infinity());

/// Bootstrap over `n_units` independent units (the realizations of a speed): `refit(pick)`
/// returns the fits of one resample `pick` (n_units indices drawn with replacement), one per
/// target. Each target's parameters get the percentile interval (`confidence`) and standard
/// deviation of the replicates whose status is ok; boot_valid / boot_resamples count them.
/// Targets without values, or with fewer than 2 ok replicates, get no interval.
void bootstrap_fits(std::span<FitResult* const> targets, std::size_t n_units, std::int64_t resamples, Rng& rng,
                    double confidence,
                    const std::function<std::vector<FitResult>(std::span<const std::size_t>)>& refit);

// ---------------------------------------------------------------------------------------------
// A whole scan.

/// The fragments of one impact, as the fit stage reads them.
struct ImpactFragments {
  double speed_m_s = 0.0;
  std::uint64_t realization_seed = 0;
  std::int64_t n_particles = 0;        ///< spheres of the specimen
  std::vector<double> mass_fraction;   ///< per fragment
  std::vector<std::int64_t> particles; ///< per fragment
};

struct AnalysisConfig {
  int bins_per_decade = 5;
  /// tau range rule (SPEC §5.9): from `range_min_particles` mean sphere masses (m = n/N; below it
  /// the fragments' discreteness shapes F) up to `range_max_mass` (below the large fragments).
  double range_min_particles = 5.0;
  double range_max_mass = 0.05;
  std::int64_t min_fragments = 20;
  double combined_min_particles = 3.0;  ///< lower end of the combined fit, in mean sphere masses
  CombinedStart combined_start;
  CombinedLimits combined_limits;
  double q3_shape_start = 1.0;
  Q3Limits q3_limits;
  /// The study's Q3 fit: the sizes of the large fragments, s in [lo, hi]; default from
  /// the split mass of its F(m) fit, s = (1/40)^(1/3) (params/analysis.toml [q3], the reason there).
  double q3_large_size_lo = 0.2924, q3_large_size_hi = 1.0;
  /// The study's two-part fit of F(m): split mass; lower end in mean sphere masses;
  /// fragments needed above the split (the small-mass part needs min_fragments).
  double two_part_split_mass = 1.0 / 40.0;
  double two_part_min_particles = 3.0;
  std::int64_t two_part_min_large_fragments = 10;
  int max_iterations = 500;
  ThresholdRule rule = ThresholdRule::m2m1_peak;
  double largest_level = 0.5;
  double onset_level = 0.9;  ///< v_onset: mean m_1 first below this (the study's v_th)
  std::int64_t bootstrap_resamples = 1000;
  /// Fewer realizations at a speed: no bootstrap there (nor of v_th, unless every speed has them).
  std::int64_t bootstrap_min_realizations = 5;
  std::uint64_t bootstrap_seed = 1;
  double confidence = 0.68;
};

struct Regimes {
  std::int64_t n_realizations = 0;
  std::int64_t n_not_fragmented = 0;  ///< realizations left in one piece
  std::int64_t n_below_level = 0;     ///< realizations whose largest fragment is < largest_level
  MeanSe largest, second, m2_over_m1, n_fragments;
};

/// The fits of one speed's pooled fragments.
struct VelocityFits {
  FitResult power_law, power_law_mle, q3_weibull, combined;
  FitResult q3_weibull_large;  ///< the study's Q3 fit: the large fragments' sizes only
  FitResult two_part;          ///< the study's F(m) fit in two parts
  /// In this order: the bootstrap's targets and its replicates' fits.
  std::vector<FitResult*> all() {
    return {&power_law, &power_law_mle, &q3_weibull, &combined, &q3_weibull_large, &two_part};
  }
};

struct VelocityAnalysis : VelocityFits {
  double speed_m_s = 0.0;
  Regimes regimes;
  MassHistogram histogram;
  Q3Curve q3;
};

/// A speed read off the mean curves of the scan, with its bootstrap interval over realizations.
struct ScanSpeed {
  ThresholdEstimate estimate;
  bool bootstrapped = false;  ///< estimate ok, every speed with >= bootstrap_min_realizations
  Interval boot;              ///< over the replicates whose status is ok
  std::int64_t boot_valid = 0, boot_resamples = 0;
};

struct ThresholdResult : ScanSpeed {
  ThresholdRule rule = ThresholdRule::m2m1_peak;
};

/// The threshold by the study's definitions, from the same bootstrap replicates as v_th.
struct ThresholdDefinitions {
  ScanSpeed onset;        ///< mean m_1 first below onset_level (interpolated): the study's v_th
  ScanSpeed second_peak;  ///< peak of mean m_2 (parabola vertex), reported by the study on its own
  ScanSpeed m2m1_peak;    ///< peak of mean M2/M1 (the same rule as v_th's m2m1_peak, always computed)
};

struct StudyAnalysis {
  std::vector<VelocityAnalysis> velocities;  ///< ascending speed
  ThresholdResult threshold;                 ///< config.rule
  ThresholdResult threshold_other;           ///< the other rule, for comparison
  ThresholdDefinitions definitions;          ///< the study's threshold definitions
  double two_part_split_edge = 0.0;          ///< the bin edge of the two-part fits (split_edge)
  std::vector<double> edges;                 ///< F(m) bins, shared by all velocities
  std::int64_t n_impacts = 0;
};

/// Groups the impacts by speed, computes regimes, F(m), Q3 and all fits with their bootstrap
/// (stream k of the bootstrap seed for the k-th speed, stream V for v_th), v_th by both rules and
/// the study's threshold definitions (on v_th's replicates).
/// Impacts are sorted by (speed, realization seed) first, so input order does not matter.
StudyAnalysis analyze_study(std::vector<ImpactFragments> impacts, const AnalysisConfig& config);

}  // namespace fragsim::analysis
