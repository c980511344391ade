// Schema of the survey artifact (survey stage: Table 1 from the study's own micro
// parameters, one model variant per artifact; layout in docs/artifacts.md).
#pragma once

#include <filesystem>
#include <vector>

#include "fragsim/io/artifact.hpp"
#include "fragsim/scenes/tensile/tensile.hpp"

namespace fragsim::stagelib {

inline constexpr const char* kSurveySchema = "fragsim.survey";
inline constexpr std::int64_t kSurveyVersion = 1;

/// One tensile test of the survey.
struct SurveyRun {
  double strain_rate_1_s = 0.0;
  scenes::TensileCurve curve;
  scenes::TensileResult result;
};

/// /rates/* (one row per rate: E, nu, strength, failure strain, linearity, broken fraction at
/// the peak), /curves/r<k>/* (strain, stress, lateral strain, broken beams) and the variant.
void write_survey(const std::filesystem::path& target, const scenes::MicroParams& micro, bool contacts_between_bonded,
                  const scenes::CalibrationTargets& targets, std::size_t n_particles, std::size_t n_beams, const std::vector<SurveyRun>& runs, io::Provenance provenance);

}  // namespace fragsim::stagelib
