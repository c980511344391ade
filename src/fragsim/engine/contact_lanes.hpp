// Hertz contact (contact.hpp, sphere_contact) written over SIMD lanes for the pairs a beam batch
// joins: every operation a plain loop over the lanes that the compiler vectorises, the
// no-contact and no-sliding cases as selects. The same formulas as sphere_contact; the rounding
// may differ from it in the last bits (sums grouped for the lanes), never between vector widths.
#pragma once

#include "fragsim/engine/beam_lanes.hpp"
#include "fragsim/engine/contact.hpp"

namespace fragsim {

template <int W>
struct PairContactLanes {
  // Inputs: the ends' centres come with the beam batch (xi, xj).
  double velocity_i[3][W], velocity_j[3][W], spin_i[3][W], spin_j[3][W];
  double radius_i[W], radius_j[W], mass_i[W], mass_j[W];  ///< radius 0: an idle lane (no contact)
  // Outputs: zero where the spheres do not overlap.
  double force_on_i[3][W], torque_i[3][W], torque_j[3][W];
  double dissipated_power_W[W];
  double touching[W];  ///< 1 where they overlap, else 0

  void set_idle(int l) {
    for (int d = 0; d < 3; ++d) velocity_i[d][l] = velocity_j[d][l] = spin_i[d][l] = spin_j[d][l] = 0.0;
    radius_i[l] = radius_j[l] = 0.0;
    mass_i[l] = mass_j[l] = 1.0;
  }
};

/// sphere_contact on i from j for every lane: (P1) with the law's damping and capped friction.
template <int W>
[[gnu::always_inline]] inline void evaluate_contact_lanes(const HertzContactLaw& law, const double (&xi)[3][W],
                                                          const double (&xj)[3][W], PairContactLanes<W>& C) {
  const bool viscous_law = law.damping_law == DampingLaw::viscous;
  const bool friction = law.friction_coefficient > 0.0 && law.damping_tangential > 0.0;
  const double four_thirds_E = (4.0 / 3.0) * law.effective_modulus_Pa;
#pragma omp simd
  for (int l = 0; l < W; ++l) {
    const double rx = xj[0][l] - xi[0][l], ry = xj[1][l] - xi[1][l], rz = xj[2][l] - xi[2][l];
    const double dist2 = rx * rx + ry * ry + rz * rz;
    const double reach = C.radius_i[l] + C.radius_j[l];
    const bool touching = dist2 < reach * reach;
    const double dist = __builtin_sqrt(dist2);
    const double inv_dist = 1.0 / dist;
    const double nx = rx * inv_dist, ny = ry * inv_dist, nz = rz * inv_dist;
    const double overlap = touching ? reach - dist : 0.0;
    const double radius_eff = 1.0 / (1.0 / (touching ? C.radius_i[l] : 1.0) + 1.0 / (touching ? C.radius_j[l] : 1.0));
    const double mass_eff = 1.0 / (1.0 / C.mass_i[l] + 1.0 / C.mass_j[l]);
    // Contact-point velocities; lever arms reach the middle of the overlap.
    const double arm_i = C.radius_i[l] - 0.5 * overlap, arm_j = C.radius_j[l] - 0.5 * overlap;
    const double ai_x = arm_i * nx, ai_y = arm_i * ny, ai_z = arm_i * nz;
    const double aj_x = arm_j * nx, aj_y = arm_j * ny, aj_z = arm_j * nz;
    const double wix = C.spin_i[0][l], wiy = C.spin_i[1][l], wiz = C.spin_i[2][l];
    const double wjx = C.spin_j[0][l], wjy = C.spin_j[1][l], wjz = C.spin_j[2][l];
    // v_rel = (v_j + w_j x (-arm_j n)) - (v_i + w_i x (arm_i n))
    const double vx = (C.velocity_j[0][l] - (wjy * aj_z - wjz * aj_y)) - (C.velocity_i[0][l] + (wiy * ai_z - wiz * ai_y));
    const double vy = (C.velocity_j[1][l] - (wjz * aj_x - wjx * aj_z)) - (C.velocity_i[1][l] + (wiz * ai_x - wix * ai_z));
    const double vz = (C.velocity_j[2][l] - (wjx * aj_y - wjy * aj_x)) - (C.velocity_i[2][l] + (wix * ai_y - wiy * ai_x));
    const double approach = -(vx * nx + vy * ny + vz * nz);  // dxi/dt

    // hertz_normal_force
    const double k_hertz = four_thirds_E * __builtin_sqrt(radius_eff);
    const double sqrt_xi = __builtin_sqrt(overlap);
    const double elastic = k_hertz * overlap * sqrt_xi;
    const double damping_scale = viscous_law ? mass_eff : __builtin_sqrt(mass_eff * k_hertz) * __builtin_sqrt(sqrt_xi);
    double normal = elastic + law.damping_normal * damping_scale * approach;
    normal = normal > 0.0 ? normal : 0.0;
    double fx = -normal * nx, fy = -normal * ny, fz = -normal * nz;
    double power = (normal - elastic) * approach;
    double tix = 0.0, tiy = 0.0, tiz = 0.0, tjx = 0.0, tjy = 0.0, tjz = 0.0;
    if (friction) {
      const double vtx = vx + approach * nx, vty = vy + approach * ny, vtz = vz + approach * nz;
      const double speed_t = __builtin_sqrt(vtx * vtx + vty * vty + vtz * vtz);
      const double viscous = law.damping_tangential * damping_scale * speed_t;
      const double coulomb = law.friction_coefficient * normal;
      const double magnitude = viscous < coulomb ? viscous : coulomb;
      const double scale = speed_t > 0.0 ? magnitude / speed_t : 0.0;  // drags i along j's relative motion
      const double ftx = scale * vtx, fty = scale * vty, ftz = scale * vtz;
      fx += ftx;
      fy += fty;
      fz += ftz;
      tix = ai_y * ftz - ai_z * fty;
      tiy = ai_z * ftx - ai_x * ftz;
      tiz = ai_x * fty - ai_y * ftx;
      tjx = aj_y * ftz - aj_z * fty;  // -f_t at -arm_j n
      tjy = aj_z * ftx - aj_x * ftz;
      tjz = aj_x * fty - aj_y * ftx;
      power += magnitude * speed_t;
    }
    C.touching[l] = touching ? 1.0 : 0.0;
    C.force_on_i[0][l] = touching ? fx : 0.0;
    C.force_on_i[1][l] = touching ? fy : 0.0;
    C.force_on_i[2][l] = touching ? fz : 0.0;
    C.torque_i[0][l] = touching ? tix : 0.0;
    C.torque_i[1][l] = touching ? tiy : 0.0;
    C.torque_i[2][l] = touching ? tiz : 0.0;
    C.torque_j[0][l] = touching ? tjx : 0.0;
    C.torque_j[1][l] = touching ? tjy : 0.0;
    C.torque_j[2][l] = touching ? tjz : 0.0;
    C.dissipated_power_W[l] = touching ? power : 0.0;
  }
}

/// evaluate_contact_lanes over a beam batch's ends. Compiled for AVX2 and for the baseline x86-64
/// ISA, chosen when the program loads (forces.cpp), as evaluate_batch: the same bits.
void evaluate_pair_contacts(const HertzContactLaw& law, const BeamLanes<kBeamBatch>& ends,
                            PairContactLanes<kBeamBatch>& contacts);

}  // namespace fragsim
