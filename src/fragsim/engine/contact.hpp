// Hertz contact with viscoelastic normal damping and viscous friction capped by Coulomb (SPEC §1.1).
#pragma once

#include <cmath>
#include <cstdint>

#include "fragsim/engine/vec.hpp"

namespace fragsim {

/// Effective modulus of two elastic bodies, 1/E* = (1-nu1^2)/E1 + (1-nu2^2)/E2 (Johnson 1985).
inline double effective_modulus(double E1, double nu1, double E2, double nu2) {
  return 1.0 / ((1.0 - nu1 * nu1) / E1 + (1.0 - nu2 * nu2) / E2);
}

/// Reduced radius R_i R_j / (R_i + R_j) of two spheres in contact (Johnson 1985).
inline double reduced_radius(double radius_i_m, double radius_j_m) {
  return 1.0 / (1.0 / radius_i_m + 1.0 / radius_j_m);
}

/// How the contact damps (SPEC §1.1; the coefficients' units follow the law).
enum class DampingLaw : std::uint8_t {
  /// gamma dimensionless, c = gamma sqrt(m_eff k_H) xi^{1/4} (Tsuji et al. 1992): a restitution
  /// coefficient independent of the impact speed.
  tsuji = 0,
  /// gamma in 1/s as the study prints it, c = gamma m_eff: F = -gamma m_eff v_rel (a dashpot
  /// whose decay time 1/gamma is seconds for the study's 0.25 and 0.05 1/s).
  viscous = 1,
};

/// Contact law between two spheres, or a sphere and the plate (R_j = inf, m_j = inf).
///   normal elastic  (P1): F_e = k_H xi^{3/2},  k_H = (4/3) E* sqrt(R_eff)
///   normal damping      : F_d = gamma_n c dxi/dt,  c from DampingLaw
///   total normal force  : F_n = max(F_e + F_d, 0)   (no attraction)
///   friction            : F_t = -min(gamma_t c |v_t|, mu F_n) v_t/|v_t|
///       (viscous friction with a Coulomb cap, Pöschel & Schwager 2005, §2.2; no tangential spring,
///        so a contact carries no history)
struct HertzContactLaw {
  double effective_modulus_Pa;  ///< E* (for (P1) between two spheres: E_p/(1-nu_p^2))
  double damping_normal = 0.0;  ///< gamma_n: dimensionless (tsuji) or 1/s (viscous)
  double damping_tangential = 0.0;  ///< gamma_t: dimensionless (tsuji) or 1/s (viscous)
  double friction_coefficient = 0.0;  ///< mu
  DampingLaw damping_law = DampingLaw::tsuji;

  [[nodiscard]] double hertz_stiffness(double radius_eff) const {
    return (4.0 / 3.0) * effective_modulus_Pa * std::sqrt(radius_eff);
  }
  /// c of the damping force gamma c v (see DampingLaw) at overlap xi, given sqrt(xi).
  [[nodiscard]] double damping_scale(double mass_eff, double k_hertz, double sqrt_overlap) const {
    return damping_law == DampingLaw::viscous ? mass_eff : std::sqrt(mass_eff * k_hertz) * std::sqrt(sqrt_overlap);
  }
  /// Stored elastic energy (2/5) k_H xi^{5/2}.
  [[nodiscard]] double elastic_energy(double radius_eff, double overlap) const {
    return 0.4 * hertz_stiffness(radius_eff) * overlap * overlap * std::sqrt(overlap);
  }
};

/// Hertz maximum approach of an undamped impact, delta_max = (5 m* v0^2 / (4 k_H))^(2/5)
/// (Johnson 1985; VALIDATION.md).
inline double hertz_max_overlap(double k_hertz, double mass_eff, double speed) {
  return std::pow(5.0 * mass_eff * speed * speed / (4.0 * k_hertz), 0.4);
}
/// Its inverse: the impact speed whose maximum approach is `overlap`, v0 = sqrt(4 k_H delta^{5/2} / (5 m*)).
inline double hertz_speed_for_overlap(double k_hertz, double mass_eff, double overlap) {
  return std::sqrt(4.0 * k_hertz * std::pow(overlap, 2.5) / (5.0 * mass_eff));
}

/// Normal force of one contact: elastic (P1) plus damping on the approach speed dxi/dt, never
/// attractive. The one normal law of sphere–sphere and sphere–plate contacts.
struct NormalForce {
  double elastic_N;       ///< k_H xi^{3/2}
  double total_N;         ///< max(elastic + gamma_n c dxi/dt, 0)
  double damping_scale;   ///< c of the damping (DampingLaw), for the friction too
};
inline NormalForce hertz_normal_force(const HertzContactLaw& law, double radius_eff, double mass_eff,
                                      double overlap, double approach_speed) {
  const double k_hertz = law.hertz_stiffness(radius_eff);
  const double sqrt_xi = std::sqrt(overlap);
  const double elastic = k_hertz * overlap * sqrt_xi;
  const double damping_scale = law.damping_scale(mass_eff, k_hertz, sqrt_xi);
  double total = elastic + law.damping_normal * damping_scale * approach_speed;
  if (total < 0.0) total = 0.0;
  return {elastic, total, damping_scale};
}

/// Force and torque on sphere i from one contact, the friction torque on j (the force on j is
/// -force_on_i_N), and the power the contact dissipates.
struct ContactLoad {
  Vec3 force_on_i_N = Vec3::Zero();
  Vec3 torque_on_i_N_m = Vec3::Zero();
  Vec3 torque_on_j_N_m = Vec3::Zero();
  double dissipated_power_W = 0.0;
};

/// Kinematic state of a body at a contact.
struct ContactBody {
  const Vec3& position;
  const Vec3& velocity;
  const Vec3& angular_velocity;
  double radius;
  double mass;
};

/// Evaluates a sphere–sphere contact on i from j. The caller has checked overlap > 0.
/// `n` is the unit vector from i to j, `overlap` = R_i + R_j - |x_j - x_i|.
/// The result for (j, i) is the exact negative of the one for (i, j) (tests/unit/test_contact).
inline ContactLoad sphere_contact(const HertzContactLaw& law, const ContactBody& i,
                                  const ContactBody& j, const Vec3& n, double overlap) {
  const double mass_eff = 1.0 / (1.0 / i.mass + 1.0 / j.mass);

  // Contact-point velocities; lever arms reach the middle of the overlap.
  const double arm_i = i.radius - 0.5 * overlap;
  const double arm_j = j.radius - 0.5 * overlap;
  const Vec3 v_rel = (j.velocity + j.angular_velocity.cross((-arm_j) * n)) -
                     (i.velocity + i.angular_velocity.cross(arm_i * n));
  const double approach = -v_rel.dot(n);  // dxi/dt
  const NormalForce f_n = hertz_normal_force(law, reduced_radius(i.radius, j.radius), mass_eff, overlap, approach);
  const double normal = f_n.total_N, damping_coeff = f_n.damping_scale;

  ContactLoad out;
  out.force_on_i_N = -normal * n;
  out.dissipated_power_W = (normal - f_n.elastic_N) * approach;  // damping force times approach speed
  if (law.friction_coefficient > 0.0 && law.damping_tangential > 0.0) {
    const Vec3 v_t = v_rel + approach * n;  // v_rel minus its normal part
    const double speed_t = v_t.norm();
    if (speed_t > 0.0) {
      const double viscous = law.damping_tangential * damping_coeff * speed_t;
      const double coulomb = law.friction_coefficient * normal;
      const double magnitude = viscous < coulomb ? viscous : coulomb;
      const Vec3 f_t = (magnitude / speed_t) * v_t;  // drags i along j's relative motion
      out.force_on_i_N += f_t;
      out.torque_on_i_N_m = (arm_i * n).cross(f_t);
      out.torque_on_j_N_m = (arm_j * n).cross(f_t);  // -f_t at -arm_j n
      out.dissipated_power_W += magnitude * speed_t;
    }
  }
  return out;
}

/// A rigid, fixed half-space z < top_z (normal +z): the impact plate.
struct Plate {
  double top_z_m = 0.0;
  HertzContactLaw law;  ///< E* from the sphere's and the plate's moduli
};

/// Contact of sphere i with the plate; zero when not touching.
inline ContactLoad plate_contact(const Plate& plate, const ContactBody& i, double* elastic_energy) {
  const double overlap = i.radius - (i.position.z() - plate.top_z_m);
  ContactLoad out;
  if (elastic_energy) *elastic_energy = 0.0;
  if (overlap <= 0.0) return out;
  const double approach = -i.velocity.z();  // dxi/dt
  const NormalForce f_n = hertz_normal_force(plate.law, i.radius, i.mass, overlap, approach);
  out.force_on_i_N = Vec3(0.0, 0.0, f_n.total_N);
  out.dissipated_power_W = (f_n.total_N - f_n.elastic_N) * approach;
  if (elastic_energy) *elastic_energy = 0.4 * f_n.elastic_N * overlap;
  return out;
}

}  // namespace fragsim
