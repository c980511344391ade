// The pack stage's parameters (params/packing.toml [gas], [compaction], [<specimen>] and
// params/particles.toml), typed: its scope and its reader declared together.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fragsim/io/params.hpp"
#include "fragsim/specimen/packing.hpp"
#include "fragsim/stagelib/material.hpp"

namespace fragsim::stagelib {

struct PackStageConfig {
  /// The sections the pack stage reads for `shape` ("sphere" or "bar").
  static std::vector<std::string> scope(const std::string& shape) {
    return {"particles", "packing.gas", "packing.compaction", "packing." + shape};
  }

  Material material;  ///< particles.*
  specimen::SphereMix mix;
  std::uint64_t seed = 0;  ///< packing.<shape>.seed
  specimen::GasPhase gas;
  specimen::CompactionPhase compaction;
};

/// Reads every key of PackStageConfig::scope(shape) (each failure a ParamError naming file and
/// key) and finishes the reader.
PackStageConfig read_pack_config(io::ParamReader& r, const std::string& shape);

}  // namespace fragsim::stagelib
