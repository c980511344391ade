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
