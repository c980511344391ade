// Statistics over the realizations of a velocity and across velocities (SPEC §5.8–5.9): means and
// standard errors, the mass density F(m) on logarithmic bins, the mass-weighted cumulative size
// distribution Q3(s), bootstrap resampling and the threshold velocity v_th.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "fragsim/engine/weibull.hpp"

namespace fragsim::analysis {

/// Mean and standard error sd/sqrt(n) (sd with n-1). se is 0 when n < 2 (undefined: see n).
struct MeanSe {
  double mean = 0.0;
  double se = 0.0;
  std::size_t n = 0;
};
MeanSe mean_and_se(std::span<const double> values);

/// Logarithmic bin edges 10^(j/b), j from floor(b log10 lo) to ceil(b log10 hi) (b bins per
/// decade), so every value in [lo, hi] falls in a bin and edges do not depend on the data
/// beyond its range. Requires 0 < lo <= hi.
std::vector<double> log_bin_edges(double lo, double hi, int per_decade);
/// Bin of x for `edges` (bins [e_k, e_k+1), the last one closed); -1 outside.
std::ptrdiff_t bin_index(std::span<const double> edges, double x);

/// F(m) (SPEC §5.9): fragments of all realizations pooled, density_k = n_k / (N dm_k) with N the
/// number of fragments of all realizations, so sum_k density_k dm_k = 1 (a probability density per
/// fragment, the realizations weighted by their fragment counts). density_se is the Poisson error
/// sqrt(n_k) / (N dm_k).
struct MassHistogram {
  std::vector<double> edges;          ///< (B+1)
  std::vector<double> centre;         ///< (B) geometric centre sqrt(e_k e_k+1)
  std::vector<std::int64_t> counts;   ///< (B)
  std::vector<double> density;        ///< (B)
  std::vector<double> density_se;     ///< (B)
  std::int64_t n_fragments = 0;       ///< N
};
/// `realizations[r]`: mass fractions of the fragments of realization r (all inside the edges).
MassHistogram mass_histogram(const std::vector<std::vector<double>>& realizations, std::span<const double> edges);

/// Q3(s) (SPEC §5.9): mass of the fragments of size <= s over the total mass, all realizations
/// pooled (each carries the whole sphere's mass, so this is the mean of the realizations' Q3).
struct Q3Curve {
  std::vector<double> size;  ///< distinct sizes, ascending
  std::vector<double> q3;    ///< Q3 at size[j] (the step's upper value)
  std::vector<double> mid;   ///< middle of the step at size[j]: (Q3(s-) + Q3(s))/2, what fits use
};
/// `sizes[r]`, `weights[r]`: sizes and masses (any unit) of the fragments of realization r.
Q3Curve q3_curve(const std::vector<std::vector<double>>& sizes, const std::vector<std::vector<double>>& weights);

/// Uniform index in [0, n) by rejection from 64 random bits (no modulo bias, no library
/// distribution, so the same on every platform).
std::size_t uniform_index(Rng& rng, std::size_t n);
/// One bootstrap resample of n units: n indices drawn with replacement.
std::vector<std::size_t> resample(Rng& rng, std::size_t n);
using fragsim::stream_seed;  // engine/weibull.hpp

/// Percentile interval of bootstrap replicates: the (1-c)/2 and (1+c)/2 quantiles (linear
/// interpolation between order statistics, type 7) and their standard deviation.
struct Interval {
  double lo = 0.0, hi = 0.0, se = 0.0;
  std::size_t n = 0;
};
Interval percentile_interval(std::vector<double> values, double confidence);

/// The threshold velocity v_th (SPEC §5.8) from the mean curves of a velocity scan.
enum class ThresholdRule {
  m2m1_peak,      ///< the maximum of M2/M1: vertex of the parabola through the largest mean and its two neighbours
  largest_level,  ///< the first downward crossing of `level` by the mean largest mass, linear interpolation
};
std::string_view to_string(ThresholdRule rule);
enum class ThresholdStatus {
  ok,             ///< bracketed by the scan
  at_lower_edge,  ///< peak at the lowest speed, or the largest already below the level there: v_th <= v_min
  at_upper_edge,  ///< peak at the highest speed, or the largest never below the level: v_th >= v_max
  undefined,      ///< no peak (flat curve, a single speed)
};
std::string_view to_string(ThresholdStatus status);
struct ThresholdEstimate {
  ThresholdStatus status = ThresholdStatus::undefined;
  double speed_m_s = 0.0;  ///< v_th when ok; the edge speed at an edge; 0 when undefined
};
/// `speeds` strictly ascending; `largest`, `m2_over_m1`: the mean curves at those speeds.
ThresholdEstimate threshold_velocity(std::span<const double> speeds, std::span<const double> largest,
                                     std::span<const double> m2_over_m1, ThresholdRule rule, double level);

/// The two rules on any mean curve over a scan (`speeds` strictly ascending); threshold_velocity
/// applies them to m_1 and M2/M1, the study's definitions to m_1 at another level and to m_2.
/// The speed where `curve` first falls below `level`: linear interpolation between the speeds
/// around the crossing; below it at the first speed at_lower_edge, never below at_upper_edge.
ThresholdEstimate level_crossing_speed(std::span<const double> speeds, std::span<const double> curve, double level);
/// The speed of the maximum of `curve`: the vertex of the parabola through the largest value and
/// its two neighbours (clamped to their interval); at the first or last speed the edge statuses;
/// flat or a single speed: undefined.
ThresholdEstimate peak_speed(std::span<const double> speeds, std::span<const double> curve);

}  // namespace fragsim::analysis
