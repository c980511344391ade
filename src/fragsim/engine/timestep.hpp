// Critical time step from the stiffest beam and contact modes, and the integrator's own limit.
#pragma once

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>

#include "fragsim/engine/beams.hpp"
#include "fragsim/engine/forces.hpp"
#include "fragsim/engine/integrators.hpp"
#include "fragsim/engine/particles.hpp"

namespace fragsim {

/// The explicit damping that dominates a FrequencyBound's damping rate.
enum class DampingSource : std::uint8_t { none, normal_contact, tangential_contact, drag };
const char* to_string(DampingSource s);

struct FrequencyBound {
  double omega_max_rad_s = 0.0;   ///< upper bound on the assembled system's highest frequency
  double omega_beam_rad_s = 0.0;  ///< highest single-beam mode (axial, torsion or bending/shear)
  std::string beam_mode;          ///< which single-beam mode that is
  double omega_contact_rad_s = 0.0;
  /// Largest sum, on one sphere, of the explicit damping rates c/m (1/s) acting on it: contact
  /// dashpots (normal, and tangential where friction acts) at the reference overlap, and drag.
  double damping_rate_1_s = 0.0;
  DampingSource damping_source = DampingSource::none;  ///< which of them dominates that sum
  /// zeta = c / (2 omega_max): the damping ratio of the stiffest mode under the largest damping.
  [[nodiscard]] double damping_ratio() const {
    return omega_max_rad_s > 0.0 ? damping_rate_1_s / (2.0 * omega_max_rad_s)
                                 : (damping_rate_1_s > 0.0 ? HUGE_VAL : 0.0);
  }
};

/// More steps than any scene of the study needs (its longest runs take ~1e6): a run asking for
/// this many is a mistake (dt or a mass scale too small, a time too long), refused before it starts.
inline constexpr double kMaxRunSteps = 1e8;

/// Upper bound on the highest natural frequency. For the beam lattice, with K_b the
/// mass-normalised 12x12 stiffness of beam b and lambda_b its largest eigenvalue,
///   x^T K x = sum_b x_b^T K_b x_b <= sum_i |x_i|^2 sum_{b at i} lambda_b,
/// so omega_max^2 <= max_i sum_{b at i} lambda_b (rigorous, rotation invariant). lambda_b is the
/// largest of the axial k(1/m_i+1/m_j), torsional, and the 4x4 bending/shear eigenvalue.
/// Contacts add `contacts_per_sphere` Hertz modes at the reference overlap (tangent stiffness
/// (3/2) k_H sqrt(xi)), sphere–sphere and sphere–plate, whichever is stiffer. The damping rate
/// adds, per sphere, `contacts_per_sphere` contact dashpots (the larger of normal and tangential;
/// the tangential one acts on the contact point, whose effective mass is 2/7 of the sphere's)
/// and the drag.
FrequencyBound estimate_max_frequency(const ParticleStore& p, const BeamStore& b,
                                      const ForceModel& model, double contact_overlap_ref_m,
                                      int contacts_per_sphere);

struct TimeStepCheck {
  double dt_s;
  double dt_critical_s;  ///< critical_step_s (damping included)
  FrequencyBound bound;
};

class UnstableTimeStep : public std::runtime_error {
 public:
  UnstableTimeStep(const std::string& what, FrequencyBound bound)
      : std::runtime_error(what), bound_(std::move(bound)) {}
  /// What set the critical step (a stage names the parameter behind it).
  [[nodiscard]] const FrequencyBound& bound() const { return bound_; }

 private:
  FrequencyBound bound_;
};

/// Critical step of `integrator` for the bound, with the damping (Belytschko, Liu & Moran 2000,
/// "Nonlinear Finite Elements", eq. 6.2.15, for the central difference):
///   dt_crit = (S / omega_max) (sqrt(1 + zeta^2) - zeta),  zeta = c / (2 omega_max),
/// S the integrator's undamped limit omega dt (2 for Verlet). Without stiffness it is S / c, the
/// explicit dashpot's own limit. For Gear PC6 the same factor is an approximation (docs/model.md).
double critical_step_s(IntegratorKind integrator, const FrequencyBound& bound);

/// `fraction` of the undamped critical step S / omega_max of `integrator` (a scene choosing its
/// own dt; its Simulation then checks that dt against the damped critical_step_s).
double fraction_of_critical_step(double fraction, IntegratorKind integrator, const FrequencyBound& bound);

/// Throws UnstableTimeStep naming dt, the critical step (critical_step_s, damping included) and
/// what sets it, when dt > dt_critical.
TimeStepCheck check_time_step(double dt_s, IntegratorKind integrator, const FrequencyBound& bound);

}  // namespace fragsim
