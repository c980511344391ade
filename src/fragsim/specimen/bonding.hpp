// Making a specimen, steps 3–5 of SPEC §2: Delaunay beams, stiffening while the field is
// lowered, relaxation, rest-state reset, carving, and the specimen's figures.
#pragma once

#include <cstdint>
#include <functional>

#include "fragsim/engine/beams.hpp"
#include "fragsim/engine/contact.hpp"
#include "fragsim/engine/lattice.hpp"
#include "fragsim/engine/particles.hpp"
#include "fragsim/specimen/packing.hpp"

namespace fragsim::specimen {

struct DelaunayStats {
  std::size_t finite_edges = 0;  ///< edges of the triangulation
  std::size_t dropped_long = 0;  ///< removed by the length rule
};

/// Beams on the edges of the 3D Delaunay triangulation (CGAL) of the sphere centres.
/// Length rule: an edge (i, j) becomes a beam only if |x_i - x_j| <= max_length_factor (R_i + R_j).
/// The long edges it drops are those that span the concave dips of the hull (and the rare long
/// interior edge across a pore): a beam longer than its spheres' reach is not a bond.
BeamStore delaunay_beams(const ParticleStore& p, double max_length_factor, DelaunayStats* stats);

struct StiffeningPhase {
  BeamLaw final_law;
  double initial_modulus_fraction = 0.01;  ///< beam moduli start at this fraction of final ...
  std::int64_t ramp_steps = 20000;  ///< ... and rise linearly while the field falls linearly to 0
  std::int64_t relax_steps = 20000;  ///< then relax with the field off
  CentralField initial_field;  ///< the compaction field at the start of the ramp (none: 0 m/s^2)
  double drag_rate_1_s = 2e4;
  double dt_fraction = 0.5;  ///< of the critical Verlet step of the final beam law
};

struct StiffeningResult {
  double dt_s;
  double max_speed_before_reset_m_s;
};

/// Raises the beam moduli while lowering the centripetal field, relaxes, then resets every
/// beam's rest length and rest frames to the relaxed state and zeroes all velocities (SPEC §2.3).
StiffeningResult stiffen_and_relax(ParticleStore& p, BeamStore& b, const HertzContactLaw& contact,
                                   const StiffeningPhase& phase,
                                   const ProgressFn& progress);

/// Keeps the spheres whose centre satisfies `inside` and the beams between two kept spheres;
/// slots are renumbered in order, ids are kept.
BondedSpecimen carve(const ParticleStore& p, const BeamStore& b,
                     const std::function<bool(const Vec3&)>& inside);

Vec3 centre_of_mass(const ParticleStore& p);

struct SpecimenFigures {
  std::size_t particles = 0, beams = 0;
  double beams_per_particle = 0.0;  ///< N_b / N_p (the study: 136 000 / 22 000 = 6.2)
  double solid_fraction = 0.0;      ///< sum of sphere volumes / shape volume
  double bulk_density_kg_m3 = 0.0;
  Vec3 fabric_eigenvalues = Vec3::Zero();  ///< of <n n> over beams, ascending; 1/3 each if isotropic
  double max_speed_m_s = 0.0;
  double max_force_N = 0.0;  ///< largest net force on a sphere with nothing applied
  double max_torque_N_m = 0.0;
};

/// Counts, solid fraction, fabric, and the residual forces with nothing applied (beams and
/// contacts between unbonded spheres).
SpecimenFigures measure(const ParticleStore& p, const BeamStore& b, const BeamLaw& law,
                        const HertzContactLaw& contact, double shape_volume_m3);

struct RestCheck {
  std::int64_t steps;
  double dt_s;
  double max_speed_start_m_s, max_speed_end_m_s;
  double max_displacement_m;
};

/// Runs the specimen with nothing applied (no field, no drag, contacts and beams on, breaking
/// off) and reports whether any motion appears.
RestCheck rest_check(const ParticleStore& p, const BeamStore& b, const BeamLaw& law,
                     const HertzContactLaw& contact, std::int64_t steps, double dt_fraction,
                     const ProgressFn& progress);

}  // namespace fragsim::specimen
