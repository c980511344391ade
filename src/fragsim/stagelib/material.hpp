// The study's material (SPEC §3: params/particles.toml, params/beams.toml) mapped onto the
// engine's laws.
#pragma once

#include "fragsim/engine/timestep.hpp"

#include "fragsim/engine/beams.hpp"
#include "fragsim/engine/contact.hpp"
#include "fragsim/engine/weibull.hpp"
#include "fragsim/io/params.hpp"

namespace fragsim::stagelib {

/// The smallest Weibull shape k (P6) accepted: below it the thresholds span hundreds of decades,
/// and below ~0.005 a draw overflows to infinity.
inline constexpr double kMinWeibullShape = 0.1;

struct Material {
  BeamLaw beam;
  WeibullDistribution strain_threshold;      ///< (P6) scale eps0, shape k
  WeibullDistribution rotation_threshold_rad;  ///< (P6) scale theta0, shape k
  double particle_diameter_large_m;
  double particle_diameter_ratio;
  double particle_density_kg_m3;
  double particle_hertz_modulus_Pa;  ///< E_p
  double particle_poisson_ratio;     ///< nu_p
  double plate_modulus_Pa;           ///< E_w
  double plate_poisson_ratio;
  double damping_normal, damping_tangential, friction_coefficient;  ///< gamma_n, gamma_t in damping_law's units
  DampingLaw damping_law = DampingLaw::viscous;
  bool contacts_between_bonded = false;  ///< Hertz (P1) also between spheres joined by an intact beam

  /// (P1) between two spheres: E* = E_p / (1 - nu_p^2), with the study's damping and friction.
  [[nodiscard]] HertzContactLaw sphere_contact() const;
  /// Sphere on the frictionless plate: 1/E* = (1-nu_p^2)/E_p + (1-nu_w^2)/E_w.
  [[nodiscard]] HertzContactLaw plate_contact() const;
  /// The parameter key of the damping coefficient in use ("particles.contacts.viscous_normal_1_s").
  [[nodiscard]] std::string damping_key(bool tangential) const;
};

/// Refuses, naming its cause, a time step the stability check rejected: the damping key in use
/// when the damping, not the stiffness, sets the critical step (damping ratio > 0.75), else
/// `dt_key` (the scene's step or its fraction of the critical one).
[[noreturn]] void refuse_unstable_step(const UnstableTimeStep& e, const io::ParamReader& r, const Material& m,
                                       const std::string& dt_key);

/// Refuses a specimen whose spheres contradict the particle parameters (the stage uses the
/// specimen's masses and radii, so a changed density or size would be recorded but not used):
/// their density and largest diameter must match particles.spheres.* to 1e-9.
void check_specimen_matches(const ParticleStore& p, const Material& m, const io::ParamReader& r,
                            const std::string& specimen_path);

/// Reads every key of the "particles" section (params/particles.toml) into `m`.
void read_particles(io::ParamReader& r, Material& m);
/// Reads every key of the "beams" section (params/beams.toml) into `m`.
void read_beams(io::ParamReader& r, Material& m);
/// Both.
Material read_material(io::ParamReader& r);

}  // namespace fragsim::stagelib
