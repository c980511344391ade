// Shared by the beam-law tests (test_beam.cpp, test_beam_stiffness.cpp): the study's beam, random
// deformed configurations, finite-difference stiffness and the frame-element matrices of each
// bending variant (SPEC §1.2, (P2)–(P4); VALIDATION.md "The 3D Euler–Bernoulli frame element").
//
// Conventions: generalised displacements of one beam u = (x_i, phi_i, x_j, phi_j) (12 values), with
// phi a small space-frame rotation applied as q -> quat_from_rotation_vector(phi) * q; generalised
// loads f = (F_i, tau_i, F_j, tau_j) with F_i = -force_on_j (by construction of BeamLoad).
// Loads are -dU/du, the stiffness is K = -df/du.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <limits>
#include <random>

#include "fragsim/engine/beams.hpp"
#include "fragsim/engine/vec.hpp"
#include "support/study_constants.hpp"

namespace beam_test {

using namespace fragsim;

inline constexpr double kEps = std::numeric_limits<double>::epsilon();  // 2.2e-16
// The study's beam (SPEC §3, support/study_constants.hpp), short names for the formulas.
inline constexpr double kD = fragsim::test::kBeamDiameter_m;        // beam diameter (m)
inline constexpr double kE = fragsim::test::kBeamYoungsModulus_Pa;  // E_b (Pa)
inline constexpr double kG = fragsim::test::kBeamShearModulus_Pa;   // G_b (Pa)
inline constexpr double kL = fragsim::test::kBeamLength_m;          // rest length (m)

inline BeamLaw study_law(BendingVariant v, bool compression_breaks = false) {
  return BeamLaw{kE, kG, BeamSection{kD}, v, compression_breaks};
}

inline const char* name_of(BendingVariant v) { return bending_variant_name(v); }

/// Stiffness scales of one beam: EA/L0, EI/L0, GJ/L0 (computed here from the SPEC section formulas,
/// not from BeamSection, so a wrong section constant is caught by the stiffness test).
struct Scales {
  double k_axial, k_bend, k_torsion;
};
inline Scales scales(double L0) {
  const double A = std::numbers::pi * kD * kD / 4.0;
  const double I = std::numbers::pi * kD * kD * kD * kD / 64.0;
  const double J = std::numbers::pi * kD * kD * kD * kD / 32.0;
  return {kE * A / L0, kE * I / L0, kG * J / L0};
}

struct Config {
  Vec3 xi, xj;
  Quat fi, fj;
  double L0;
};

inline Vec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Vec3 v(g(rng), g(rng), g(rng));
  return v.normalized();
}

/// A random, moderately deformed beam: random position (|x| ~ L), random chord direction, strain in
/// [-3 %, 3 %], a frame whose x axis is along the chord with a random roll (the rest state), then each
/// end frame rotated by a random rotation vector of norm <= 0.1 rad.
inline Config random_config(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Config c;
  c.L0 = kL;
  c.xi = kL * Vec3(u(rng), u(rng), u(rng));
  const Vec3 n = random_unit(rng);
  const double strain = 0.03 * u(rng);
  c.xj = c.xi + kL * (1.0 + strain) * n;
  const Quat chord = Quat::FromTwoVectors(Vec3::UnitX(), n) *
                     Quat(Eigen::AngleAxisd(std::numbers::pi * u(rng), Vec3::UnitX()));
  c.fi = quat_from_rotation_vector(0.1 * std::abs(u(rng)) * random_unit(rng)) * chord;
  c.fj = quat_from_rotation_vector(0.1 * std::abs(u(rng)) * random_unit(rng)) * chord;
  c.fi.normalize();
  c.fj.normalize();
  return c;
}

/// random_config, and on odd trials the whole beam moved 20 L from the origin (where x x F
/// cancels between the two ends).
inline Config random_config_far_on_odd(std::mt19937_64& rng, int trial) {
  Config c = random_config(rng);
  if (trial % 2) {
    const Vec3 shift = 20.0 * kL * random_unit(rng);
    c.xi += shift;
    c.xj += shift;
  }
  return c;
}

/// Generalised loads (F_i, tau_i, F_j, tau_j).
using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;

inline Vec12 loads_of(const BeamLoad& l) {
  Vec12 f;
  f << -l.force_on_j_N, l.torque_on_i_N_m, l.force_on_j_N, l.torque_on_j_N_m;
  return f;
}

/// Configuration displaced by the generalised displacement du (translations added, rotations
/// applied on the left of the end frames).
inline Config displaced(const Config& c, const Vec12& du) {
  Config d = c;
  d.xi += du.segment<3>(0);
  d.fi = quat_from_rotation_vector(du.segment<3>(3)) * c.fi;
  d.xj += du.segment<3>(6);
  d.fj = quat_from_rotation_vector(du.segment<3>(9)) * c.fj;
  return d;
}

inline BeamLaw::Result eval(const BeamLaw& law, const Config& c) {
  return law.evaluate(c.xi, c.xj, c.fi, c.fj, c.L0);
}

/// Central-difference stiffness K_ab = -(f_a(u + h_b e_b) - f_a(u - h_b e_b)) / (2 h_b), with
/// h = h_hat * L for translations and h_hat (rad) for rotations.
inline Mat12 fd_stiffness(const BeamLaw& law, const Config& c, double h_hat) {
  Mat12 K;
  for (int b = 0; b < 12; ++b) {
    const bool translation = (b % 6) < 3;
    const double h = translation ? h_hat * c.L0 : h_hat;
    Vec12 du = Vec12::Zero();
    du[b] = h;
    const Vec12 fp = loads_of(eval(law, displaced(c, du)).load);
    const Vec12 fm = loads_of(eval(law, displaced(c, -du)).load);
    K.col(b) = -(fp - fm) / (2.0 * h);
  }
  return K;
}

/// Length scale of each generalised coordinate: L for translations, 1 for rotations. K_hat_ab =
/// K_ab l_a l_b has units of energy for every entry, so one tolerance serves the whole matrix.
inline Vec12 dof_lengths(double L) {
  Vec12 l;
  for (int a = 0; a < 12; ++a) l[a] = (a % 6) < 3 ? L : 1.0;
  return l;
}

/// Frame-element stiffness (VALIDATION.md) for a beam along +x, in the DOF order above, with
/// bending coefficients (c12, c6, c4, c2): the entries 12EI/L^3, 6EI/L^2, 4EI/L, 2EI/L of the
/// Euler–Bernoulli element are c12 = 12, c6 = 6, c4 = 4, c2 = 2.
inline Mat12 frame_element(double L, double c12, double c6, double c4, double c2) {
  const Scales s = scales(L);
  const double EA_L = s.k_axial, GJ_L = s.k_torsion, EI = s.k_bend * L;
  Mat12 K = Mat12::Zero();
  auto pair = [&](int a, int b, double k) {  // [[k,-k],[-k,k]] on (a, b)
    K(a, a) += k; K(b, b) += k; K(a, b) -= k; K(b, a) -= k;
  };
  pair(0, 6, EA_L);   // axial u_i, u_j
  pair(3, 9, GJ_L);   // torsion phi_x
  // x–y bending on (v1, phi_z1, v2, phi_z2) = DOFs (1, 5, 7, 11).
  Eigen::Matrix4d B;
  B << c12, c6 * L, -c12, c6 * L,
       c6 * L, c4 * L * L, -c6 * L, c2 * L * L,
       -c12, -c6 * L, c12, -c6 * L,
       c6 * L, c2 * L * L, -c6 * L, c4 * L * L;
  B *= EI / (L * L * L);
  const int xy[4] = {1, 5, 7, 11};
  const int xz[4] = {2, 4, 8, 10};  // (w1, phi_y1, w2, phi_y2): w–phi_y couplings change sign
  for (int r = 0; r < 4; ++r)
    for (int q = 0; q < 4; ++q) {
      K(xy[r], xy[q]) += B(r, q);
      const double sign = ((r % 2) != (q % 2)) ? -1.0 : 1.0;
      K(xz[r], xz[q]) += sign * B(r, q);
    }
  return K;
}

/// Bending coefficients of each variant. Euler–Bernoulli: (12, 6, 4, 2) (VALIDATION.md).
/// Literal (P3) (beams.hpp): end moments M_i = EI(1.5 Θi − 0.5 Θj)/L, shear EI(Θi+Θj)/L^2, with
/// Θi = phi_i − (v_j − v_i)/L. Hence dM_i/dphi_i = 1.5, dM_i/dphi_j = −0.5, dM_i/dv_i = (1.5−0.5)/L
/// = 1/L, dV/dv_i = (1+1)/L^2 = 2/L^2: (c12, c6, c4, c2) = (2, 1, 1.5, −0.5).
inline std::array<double, 4> bending_coefficients(BendingVariant v) {
  if (v == BendingVariant::study_literal) return {2.0, 1.0, 1.5, -0.5};
  return {12.0, 6.0, 4.0, 2.0};  // euler_bernoulli, and the moment rows of printed
}

/// Rest stiffness of each variant for a beam along +x. The printed (P3): end moments of the frame
/// element, M_i = EI(4Θi+2Θj)/L, M_j = EI(2Θi+4Θj)/L, with the shear Q = 3EI(Θi+Θj)/L^2, half the
/// frame element's 6EI(Θi+Θj)/L^2: the frame element with the bending part of its four transverse
/// force rows (v_i, w_i, v_j, w_j) halved, i.e. v-v 6EI/L^3 and v-phi 3EI/L^2 while phi-v stays
/// 6EI/L^2: not symmetric.
inline Mat12 rest_stiffness(BendingVariant v, double L) {
  const auto c = bending_coefficients(v);
  Mat12 K = frame_element(L, c[0], c[1], c[2], c[3]);
  if (v == BendingVariant::printed) {
    const Mat12 bending = K - frame_element(L, 0.0, 0.0, 0.0, 0.0);
    for (int row : {1, 2, 7, 8}) K.row(row) -= 0.5 * bending.row(row);
  }
  return K;
}

/// FD error of a stiffness entry, in the energy units of K_hat (see dof_lengths):
///   truncation (h_hat^2/6) max|d^4 U/ds^4|, s = u/l the dimensionless coordinate. With
///   S = k_axial L^2 (the largest energy scale; k_bend = S/16 and k_torsion = S/8 at d = L),
///   |d^4U/ds^4| <= 15 S (axial: 3 L''^2 + 4 L' L''' with |L'|<=1, |L''|<=1, |L'''|<=3 in units of L)
///   + ~1000 k_bend (b = n x a, |d^m n/ds^m| <= m!·c, quadratic form norm <= 6) ~ 80 S: take 100 S.
///   rounding: each load is computed to ~8 eps of its own scale (stretch |r| - L0 loses eps L,
///   b = n x a loses eps), i.e. 8 eps S in K_hat units, divided by h_hat.
inline double stiffness_entry_tolerance(double S, double h_hat) {
  return 2.0 * (h_hat * h_hat / 6.0 * 100.0 * S + 8.0 * kEps * S / h_hat);
}

/// The laws that derive from U (loads = -dU/du exactly).
inline constexpr BendingVariant kVariants[2] = {BendingVariant::euler_bernoulli,
                                         BendingVariant::study_literal};
/// ... and the printed (P3), whose force is -dU/dx plus BeamLaw::Result::nonconservative_force_on_j_N.
inline constexpr BendingVariant kAllVariants[3] = {BendingVariant::euler_bernoulli, BendingVariant::study_literal,
                                            BendingVariant::printed};


}  // namespace beam_test
