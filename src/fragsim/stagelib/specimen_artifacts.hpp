// Schemas of the agglomerate (pack) and specimen (bond) artifacts; layout in docs/artifacts.md,
// whose tables fragsim-schema generates from the schema functions in specimen_artifacts.cpp.
#pragma once

#include <filesystem>

#include "fragsim/engine/lattice.hpp"
#include "fragsim/io/artifact.hpp"
#include "fragsim/io/schema.hpp"
#include "fragsim/specimen/bonding.hpp"
#include "fragsim/specimen/packing.hpp"

namespace fragsim::stagelib {

inline constexpr const char* kAgglomerateSchema = "fragsim.agglomerate";
inline constexpr std::int64_t kAgglomerateVersion = 3;  // 2: compaction_core_radius_m; 3: shape
inline constexpr const char* kSpecimenSchema = "fragsim.specimen";
inline constexpr std::int64_t kSpecimenVersion = 1;

/// Writes /particles (id, position_m, radius_m, mass_kg) and the packing's figures, plus an XDMF
/// sidecar. `shape` ("sphere" | "bar"): the specimen it is packed for, which bond checks.
/// `provenance` names schema and stage.
void write_agglomerate(const std::filesystem::path& target, const specimen::PackingResult& packing,
                       const std::string& shape, io::Provenance provenance);

struct Agglomerate {
  ParticleStore particles;
  CentralField compaction_field;  ///< the field it settled under (its centre: the box centre)
  std::string shape;              ///< the specimen it was packed for: "sphere" | "bar"
};
/// Also checks the physical ranges (input_checks.hpp): radii and masses > 0, unit quaternions,
/// centres inside the packing's box. Not the content hash (the caller verifies it).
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
/// Also checks the physical ranges: radii, masses, thresholds > 0, rotation thresholds < pi,
/// unit orientations and rest frames, centres inside the recorded shape. Not the content hash.
BondedSpecimen read_specimen(const io::ArtifactReader& reader);

/// The fields of fragsim.agglomerate and fragsim.specimen, for fragsim-schema.
std::vector<io::schema::Field> agglomerate_fields();
std::vector<io::schema::Field> specimen_fields();

}  // namespace fragsim::stagelib
