// Unit tests of BeamLaw (SPEC §1.2, (P2)–(P4); VALIDATION.md "The 3D Euler–Bernoulli frame
// element"), the stiffness and the variants: the rest stiffness of each bending variant, the
// deformation measures, the printed (P3)'s net torque and breaking in compression. Study values
// throughout (SPEC §3); conventions in beam_frames.hpp.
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

// At the rest state the tangent stiffness is the 3D frame element of VALIDATION.md (EA/L, GJ/L,
// 12EI/L^3, 6EI/L^2, 4EI/L, 2EI/L) for the Euler–Bernoulli variant, the literal-(P3) matrix for
// study_literal and the half-shear frame element for printed (rest_stiffness), for a beam along x
// and for a beam in a random orientation (K rotated).
TEST(BeamLaw, RestStiffnessIsFrameElement) {
  std::mt19937_64 rng(17);
  const double h_hat = 1e-5;
  const Vec12 l = dof_lengths(kL);
  const Scales s = scales(kL);
  const double S = s.k_axial * kL * kL;
  const double tol = stiffness_entry_tolerance(S, h_hat);
  for (BendingVariant variant : kAllVariants) {
    const BeamLaw law = study_law(variant);
    const Mat12 expected_local = rest_stiffness(variant, kL);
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
                    "%.9f EI/L^2, phi-v: %.9f EI/L^2, phi-phi: %.9f EI/L, phi_i-phi_j: %.9f EI/L, "
                    "w-phi_y: %.9f EI/L^2; max |err|/tol = %.2e\n",
                    name_of(variant), K(0, 0) / s.k_axial, K(3, 3) / s.k_torsion,
                    K(1, 1) * kL * kL * kL / EI, K(1, 5) * kL * kL / EI, K(5, 1) * kL * kL / EI,
                    K(5, 5) * kL / EI, K(5, 11) * kL / EI, K(2, 4) * kL * kL / EI, worst / tol);
        const Mat12 K_hat = K.cwiseProduct(l * l.transpose());
        // Rigid motions load no variant: K r = 0 for the three translations and the three
        // rotations about x_i = 0. In scaled units (r_hat = r / l, entries <= 1), each entry of
        // l o (K r) = K_hat r_hat sums 12 entries of K_hat's FD error: <= 12 tol.
        for (int d = 0; d < 3; ++d) {
          const Vec3 e = Vec3::Unit(d);
          Vec12 translation, rotation;
          translation << e, Vec3::Zero(), e, Vec3::Zero();
          rotation << Vec3::Zero(), e, e.cross(rest.xj) / kL, e;  // already scaled
          EXPECT_LE((K_hat * translation).cwiseAbs().maxCoeff(), 12.0 * tol) << name_of(variant);
          EXPECT_LE((K_hat * rotation).cwiseAbs().maxCoeff(), 12.0 * tol) << name_of(variant);
        }
        if (!law.conservative()) {
          // Not symmetric: v-phi 3 EI/L^2 against phi-v 6 EI/L^2 (in K_hat units EI/L: 3 vs 6).
          EXPECT_NEAR(K_hat(1, 5) / EI * kL, 3.0, tol / EI * kL) << name_of(variant);
          EXPECT_NEAR(K_hat(5, 1) / EI * kL, 6.0, tol / EI * kL) << name_of(variant);
          EXPECT_GT((K_hat - K_hat.transpose()).cwiseAbs().maxCoeff(), 1e3 * tol);
          continue;
        }
        // Symmetric, and exactly six zero modes (three translations, three rotations): the six
        // smallest |eigenvalues| of K_hat are at FD-error level, the seventh is a real stiffness.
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
//   Printed (rest_stiffness): tip rows EI [6/L^3, −3/L^2; −6/L^2, 4/L] (v, φ) = (F, 0) give
//   φ = 1.5 δ/L and 1.5 EI δ/L^3 = F: δ = 2 F L^3/(3EI) = 2 δ_EB, θ = F L^2/EI = 2 θ_EB (the clamp
//   takes the moment the beam does not balance).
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
  double delta[3], theta[3];
  for (int v = 0; v < 3; ++v) {
    const BeamLaw law = study_law(kAllVariants[v]);
    const Mat12 K = fd_stiffness(law, rest, h_hat);
    const Eigen::Matrix<double, 6, 6> Kjj = K.block<6, 6>(6, 6);
    Eigen::Matrix<double, 6, 1> f = Eigen::Matrix<double, 6, 1>::Zero();
    f[1] = F;
    const Eigen::Matrix<double, 6, 1> u = Kjj.fullPivLu().solve(f);
    delta[v] = u[1];
    theta[v] = u[5];
    // Error of the solution from the FD error of K: |du|/|u| <= ||K_hat^-1||_2 ||dK_hat||_F with
    // ||dK_hat||_F <= 6 entry_tol (6x6 block); factor 2. ||K_hat^-1||_2 = 1/sigma_min (the printed
    // K is not symmetric).
    const Eigen::Matrix<double, 6, 1> lj = l.segment<6>(6);
    const Eigen::Matrix<double, 6, 6> Kjj_hat = Kjj.cwiseProduct(lj * lj.transpose());
    // sigma_min^2 = smallest eigenvalue of K_hat^T K_hat.
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(Kjj_hat.transpose() * Kjj_hat,
                                                                   Eigen::EigenvaluesOnly);
    const double inv_norm = 1.0 / std::sqrt(es.eigenvalues().minCoeff());
    const double rel_tol = 2.0 * inv_norm * 6.0 * entry_tol;
    const double delta_eb = F * kL * kL * kL / (3.0 * EI);
    const double theta_eb = F * kL * kL / (2.0 * EI);
    const double delta_factor[3] = {1.0, 2.25, 2.0}, theta_factor[3] = {1.0, 1.0, 2.0};
    EXPECT_NEAR(delta[v] / (delta_factor[v] * delta_eb), 1.0, rel_tol) << name_of(kAllVariants[v]);
    EXPECT_NEAR(theta[v] / (theta_factor[v] * theta_eb), 1.0, rel_tol) << name_of(kAllVariants[v]);
    // No axial, out-of-plane or twist response to a y force.
    for (int k : {0, 2, 3, 4}) EXPECT_LE(std::abs(u[k]) / l[6 + k], rel_tol * delta_eb / kL);
    std::printf("[cantilever %s] tip deflection %.6e m = %.9f x FL^3/(3EI); tip rotation %.9f x "
                "FL^2/(2EI) (tol %.1e)\n",
                name_of(kAllVariants[v]), delta[v], delta[v] / delta_eb, theta[v] / theta_eb, rel_tol);
  }
  EXPECT_NEAR(delta[1] / delta[0], 9.0 / 4.0, 1e-6);
  EXPECT_NEAR(delta[2] / delta[0], 2.0, 1e-6);
  std::printf("[cantilever] literal / frame-element tip deflection = %.9f (9/4 = 2.25), printed / "
              "frame element = %.9f (2)\n",
              delta[1] / delta[0], delta[2] / delta[0]);

  // End moments from a pure rotation theta of end i about z (chord and end j fixed), with the
  // nonlinear law: tau_i = -(EI/L)(2 c_s) sin(theta) cos(theta), tau_j = -(EI/L) c_c sin(theta),
  // i.e. coefficients (4, 2) for the frame element and the printed law, (1.5, -0.5) for the
  // literal form, to relative O(theta^2) plus rounding eps/theta (b = n x a has absolute rounding
  // eps).
  const double th = 1e-4;
  const double tol = 2.0 * (th * th + 16.0 * kEps / th);
  const double expected[3][2] = {{4.0, 2.0}, {1.5, -0.5}, {4.0, 2.0}};
  for (int v = 0; v < 3; ++v) {
    const BendingVariant variant = kAllVariants[v];
    const BeamLaw law = study_law(variant);
    Config c = rest;
    c.fi = quat_from_rotation_vector(Vec3(0, 0, th));
    const auto r = law.evaluate(c.xi, c.xj, c.fi, c.fj, c.L0);
    const double m_i = -r.load.torque_on_i_N_m.z() / (EI * th / kL);
    const double m_j = -r.load.torque_on_j_N_m.z() / (EI * th / kL);
    EXPECT_NEAR(m_i, expected[v][0], tol * std::abs(expected[v][0])) << name_of(variant);
    EXPECT_NEAR(m_j, expected[v][1], tol * std::abs(expected[v][1])) << name_of(variant);
    // The laws from U: the shear force on j balances the end moments, F_y L = -(tau_i + tau_j)_z
    // (moment balance about j), i.e. (c4 + c2) EI theta / L^2: 6 (frame element) vs 1 (literal).
    // The printed law: half of that, 3, and a net torque -3 EI theta / L about z.
    const double shear_factor = law.conservative() ? 1.0 : 0.5;
    const double shear = r.load.force_on_j_N.y() / (EI * th / (kL * kL));
    EXPECT_NEAR(shear, shear_factor * (expected[v][0] + expected[v][1]),
                tol * (std::abs(expected[v][0]) + std::abs(expected[v][1])))
        << name_of(variant);
    const double net = (r.load.torque_on_i_N_m.z() + r.load.torque_on_j_N_m.z() + kL * r.load.force_on_j_N.y()) /
                       (EI * th / kL);
    EXPECT_NEAR(net, law.conservative() ? 0.0 : -3.0, tol * (std::abs(expected[v][0]) + std::abs(expected[v][1])))
        << name_of(variant);
    std::printf("[end moments %s] M_i = %.9f EI theta/L, M_j = %.9f EI theta/L, shear on j = %.9f "
                "EI theta/L^2, net torque %.9f EI theta/L\n",
                name_of(variant), m_i, m_j, shear, net);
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

// The printed (P3) derives from no energy: its net torque on the beam, tau_i + tau_j +
// (x_j - x_i) x F_j, is (x_j - x_i) x F_nc (the part from U has none, AngularMomentumBalance) and,
// with F_nc = (1/2)(n x ... ) the shear left out and n . B_k = 0 (B_k = dU/db_k is a combination
// of b_i, b_j, both normal to n), exactly
//   N = -(EI/2L0) [cos th_i (4 b_i + 2 b_j) + cos th_j (4 b_j + 2 b_i)],  b_k = n x a_k,
// i.e. -3 EI (b_i + b_j)/L0 to first order, with |error| <= (EI/4L0)(th_i^2 |4b_i+2b_j| +
// th_j^2 |4b_j+2b_i|) (1 - cos th <= th^2/2). Random configurations as above (end rotations up to
// 0.1 rad, strain up to 3 %, half of them far from the origin).
TEST(BeamLaw, PrintedNetTorqueIsMinusThreeEIbOverL) {
  std::mt19937_64 rng(23);
  const BeamLaw law = study_law(BendingVariant::printed);
  double worst_closed = 0.0, worst_first = 0.0, worst_lever = 0.0, largest_rel = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const Config c = random_config_far_on_odd(rng, trial);
    const auto r = eval(law, c);
    const Vec3 r_ij = c.xj - c.xi;
    const Vec3 N = r.load.torque_on_i_N_m + r.load.torque_on_j_N_m + r_ij.cross(r.load.force_on_j_N);
    const Vec3 n = r_ij.normalized();
    const Vec3 ai = rotated_x_axis(c.fi), aj = rotated_x_axis(c.fj);
    const Vec3 bi = n.cross(ai), bj = n.cross(aj);
    const double k_b = scales(c.L0).k_bend;
    const Vec3 closed = -0.5 * k_b * (n.dot(ai) * (4.0 * bi + 2.0 * bj) + n.dot(aj) * (4.0 * bj + 2.0 * bi));
    const Vec3 first = -3.0 * k_b * (bi + bj);
    const double th_i = r.deformation.angle_i_rad, th_j = r.deformation.angle_j_rad;
    const double first_bound =
        0.25 * k_b * (th_i * th_i * (4.0 * bi + 2.0 * bj).norm() + th_j * th_j * (4.0 * bj + 2.0 * bi).norm());
    // Rounding: as AngularMomentumBalance (64 eps of the terms' scale).
    const Scales s = scales(c.L0);
    const double scale = r.load.torque_on_i_N_m.norm() + r.load.torque_on_j_N_m.norm() +
                         r_ij.norm() * r.load.force_on_j_N.norm() + 0.2 * (6.0 * s.k_bend + s.k_torsion);
    const double rounding = 64.0 * kEps * scale;
    EXPECT_LE((N - closed).norm(), rounding) << "trial " << trial;
    EXPECT_LE((N - r_ij.cross(r.nonconservative_force_on_j_N)).norm(), rounding) << "trial " << trial;
    EXPECT_LE((N - first).norm(), first_bound + rounding) << "trial " << trial;
    // Not a rounding effect: comparable to the bending moments.
    EXPECT_GT(N.norm(), 1e6 * rounding) << "trial " << trial;
    worst_closed = std::max(worst_closed, (N - closed).norm() / (kEps * scale));
    worst_lever = std::max(worst_lever, (N - r_ij.cross(r.nonconservative_force_on_j_N)).norm() / (kEps * scale));
    worst_first = std::max(worst_first, (N - first).norm() / (first_bound + rounding));
    largest_rel = std::max(largest_rel, N.norm() / std::max(r.load.torque_on_i_N_m.norm(), r.load.torque_on_j_N_m.norm()));
  }
  std::printf("[printed net torque] 200 random beams: |N - closed form| <= %.1f eps x scale, |N - r x F_nc| "
              "<= %.1f eps x scale, |N + 3EI(b_i+b_j)/L0| <= %.6f x its O(theta^2) bound; max |N|/max|tau| = %.3f\n",
              worst_closed, worst_lever, worst_first, largest_rel);

  // One beam bent symmetrically (both ends by theta about z, the s-mode): frame element N = 0,
  // printed N_z = -6 EI theta / L0 (b_i = b_j = theta e_z) to O(theta^3).
  const double th = 1e-3;
  Config c;
  c.L0 = kL;
  c.xi = Vec3::Zero();
  c.xj = Vec3(kL, 0, 0);
  c.fi = c.fj = quat_from_rotation_vector(Vec3(0, 0, th));
  for (BendingVariant v : kAllVariants) {
    const auto r = eval(study_law(v), c);
    const double Nz = (r.load.torque_on_i_N_m + r.load.torque_on_j_N_m + c.xj.cross(r.load.force_on_j_N)).z() /
                      (scales(kL).k_bend * th);
    const double expected = v == BendingVariant::printed ? -6.0 : 0.0;
    EXPECT_NEAR(Nz, expected, 6.0 * th * th + 1e-9) << name_of(v);
    std::printf("[net torque, both ends bent by %.0e rad] %s: N_z = %.9f EI theta/L\n", th, name_of(v), Nz);
  }
}

// (P5) as printed counts compression: (eps/eps_th)^2 for eps < 0 too (BeamLaw::compression_breaks);
// the stretching-only reading uses max(eps, 0). breaking_measure directly, then evaluate_step
// (the hot loop's verdict and, where the bound does not decide, the exact angles).
TEST(BeamLaw, CompressionBreaksAsPrinted) {
  // breaking_measure on hand-made deformations (exact in binary: 0.25, 0.5 and their squares).
  const double eps_th = 0.02, theta_th = 0.05;
  const BeamDeformation half_compressed{-0.5 * eps_th, 0.25 * theta_th, 0.0, 0.0};
  EXPECT_EQ(breaking_measure(half_compressed, eps_th, theta_th, true), 0.25 + 0.25);
  EXPECT_EQ(breaking_measure(half_compressed, eps_th, theta_th, false), 0.25);
  EXPECT_EQ(breaking_measure(half_compressed, eps_th, theta_th), 0.25);  // default: stretching only
  const BeamDeformation half_stretched{0.5 * eps_th, 0.25 * theta_th, 0.0, 0.0};
  EXPECT_EQ(breaking_measure(half_stretched, eps_th, theta_th, true), 0.5);
  EXPECT_EQ(breaking_measure(half_stretched, eps_th, theta_th, false), 0.5);
  const BeamDeformation crushed{-eps_th, 0.0, 0.0, 0.0};
  EXPECT_EQ(dominant_break_mode(crushed, eps_th, theta_th, true), BreakMode::compression);
  EXPECT_EQ(dominant_break_mode(crushed, eps_th, theta_th, false), BreakMode::stretching);  // no term: the old label
  const BeamDeformation stretched{eps_th, 0.0, 0.0, 0.0};
  EXPECT_EQ(dominant_break_mode(stretched, eps_th, theta_th, true), BreakMode::stretching);

  // A straight beam along a random chord, shortened: end frames on the chord (no bending).
  const Vec3 n = Vec3(2, -1, 3).normalized();
  const Quat chord = Quat::FromTwoVectors(Vec3::UnitX(), n);
  const Vec3 xi(1e-4, 2e-4, -3e-4);
  for (BendingVariant v : kAllVariants) {
    const BeamLaw as_printed = study_law(v, true), stretching_only = study_law(v, false);
    // eps_th is set to -eps of the beam as the law computes it, so eps/eps_th = -1 exactly and
    // (eps/eps_th)^2 = 1: the printed reading breaks at the threshold, the other is far from it.
    const Vec3 xj_short = xi + kL * (1.0 - 0.015) * n;
    const double eps = as_printed.evaluate(xi, xj_short, chord, chord, kL).deformation.strain;
    ASSERT_LT(eps, 0.0);
    const double th_far = 0.1;  // rad, the beam is straight: the angle term is ~0
    EXPECT_TRUE(as_printed.evaluate_step(xi, xj_short, chord, chord, kL, -eps, th_far).breaks) << name_of(v);
    EXPECT_FALSE(stretching_only.evaluate_step(xi, xj_short, chord, chord, kL, -eps, th_far).breaks) << name_of(v);
    // Just inside the threshold neither breaks; stretched to it, both do.
    EXPECT_FALSE(as_printed.evaluate_step(xi, xj_short, chord, chord, kL, -eps * (1.0 + 1e-9), th_far).breaks);
    const Vec3 xj_long = xi + kL * (1.0 + 0.015) * n;
    const double eps_long = as_printed.evaluate(xi, xj_long, chord, chord, kL).deformation.strain;
    EXPECT_TRUE(as_printed.evaluate_step(xi, xj_long, chord, chord, kL, eps_long, th_far).breaks);
    EXPECT_TRUE(stretching_only.evaluate_step(xi, xj_long, chord, chord, kL, eps_long, th_far).breaks);

    // Compression and bending together, where only the exact angles decide (verdict_check_angles):
    // eps = -0.9 eps_th gives 0.81, end i bent by theta = 0.19 theta_th (1 + 1e-6): the printed
    // reading sums to 1 + 2e-7 and breaks, the other has 0.19 and holds. The margin 2e-7 is far
    // above the rounding of eps/eps_th (a few eps).
    const Vec3 axis = n.cross(Vec3::UnitZ()).normalized();
    const Quat bent = quat_from_rotation_vector(0.01 * axis) * chord;
    const auto r = as_printed.evaluate(xi, xj_short, bent, chord, kL);
    const double eps_th_mix = -r.deformation.strain / 0.9;
    const double theta_th_mix = r.deformation.angle_i_rad / (0.19 * (1.0 + 1e-6));
    EXPECT_NEAR(breaking_measure(r.deformation, eps_th_mix, theta_th_mix, true), 1.0 + 0.19e-6, 1e-12);
    EXPECT_TRUE(as_printed.evaluate_step(xi, xj_short, bent, chord, kL, eps_th_mix, theta_th_mix).breaks)
        << name_of(v);
    EXPECT_FALSE(stretching_only.evaluate_step(xi, xj_short, bent, chord, kL, eps_th_mix, theta_th_mix).breaks)
        << name_of(v);
    // theta_th 1e-5 larger (measure 1 - 1.7e-6): the printed reading holds too.
    EXPECT_FALSE(as_printed.evaluate_step(xi, xj_short, bent, chord, kL, eps_th_mix, theta_th_mix * 1.00001).breaks);
  }
  std::printf("[P5 compression] a beam at eps = -eps_th breaks with compression_breaks, holds without; "
              "at eps = -0.9 eps_th it breaks with an end angle of 0.19 theta_th as printed\n");
}
