// Schema of the calibration artifact (calibrate stage); layout in docs/artifacts.md, whose tables
// fragsim-schema generates from the schema function in calibration_artifact.cpp.
// Uses the tensile scene's types from its header only (no link dependency on the scene).
#pragma once

#include <filesystem>
#include <string>

#include "fragsim/engine/weibull.hpp"
#include "fragsim/io/artifact.hpp"
#include "fragsim/io/schema.hpp"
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
  BeamLaw beam;                               ///< calibrated E_b, G_b; d and variant as given
  WeibullDistribution strain_threshold;       ///< (P6) calibrated eps0, shape k
  WeibullDistribution rotation_threshold_rad;  ///< (P6) calibrated theta0, shape k
  scenes::TensileResult macroscopic;           ///< the converged run's analysis (/macroscopic)
  bool quasi_static;  ///< the rate check stayed within its tolerance
};

CalibratedMaterial read_calibrated_material(const io::ArtifactReader& reader);
/// The fields of fragsim.calibration, for fragsim-schema.
std::vector<io::schema::Field> calibration_fields();

}  // namespace fragsim::stagelib
