// Schema "fragsim.survey" (kSurveyVersion): Table 1 from the study's own micro parameters, one model
// variant per artifact, written by `survey`; read by `tradeoff` (one rate per run) and
// pipeline/report/table1.py. Layout in docs/artifacts.md, whose tables fragsim-schema generates from
// the schema function in survey_artifact.cpp.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "fragsim/io/artifact.hpp"
#include "fragsim/io/schema.hpp"
#include "fragsim/scenes/tensile/tensile.hpp"
#include "fragsim/stagelib/schema_groups.hpp"

namespace fragsim::stagelib {

inline constexpr const char* kSurveySchema = "fragsim.survey";
inline constexpr std::int64_t kSurveyVersion = 1;

/// One tensile test of the survey.
struct SurveyRun {
  double strain_rate_1_s = 0.0;
  scenes::TensileCurve curve;
  scenes::TensileResult result;
};

/// One rate as the artifact holds it: a row of /rates and the group /curves/r<k>.
struct SurveyRate {
  double strain_rate_1_s = 0.0, youngs_modulus_Pa = 0.0, youngs_modulus_se_Pa = 0.0, poisson_ratio = 0.0,
         poisson_ratio_se = 0.0, strength_Pa = 0.0, failure_strain = 0.0, linearity = 0.0,
         broken_beams_at_peak = 0.0, stress_intercept_Pa = 0.0, dt_s = 0.0;
  std::int64_t steps = 0;
  bool failed = false;
  std::vector<double> strain, stress_Pa, strain_lateral, strain_zz;
  std::vector<std::int64_t> broken_beams;
};

struct SurveyRecord {
  MicroRecord micro;
  bool hertz_between_bonded = false;
  std::int64_t n_particles = 0, n_beams = 0;
  scenes::CalibrationTargets targets;
  std::vector<SurveyRate> rates;
};

/// /rates/* (one row per rate: E, nu, strength, failure strain, linearity, broken beams at the
/// peak), /curves/r<k>/* (strain, stress, lateral strain, broken beams) and the variant.
void write_survey(const std::filesystem::path& target, const scenes::MicroParams& micro, bool contacts_between_bonded,
                  const scenes::CalibrationTargets& targets, std::size_t n_particles, std::size_t n_beams,
                  const std::vector<SurveyRun>& runs, io::Provenance provenance);
/// The rows of /rates (not the curves), with the reader's checks.
std::vector<SurveyRate> read_survey_rates(const io::ArtifactReader& reader);
/// The fields of fragsim.survey, for fragsim-schema.
std::vector<io::schema::Field> survey_fields();

}  // namespace fragsim::stagelib
