// Unit tests of BeamLaw::evaluate (SPEC §1.2, (P2)–(P4); VALIDATION.md "The 3D Euler–Bernoulli
// frame element"). Study values throughout: d = 0.5 mm, E_b = G_b = 6 GPa, L = 0.5 mm (SPEC §3).
//
// Conventions: generalised displacements of one beam u = (x_i, phi_i, x_j, phi_j) (12 values), with
// phi a small space-frame rotation applied as q -> quat_from_rotation_vector(phi) * q; generalised
// loads f = (F_i, tau_i, F_j, tau_j) with F_i = -force_on_j (by construction of BeamLoad).
// Loads are -dU/du, the stiffness is K = -df/du.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>

#include "fragsim/engine/beams.hpp"
#include "fragsim/engine/vec.hpp"

using namespace fragsim;

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();  // 2.2e-16
constexpr double kD = 0.5e-3;   // beam diameter (m)
constexpr double kE = 6e9;      // E_b (Pa)
constexpr double kG = 6e9;      // G_b (Pa)
constexpr double kL = 0.5e-3;   // rest length (m)

BeamLaw study_law(BendingVariant v) { return BeamLaw{kE, kG, BeamSection{kD}, v}; }

const char* name_of(BendingVariant v) {
  return v == BendingVariant::euler_bernoulli ? "euler_bernoulli" : "study_literal";
}

/// Stiffness scales of one beam: EA/L0, EI/L0, GJ/L0 (computed here from the SPEC section formulas,
/// not from BeamSection, so a wrong section constant is caught by the stiffness test).
struct Scales {
  double k_axial, k_bend, k_torsion;
};
Scales scales(double L0) {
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

Vec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Vec3 v(g(rng), g(rng), g(rng));
  return v.normalized();
}

/// A random, moderately deformed beam: random position (|x| ~ L), random chord direction, strain in
/// [-3 %, 3 %], a frame whose x axis is along the chord with a random roll (the rest state), then each
/// end frame rotated by a random rotation vector of norm <= 0.1 rad.
Config random_config(std::mt19937_64& rng) {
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

/// Generalised loads (F_i, tau_i, F_j, tau_j).
using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;

Vec12 loads_of(const BeamLoad& l) {
  Vec12 f;
  f << -l.force_on_j_N, l.torque_on_i_N_m, l.force_on_j_N, l.torque_on_j_N_m;
  return f;
}

/// Configuration displaced by the generalised displacement du (translations added, rotations
/// applied on the left of the end frames).
Config displaced(const Config& c, const Vec12& du) {
  Config d = c;
  d.xi += du.segment<3>(0);
  d.fi = quat_from_rotation_vector(du.segment<3>(3)) * c.fi;
  d.xj += du.segment<3>(6);
  d.fj = quat_from_rotation_vector(du.segment<3>(9)) * c.fj;
  return d;
}

BeamLaw::Result eval(const BeamLaw& law, const Config& c) {
  return law.evaluate(c.xi, c.xj, c.fi, c.fj, c.L0);
}

/// Central-difference stiffness K_ab = -(f_a(u + h_b e_b) - f_a(u - h_b e_b)) / (2 h_b), with
/// h = h_hat * L for translations and h_hat (rad) for rotations.
Mat12 fd_stiffness(const BeamLaw& law, const Config& c, double h_hat) {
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
Vec12 dof_lengths(double L) {
  Vec12 l;
  for (int a = 0; a < 12; ++a) l[a] = (a % 6) < 3 ? L : 1.0;
  return l;
}

/// Frame-element stiffness (VALIDATION.md) for a beam along +x, in the DOF order above, with
/// bending coefficients (c12, c6, c4, c2): the entries 12EI/L^3, 6EI/L^2, 4EI/L, 2EI/L of the
/// Euler–Bernoulli element are c12 = 12, c6 = 6, c4 = 4, c2 = 2.
Mat12 frame_element(double L, double c12, double c6, double c4, double c2) {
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
std::array<double, 4> bending_coefficients(BendingVariant v) {
  if (v == BendingVariant::euler_bernoulli) return {12.0, 6.0, 4.0, 2.0};
  return {2.0, 1.0, 1.5, -0.5};
}

/// FD error of a stiffness entry, in the energy units of K_hat (see dof_lengths):
///   truncation (h_hat^2/6) max|d^4 U/ds^4|, s = u/l the dimensionless coordinate. With
///   S = k_axial L^2 (the largest energy scale; k_bend = S/16 and k_torsion = S/8 at d = L),
///   |d^4U/ds^4| <= 15 S (axial: 3 L''^2 + 4 L' L''' with |L'|<=1, |L''|<=1, |L'''|<=3 in units of L)
///   + ~1000 k_bend (b = n x a, |d^m n/ds^m| <= m!·c, quadratic form norm <= 6) ~ 80 S: take 100 S.
///   rounding: each load is computed to ~8 eps of its own scale (stretch |r| - L0 loses eps L,
///   b = n x a loses eps), i.e. 8 eps S in K_hat units, divided by h_hat.
double stiffness_entry_tolerance(double S, double h_hat) {
  return 2.0 * (h_hat * h_hat / 6.0 * 100.0 * S + 8.0 * kEps * S / h_hat);
}

constexpr BendingVariant kVariants[2] = {BendingVariant::euler_bernoulli,
                                         BendingVariant::study_literal};

}  // namespace

// ---------------------------------------------------------------------------------------------
// Loads are the exact derivatives of energy_J: central finite differences, both variants.
TEST(BeamLaw, LoadsAreMinusEnergyGradient) {
  std::mt19937_64 rng(20240611);
  for (BendingVariant variant : kVariants) {
    const BeamLaw law = study_law(variant);
    double worst_force_ratio = 0.0, worst_torque_ratio = 0.0, worst_rel_force = 0.0,
           worst_rel_torque = 0.0;
    for (int trial = 0; trial < 40; ++trial) {
      const Config c = random_config(rng);
      const auto r = eval(law, c);
      const Scales s = scales(c.L0);
      const double len = (c.xj - c.xi).norm();
      const double x_max = std::max(c.xi.norm(), c.xj.norm()) + len;
      // Tolerances (central differences, D(h) - D = (h^2/6) U''' + rounding/h):
      // translations, |U'''| <= M3x = 2 k_a/L (axial: 3 L' L'' + (L-L0) L''') + 150 k_b/L^3
      //   (bending, b = n x a: 2·6·(|b| |n'''| + 3 |n''||n'|) with |n'|<=1/L, |n''|<=3/L^2,
      //   |n'''|<=15/L^3) + 2 k_t/L^3 (torsion, |vec P| <= 0.1);
      // rotations, |U'''| <= M3phi = 40 k_b (|a^(m)| <= 1, 2·6·(|b| + 3) ≈ 40) + 2 k_t;
      // rounding of U: 8 eps (k_a L |L - L0| + 6 k_b + k_t + U), plus the rounding of the perturbed
      //   coordinate x ± h, eps |x| / h relative to the force. Factor 2 on the sum.
      const double U = r.energy_J;
      const double dU = 8.0 * kEps *
                        (s.k_axial * len * std::abs(len - c.L0) + 6.0 * s.k_bend + s.k_torsion + U);
      const double hx = 1e-5 * c.L0, hphi = 1e-5;
      const double M3x = 2.0 * s.k_axial / len + 150.0 * s.k_bend / std::pow(len, 3) +
                         2.0 * s.k_torsion / std::pow(len, 3);
      const double M3phi = 40.0 * s.k_bend + 2.0 * s.k_torsion;
      const double f_norm = r.load.force_on_j_N.norm();
      const double tol_f =
          2.0 * (hx * hx / 6.0 * M3x + dU / hx + kEps * x_max / hx * f_norm);
      const double tol_t = 2.0 * (hphi * hphi / 6.0 * M3phi + dU / hphi);

      for (int k = 0; k < 3; ++k) {
        const Vec3 e = Vec3::Unit(k);
        Config p = c, m = c;
        // force on j
        p.xj = c.xj + hx * e;
        m.xj = c.xj - hx * e;
        const double fj = -(eval(law, p).energy_J - eval(law, m).energy_J) / (2.0 * hx);
        // force on i (Newton's third law: must be -force_on_j)
        p = c; m = c;
        p.xi = c.xi + hx * e;
        m.xi = c.xi - hx * e;
        const double fi = -(eval(law, p).energy_J - eval(law, m).energy_J) / (2.0 * hx);
        // torque on i
        p = c; m = c;
        p.fi = quat_from_rotation_vector(hphi * e) * c.fi;
        m.fi = quat_from_rotation_vector(-hphi * e) * c.fi;
        const double ti = -(eval(law, p).energy_J - eval(law, m).energy_J) / (2.0 * hphi);
        // torque on j
        p = c; m = c;
        p.fj = quat_from_rotation_vector(hphi * e) * c.fj;
        m.fj = quat_from_rotation_vector(-hphi * e) * c.fj;
        const double tj = -(eval(law, p).energy_J - eval(law, m).energy_J) / (2.0 * hphi);

        const double ef_j = std::abs(fj - r.load.force_on_j_N[k]);
        const double ef_i = std::abs(fi + r.load.force_on_j_N[k]);
        const double et_i = std::abs(ti - r.load.torque_on_i_N_m[k]);
        const double et_j = std::abs(tj - r.load.torque_on_j_N_m[k]);
        EXPECT_LE(ef_j, tol_f) << name_of(variant) << " trial " << trial << " F_j[" << k << "]";
        EXPECT_LE(ef_i, tol_f) << name_of(variant) << " trial " << trial << " F_i[" << k << "]";
        EXPECT_LE(et_i, tol_t) << name_of(variant) << " trial " << trial << " tau_i[" << k << "]";
        EXPECT_LE(et_j, tol_t) << name_of(variant) << " trial " << trial << " tau_j[" << k << "]";
        worst_force_ratio = std::max({worst_force_ratio, ef_j / tol_f, ef_i / tol_f});
        worst_torque_ratio = std::max({worst_torque_ratio, et_i / tol_t, et_j / tol_t});
        worst_rel_force = std::max(worst_rel_force, std::max(ef_i, ef_j) / f_norm);
        worst_rel_torque = std::max(
            worst_rel_torque,
            std::max(et_i, et_j) /
                std::max(r.load.torque_on_i_N_m.norm(), r.load.torque_on_j_N_m.norm()));
      }
    }
    std::printf("[beam FD gradient %s] max |err|/tol: force %.2e, torque %.2e; "
                "max |err|/|load|: force %.2e, torque %.2e\n",
                name_of(variant), worst_force_ratio, worst_torque_ratio, worst_rel_force,
                worst_rel_torque);
  }
}

// Newton's third law holds by construction (BeamLoad stores one force); the angular momentum
// balance tau_i + tau_j + x_i x F_i + x_j x F_j = 0 follows from the rotation invariance of U and
// must hold to rounding.
TEST(BeamLaw, AngularMomentumBalance) {
  std::mt19937_64 rng(7);
  for (BendingVariant variant : kVariants) {
    const BeamLaw law = study_law(variant);
    double worst = 0.0;
    for (int trial = 0; trial < 200; ++trial) {
      Config c = random_config(rng);
      // Also far from the origin, where x x F cancels between the two ends.
      if (trial % 2) {
        const Vec3 shift = 20.0 * kL * random_unit(rng);
        c.xi += shift;
        c.xj += shift;
      }
      const auto r = eval(law, c);
      const Vec3 Fj = r.load.force_on_j_N, Fi = -Fj;
      const Vec3 total = r.load.torque_on_i_N_m + r.load.torque_on_j_N_m + c.xi.cross(Fi) +
                         c.xj.cross(Fj);
      // Rounding: each term is computed to a few ulps of its own magnitude and of the intermediate
      // bending/torsion moments (<= (6 k_b + k_t) per rad of end rotation, rotations <= 0.2 rad);
      // ~30 operations in the chain -> 64 eps of that scale.
      const Scales s = scales(c.L0);
      const double scale = r.load.torque_on_i_N_m.norm() + r.load.torque_on_j_N_m.norm() +
                           (c.xi.norm() + c.xj.norm()) * Fj.norm() +
                           0.2 * (6.0 * s.k_bend + s.k_torsion);
      EXPECT_LE(total.norm(), 64.0 * kEps * scale) << name_of(variant) << " trial " << trial;
      worst = std::max(worst, total.norm() / (kEps * scale));
    }
    std::printf("[beam angular momentum %s] max |sum| = %.1f eps x scale\n", name_of(variant), worst);
  }
}

// Swapping the ends (i <-> j, with each frame turned by pi about its body z axis so that its x axis
// again points along the new chord j -> i) describes the same beam: the energy is unchanged and the
// loads are mirrored (force on the new j is the old force on i, torques exchanged).
TEST(BeamLaw, SwappingEndsMirrorsLoads) {
  std::mt19937_64 rng(11);
  const Quat flip(0.0, 0.0, 0.0, 1.0);  // pi about body z: x -> -x, y -> -y
  for (BendingVariant variant : kVariants) {
    const BeamLaw law = study_law(variant);
    double worst = 0.0;
    for (int trial = 0; trial < 100; ++trial) {
      const Config c = random_config(rng);
      const auto a = eval(law, c);
      const auto b = law.evaluate(c.xj, c.xi, c.fj * flip, c.fi * flip, c.L0);
      // Rounding: the flipped frames' x axes are -a to a few ulps (|q| = 1 only to rounding), so
      // the loads agree to ~16 eps of the load scale (force ~ k L eps, torque ~ k_b theta).
      const Scales s = scales(c.L0);
      const double f_scale = a.load.force_on_j_N.norm() + 0.2 * 6.0 * s.k_bend / c.L0;
      const double t_scale = a.load.torque_on_i_N_m.norm() + a.load.torque_on_j_N_m.norm() +
                             0.2 * (6.0 * s.k_bend + s.k_torsion);
      const double ef = (b.load.force_on_j_N + a.load.force_on_j_N).norm();
      const double eti = (b.load.torque_on_i_N_m - a.load.torque_on_j_N_m).norm();
      const double etj = (b.load.torque_on_j_N_m - a.load.torque_on_i_N_m).norm();
      EXPECT_LE(ef, 64.0 * kEps * f_scale) << name_of(variant) << " trial " << trial;
      EXPECT_LE(eti, 64.0 * kEps * t_scale) << name_of(variant) << " trial " << trial;
      EXPECT_LE(etj, 64.0 * kEps * t_scale) << name_of(variant) << " trial " << trial;
      EXPECT_NEAR(b.energy_J, a.energy_J, 64.0 * kEps * (a.energy_J + 0.04 * s.k_bend));
      EXPECT_NEAR(b.deformation.angle_i_rad, a.deformation.angle_j_rad, 1e-12);
      EXPECT_NEAR(b.deformation.angle_j_rad, a.deformation.angle_i_rad, 1e-12);
      EXPECT_NEAR(b.deformation.strain, a.deformation.strain, 16.0 * kEps);
      worst = std::max({worst, ef / (kEps * f_scale), eti / (kEps * t_scale), etj / (kEps * t_scale)});
    }
    std::printf("[beam swap %s] max mismatch = %.1f eps x scale\n", name_of(variant), worst);
  }
}

// Rigid motions: from the rest state a rigid translation or rotation gives zero load (to rounding);
// from a deformed state the loads are unchanged by a translation and rotate with a rotation.
TEST(BeamLaw, RigidMotions) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (BendingVariant variant : kVariants) {
    const BeamLaw law = study_law(variant);
    double worst_rest_f = 0.0, worst_rest_t = 0.0, worst_rot = 0.0;
    for (int trial = 0; trial < 100; ++trial) {
      const Config deformed = random_config(rng);
      // Rest state with the same chord: both end frames equal the chord frame, length L0.
      Config rest = deformed;
      const Vec3 n = (deformed.xj - deformed.xi).normalized();
      rest.xj = rest.xi + rest.L0 * n;
      rest.fi = Quat::FromTwoVectors(Vec3::UnitX(), n);
      rest.fj = rest.fi;
      const Vec3 T = 10.0 * kL * Vec3(u(rng), u(rng), u(rng));
      const Quat R = quat_from_rotation_vector(std::numbers::pi * std::abs(u(rng)) * random_unit(rng));
      const Eigen::Matrix3d Rm = R.toRotationMatrix();
      auto moved = [&](const Config& c) {
        Config m = c;
        m.xi = Rm * c.xi + T;
        m.xj = Rm * c.xj + T;
        m.fi = (R * c.fi).normalized();
        m.fj = (R * c.fj).normalized();
        return m;
      };
      const Scales s = scales(kL);
      // Rounding of a state that is at rest in exact arithmetic: the chord n = r/|r| and the frame
      // axis a differ by ~eps (more, eps |x|/L, after cancellation in r = x_j - x_i), so
      // |b| <~ 8 eps (|x| + L)/L, giving |tau| <~ (6 k_b + k_t) |b| and |F| <~ 6 k_b |b| / L plus the
      // axial k_a |r| eps (|x| + L)/L; factor 8 on top.
      const double x_scale = (std::max(moved(rest).xi.norm(), moved(rest).xj.norm()) + kL) / kL;
      const double b_round = 8.0 * kEps * x_scale;
      const double tol_rest_t = 8.0 * (6.0 * s.k_bend + s.k_torsion) * b_round;
      const double tol_rest_f = 8.0 * (6.0 * s.k_bend / kL + s.k_axial * kL) * b_round;
      for (const Config& c : {rest, moved(rest)}) {
        const auto r = eval(law, c);
        EXPECT_LE(r.load.force_on_j_N.norm(), tol_rest_f) << name_of(variant) << " trial " << trial;
        EXPECT_LE(r.load.torque_on_i_N_m.norm(), tol_rest_t) << name_of(variant);
        EXPECT_LE(r.load.torque_on_j_N_m.norm(), tol_rest_t) << name_of(variant);
        EXPECT_LE(r.energy_J, tol_rest_t * b_round);
        worst_rest_f = std::max(worst_rest_f, r.load.force_on_j_N.norm());
        worst_rest_t = std::max({worst_rest_t, r.load.torque_on_i_N_m.norm(),
                                 r.load.torque_on_j_N_m.norm()});
      }
      // Deformed state: loads rotate with R (and do not see T).
      const auto a = eval(law, deformed);
      const auto b = eval(law, moved(deformed));
      const double f_scale = a.load.force_on_j_N.norm() + 0.2 * 6.0 * s.k_bend / kL +
                             s.k_axial * kL * b_round;
      const double t_scale = a.load.torque_on_i_N_m.norm() + a.load.torque_on_j_N_m.norm() +
                             0.2 * (6.0 * s.k_bend + s.k_torsion);
      const double ef = (b.load.force_on_j_N - Rm * a.load.force_on_j_N).norm();
      const double eti = (b.load.torque_on_i_N_m - Rm * a.load.torque_on_i_N_m).norm();
      const double etj = (b.load.torque_on_j_N_m - Rm * a.load.torque_on_j_N_m).norm();
      EXPECT_LE(ef, 64.0 * kEps * x_scale * f_scale) << name_of(variant) << " trial " << trial;
      EXPECT_LE(eti, 64.0 * kEps * x_scale * t_scale) << name_of(variant) << " trial " << trial;
      EXPECT_LE(etj, 64.0 * kEps * x_scale * t_scale) << name_of(variant) << " trial " << trial;
      worst_rot = std::max({worst_rot, ef / (kEps * x_scale * f_scale),
                            eti / (kEps * x_scale * t_scale), etj / (kEps * x_scale * t_scale)});
    }
    std::printf("[beam rigid %s] rest: max |F| = %.2e N, max |tau| = %.2e N m; deformed: max "
                "rotation mismatch = %.1f eps x scale\n",
                name_of(variant), worst_rest_f, worst_rest_t, worst_rot);
  }
}

// At the rest state the tangent stiffness is the 3D frame element of VALIDATION.md (EA/L, GJ/L,
// 12EI/L^3, 6EI/L^2, 4EI/L, 2EI/L) for the Euler–Bernoulli variant and the literal-(P3) matrix for
// the other, for a beam along x and for a beam in a random orientation (K rotated).
TEST(BeamLaw, RestStiffnessIsFrameElement) {
  std::mt19937_64 rng(17);
  const double h_hat = 1e-5;
  const Vec12 l = dof_lengths(kL);
  const Scales s = scales(kL);
  const double S = s.k_axial * kL * kL;
  const double tol = stiffness_entry_tolerance(S, h_hat);
  for (BendingVariant variant : kVariants) {
    const BeamLaw law = study_law(variant);
    const auto c = bending_coefficients(variant);
    const Mat12 expected_local = frame_element(kL, c[0], c[1], c[2], c[3]);
    for (int orientation = 0; orientation < 4; ++orientation) {
      Config rest;
      rest.L0 = kL;
      Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
      Quat q = Quat::Identity();
      if (orientation > 0) {  // random orientation and position of the whole beam
        q = quat_from_rotation_vector(2.0 * random_unit(rng));
        R = q.toRotationMatrix();
      }
      rest.xi = orientation > 0 ? Vec3(kL * random_unit(rng)) : Vec3::Zero();
      rest.xj = rest.xi + R * Vec3(kL, 0, 0);
      rest.fi = q;
      rest.fj = q;
      Mat12 Q = Mat12::Zero();
      for (int blk = 0; blk < 4; ++blk) Q.block<3, 3>(3 * blk, 3 * blk) = R;
      const Mat12 expected = Q * expected_local * Q.transpose();
      const Mat12 K = fd_stiffness(law, rest, h_hat);
      const Mat12 err_hat = (K - expected).cwiseProduct(l * l.transpose());
      const double worst = err_hat.cwiseAbs().maxCoeff();
      EXPECT_LE(worst, tol) << name_of(variant) << " orientation " << orientation;
      if (orientation == 0) {
        // The named entries, for the record (units EI/L^3 etc.).
        const double EI = s.k_bend * kL;
        std::printf("[beam stiffness %s] EA/L: %.9f (x EA/L), GJ/L: %.9f, v-v: %.9f EI/L^3, v-phi: "
                    "%.9f EI/L^2, phi-phi: %.9f EI/L, phi_i-phi_j: %.9f EI/L, w-phi_y: %.9f EI/L^2; "
                    "max |err|/tol = %.2e\n",
                    name_of(variant), K(0, 0) / s.k_axial, K(3, 3) / s.k_torsion,
                    K(1, 1) * kL * kL * kL / EI, K(1, 5) * kL * kL / EI, K(5, 5) * kL / EI,
                    K(5, 11) * kL / EI, K(2, 4) * kL * kL / EI, worst / tol);
        // Symmetric, and exactly six zero modes (three translations, three rotations): the six
        // smallest |eigenvalues| of K_hat are at FD-error level, the seventh is a real stiffness.
        const Mat12 K_hat = K.cwiseProduct(l * l.transpose());
        EXPECT_LE((K_hat - K_hat.transpose()).cwiseAbs().maxCoeff(), 2.0 * tol);
        Eigen::SelfAdjointEigenSolver<Mat12> es(0.5 * (K_hat + K_hat.transpose()));
        Eigen::VectorXd ev = es.eigenvalues().cwiseAbs();
        std::sort(ev.data(), ev.data() + ev.size());
        EXPECT_LE(ev[5], 12.0 * tol) << name_of(variant);
        EXPECT_GT(ev[6], 1e3 * 12.0 * tol) << name_of(variant);
      }
    }
  }
}

// How the literal (P3) variant differs from the frame element, on a single-beam cantilever
// (clamp end i: x_i and phi_i fixed; tip load at j) and on the end moments of a pure end rotation.
//   Frame element: delta = F L^3/(3EI), theta = F L^2/(2EI) (VALIDATION.md, cantilever).
//   Literal: U = (EI/L)(0.75(Θi²+Θj²) − 0.5 Θi Θj); the free tip rotation gives Θj = Θi/3 and
//   U = (2/3)(EI/L)(δ/L)², so δ = 3 F L^3/(4EI) = (9/4) δ_EB, θ = δ/L − δ/(3L) = F L^2/(2EI).
TEST(BeamLaw, StudyLiteralVariantDiffersFromFrameElement) {
  const Scales s = scales(kL);
  const double EI = s.k_bend * kL;
  const double h_hat = 1e-5;
  const Vec12 l = dof_lengths(kL);
  const double S = s.k_axial * kL * kL;
  const double entry_tol = stiffness_entry_tolerance(S, h_hat);
  Config rest;
  rest.L0 = kL;
  rest.xi = Vec3::Zero();
  rest.xj = Vec3(kL, 0, 0);
  rest.fi = rest.fj = Quat::Identity();
  const double F = 1e-3;  // N along +y at the tip
  double delta[2], theta[2];
  for (int v = 0; v < 2; ++v) {
    const BeamLaw law = study_law(kVariants[v]);
    const Mat12 K = fd_stiffness(law, rest, h_hat);
    const Eigen::Matrix<double, 6, 6> Kjj = K.block<6, 6>(6, 6);
    Eigen::Matrix<double, 6, 1> f = Eigen::Matrix<double, 6, 1>::Zero();
    f[1] = F;
    const Eigen::Matrix<double, 6, 1> u = Kjj.fullPivLu().solve(f);
    delta[v] = u[1];
    theta[v] = u[5];
    // Error of the solution from the FD error of K: |du|/|u| <= ||K_hat^-1||_2 ||dK_hat||_F with
    // ||dK_hat||_F <= 6 entry_tol (6x6 block); factor 2.
    const Eigen::Matrix<double, 6, 1> lj = l.segment<6>(6);
    const Eigen::Matrix<double, 6, 6> Kjj_hat = Kjj.cwiseProduct(lj * lj.transpose());
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(
        0.5 * (Kjj_hat + Kjj_hat.transpose()), Eigen::EigenvaluesOnly);
    const double inv_norm = 1.0 / es.eigenvalues().cwiseAbs().minCoeff();
    const double rel_tol = 2.0 * inv_norm * 6.0 * entry_tol;
    const double delta_eb = F * kL * kL * kL / (3.0 * EI);
    const double theta_eb = F * kL * kL / (2.0 * EI);
    const double delta_expected = v == 0 ? delta_eb : 2.25 * delta_eb;
    EXPECT_NEAR(delta[v] / delta_expected, 1.0, rel_tol) << name_of(kVariants[v]);
    EXPECT_NEAR(theta[v] / theta_eb, 1.0, rel_tol) << name_of(kVariants[v]);
    // No axial, out-of-plane or twist response to a y force.
    for (int k : {0, 2, 3, 4}) EXPECT_LE(std::abs(u[k]) / l[6 + k], rel_tol * delta_eb / kL);
    std::printf("[cantilever %s] tip deflection %.6e m = %.9f x FL^3/(3EI); tip rotation %.9f x "
                "FL^2/(2EI) (tol %.1e)\n",
                name_of(kVariants[v]), delta[v], delta[v] / delta_eb, theta[v] / theta_eb, rel_tol);
  }
  EXPECT_NEAR(delta[1] / delta[0], 9.0 / 4.0, 1e-6);
  std::printf("[cantilever] literal / frame-element tip deflection = %.9f (9/4 = 2.25)\n",
              delta[1] / delta[0]);

  // End moments from a pure rotation theta of end i about z (chord and end j fixed), with the
  // nonlinear law: tau_i = -(EI/L)(2 c_s) sin(theta) cos(theta), tau_j = -(EI/L) c_c sin(theta),
  // i.e. coefficients (4, 2) for the frame element and (1.5, -0.5) for the literal form, to
  // relative O(theta^2) plus rounding eps/theta (b = n x a has absolute rounding eps).
  const double th = 1e-4;
  const double tol = 2.0 * (th * th + 16.0 * kEps / th);
  const double expected[2][2] = {{4.0, 2.0}, {1.5, -0.5}};
  for (int v = 0; v < 2; ++v) {
    const BeamLaw law = study_law(kVariants[v]);
    Config c = rest;
    c.fi = quat_from_rotation_vector(Vec3(0, 0, th));
    const auto r = law.evaluate(c.xi, c.xj, c.fi, c.fj, c.L0);
    const double m_i = -r.load.torque_on_i_N_m.z() / (EI * th / kL);
    const double m_j = -r.load.torque_on_j_N_m.z() / (EI * th / kL);
    EXPECT_NEAR(m_i, expected[v][0], tol * std::abs(expected[v][0])) << name_of(kVariants[v]);
    EXPECT_NEAR(m_j, expected[v][1], tol * std::abs(expected[v][1])) << name_of(kVariants[v]);
    // The shear force on j balances the end moments: F_y L = -(tau_i + tau_j)_z (moment balance
    // about j), i.e. (c4 + c2) EI theta / L^2: 6 (frame element) vs 1 (literal).
    const double shear = r.load.force_on_j_N.y() / (EI * th / (kL * kL));
    EXPECT_NEAR(shear, expected[v][0] + expected[v][1],
                tol * (std::abs(expected[v][0]) + std::abs(expected[v][1])))
        << name_of(kVariants[v]);
    std::printf("[end moments %s] M_i = %.9f EI theta/L, M_j = %.9f EI theta/L, shear on j = %.9f "
                "EI theta/L^2\n",
                name_of(kVariants[v]), m_i, m_j, shear);
  }
}

// Deformation measures used by (P2) and (P5): strain, end angles (cos theta_i = e_x^i . e_x) and
// twist, on configurations where they are known exactly.
TEST(BeamLaw, DeformationMeasures) {
  const BeamLaw law = study_law(BendingVariant::euler_bernoulli);
  const Vec3 xi(1e-4, -2e-4, 3e-4);
  const Vec3 n = Vec3(1, 2, -2).normalized();
  const Quat chord = Quat::FromTwoVectors(Vec3::UnitX(), n);
  const double strain = 0.0125;
  // End i bent by 0.07 rad about an axis normal to the chord, end j twisted by 0.05 about it.
  const Vec3 normal = n.cross(Vec3::UnitZ()).normalized();
  const Quat fi = quat_from_rotation_vector(0.07 * normal) * chord;
  const Quat fj = quat_from_rotation_vector(0.05 * n) * chord;
  const auto r = law.evaluate(xi, xi + kL * (1 + strain) * n, fi, fj, kL);
  EXPECT_NEAR(r.deformation.strain, strain, 1e-13);
  EXPECT_NEAR(r.deformation.angle_i_rad, 0.07, 1e-12);
  EXPECT_NEAR(r.deformation.angle_j_rad, 0.0, 1e-7);  // twist does not tilt the axis
  // (P2) axial force EA eps along the chord on j (pulls j back), (P4) torque GJ phi/L about the
  // chord (restoring, on j negative along n).
  const Scales s = scales(kL);
  const auto axial_only = law.evaluate(xi, xi + kL * (1 + strain) * n, chord, chord, kL);
  EXPECT_NEAR(axial_only.load.force_on_j_N.dot(n), -s.k_axial * kL * strain,
              1e-12 * s.k_axial * kL * strain);
  EXPECT_LE((axial_only.load.force_on_j_N - axial_only.load.force_on_j_N.dot(n) * n).norm(),
            1e-12 * s.k_axial * kL * strain);
  const auto twist_only = law.evaluate(xi, xi + kL * n, chord, fj, kL);
  // twist_rad is 2 sin(phi/2) of the relative twist about the chord (beams.hpp): 2 sin(0.025).
  EXPECT_NEAR(twist_only.deformation.twist_rad, 2.0 * std::sin(0.025), 1e-12);
  EXPECT_NEAR(twist_only.deformation.angle_i_rad, 0.0, 1e-7);
  EXPECT_NEAR(twist_only.deformation.angle_j_rad, 0.0, 1e-7);
  // U_t = (k_t/2) (2 sin(psi/2))^2 for a relative twist psi, so the torque is -k_t sin(psi).
  const double t_exp = s.k_torsion * std::sin(0.05);
  EXPECT_NEAR(twist_only.load.torque_on_j_N_m.dot(n), -t_exp, 1e-12 * t_exp);
  EXPECT_NEAR(twist_only.load.torque_on_i_N_m.dot(n), t_exp, 1e-12 * t_exp);
  EXPECT_LE((twist_only.load.torque_on_j_N_m - twist_only.load.torque_on_j_N_m.dot(n) * n).norm(),
            1e-12 * t_exp);
  EXPECT_LE(twist_only.load.force_on_j_N.norm(), 1e-9 * t_exp / kL);
}
