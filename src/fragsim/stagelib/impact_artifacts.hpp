// Schemas of the impact result and its checkpoint (SPEC §4, §5.2); layout in docs/artifacts.md,
// whose tables fragsim-schema generates from the schema functions in impact_artifacts.cpp.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "fragsim/io/artifact.hpp"
#include "fragsim/io/schema.hpp"
#include "fragsim/scenes/impact/hertz_reference.hpp"
#include "fragsim/scenes/impact/impact.hpp"

namespace fragsim::stagelib {

inline constexpr const char* kImpactSchema = "fragsim.impact";
inline constexpr std::int64_t kImpactVersion = 2;  ///< 2: /series/center_of_mass_z_m
inline constexpr const char* kImpactCheckpointSchema = "fragsim.impact_checkpoint";
/// 4: the integrator's arrays listed in schema columns; 3: its state opaque; 2: its series as the impact's.
inline constexpr std::int64_t kImpactCheckpointVersion = 4;

/// The root attributes of fragsim.impact: the run's settings and summary. A quantity that could
/// not be measured is -1.
struct ImpactAttributes {
  double speed_m_s = 0.0;
  std::int64_t realization_seed = 0;
  std::string integrator, end_reason;
  double dt_s = 0.0, dt_critical_s = 0.0, plate_z_m = 0.0, wave_threshold_m_s2 = 0.0, specimen_diameter_m = 0.0;
  double quiet_time_s = 0.0, end_time_s = 0.0, first_contact_time_s = -1.0;
  std::int64_t steps = 0, n_broken = 0, n_beams = 0, wave_points = 0;
  double peak_plate_force_N = 0.0, contact_time_s = -1.0, pulse_fwhm_s = -1.0, dissipated_J = 0.0;
  double beam_nonconservative_work_J = 0.0, wave_speed_m_s = -1.0, wave_speed_stderr_m_s = -1.0;
  double energy_balance_max_rel_error = 0.0, initial_kinetic_J = 0.0;
  double hertz_contact_time_s = -1.0, hertz_contact_time_closed_form_s = 0.0, hertz_max_approach_m = 0.0;
};
ImpactAttributes impact_attributes(const scenes::ImpactRun& run, const scenes::ImpactSummary& summary,
                                   const scenes::HertzReference& hertz);

/// The finished run: series, break events, snapshots, initial and final state, wave front,
/// the Hertz reference and the summary. Writes an XDMF sidecar (final state, snapshots, breaks).
void write_impact(const std::filesystem::path& target, const scenes::ImpactRun& run,
                  const scenes::ImpactSummary& summary, const scenes::HertzReference& hertz,
                  io::Provenance provenance);

/// What `label` reads of an impact artifact: the spheres, their initial and final state, the
/// beams' topology, the break events and the snapshot times (not their data).
struct ImpactOutcome {
  std::vector<std::int64_t> id;
  std::vector<double> radius_m, mass_kg;
  std::vector<Vec3> initial_position_m, final_position_m, final_velocity_m_s;
  std::vector<std::int32_t> end_i, end_j;
  std::vector<std::uint8_t> intact;
  std::vector<BreakEvent> breaks;
  ImpactAttributes attributes;
  std::vector<scenes::ImpactSnapshot> snapshots;  ///< times only
  // the break events' columns the analysis takes
  std::vector<double> break_time_s;
  std::vector<std::int32_t> break_beam;  ///< rows of /beams
  std::vector<Vec3> break_midpoint_m;
  [[nodiscard]] std::vector<double> snapshot_time_s() const;
};
/// Reads and checks the physical ranges the labelling relies on (radii, masses, beam ends, speed,
/// break events of broken beams).
ImpactOutcome read_impact_outcome(const io::ArtifactReader& impact);

/// The root attributes and the /series of an impact artifact, with the reader's checks.
ImpactAttributes read_impact_attributes(const io::ArtifactReader& impact);
scenes::ImpactSeries read_impact_series(const io::ArtifactReader& impact);

/// A checkpoint of a run in progress (atomic, like every artifact).
void write_impact_checkpoint(const std::filesystem::path& target, const scenes::ImpactRunState& state,
                             io::Provenance provenance);
/// Reads a checkpoint for a run of these spheres (their fixed properties are taken from
/// `spheres`) and m beams.
scenes::ImpactRunState read_impact_checkpoint(const io::ArtifactReader& reader, const ParticleStore& spheres,
                                              std::size_t m);

/// The fields of fragsim.impact, for fragsim-schema.
std::vector<io::schema::Field> impact_fields();

}  // namespace fragsim::stagelib
