// Schema of the calibration artifact (calibrate stage; layout in docs/artifacts.md).
// Uses the tensile scene's types from its header only (no link dependency on the scene).
#pragma once

#include <filesystem>
#include <string>

#include "fragsim/io/artifact.hpp"
#include "fragsim/scenes/tensile/tensile.hpp"

namespace fragsim::stagelib {

inline constexpr const char* kCalibrationSchema = "fragsim.calibration";
inline constexpr std::int64_t kCalibrationVersion = 1;

/// What the stage adds to the scene's result.
struct CalibrationRecord {
  double bar_size_x_m = 0.0, bar_size_y_m = 0.0, bar_size_z_m = 0.0;  ///< the specimen's carving box
  double bulk_density_kg_m3 = 0.0;  ///< of the specimen (SPEC §3 target 1920 kg/m^3)
  std::size_t n_particles = 0, n_beams = 0;
};

void write_calibration(const std::filesystem::path& target, const scenes::CalibrationResult& result,
                       const scenes::CalibrationConfig& config, const CalibrationRecord& record,
                       io::Provenance provenance);

/// What downstream stages need: the calibrated micro parameters and the macroscopic figures.
struct CalibratedMaterial {
  scenes::MicroParams micro;
  double youngs_modulus_Pa, youngs_modulus_se_Pa;
  double poisson_ratio, poisson_ratio_se;
  double strength_Pa, strength_se_Pa;
  double failure_strain, failure_strain_se;
  bool quasi_static;
};

CalibratedMaterial read_calibration(const io::ArtifactReader& reader);

}  // namespace fragsim::stagelib
