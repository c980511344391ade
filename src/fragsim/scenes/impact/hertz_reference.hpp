// Continuum reference for the impact (SPEC §5.2): a Hertzian elastic sphere on the plate,
// M x'' = -k_H x^{3/2}, k_H = (4/3) E* sqrt(R), integrated with SUNDIALS CVODE.
#pragma once

#include <vector>

namespace fragsim::scenes {

struct HertzSphereOnPlate {
  double mass_kg;
  double radius_m;
  double effective_modulus_Pa;  ///< 1/E* = (1-nu^2)/E + (1-nu_w^2)/E_w with the calibrated E, nu
  double speed_m_s;
};

struct HertzReference {
  std::vector<double> time_s;       ///< from first contact
  std::vector<double> approach_m;
  std::vector<double> elastic_energy_J;  ///< (2/5) k_H x^{5/2}
  double contact_time_s;            ///< from CVODE's root x = 0 after rebound
  double contact_time_closed_form_s;  ///< 2.943275 x_max / v (VALIDATION.md)
  double max_approach_m;
};

/// Integrates from first contact to rebound; samples at `sample_times_s` (relative to contact,
/// within [0, contact time]; later samples read zero energy).
/// The closed form: x_max = (5 M v^2 / (4 k_H))^(2/5), t_c = 2.943275 x_max / v (VALIDATION.md).
double hertz_max_approach_m(const HertzSphereOnPlate& s);
double hertz_contact_time_closed_form_s(const HertzSphereOnPlate& s);

HertzReference integrate_hertz_reference(const HertzSphereOnPlate& s,
                                         const std::vector<double>& sample_times_s);

}  // namespace fragsim::scenes
