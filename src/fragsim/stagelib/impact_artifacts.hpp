// Schemas of the impact result and its checkpoint; layout in docs/artifacts.md.
#pragma once

#include <filesystem>

#include "fragsim/io/artifact.hpp"
#include "fragsim/scenes/impact/hertz_reference.hpp"
#include "fragsim/scenes/impact/impact.hpp"

namespace fragsim::stagelib {

inline constexpr const char* kImpactSchema = "fragsim.impact";
inline constexpr std::int64_t kImpactVersion = 2;  ///< 2: /series/center_of_mass_z_m
inline constexpr const char* kImpactCheckpointSchema = "fragsim.impact_checkpoint";
inline constexpr std::int64_t kImpactCheckpointVersion = 3;  ///< 3: the integrator's state opaque; 2: its series as the impact's

/// The finished run: series, break events, snapshots, initial and final state, wave front,
/// the Hertz reference and the summary. Writes an XDMF sidecar (final state, snapshots, breaks).
void write_impact(const std::filesystem::path& target, const scenes::ImpactRun& run,
                  const scenes::ImpactSummary& summary, const scenes::HertzReference& hertz,
                  io::Provenance provenance);

/// A checkpoint of a run in progress (atomic, like every artifact).
void write_impact_checkpoint(const std::filesystem::path& target, const scenes::ImpactRunState& state,
                             io::Provenance provenance);
/// Reads a checkpoint for a run of these spheres (their fixed properties are taken from
/// `spheres`) and m beams.
scenes::ImpactRunState read_impact_checkpoint(const io::ArtifactReader& reader, const ParticleStore& spheres,
                                              std::size_t m);

}  // namespace fragsim::stagelib
