// Unit tests of BeamLaw::evaluate (SPEC §1.2, (P2)–(P4); VALIDATION.md "The 3D Euler–Bernoulli
// frame element"), the loads: the negative energy gradient, angular momentum balance, the ends
// swapped and rigid motions. Study values throughout: d = 0.5 mm, E_b = G_b = 6 GPa, L = 0.5 mm
// (SPEC §3); conventions in beam_frames.hpp.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>

#include "beam_frames.hpp"
#include "fragsim/engine/beams.hpp"
#include "fragsim/engine/vec.hpp"

using namespace fragsim;
using namespace beam_test;

// ---------------------------------------------------------------------------------------------
// Loads are the exact derivatives of energy_J: central finite differences, every variant. For the
// printed (P3) the torques are -dU/drotation and the force is -dU/dx plus the reported
// non-conservative part (minus half the bending shear; exactly zero for the laws from U).
TEST(BeamLaw, LoadsAreMinusEnergyGradient) {
  std::mt19937_64 rng(20240611);
  for (BendingVariant variant : kAllVariants) {
    const BeamLaw law = study_law(variant);
    double worst_force_ratio = 0.0, worst_torque_ratio = 0.0, worst_rel_force = 0.0,
           worst_rel_torque = 0.0, nc_share = 0.0;
    for (int trial = 0; trial < 40; ++trial) {
      const Config c = random_config(rng);
      const auto r = eval(law, c);
      // The part of the force that derives from U.
      const Vec3 f_u = r.load.force_on_j_N - r.nonconservative_force_on_j_N;
      if (law.conservative()) {
        EXPECT_EQ(r.nonconservative_force_on_j_N, Vec3::Zero()) << name_of(variant);
      } else {
        // Across the chord (a shear): |n . F_nc| is rounding of the projection, 8 eps |F_nc|.
        const Vec3 n = (c.xj - c.xi).normalized();
        EXPECT_LE(std::abs(n.dot(r.nonconservative_force_on_j_N)),
                  8.0 * kEps * r.nonconservative_force_on_j_N.norm());
        nc_share = std::max(nc_share, r.nonconservative_force_on_j_N.norm() / r.load.force_on_j_N.norm());
      }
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
      const double f_norm = f_u.norm();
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

        const double ef_j = std::abs(fj - f_u[k]);
        const double ef_i = std::abs(fi + f_u[k]);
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
                "max |err|/|load|: force %.2e, torque %.2e; max |F_nc|/|F| = %.3f\n",
                name_of(variant), worst_force_ratio, worst_torque_ratio, worst_rel_force,
                worst_rel_torque, nc_share);
  }
}

// Newton's third law holds by construction (BeamLoad stores one force); the angular momentum
// balance tau_i + tau_j + x_i x F_i + x_j x F_j = 0 follows from the rotation invariance of U and
// must hold to rounding. (Not for the printed (P3): BeamLaw.PrintedNetTorqueIsMinusThreeEIbOverL.)
TEST(BeamLaw, AngularMomentumBalance) {
  std::mt19937_64 rng(7);
  for (BendingVariant variant : kVariants) {
    const BeamLaw law = study_law(variant);
    double worst = 0.0;
    for (int trial = 0; trial < 200; ++trial) {
      const Config c = random_config_far_on_odd(rng, trial);  // also far from the origin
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
// loads are mirrored (force on the new j is the old force on i, torques exchanged), the printed
// law's non-conservative part too.
TEST(BeamLaw, SwappingEndsMirrorsLoads) {
  std::mt19937_64 rng(11);
  const Quat flip(0.0, 0.0, 0.0, 1.0);  // pi about body z: x -> -x, y -> -y
  for (BendingVariant variant : kAllVariants) {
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
      const double enc = (b.nonconservative_force_on_j_N + a.nonconservative_force_on_j_N).norm();
      EXPECT_LE(enc, 64.0 * kEps * f_scale) << name_of(variant) << " trial " << trial;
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
  for (BendingVariant variant : kAllVariants) {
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
        EXPECT_LE(r.nonconservative_force_on_j_N.norm(), tol_rest_f) << name_of(variant);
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
      const double enc = (b.nonconservative_force_on_j_N - Rm * a.nonconservative_force_on_j_N).norm();
      EXPECT_LE(enc, 64.0 * kEps * x_scale * f_scale) << name_of(variant) << " trial " << trial;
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
