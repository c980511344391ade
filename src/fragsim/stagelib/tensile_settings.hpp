// The tensile test's settings ([calibrate.test], [calibrate.analysis]) as the calibrate and survey
// stages read them, and the check that a bar's thresholds were drawn with the given scales.
#pragma once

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

/// Opens the bar specimen for the tensile test: a specimen artifact of shape "bar" whose
/// thresholds (P6) were drawn at bond with the scales and shape of `m`; throws io::ArtifactError
/// naming the file (and the key) otherwise ("rebuild the specimen").
io::ArtifactReader open_tensile_bar(const std::filesystem::path& path, const Material& m);

}  // namespace fragsim::stagelib
