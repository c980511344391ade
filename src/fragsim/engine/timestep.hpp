// Critical time step from the stiffest beam and contact modes, and the integrator's own limit.
#pragma once

#include <stdexcept>
#include <string>

#include "fragsim/engine/beams.hpp"
#include "fragsim/engine/forces.hpp"
#include "fragsim/engine/integrators.hpp"
#include "fragsim/engine/particles.hpp"

namespace fragsim {

struct FrequencyBound {
  double omega_max_rad_s = 0.0;   ///< upper bound on the assembled system's highest frequency
  double omega_beam_rad_s = 0.0;  ///< highest single-beam mode (axial, torsion or bending/shear)
  std::string beam_mode;          ///< which single-beam mode that is
  double omega_contact_rad_s = 0.0;
};

/// Upper bound on the highest natural frequency. For the beam lattice, with K_b the
/// mass-normalised 12x12 stiffness of beam b and lambda_b its largest eigenvalue,
///   x^T K x = sum_b x_b^T K_b x_b <= sum_i |x_i|^2 sum_{b at i} lambda_b,
/// so omega_max^2 <= max_i sum_{b at i} lambda_b (rigorous, rotation invariant). lambda_b is the
/// largest of the axial k(1/m_i+1/m_j), torsional, and the 4x4 bending/shear eigenvalue.
/// Contacts add `contacts_per_sphere` Hertz modes at the reference overlap (tangent stiffness
/// (3/2) k_H sqrt(xi)), sphere–sphere and sphere–plate, whichever is stiffer.
FrequencyBound estimate_max_frequency(const ParticleStore& p, const BeamStore& b,
                                      const ForceModel& model, double contact_overlap_ref_m,
                                      int contacts_per_sphere);

struct TimeStepCheck {
  double dt_s;
  double dt_critical_s;  ///< stability_limit / omega_max
  FrequencyBound bound;
};

class UnstableTimeStep : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// `fraction` of the critical step of `integrator` for the bound (a scene choosing its own dt).
double fraction_of_critical_step(double fraction, IntegratorKind integrator, const FrequencyBound& bound);

/// Throws UnstableTimeStep naming dt and the critical step when dt > dt_critical.
TimeStepCheck check_time_step(double dt_s, IntegratorKind integrator, const FrequencyBound& bound);

}  // namespace fragsim
