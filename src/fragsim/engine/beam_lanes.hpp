// The beam law of beams.hpp written once over SIMD lanes: W beams in structure-of-arrays form,
// every operation a plain loop over the lanes that the compiler vectorises (`omp simd`). The
// scalar BeamLaw::evaluate is W = 1 and the force field's hot loop W = kBeamBatch; both run the
// same correctly rounded IEEE operations in the same order (no FMA contraction), so a beam's loads
// are bit-identical whichever path, vector width or CPU evaluated it (tests/unit/test_beam_lanes).
#pragma once

#include <cstdint>

namespace fragsim {

/// Beams evaluated together by the force field: two AVX2 registers or four SSE2 ones per quantity.
inline constexpr int kBeamBatch = 8;

/// Stiffness constants of one beam law: k_axial = EA/L0 etc. are these times 1/L0 (P2)–(P4).
struct BeamConstants {
  double EA_N, GJ_N_m2, EI_N_m2;
  double c_self, c_cross;  ///< bending quadratic form, see BendingVariant
  /// Fraction of the energy-consistent bending shear force that acts: 1 for the laws that derive
  /// from U, 1/2 for the printed (P3), whose shear is 3EI(θi+θj)/L^2 against the frame's 6EI.
  double shear_factor = 1.0;
  /// (P5) first term: 1 counts compression (eps^2 as printed), 0 stretching only (max(eps,0)^2).
  double compression_breaks = 0.0;
};

/// What (P5) says of a lane before the (rarely needed) exact end angles are computed (a batch
/// stores it as a double code, breaking_verdict_code, so that its loop vectorises).
enum BeamVerdict : std::int64_t { verdict_intact = 0, verdict_breaks = 1, verdict_check_angles = 2 };

template <int W>
struct BeamLanes {
  // Inputs: end positions, end frames (orientation * rest frame; w, x, y, z), rest length.
  double xi[3][W], xj[3][W];
  double frame_i[4][W], frame_j[4][W];
  double rest_length[W];
  // Outputs of evaluate_lanes.
  double force_on_j[3][W], torque_i[3][W], torque_j[3][W];
  /// The non-conservative part of force_on_j: (shear_factor - 1) x the bending shear of U
  /// (zero for the conservative laws); its power is the beam work no energy accounts for.
  double nonconservative_force_on_j[3][W];
  double strain[W];
  double sin2_i[W], cos_i[W], sin2_j[W], cos_j[W];  ///< |n x a_k|^2 and n . a_k
  double phi[W];                                    ///< twist (P4)
  double bend_form[W];                              ///< c_s(|b_i|^2+|b_j|^2) + c_c b_i.b_j

  /// A harmless beam at rest (padding of a partial batch, broken beams): finite, no load.
  void set_idle(int l) {
    for (int d = 0; d < 3; ++d) xi[d][l] = xj[d][l] = 0.0;
    xj[0][l] = 1.0;
    for (int d = 0; d < 4; ++d) frame_i[d][l] = frame_j[d][l] = d == 0 ? 1.0 : 0.0;
    rest_length[l] = 1.0;
  }
};

/// Hamilton product c = a * b of quaternions stored (w, x, y, z), written out so that the scalar
/// and lane paths round identically (Eigen's product may reorder the sums).
[[gnu::always_inline]] inline void quat_product(double aw, double ax, double ay, double az, double bw,
                                                double bx, double by, double bz, double& cw, double& cx,
                                                double& cy, double& cz) {
  cw = aw * bw - ax * bx - ay * by - az * bz;
  cx = aw * bx + ax * bw + ay * bz - az * by;
  cy = aw * by - ax * bz + ay * bw + az * bx;
  cz = aw * bz + ax * by - ay * bx + az * bw;
}

/// Loads and deformation of every lane: the exact derivatives of
///   U = (EA/2L0)(L−L0)^2 + (GJ/2L0) phi^2 + (EI/L0)(c_s(|b_i|^2+|b_j|^2) + c_c b_i.b_j)
/// (beams.hpp, BeamLaw). Branch-free, so it vectorises. Steps 1-8 are those of docs/model.md,
/// "The beam kernel, step by step".
template <int W>
[[gnu::always_inline]] inline void evaluate_lanes(const BeamConstants& c, BeamLanes<W>& L) {
  const double two_c_s = 2.0 * c.c_self, c_c = c.c_cross, c_s = c.c_self;
#pragma omp simd
  for (int l = 0; l < W; ++l) {
    // 1. Chord.
    const double rx = L.xj[0][l] - L.xi[0][l], ry = L.xj[1][l] - L.xi[1][l], rz = L.xj[2][l] - L.xi[2][l];
    const double length = __builtin_sqrt(rx * rx + ry * ry + rz * rz);
    const double inv_length = 1.0 / length;
    const double nx = rx * inv_length, ny = ry * inv_length, nz = rz * inv_length;

    // 2. End axes: the first column of each end frame's rotation matrix.
    const double iw = L.frame_i[0][l], ix = L.frame_i[1][l], iy = L.frame_i[2][l], iz = L.frame_i[3][l];
    const double jw = L.frame_j[0][l], jx = L.frame_j[1][l], jy = L.frame_j[2][l], jz = L.frame_j[3][l];
    const double aix = 1.0 - 2.0 * (iy * iy + iz * iz), aiy = 2.0 * (ix * iy + iw * iz), aiz = 2.0 * (ix * iz - iw * iy);
    const double ajx = 1.0 - 2.0 * (jy * jy + jz * jz), ajy = 2.0 * (jx * jy + jw * jz), ajz = 2.0 * (jx * jz - jw * jy);
    // 3. Bending vectors b_k = n x a_k: rotation of end k relative to the chord (small angle).
    const double bix = ny * aiz - nz * aiy, biy = nz * aix - nx * aiz, biz = nx * aiy - ny * aix;
    const double bjx = ny * ajz - nz * ajy, bjy = nz * ajx - nx * ajz, bjz = nx * ajy - ny * ajx;

    const double inv_l0 = 1.0 / L.rest_length[l];
    const double k_axial = c.EA_N * inv_l0;     // (P2)
    const double k_torsion = c.GJ_N_m2 * inv_l0;  // (P4)
    const double k_bend = c.EI_N_m2 * inv_l0;     // (P3)

    // 4. Bending loads B_k = dU/db_k; dU/dn and dU/drot_k follow from db_k = dn x a_k + n x (drot_k x a_k).
    const double Bix = k_bend * (two_c_s * bix + c_c * bjx), Biy = k_bend * (two_c_s * biy + c_c * bjy),
                 Biz = k_bend * (two_c_s * biz + c_c * bjz);
    const double Bjx = k_bend * (two_c_s * bjx + c_c * bix), Bjy = k_bend * (two_c_s * bjy + c_c * biy),
                 Bjz = k_bend * (two_c_s * bjz + c_c * biz);
    // The printed (P3) applies shear_factor of the bending shear (BeamConstants); x 1.0 is exact.
    const double bnx = (aiy * Biz - aiz * Biy) + (ajy * Bjz - ajz * Bjy);
    const double bny = (aiz * Bix - aix * Biz) + (ajz * Bjx - ajx * Bjz);
    const double bnz = (aix * Biy - aiy * Bix) + (ajx * Bjy - ajy * Bjx);
    double dnx = c.shear_factor * bnx, dny = c.shear_factor * bny, dnz = c.shear_factor * bnz;
    const double Cix = Biy * nz - Biz * ny, Ciy = Biz * nx - Bix * nz, Ciz = Bix * ny - Biy * nx;  // B_i x n
    const double Cjx = Bjy * nz - Bjz * ny, Cjy = Bjz * nx - Bjx * nz, Cjz = Bjx * ny - Bjy * nx;
    double rix = aiy * Ciz - aiz * Ciy, riy = aiz * Cix - aix * Ciz, riz = aix * Ciy - aiy * Cix;
    double rjx = ajy * Cjz - ajz * Cjy, rjy = ajz * Cjx - ajx * Cjz, rjz = ajx * Cjy - ajy * Cjx;

    // 5. Torsion (P4): phi = 2 s n.vec(P), P = Q_j Q_i^*, s the sign of P's scalar part.
    double pw, px, py, pz;
    quat_product(jw, jx, jy, jz, iw, -ix, -iy, -iz, pw, px, py, pz);
    const double s = pw >= 0.0 ? 1.0 : -1.0;
    const double phi = 2.0 * s * (nx * px + ny * py + nz * pz);
    const double torque_mag = k_torsion * phi;
    const double two_s_t = 2.0 * s * torque_mag, s_t = s * torque_mag;
    dnx += two_s_t * px;
    dny += two_s_t * py;
    dnz += two_s_t * pz;
    const double vnx = py * nz - pz * ny, vny = pz * nx - px * nz, vnz = px * ny - py * nx;  // v x n
    rix += s_t * (vnx - pw * nx);
    riy += s_t * (vny - pw * ny);
    riz += s_t * (vnz - pw * nz);
    rjx += s_t * (vnx + pw * nx);
    rjy += s_t * (vny + pw * ny);
    rjz += s_t * (vnz + pw * nz);

    // 6. Forces: axial (P2) plus the transverse part of dU/dn, dn/dx_j = (I - n n^T)/L.
    const double stretch = length - L.rest_length[l];
    const double axial = k_axial * stretch;
    const double n_dn = nx * dnx + ny * dny + nz * dnz;
    L.force_on_j[0][l] = -(axial * nx + (dnx - n_dn * nx) * inv_length);
    L.force_on_j[1][l] = -(axial * ny + (dny - n_dn * ny) * inv_length);
    L.force_on_j[2][l] = -(axial * nz + (dnz - n_dn * nz) * inv_length);
    const double nc = (1.0 - c.shear_factor) * inv_length;  // minus the shear left out
    const double n_bn = nx * bnx + ny * bny + nz * bnz;
    L.nonconservative_force_on_j[0][l] = nc * (bnx - n_bn * nx);
    L.nonconservative_force_on_j[1][l] = nc * (bny - n_bn * ny);
    L.nonconservative_force_on_j[2][l] = nc * (bnz - n_bn * nz);
    // 7. Torques.
    L.torque_i[0][l] = -rix;
    L.torque_i[1][l] = -riy;
    L.torque_i[2][l] = -riz;
    L.torque_j[0][l] = -rjx;
    L.torque_j[1][l] = -rjy;
    L.torque_j[2][l] = -rjz;

    // 8. What (P5) and the energy need (the verdict, step 9, is breaking_verdict_code).
    L.strain[l] = stretch * inv_l0;
    const double sin2_i = bix * bix + biy * biy + biz * biz, sin2_j = bjx * bjx + bjy * bjy + bjz * bjz;
    L.sin2_i[l] = sin2_i;
    L.sin2_j[l] = sin2_j;
    L.cos_i[l] = nx * aix + ny * aiy + nz * aiz;
    L.cos_j[l] = nx * ajx + ny * ajy + nz * ajz;
    L.phi[l] = phi;
    L.bend_form[l] = c_s * (sin2_i + sin2_j) + c_c * (bix * bjx + biy * bjy + biz * bjz);
  }
}

/// The force field's batch: end orientations and rest frames (w, x, y, z) in, frames composed
/// inside, so that the quaternion products vectorise too.
struct BeamBatch : BeamLanes<kBeamBatch> {
  double orientation_i[4][kBeamBatch], orientation_j[4][kBeamBatch];
  double rest_frame_i[4][kBeamBatch], rest_frame_j[4][kBeamBatch];
  double strain_threshold[kBeamBatch], rotation_threshold_rad[kBeamBatch];  ///< (P5)
  double verdict[kBeamBatch];  ///< out: breaking_verdict_code of each lane

  void set_idle(int l) {
    BeamLanes::set_idle(l);
    for (int d = 0; d < 4; ++d)
      orientation_i[d][l] = orientation_j[d][l] = rest_frame_i[d][l] = rest_frame_j[d][l] = d == 0 ? 1.0 : 0.0;
    strain_threshold[l] = rotation_threshold_rad[l] = 1.0;
  }
};

/// frame_k = orientation_k * rest_frame_k, evaluate_lanes, then the breaking verdict. Compiled for
/// AVX2 and for the baseline x86-64 ISA, chosen when the program loads (beams.cpp): same bits.
void evaluate_batch(const BeamConstants& c, BeamBatch& batch);

/// (P5) without the end angles where a bound decides: breaks when max(theta_k) >= theta_th * room,
/// room = 1 - (eps_c/eps_th)^2 with eps_c = eps (compression_breaks = 1) or max(eps, 0) (0); theta <= tan(theta) = sin/cos for cos > 0, so a lane whose
/// bounds stay below the limit is intact without the two atan2. Returns the BeamVerdict as a
/// double, from selects only, so that the lanes vectorise on SSE2 too.
[[gnu::always_inline]] inline double breaking_verdict_code(double strain, double sin2_i, double cos_i,
                                                           double sin2_j, double cos_j, double eps_th,
                                                           double theta_th, double compression_breaks) {
  const double stretch = (strain > 0.0 ? strain : compression_breaks * strain) / eps_th;
  const double room = 1.0 - stretch * stretch;
  const double limit = theta_th * room;
  const double limit2 = limit * limit;
  double surely_intact = cos_i > 0.0 ? 1.0 : 0.0;
  surely_intact = cos_j > 0.0 ? surely_intact : 0.0;
  surely_intact = sin2_i < limit2 * cos_i * cos_i ? surely_intact : 0.0;
  surely_intact = sin2_j < limit2 * cos_j * cos_j ? surely_intact : 0.0;
  return room <= 0.0 ? double{verdict_breaks}
                     : surely_intact > 0.0 ? double{verdict_intact} : double{verdict_check_angles};
}

inline BeamVerdict breaking_verdict(double strain, double sin2_i, double cos_i, double sin2_j,
                                    double cos_j, double eps_th, double theta_th, double compression_breaks) {
  return static_cast<BeamVerdict>(
      breaking_verdict_code(strain, sin2_i, cos_i, sin2_j, cos_j, eps_th, theta_th, compression_breaks));
}

}  // namespace fragsim
