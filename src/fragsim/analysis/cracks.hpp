// Meridional cracks of one impact (SPEC §5.4): the broken beams' positions projected onto the
// plane normal to the load axis, the angular distribution g(theta) of pairs of broken beams by the
// separation of their azimuths about the axis, at several times, and the mean angular spacing of
// the meridional cracks from the number of cracks. No I/O.
//
// The load axis is the vertical line (along z, the load direction) through the centre of mass of
// the initial configuration. A broken beam's azimuth is theta = atan2(y - y_c, x - x_c) of its
// midpoint at the time of breaking. Two zones whose breaks belong to no meridional plane are left
// out: midpoints within `axis_exclusion_fraction` of the specimen's horizontal radius R_h of the
// axis (the crushed cone above the contact disc, where the azimuth is also ill-defined), and
// midpoints less than `plate_exclusion_fraction` of the specimen's height H above the plate when
// they broke (the contact zone, crushed under the load). R_h = max_i (horizontal distance of
// sphere i from the axis + r_i) and H = max_i (z_i + r_i) - z_plate, in the initial state.
//
// g(theta): the unordered pairs of the N kept azimuths, counted by their angular separation
// d in [0, pi] (d = the smaller of the two arcs), in `theta_bins` bins of width pi/G,
// g_c = pairs_c / (C(N,2) / G): uniformly scattered azimuths give g = 1 in every bin, and the mean
// of g over the bins is exactly 1. Pair counts are exact (a sweep over the sorted azimuths per bin
// edge, O(N G), no pair loop). For uniform azimuths the count of a bin is a degenerate
// U-statistic: its variance is exactly C(N,2) p (1-p), p = 1/G, so g's sampling error under that
// null is sqrt((G-1)/C(N,2)) (`null_se`).
//
// Spacing: a meridional crack is a concentration of broken beams at one azimuth. The azimuths are
// histogrammed in kAzimuthBins (1 degree) bins around the circle and smoothed with a circular
// Gaussian of standard deviation `peak_smoothing_deg`; the profile is reported relative to its
// uniform level lambda = N / 360 (1 = uniform), with its null standard error
// sqrt(sum_k w_k^2 / lambda) (Poisson counts; w the kernel weights). A crack is a local maximum
// whose prominence (its height above the higher of the two lowest points that separate it from a
// higher maximum on either side, or from itself around the circle) is at least `peak_prominence`
// null standard errors: for uniformly scattered azimuths (7.5 degree smoothing) the largest
// spurious prominence exceeds 6 of them in 1.1-1.5 % of impacts, 6.5 in 0.35 %, at any N
// (simulated; tests/unit/test_cracks.cpp checks the 6). With n >= 2
// cracks the n gaps between neighbouring cracks add up to 2 pi, so their mean, the mean angular
// spacing, is 2 pi / n, however irregular the cracks are. Cracks closer than about 2.5 smoothing
// widths (~20 degrees) merge into one peak, so the rule resolves up to ~18 cracks. Fewer than `min_breaks` kept azimuths:
// "too_few_breaks"; one crack: "single_crack"; none: "no_crack" (spacing undefined in all three).
//
// Cracks over time (the study's reading of g(theta) "at several times"): the rule above
// is applied at every recorded time (only the breaks up to it), giving the crack count per time.
// The crack onset is the first recorded time, in ascending order, at which at least
// `onset_min_cracks` peaks stand above the null band by the prominence rule (with at least
// `min_breaks` kept azimuths); its resolution is that of `times_contact_times` (the onset lies
// between the previous recorded time and it). None by the end: no onset ("no_onset"). The spacing
// at the onset is that row's 2 pi / n (defined when n >= 2), the spacing at the end the end row's.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "fragsim/analysis/statistics.hpp"
#include "fragsim/engine/vec.hpp"

namespace fragsim::analysis {

struct CrackConfig {
  /// Times of g(theta), in contact times after first contact (ascending, > 0); the end of the
  /// run is always added. Times at or after the end are dropped.
  std::vector<double> times_contact_times{0.25, 0.5, 1.0, 2.0};
  double axis_exclusion_fraction = 0.25;   ///< of R_h, in [0, 1)
  double plate_exclusion_fraction = 0.15;  ///< of H, in [0, 1)
  int theta_bins = 36;                     ///< G, bins of g on [0, pi]
  std::int64_t min_breaks = 50;            ///< fewer kept azimuths: too_few_breaks
  double peak_smoothing_deg = 7.5;         ///< kernel of the azimuthal profile
  double peak_prominence = 6.0;            ///< of a crack, in null standard errors of the profile
  int onset_min_cracks = 2;                ///< the onset: the first time with at least this many cracks
};

/// Bins of the azimuthal profile around the circle (1 degree each).
inline constexpr int kAzimuthBins = 360;

/// The pairs of azimuths by angular separation (see the file comment).
struct AngularPairs {
  std::int64_t n = 0;               ///< azimuths
  std::vector<std::int64_t> pairs;  ///< (G) unordered pairs per separation bin; they sum to C(n,2)
  std::vector<double> g;            ///< (G) pairs / (C(n,2)/G); 0 when n < 2
  double null_se = 0.0;             ///< sqrt((G-1)/C(n,2)): g's standard error for uniform azimuths
};
/// `azimuth_rad`: any real angles (taken modulo 2 pi). `bins` >= 1.
AngularPairs angular_pairs(std::span<const double> azimuth_rad, int bins);

/// Edges k pi / G, k = 0..G, and centres (k + 1/2) pi / G of the separation bins.
std::vector<double> separation_bin_edges(int bins);
std::vector<double> separation_bin_centres(int bins);

/// The smoothed azimuthal distribution and its significant peaks (the cracks).
struct AzimuthProfile {
  std::vector<double> density;            ///< (kAzimuthBins) relative to uniform; 0 when n = 0
  double null_se = 0.0;                   ///< standard error of `density` for uniform azimuths
  std::vector<double> crack_azimuth_rad;  ///< centres of the bins of the cracks' peaks, ascending in [0, 2 pi)
  std::vector<double> crack_prominence;   ///< their prominences, in null standard errors
};
/// Centres (k + 1/2) 2 pi / kAzimuthBins of the profile's bins.
std::vector<double> azimuth_bin_centres();
AzimuthProfile azimuth_profile(std::span<const double> azimuth_rad, double smoothing_deg, double min_prominence);

enum class SpacingStatus { ok, too_few_breaks, single_crack, no_crack };
std::string_view to_string(SpacingStatus status);

struct SpacingEstimate {
  SpacingStatus status = SpacingStatus::too_few_breaks;
  int cracks = 0;            ///< n, the significant peaks (0 with too few breaks)
  double spacing_rad = 0.0;  ///< 2 pi / n when ok (n >= 2), else 0
};
/// The spacing rule of the file comment, from the profile of `n_azimuths` kept azimuths.
SpacingEstimate crack_spacing(const AzimuthProfile& profile, std::int64_t n_azimuths, const CrackConfig& config);
/// Both steps on raw azimuths.
SpacingEstimate crack_spacing(std::span<const double> azimuth_rad, const CrackConfig& config);

/// The load axis (SPEC §5.4): the vertical line through the centre of mass of the initial
/// configuration; its x and y.
struct LoadAxis {
  double x_m = 0.0, y_m = 0.0;
};
LoadAxis load_axis(std::span<const double> mass_kg, std::span<const Vec3> initial_position_m);

/// One impact's spheres and broken beams, as the break analyses (the cracks here, the first
/// damage in first_damage.hpp) read them: views into the impact artifact's data.
struct ImpactBreaks {
  std::span<const double> mass_kg;           ///< (N)
  std::span<const Vec3> initial_position_m;  ///< (N)
  std::span<const double> break_time_s;      ///< (B)
  std::span<const Vec3> break_midpoint_m;    ///< (B), at the time of breaking
  double first_contact_time_s = -1.0;        ///< < 0: never touched
  double plate_z_m = 0.0;                    ///< the plate's surface (load along -z)
};
/// The load axis of `in`'s spheres, once their spans and the breaks' agree in length (else
/// std::invalid_argument, its message led by `who`).
LoadAxis load_axis(const ImpactBreaks& in, std::string_view who);

/// What the crack analysis reads beyond the breaks.
struct CrackInput : ImpactBreaks {
  std::span<const double> radius_m;  ///< (N)
  double contact_time_s = -1.0;      ///< <= 0: not measured (then only the end)
  double end_time_s = 0.0;
};

struct CrackAnalysis {
  double axis_x_m = 0.0, axis_y_m = 0.0;  ///< the load axis
  double horizontal_radius_m = 0.0;       ///< R_h
  double exclusion_radius_m = 0.0;        ///< axis_exclusion_fraction R_h
  double height_m = 0.0;                  ///< H
  double exclusion_height_m = 0.0;        ///< plate_exclusion_fraction H
  std::vector<double> theta_edges_rad, theta_centre_rad;  ///< (G+1), (G)
  std::vector<double> azimuth_centre_rad;                 ///< (kAzimuthBins)
  // per time, ascending; the last row is the end of the run (every break)
  std::vector<double> time_s;
  std::vector<std::int64_t> n_breaks;     ///< broken beams up to the time
  std::vector<AngularPairs> pairs;        ///< of the kept azimuths
  std::vector<AzimuthProfile> profile;
  std::vector<SpacingEstimate> spacing;
  /// The impact's estimate: the end row's (the final crack pattern).
  [[nodiscard]] const SpacingEstimate& estimate() const { return spacing.back(); }
  /// The crack onset: the first row with at least onset_min_cracks cracks; -1: none.
  std::ptrdiff_t onset_row = -1;
};
/// The first row of `spacing` (ascending times) with at least `min_cracks` cracks (status not
/// too_few_breaks); -1 when there is none.
std::ptrdiff_t crack_onset_row(std::span<const SpacingEstimate> spacing, int min_cracks);
CrackAnalysis analyze_cracks(const CrackInput& input, const CrackConfig& config);

/// The spacing over the realizations of a speed: mean and standard error of 2 pi / n and of n
/// over the realizations whose estimate is defined (spacing > 0, i.e. n >= 2).
struct SpacingSummary {
  std::int64_t n_defined = 0;
  MeanSe spacing_rad, cracks;
};
SpacingSummary summarize_spacing(std::span<const std::int64_t> cracks, std::span<const double> spacing_rad);

}  // namespace fragsim::analysis
