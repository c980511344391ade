// The tensile test's settings ([calibrate.test], [calibrate.analysis]) as the calibrate and survey
// stages read them, their typed configurations, and the check that a bar's thresholds were drawn
// with the given scales.
#pragma once

#include <string>
#include <vector>

#include "fragsim/io/artifact.hpp"
#include "fragsim/io/params.hpp"
#include "fragsim/scenes/tensile/tensile.hpp"
#include "fragsim/stagelib/material.hpp"

namespace fragsim::stagelib {

struct TensileSettings {
  scenes::TensileConfig test;  ///< cross section and rate are the caller's
  scenes::TensileWindow window;
};

/// Reads every key of [calibrate.test] but the rates, and [calibrate.analysis].
TensileSettings read_tensile_settings(io::ParamReader& r);

/// Reads [calibrate.targets] (SPEC §3); `fit_poisson_ratio` is the loop's and left as given.
void read_calibration_targets(io::ParamReader& r, scenes::CalibrationTargets& targets);

/// The calibrate stage's parameters, typed: its scope and its reader together.
struct CalibrateStageConfig {
  static std::vector<std::string> scope() {
    return {"particles", "beams", "calibrate.test", "calibrate.analysis", "calibrate.targets", "calibrate.loop"};
  }
  Material material;  ///< particles.*, beams.*
  scenes::CalibrationConfig calibration;  ///< the test (cross section the caller's), window, targets, loop
};
/// Reads every key of CalibrateStageConfig::scope() and finishes the reader.
CalibrateStageConfig read_calibrate_config(io::ParamReader& r);

/// The survey stage's parameters, typed: its scope and its reader together.
struct SurveyStageConfig {
  static std::vector<std::string> scope() {
    return {"particles", "beams", "calibrate.test", "calibrate.analysis", "calibrate.targets", "calibrate.survey"};
  }
  Material material;
  TensileSettings settings;
  scenes::CalibrationTargets targets;  ///< what the table scores against
  std::vector<double> strain_rates_1_s;  ///< calibrate.survey: one test per rate
};
/// Reads every key of SurveyStageConfig::scope() and finishes the reader.
SurveyStageConfig read_survey_config(io::ParamReader& r);

/// Opens the bar specimen for the tensile test: a specimen artifact of shape "bar" whose
/// thresholds (P6) were drawn at bond with the scales and shape of `m`; throws io::ArtifactError
/// naming the file otherwise, or, for other threshold parameters, a ParamError naming the key and
/// the bar ("rebuild the specimen or restore the value").
io::ArtifactReader open_tensile_bar(const std::filesystem::path& path, const Material& m, const io::ParamReader& r);

/// Refuses a bar the test cannot use with these parameters: spheres that contradict
/// particles.spheres.* (check_specimen_matches), clamp layers that leave no gauge, or a beam diameter beams.elastic.diameter_m
/// above kMaxBeamAspect times the bar's mean beam length (a "beam" thicker than it is long, whose
/// stiffness d^4 would shrink the step without end).
void check_tensile_bar(const BondedSpecimen& bar, const Material& m, const scenes::TensileConfig& test,
                       const io::ParamReader& r, const std::string& bar_path);
inline constexpr double kMaxBeamAspect = 4.0;

/// Refuses, naming the key most likely behind it, a tensile test that would run without end.
[[noreturn]] void refuse_too_long(const scenes::TensileTooLong& e, const io::ParamReader& r,
                                  const scenes::TensileConfig& test);

}  // namespace fragsim::stagelib
