// The speed-accuracy map: the error of a knob's setting against a reference, for the
// elastic scene (deterministic: sampled series against a Richardson-extrapolated reference) and
// for the breaking impact (statistical: ensemble means against the reference ensemble's, in units
// of their standard error). No I/O: the tradeoff stage reads the runs and writes tradeoff.h5.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "fragsim/analysis/statistics.hpp"  // MeanSe, mean_and_se

namespace fragsim::analysis {

/// y(t) at `t_query` by linear interpolation of samples with ascending `t`; NaN outside [t0, tn].
double interpolate(std::span<const double> t, std::span<const double> y, double t_query);

/// Richardson extrapolation to h -> 0 of a quantity of order `order` in the step h, from its values
/// at h (coarse) and h/2 (fine): (2^p fine - coarse) / (2^p - 1).
double richardson(double coarse, double fine, int order);

/// When the force falls below `fraction` of its peak after the peak (the end of the contact, t_1%
/// with fraction 0.01), interpolated linearly between the samples around the crossing: unlike the
/// first sample below it, it does not move with the sampling step. NaN when it never does.
double release_time_s(std::span<const double> time_s, std::span<const double> force_N, double fraction);

/// One run of the elastic scene (unbreakable beams) as the map compares it: the series on its own
/// samples and the summary quantities. Every run starts from the same state (realization 0).
struct ElasticRun {
  std::vector<double> time_s, plate_force_N, center_of_mass_z_m, elastic_J;  ///< elastic: beams + contacts
  double contact_time_s = 0.0;   ///< the release time (release_time_s at 1 %), from t = 0
  double peak_elastic_J = 0.0;   ///< max of elastic_J
  double diameter_m = 0.0;       ///< D: the unit of the centre-of-mass error
  double energy_balance_error = 0.0;  ///< the run's own max |E(t) - E(0)| / E(0)
};

/// The reference solution: the fine run's samples, each series and quantity extrapolated with the
/// coarse run (interpolated onto them). `floor_*`: |fine - extrapolated|, the error left in the
/// finest run, i.e. the resolution of every error measured against this reference.
struct ElasticReference {
  ElasticRun run;
  double floor_force_rms = 0.0, floor_com_max_D = 0.0, floor_contact_time = 0.0, floor_peak_elastic = 0.0;
};
ElasticReference richardson_reference(const ElasticRun& coarse, const ElasticRun& fine, int order);

/// Errors of one run against the reference, each relative (the centre of mass over D). The series
/// errors use the run's samples inside the reference's time span (the reference interpolated).
struct ElasticErrors {
  double force_rms = 0.0;      ///< rms(F - F_ref) / rms(F_ref)
  double com_max_D = 0.0;      ///< max |z - z_ref| / D
  double contact_time = 0.0;   ///< |t_c - t_c,ref| / t_c,ref
  double peak_elastic = 0.0;   ///< |max U - max U_ref| / max U_ref
  double energy_balance = 0.0; ///< the run's own balance error
};
ElasticErrors elastic_errors(const ElasticRun& run, const ElasticRun& reference);

/// One realization of the breaking impact: what the ensembles compare.
struct EnsembleMember {
  double largest = 0.0;             ///< m_1, mass fraction of the largest fragment
  double broken_fraction = 0.0;     ///< broken beams / beams
  double fragments = 0.0;           ///< fragment count
  double dissipated_fraction = 0.0; ///< dissipated energy / E(0)
  std::vector<double> mass_fractions;  ///< every fragment's m
};

/// (a - b) / sqrt(se_a^2 + se_b^2), Welch's statistic; 0 when both ensembles agree exactly (no
/// spread and equal means), +-inf when the means differ without spread.
double difference_in_se(const MeanSe& a, const MeanSe& b);

/// Fragments of one realization per bin of log_bin_edges(m_min, 1, per_decade) (the fit stage's F(m)
/// bins), with m = 1, the sphere left whole, in a last bin of its own: the bins both ensembles share.
std::vector<double> mass_histogram(std::span<const double> mass_fractions, double m_min, int bins_per_decade);

/// Distance between two ensembles' F(m) histograms: the rms over bins (where either ensemble has
/// fragments) of the bin's difference_in_se of the per-realization counts. Near 1 or below for
/// ensembles of one distribution; 0 for identical ones; +inf when a bin's counts differ while
/// neither ensemble spreads there (no standard error to measure the difference in).
double histogram_distance(const std::vector<EnsembleMember>& a, const std::vector<EnsembleMember>& b,
                          double m_min, int bins_per_decade);

/// A setting's ensemble against the reference's.
struct EnsembleComparison {
  MeanSe largest, broken_fraction, fragments, dissipated_fraction;
  double z_largest = 0.0, z_broken_fraction = 0.0, z_fragments = 0.0, z_dissipated_fraction = 0.0;
  double histogram_distance = 0.0;
  double max_abs_z = 0.0;  ///< the largest |z| of the four means
};
EnsembleComparison compare_ensembles(const std::vector<EnsembleMember>& setting,
                                     const std::vector<EnsembleMember>& reference, double m_min,
                                     int bins_per_decade);

/// The statistical error against the number of realizations: the reference ensemble's first n
/// realizations, n = 2, 4, 8, ... and all of them.
struct RealizationRow {
  std::size_t realizations = 0;
  MeanSe largest, broken_fraction, fragments, dissipated_fraction;
};
std::vector<RealizationRow> realization_curve(const std::vector<EnsembleMember>& reference);

/// Realizations a mean needs for standard error `target_se`, from a sample standard deviation:
/// ceil((sd / target)^2), at least 2.
std::int64_t realizations_for(double sample_sd, double target_se);

/// Indices of the Pareto-optimal points (no other point has both lower cost and lower error, one
/// strictly), in ascending cost.
std::vector<std::size_t> pareto_front(std::span<const double> cost, std::span<const double> error);

}  // namespace fragsim::analysis
