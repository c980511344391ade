// The bond stage's parameters (params/bonding.toml [delaunay], [stiffening], [rest_check],
// [<specimen>] and params/particles.toml, params/beams.toml), typed: its scope and its reader
// declared together.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fragsim/io/params.hpp"
#include "fragsim/specimen/bonding.hpp"
#include "fragsim/stagelib/material.hpp"

namespace fragsim::stagelib {

struct BondStageConfig {
  /// The sections the bond stage reads for `shape` ("sphere" or "bar").
  static std::vector<std::string> scope(const std::string& shape) {
    return {"particles", "beams", "bonding.delaunay", "bonding.stiffening", "bonding.rest_check", "bonding." + shape};
  }

  Material material;  ///< particles.*, beams.*
  double max_length_factor = 1.0;  ///< bonding.delaunay: touching spheres are R_i + R_j apart
  specimen::StiffeningPhase stiffening;
  std::int64_t rest_steps = 0;
  double rest_dt_fraction = 0.0;
  Vec3 size_m = Vec3::Zero();  ///< the sphere's diameter (x = y = z) or the bar's edges
  std::string size_key;        ///< bonding.<shape>.diameter_m or .size_m, for messages
  std::uint64_t threshold_seed = 0;
};

/// Reads every key of BondStageConfig::scope(shape) (each failure a ParamError naming file and
/// key) and finishes the reader.
BondStageConfig read_bond_config(io::ParamReader& r, const std::string& shape);

}  // namespace fragsim::stagelib
