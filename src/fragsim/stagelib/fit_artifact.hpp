// Schema "fragsim.fit" v3: the statistics and fits of a velocity scan (SPEC §5.8–5.10), with the
// study's own definitions beside, and the meridional crack spacing over realizations
// (§5.4), written
// by `fit` together with the LaTeX macro file the report quotes. Layout and macro names in
// docs/artifacts.md. Plain structs: the artifact code does not depend on the analysis library.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "fragsim/io/artifact.hpp"
#include "fragsim/stagelib/fragments_artifact.hpp"

namespace fragsim::stagelib {

inline constexpr const char* kFitSchema = "fragsim.fit";
inline constexpr std::int64_t kFitVersion = 3;  // 2: crack spacing per speed; 3: the study's definitions

struct FitParameterRecord {
  std::string name;
  double value = 0.0, se = 0.0;  ///< se from the covariance
  bool bootstrapped = false;
  double boot_se = 0.0, boot_lo = 0.0, boot_hi = 0.0;
};

struct FitEntryRecord {
  std::string status;  ///< ok, not_fragmented, insufficient_data, failed, out_of_limits
  std::string note;
  std::vector<FitParameterRecord> params;  ///< empty unless status is ok or out_of_limits
  double range_lo = 0.0, range_hi = 0.0, objective = 0.0;
  double range_split = 0.0;  ///< two_part: the bin edge between its parts (0 for the others)
  std::int64_t n_points = 0, n_fragments = 0, dof = 0, boot_valid = 0, boot_resamples = 0;
  [[nodiscard]] const FitParameterRecord* param(const std::string& name) const;
};

/// The fits of a velocity, in this order: the project's four, then the study's Q3 over the large
/// fragments and its two-part F(m).
inline const std::vector<std::string> kFitNames{"power_law", "power_law_mle", "q3_weibull", "combined",
                                                "q3_weibull_large", "two_part"};

struct DistributionRecord {
  double speed_m_s = 0.0;
  std::int64_t n_realizations = 0, n_fragments = 0;
  std::vector<std::int64_t> counts;  ///< per bin of FitRecord::bin_edges
  std::vector<double> density, density_se;
  std::vector<double> q3_size, q3, q3_mid;
  std::map<std::string, FitEntryRecord> fits;  ///< keys: kFitNames
};

struct ThresholdRecord {
  std::string rule;    ///< m2m1_peak or largest_level; for the study's definitions onset, second_peak, m2m1_peak
  std::string status;  ///< ok, at_lower_edge, at_upper_edge, undefined
  double speed_m_s = 0.0;
  bool bootstrapped = false;
  double boot_lo = 0.0, boot_hi = 0.0, boot_se = 0.0;
  std::int64_t boot_valid = 0, boot_resamples = 0;
};

/// The crack spacing over the realizations of each speed (SPEC §5.4; group /cracks), from the
/// fragments artifacts' /cracks estimates.
struct CrackSpacingRecord {
  CracksParams params;  ///< the settings the fragments were labelled with (scalars only)
  // per speed (rows of /regimes/speed_m_s): over the realizations whose spacing is defined
  std::vector<std::int64_t> n_defined;
  std::vector<double> spacing_mean_rad, spacing_se_rad, cracks_mean, cracks_se;
};

struct FitRecord {
  // settings, as used
  std::int64_t n_particles = 0, n_impacts = 0, bins_per_decade = 0, bootstrap_resamples = 0,
               bootstrap_min_realizations = 0;
  double confidence = 0.0, largest_level = 0.0, range_min_particles = 0.0, range_max_mass = 0.0,
         combined_min_particles = 0.0;
  // the study's definitions, settings as used
  double onset_level = 0.0, q3_large_size_lo = 0.0, q3_large_size_hi = 0.0, two_part_split_mass = 0.0,
         two_part_split_edge = 0.0, two_part_min_particles = 0.0;
  std::int64_t two_part_min_large_fragments = 0;
  double two_part_speed_m_s = 0.0;  ///< the design's speed for the report's two-part fit (0: none named)
  // per impact
  std::vector<double> realization_speed_m_s, realization_largest, realization_second, realization_m2_over_m1;
  std::vector<std::int64_t> realization_seed, realization_n_fragments, realization_n_singletons;
  std::vector<std::int64_t> realization_n_cracks;
  std::vector<double> realization_crack_spacing_rad;     ///< 0: undefined
  // per speed, ascending
  std::vector<double> speed_m_s;
  std::vector<std::int64_t> n_realizations, n_not_fragmented, n_below_level;
  std::vector<double> largest_mean, largest_se, second_mean, second_se, m2_over_m1_mean, m2_over_m1_se,
      n_fragments_mean, n_fragments_se;
  ThresholdRecord threshold, threshold_other;
  ThresholdRecord onset, second_peak, m2m1_peak;  ///< the study's definitions (group /threshold_definitions)
  std::vector<double> bin_edges, bin_centre;
  std::vector<DistributionRecord> distributions;  ///< one per speed, same order
  CrackSpacingRecord cracks;
};

/// "120", "92.5": the speed as in the pipeline's file names (v<speed>).
std::string speed_key(double speed_m_s);

void write_fit(const std::filesystem::path& target, const FitRecord& record, io::Provenance provenance);
FitRecord read_fit(const io::ArtifactReader& reader);

/// The LaTeX macro file (docs/artifacts.md, "results.tex"), written atomically (temporary file in
/// the same folder, fsync, rename). `scale`: the scale's name as the report should print it.
/// `prefix` (letters only, may be empty) is prepended to every name the file defines (\fsv ->
/// \<prefix>fsv, \vth -> \<prefix>vth), so that a report can load two macro files.
void write_results_macros(const std::filesystem::path& target, const FitRecord& record, const std::string& scale,
                          const std::string& prefix = "");
/// Whether `prefix` is a valid macro prefix: ASCII letters only (the empty prefix included).
bool valid_macro_prefix(const std::string& prefix);

}  // namespace fragsim::stagelib
