// The impact stage's parameters (params/impact.toml [scene], [recording], [wave] and
// params/particles.toml), typed: its scope and its reader declared together.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fragsim/io/params.hpp"
#include "fragsim/scenes/impact/impact.hpp"
#include "fragsim/stagelib/material.hpp"

namespace fragsim::stagelib {

struct ImpactStageConfig {
  /// The sections the impact stage reads (not [design]: the DAG's).
  static std::vector<std::string> scope() { return {"particles", "impact.scene", "impact.recording", "impact.wave"}; }

  Material material;           ///< particles.*
  scenes::ImpactConfig scene;  ///< speed and realization seed still unset: the command line's
  std::uint64_t base_seed = 0;  ///< impact.scene.seed; realization r takes stream r of it
  double quiet_contact_times = 0.0;  ///< > 0: the quiet time in Hertz contact times
  double max_wall_time_s = 0.0;
  double max_energy_balance_error = 0.0;
  std::int64_t snapshot_realizations = 0;
  std::int64_t checkpoint_interval_steps = 1;

  /// The key of the time step in force: dt_fraction when set, else dt_s.
  [[nodiscard]] const char* dt_key() const {
    return scene.dt_fraction > 0.0 ? "impact.scene.dt_fraction" : "impact.scene.dt_s";
  }
};

/// Reads every key of ImpactStageConfig::scope() (each failure a ParamError naming file and key)
/// and finishes the reader (a key it did not read is refused).
ImpactStageConfig read_impact_config(io::ParamReader& r);

}  // namespace fragsim::stagelib
