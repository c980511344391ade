// Schema "fragsim.fragments" v1: the fragments of one impact (SPEC §5, last paragraph; §5.8),
// written by `label`, read by `fit`. Layout in docs/artifacts.md. Plain structs: the artifact code
// does not depend on the analysis library.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "fragsim/io/artifact.hpp"

namespace fragsim::stagelib {

inline constexpr const char* kFragmentsSchema = "fragsim.fragments";
inline constexpr std::int64_t kFragmentsVersion = 1;

/// What `label` reads of an impact artifact (fragsim.impact v1).
struct ImpactOutcome {
  std::vector<std::int64_t> id;
  std::vector<double> radius_m, mass_kg;
  std::vector<Vec3> initial_position_m, final_position_m, final_velocity_m_s;
  std::vector<std::int32_t> end_i, end_j;
  std::vector<std::uint8_t> intact;
  double speed_m_s = 0.0;
  std::int64_t realization_seed = 0;
  std::string end_reason;
};
ImpactOutcome read_impact_outcome(const io::ArtifactReader& impact);

struct FragmentsRecord {
  double speed_m_s = 0.0;
  std::int64_t realization_seed = 0;
  std::string end_reason;  ///< of the impact run
  std::int64_t n_beams = 0, n_intact_beams = 0;
  double total_mass_kg = 0.0;
  // per sphere (rows of the impact's /particles)
  std::vector<std::int64_t> particle_id;
  std::vector<double> radius_m, particle_mass_kg;
  std::vector<std::int32_t> fragment;  ///< row of the fragment tables
  std::vector<Vec3> position_m, initial_position_m;
  // per fragment, largest first
  std::vector<std::int64_t> particles;
  std::vector<double> mass_kg, mass_fraction, size;
  std::vector<Vec3> centre_of_mass_m, velocity_m_s, initial_centroid_m;
  // summary (SPEC §5.8)
  std::int64_t n_fragments = 0, n_singletons = 0;
  double largest = 0.0, second = 0.0, moment_1 = 0.0, moment_2 = 0.0, m2_over_m1 = 0.0;
};

/// Writes the artifact and its XDMF sidecar (final and initial positions with the fragment id).
void write_fragments(const std::filesystem::path& target, const FragmentsRecord& record, io::Provenance provenance);
FragmentsRecord read_fragments(const io::ArtifactReader& reader);

}  // namespace fragsim::stagelib
