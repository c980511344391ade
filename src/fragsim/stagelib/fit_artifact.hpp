// Schema "fragsim.fit" v3: the statistics and fits of a velocity scan (SPEC §5.8–5.10), with the
// study's own definitions beside, and the meridional crack spacing over realizations (§5.4),
// written by `fit` in the analysis library's own result types. Layout in docs/artifacts.md, whose
// tables fragsim-schema generates from the schema function in fit_artifact.cpp; the report's
// macros (results.tex) are written from this artifact by pipeline/report/results.py.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "fragsim/analysis/cracks.hpp"
#include "fragsim/analysis/fits.hpp"
#include "fragsim/io/artifact.hpp"
#include "fragsim/io/schema.hpp"
#include "fragsim/stagelib/fragments_artifact.hpp"

namespace fragsim::stagelib {

inline constexpr const char* kFitSchema = "fragsim.fit";
inline constexpr std::int64_t kFitVersion = 3;  // 2: crack spacing per speed; 3: the study's definitions

/// One impact of the scan (a row of /realizations).
struct FitRealization {
  double speed_m_s = 0.0;
  std::int64_t realization_seed = 0;
  analysis::FragmentSummary summary;
  std::int64_t n_cracks = 0;
  double crack_spacing_rad = 0.0;  ///< 0: undefined
};

struct FitRecord {
  // settings, as used
  std::int64_t n_particles = 0, bins_per_decade = 0, bootstrap_resamples = 0, bootstrap_min_realizations = 0;
  double confidence = 0.0, largest_level = 0.0, range_min_particles = 0.0, range_max_mass = 0.0,
         combined_min_particles = 0.0;
  // the study's definitions, settings as used
  double onset_level = 0.0, q3_large_size_lo = 0.0, q3_large_size_hi = 0.0, two_part_split_mass = 0.0,
         two_part_min_particles = 0.0;
  std::int64_t two_part_min_large_fragments = 0;
  double two_part_speed_m_s = 0.0;  ///< the design's speed for the report's two-part fit (0: none named)
  CracksParams cracks;              ///< the settings the fragments were labelled with (scalars only)
  std::vector<FitRealization> realizations;  ///< sorted by speed and seed
  analysis::StudyAnalysis study;             ///< per speed (ascending), v_th and the study's definitions
  std::vector<analysis::SpacingSummary> crack_spacing;  ///< per speed of `study`
};

/// "120", "92.5": the speed as in the pipeline's file names (v<speed>).
std::string speed_key(double speed_m_s);

void write_fit(const std::filesystem::path& target, const FitRecord& record, io::Provenance provenance);
FitRecord read_fit(const io::ArtifactReader& reader);
/// The fields of fragsim.fit, for fragsim-schema.
std::vector<io::schema::Field> fit_fields();

}  // namespace fragsim::stagelib
