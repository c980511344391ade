// Schemas of the agglomerate (pack) and specimen (bond) artifacts; layout in docs/artifacts.md.
#pragma once

#include <filesystem>

#include "fragsim/engine/lattice.hpp"
#include "fragsim/io/artifact.hpp"
#include "fragsim/specimen/bonding.hpp"
#include "fragsim/specimen/packing.hpp"

namespace fragsim::stagelib {

inline constexpr const char* kAgglomerateSchema = "fragsim.agglomerate";
inline constexpr std::int64_t kAgglomerateVersion = 2;  // 2: compaction_core_radius_m
inline constexpr const char* kSpecimenSchema = "fragsim.specimen";
inline constexpr std::int64_t kSpecimenVersion = 1;

/// Writes /particles (id, position_m, radius_m, mass_kg) and the packing's figures, plus an XDMF
/// sidecar. `provenance` names schema and stage.
void write_agglomerate(const std::filesystem::path& target, const specimen::PackingResult& packing,
                       io::Provenance provenance);

struct Agglomerate {
  ParticleStore particles;
  Vec3 centre_m;
  CentralField compaction_field;  ///< the field it settled under, centred on centre_m
};
Agglomerate read_agglomerate(const io::ArtifactReader& reader);

/// What the bond stage records about the specimen it made.
struct SpecimenRecord {
  std::string shape;            ///< "sphere" | "bar"
  Vec3 shape_size_m;            ///< sphere: (D, D, D); bar: edge lengths
  specimen::DelaunayStats delaunay;
  specimen::StiffeningResult stiffening;
  specimen::SpecimenFigures figures;
  specimen::RestCheck rest;
};

void write_specimen(const std::filesystem::path& target, const BondedSpecimen& s,
                    const SpecimenRecord& record, io::Provenance provenance);
BondedSpecimen read_specimen(const io::ArtifactReader& reader);

}  // namespace fragsim::stagelib
