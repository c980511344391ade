// Unit tests of the Hertz contact law (SPEC §1.1, (P1); contact.hpp; VALIDATION.md "Hertz normal
// impact"): sphere_contact, plate_contact, HertzContactLaw, effective_modulus; the viscous damping
// reading in test_contact_viscous.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>

#include "contact_pairs.hpp"
#include "fragsim/engine/contact.hpp"
#include "fragsim/engine/forces.hpp"
#include "fragsim/engine/simulation.hpp"
#include "fragsim/engine/vec.hpp"

using namespace fragsim;
using namespace contact_test;

// (P1) without damping: |F| = k_H xi^{3/2}, k_H = (4/3) E_p/(1-nu_p^2) sqrt(R_eff), repulsive along
// -n on i; no torque, no dissipation; the velocity state does not matter.
TEST(HertzContact, ElasticForceIsP1) {
  std::mt19937_64 rng(1);
  const HertzContactLaw law = sphere_law();
  const double E_star = kEp / (1.0 - kNup * kNup);
  double worst = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const PairState s = random_pair(rng, trial % 2 ? 10.0 : 0.0, trial % 2 ? 1e4 : 0.0);
    const ContactLoad c = eval_ij(law, s);
    const double expected = k_hertz(E_star, s.Ri, s.Rj) * std::pow(s.overlap, 1.5);
    // Different but equivalent operation orders: a handful of roundings -> 16 eps relative.
    const double rel = std::abs(c.force_on_i_N.norm() - expected) / expected;
    EXPECT_LE(rel, 16.0 * kEps) << "trial " << trial;
    EXPECT_LE((c.force_on_i_N + expected * s.n).norm(), 16.0 * kEps * expected);  // along -n
    EXPECT_EQ(c.torque_on_i_N_m.norm(), 0.0);
    EXPECT_EQ(c.dissipated_power_W, 0.0);
    EXPECT_NEAR(law.hertz_stiffness(s.Ri * s.Rj / (s.Ri + s.Rj)), k_hertz(E_star, s.Ri, s.Rj),
                8.0 * kEps * k_hertz(E_star, s.Ri, s.Rj));
    worst = std::max(worst, rel);
  }
  std::printf("[hertz P1] max relative deviation from k_H xi^1.5: %.2e\n", worst);
  // One hand-checked value: equal spheres R = 0.25 mm, xi = 1 um -> R_eff = 0.125 mm,
  // k_H = (4/3)(3e9/0.96) sqrt(1.25e-4) = 4.6585e7 N/m^1.5, F = k_H 1e-9 = 0.046585 N.
  const Vec3 zero = Vec3::Zero(), xj(2 * kR1 - 1e-6, 0, 0);
  const ContactBody a{zero, zero, zero, kR1, mass_of(kR1)};
  const ContactBody b{xj, zero, zero, kR1, mass_of(kR1)};
  const ContactLoad c = sphere_contact(law, a, b, Vec3::UnitX(), 1e-6);
  EXPECT_NEAR(-c.force_on_i_N.x(), 4.0 / 3.0 * 3e9 / 0.96 * std::sqrt(1.25e-4) * 1e-9, 1e-15);
  EXPECT_NEAR(-c.force_on_i_N.x(), 0.0465847, 1e-7);
}

// The (j, i) evaluation is the exact (bitwise) negative of (i, j) for random states with spin,
// damping and friction, so per-sphere sums of a full neighbour list conserve momentum exactly; the
// dissipated power is the same number. Torques: tau_j = (arm_j/arm_i) tau_i, and the pair conserves
// angular momentum about the origin.
TEST(HertzContact, PairAntisymmetryIsBitwise) {
  std::mt19937_64 rng(2);
  const HertzContactLaw law = sphere_law(0.25, 0.05, 1.0);
  int friction_capped = 0, friction_viscous = 0;
  double worst_L = 0.0;
  for (int trial = 0; trial < 2000; ++trial) {
    const PairState s = random_pair(rng, 5.0, 2e4);
    const ContactLoad a = eval_ij(law, s);
    const ContactLoad b = eval_ji(law, s);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(b.force_on_i_N[k], -a.force_on_i_N[k]) << "trial " << trial;
    EXPECT_EQ(b.dissipated_power_W, a.dissipated_power_W) << "trial " << trial;
    // One evaluation serves both ends (the force field's bonded pairs): its torque on j is the
    // (j, i) evaluation's torque on its i, bit for bit.
    for (int k = 0; k < 3; ++k) EXPECT_EQ(a.torque_on_j_N_m[k], b.torque_on_i_N_m[k]) << "trial " << trial;
    for (int k = 0; k < 3; ++k) EXPECT_EQ(b.torque_on_j_N_m[k], a.torque_on_i_N_m[k]) << "trial " << trial;
    // Angular momentum: the tangential force acts at the contact point c = x_i + arm_i n =
    // x_j - arm_j n, so sum of x x F + tau = 0. Rounding: 32 eps of |x| |F| + |tau|.
    const Vec3 total = a.torque_on_i_N_m + b.torque_on_i_N_m + s.xi.cross(a.force_on_i_N) +
                       s.xj.cross(b.force_on_i_N);
    const double scale = (s.xi.norm() + s.xj.norm()) * a.force_on_i_N.norm() +
                         a.torque_on_i_N_m.norm() + b.torque_on_i_N_m.norm();
    EXPECT_LE(total.norm(), 32.0 * kEps * scale) << "trial " << trial;
    worst_L = std::max(worst_L, total.norm() / (kEps * scale));
    // Which friction branch ran (both must be exercised).
    const Vec3 ft = a.force_on_i_N - a.force_on_i_N.dot(s.n) * s.n;
    const double fn = -a.force_on_i_N.dot(s.n);
    if (ft.norm() > 0.0) (ft.norm() >= fn * (1.0 - 1e-12) ? friction_capped : friction_viscous)++;
  }
  std::printf("[hertz antisymmetry] 2000 random states: bitwise; friction capped in %d, viscous in "
              "%d; max angular momentum residual %.1f eps x scale\n",
              friction_capped, friction_viscous, worst_L);
  EXPECT_GT(friction_capped, 100);
  EXPECT_GT(friction_viscous, 100);
}

// The elastic force is -dU/dxi of the stored energy (2/5) k_H xi^{5/2} (central differences).
TEST(HertzContact, ElasticForceIsEnergyDerivative) {
  const HertzContactLaw law = sphere_law();
  const Vec3 zero = Vec3::Zero();
  double worst = 0.0;
  for (double Rj : {kR1, kR2, 10.0 * kR1}) {
    const double R_eff = kR1 * Rj / (kR1 + Rj);
    for (double xi : {1e-9, 1e-8, 1e-7, 1e-6, 5e-6}) {
      const Vec3 xj(kR1 + Rj - xi, 0, 0);
      const ContactBody a{zero, zero, zero, kR1, mass_of(kR1)};
      const ContactBody b{xj, zero, zero, Rj, mass_of(Rj)};
      const double F = sphere_contact(law, a, b, Vec3::UnitX(), xi).force_on_i_N.norm();
      // D(h) - U' = (h^2/6) U''' with U''' = (3/4) k_H xi^{-1/2} (sup over [xi-h, xi+h]), i.e.
      // relative (h/xi)^2 / 8 (1 - h/xi)^{-1/2}; rounding ~4 eps U / h = 1.6 eps (xi/h) relative.
      const double h = 1e-4 * xi;
      const double fd = (law.elastic_energy(R_eff, xi + h) - law.elastic_energy(R_eff, xi - h)) / (2 * h);
      const double tol = 2.0 * (1e-8 / 8.0 / std::sqrt(1.0 - 1e-4) + 1.6 * kEps * 1e4);
      const double rel = std::abs(fd - F) / F;
      EXPECT_LE(rel, tol) << "R_j " << Rj << " xi " << xi;
      worst = std::max(worst, rel);
      // Energy of (P1): (2/5) k_H xi^{5/2} (VALIDATION.md).
      EXPECT_NEAR(law.elastic_energy(R_eff, xi), 0.4 * F * xi, 16.0 * kEps * F * xi);
    }
  }
  std::printf("[hertz energy] max |FD dU/dxi - F|/F = %.2e\n", worst);
}

// Normal damping: power dissipated is >= 0 in every state; the normal force is larger approaching
// than separating at the same overlap, and the damping term is gamma_n sqrt(m_eff k_H) xi^{1/4}
// dxi/dt (contact.hpp, Tsuji et al. 1992).
TEST(HertzContact, NormalDampingDissipates) {
  const double gn = 0.25;
  const HertzContactLaw law = sphere_law(gn);
  const HertzContactLaw elastic_law = sphere_law();
  const Vec3 zero = Vec3::Zero();
  const double xi = 2e-6;
  const Vec3 xj(kR1 + kR2 - xi, 0, 0);
  const double m_eff = mass_of(kR1) * mass_of(kR2) / (mass_of(kR1) + mass_of(kR2));
  const double kH = k_hertz(kEp / (1 - kNup * kNup), kR1, kR2);
  const double Fe = kH * std::pow(xi, 1.5);
  for (double speed : {0.01, 0.1, 1.0, 10.0}) {
    const Vec3 toward(speed, 0, 0), away(-speed, 0, 0);
    const ContactBody i_app{zero, toward, zero, kR1, mass_of(kR1)};
    const ContactBody i_sep{zero, away, zero, kR1, mass_of(kR1)};
    const ContactBody j{xj, zero, zero, kR2, mass_of(kR2)};
    const ContactLoad app = sphere_contact(law, i_app, j, Vec3::UnitX(), xi);
    const ContactLoad sep = sphere_contact(law, i_sep, j, Vec3::UnitX(), xi);
    const ContactLoad el = sphere_contact(elastic_law, i_app, j, Vec3::UnitX(), xi);
    const double Fd = gn * std::sqrt(m_eff * kH) * std::pow(xi, 0.25) * speed;
    EXPECT_GT(app.force_on_i_N.norm(), el.force_on_i_N.norm());
    EXPECT_LT(sep.force_on_i_N.norm(), el.force_on_i_N.norm());
    EXPECT_NEAR(app.force_on_i_N.norm(), Fe + Fd, 32.0 * kEps * (Fe + Fd));
    EXPECT_NEAR(sep.force_on_i_N.norm(), std::max(Fe - Fd, 0.0), 32.0 * kEps * (Fe + Fd));
    EXPECT_GT(app.dissipated_power_W, 0.0);
    EXPECT_GT(sep.dissipated_power_W, 0.0);
    // P = F_d dxi/dt while not clamped; once clamped, the elastic power F_e dxi/dt is what is lost.
    // The engine forms F_d as (F_n - F_e): cancellation error eps (F_e + F_d).
    EXPECT_NEAR(app.dissipated_power_W, Fd * speed, 32.0 * kEps * (Fe + Fd) * speed);
    EXPECT_NEAR(sep.dissipated_power_W, std::min(Fd, Fe) * speed, 32.0 * kEps * (Fe + Fd) * speed);
    std::printf("[hertz damping] v = %5.2f m/s: F approach %.6e N, elastic %.6e N, separating "
                "%.6e N; power %.3e / %.3e W\n",
                speed, app.force_on_i_N.norm(), Fe, sep.force_on_i_N.norm(), app.dissipated_power_W,
                sep.dissipated_power_W);
  }
  // Random states with spin and friction: dissipated power never negative.
  std::mt19937_64 rng(3);
  const HertzContactLaw full = sphere_law(0.25, 0.05, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const PairState s = random_pair(rng, 5.0, 2e4);
    EXPECT_GE(eval_ij(full, s).dissipated_power_W, 0.0) << "trial " << trial;
  }
}

// No attraction: a fast separation with damping would give a negative normal force; it is clamped at
// 0, and then friction (capped by mu F_n = 0) vanishes too.
TEST(HertzContact, NoAttraction) {
  const HertzContactLaw law = sphere_law(0.25, 0.05, 1.0);
  const Vec3 zero = Vec3::Zero();
  const double xi = 1e-8;
  const Vec3 xj(kR1 + kR2 - xi, 0, 0), vi(-50.0, 3.0, -2.0), wi(1e4, -2e4, 5e3);
  const ContactBody i{zero, vi, wi, kR1, mass_of(kR1)};
  const ContactBody j{xj, zero, zero, kR2, mass_of(kR2)};
  const ContactLoad c = sphere_contact(law, i, j, Vec3::UnitX(), xi);
  EXPECT_EQ(c.force_on_i_N.norm(), 0.0);
  EXPECT_EQ(c.torque_on_i_N_m.norm(), 0.0);
  EXPECT_GT(c.dissipated_power_W, 0.0);
  // In random states the normal component on i never points towards j.
  std::mt19937_64 rng(4);
  int clamped = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const PairState s = random_pair(rng, 20.0, 2e4);
    const ContactLoad r = eval_ij(law, s);
    // f_t is perpendicular to n to rounding (4 eps |f|).
    EXPECT_LE(r.force_on_i_N.dot(s.n), 4.0 * kEps * r.force_on_i_N.norm()) << "trial " << trial;
    clamped += r.force_on_i_N.norm() == 0.0;
  }
  std::printf("[hertz no attraction] clamped to zero in %d of 2000 random states\n", clamped);
  EXPECT_GT(clamped, 10);
}

// Friction: |F_t| = min(gamma_t sqrt(m_eff k_H) xi^{1/4} |v_t|, mu F_n), directed along the relative
// tangential velocity of j's contact point w.r.t. i's (opposes i's sliding), acting at the contact
// point (lever arm R_i - xi/2 along n); never above mu F_n.
TEST(HertzContact, FrictionIsCappedAndOpposesSliding) {
  std::mt19937_64 rng(5);
  const double gt = 0.05, mu = 0.7;
  const HertzContactLaw law = sphere_law(0.25, gt, mu);
  const double E_star = kEp / (1 - kNup * kNup);
  double worst_cap = 0.0;
  for (int trial = 0; trial < 2000; ++trial) {
    const PairState s = random_friction_pair(rng, trial);
    const ContactLoad c = eval_ij(law, s);
    const double Fn = -c.force_on_i_N.dot(s.n);
    const Vec3 Ft = c.force_on_i_N + Fn * s.n;
    const Vec3 slide = contact_slide(s);                  // i's sliding w.r.t. j
    const double arm_i = s.Ri - 0.5 * s.overlap, arm_j = s.Rj - 0.5 * s.overlap;  // its lever arms
    const Vec3 slide_t = slide - slide.dot(s.n) * s.n;
    const double m_eff = s.mi * s.mj / (s.mi + s.mj);
    const double kH = k_hertz(E_star, s.Ri, s.Rj);
    const double viscous = gt * std::sqrt(m_eff * kH) * std::pow(s.overlap, 0.25) * slide_t.norm();
    const double expected = std::min(viscous, mu * Fn);
    // Tolerances: rounding of a dozen operations on |v| -> 64 eps of the force scale.
    const double tol = 64.0 * kEps * (c.force_on_i_N.norm() + viscous);
    EXPECT_LE(Ft.norm(), mu * Fn * (1.0 + 8.0 * kEps) + 4.0 * kEps * Fn) << "trial " << trial;
    EXPECT_NEAR(Ft.norm(), expected, tol) << "trial " << trial;
    if (Ft.norm() > 0.0) {
      EXPECT_LT(Ft.dot(slide_t), 0.0) << "trial " << trial;  // opposes sliding
      // Parallel to it. Rounding: the relative velocity is known to eps of the summed speeds V,
      // and Ft (total force minus its normal part) to eps of the total force.
      const double V = s.vi.norm() + s.vj.norm() + s.wi.norm() * arm_i + s.wj.norm() * arm_j;
      EXPECT_LE(Ft.cross(slide_t).norm(),
                64.0 * kEps * (Ft.norm() * V + c.force_on_i_N.norm() * slide_t.norm()))
          << "trial " << trial;
      EXPECT_LE((c.torque_on_i_N_m - (arm_i * s.n).cross(Ft)).norm(),
                64.0 * kEps * arm_i * c.force_on_i_N.norm())
          << "trial " << trial;
      EXPECT_GT(c.dissipated_power_W, 0.0);
    }
    if (Fn > 0.0) worst_cap = std::max(worst_cap, Ft.norm() / (mu * Fn));
  }
  std::printf("[hertz friction] max |F_t| / (mu F_n) = %.15f\n", worst_cap);

  // A spinning sphere on a sphere at rest: friction torque opposes the spin.
  const Vec3 zero = Vec3::Zero(), w(0, 0, 3e4), xj(kR1 + kR1 - 1e-6, 0, 0);
  const ContactBody i{zero, zero, w, kR1, mass_of(kR1)};
  const ContactBody j{xj, zero, zero, kR1, mass_of(kR1)};
  const ContactLoad c = sphere_contact(law, i, j, Vec3::UnitX(), 1e-6);
  EXPECT_LT(c.torque_on_i_N_m.dot(w), 0.0);
  EXPECT_LT(c.force_on_i_N.y(), 0.0);  // contact point of i moves along +y; friction along -y
  // Friction off when mu = 0 or gamma_t = 0.
  for (const HertzContactLaw& off : {sphere_law(0.25, 0.05, 0.0), sphere_law(0.25, 0.0, 1.0)}) {
    const ContactLoad z = sphere_contact(off, i, j, Vec3::UnitX(), 1e-6);
    EXPECT_EQ(z.torque_on_i_N_m.norm(), 0.0);
    EXPECT_EQ(z.force_on_i_N.y(), 0.0);
  }
}

// effective_modulus: 1/E* = (1-nu1^2)/E1 + (1-nu2^2)/E2 (VALIDATION.md); a rigid partner gives
// E1/(1-nu1^2).
TEST(HertzContact, EffectiveModulus) {
  const double e = effective_modulus(kEp, kNup, kEw, kNuw);
  EXPECT_NEAR(e, 1.0 / ((1 - 0.04) / 3e9 + (1 - 0.09) / 70e9), 1e-6);
  EXPECT_NEAR(effective_modulus(kEp, kNup, 1e300, 0.3), kEp / (1 - kNup * kNup), 1e-6);
  EXPECT_NEAR(effective_modulus(kEp, kNup, kEp, kNup), 0.5 * kEp / (1 - kNup * kNup), 1e-6);
}

// Plate: xi = R - (z - top), F = k_H xi^{3/2} along +z with k_H from the sphere's own R (a flat has
// R_eff = R), zero when not touching; energy (2/5) k_H xi^{5/2}; damping dissipates.
TEST(HertzContact, PlateContact) {
  Plate plate;
  plate.top_z_m = 1e-3;
  plate.law = HertzContactLaw{effective_modulus(kEp, kNup, kEw, kNuw), 0.0, 0.0, 0.0};
  const double E_star = plate.law.effective_modulus_Pa;
  const Vec3 zero = Vec3::Zero(), v_slide(3.0, -4.0, 0.0), w(1e3, 2e3, 3e3);
  for (double R : {kR1, kR2}) {
    for (double xi : {1e-9, 1e-7, 3e-6}) {
      const Vec3 x(0.2e-3, -0.1e-3, plate.top_z_m + R - xi);
      const double xi_rounded = R - (x.z() - plate.top_z_m);
      const ContactBody b{x, v_slide, w, R, mass_of(R)};
      double energy = -1.0;
      const ContactLoad c = plate_contact(plate, b, &energy);
      const double expected = 4.0 / 3.0 * E_star * std::sqrt(R) * std::pow(xi_rounded, 1.5);
      EXPECT_NEAR(c.force_on_i_N.z(), expected, 16.0 * kEps * expected) << "R " << R << " xi " << xi;
      EXPECT_EQ(c.force_on_i_N.x(), 0.0);  // frictionless plate: sliding and spin do not matter
      EXPECT_EQ(c.force_on_i_N.y(), 0.0);
      EXPECT_EQ(c.torque_on_i_N_m.norm(), 0.0);
      EXPECT_EQ(c.dissipated_power_W, 0.0);
      EXPECT_NEAR(energy, 0.4 * expected * xi_rounded, 16.0 * kEps * expected * xi_rounded);
      EXPECT_NEAR(energy, plate.law.elastic_energy(R, xi_rounded), 16.0 * kEps * energy);
    }
  }
  // Same overlap, two radii: the force ratio is sqrt(R1/R2) (k_H uses the sphere's R).
  {
    const double xi = 1e-6;
    const Vec3 x1(0, 0, plate.top_z_m + kR1 - xi), x2(0, 0, plate.top_z_m + kR2 - xi);
    const ContactBody b1{x1, zero, zero, kR1, mass_of(kR1)};
    const ContactBody b2{x2, zero, zero, kR2, mass_of(kR2)};
    const double F1 = plate_contact(plate, b1, nullptr).force_on_i_N.z();
    const double F2 = plate_contact(plate, b2, nullptr).force_on_i_N.z();
    const double xi1 = kR1 - (x1.z() - plate.top_z_m), xi2 = kR2 - (x2.z() - plate.top_z_m);
    const double ratio = (F1 / std::pow(xi1, 1.5)) / (F2 / std::pow(xi2, 1.5));
    EXPECT_NEAR(ratio, std::sqrt(kR1 / kR2), 32.0 * kEps);
    std::printf("[plate] k_H(R1)/k_H(R2) = %.15f, sqrt(R1/R2) = %.15f\n", ratio, std::sqrt(kR1 / kR2));
  }
  // Not touching: exactly zero load (just above contact, and far above).
  for (double gap : {0.0, 1e-12, 1e-6, 1.0}) {
    const Vec3 x(0, 0, plate.top_z_m + kR1 + gap);
    const Vec3 v(0, 0, -100.0);
    const ContactBody b{x, v, w, kR1, mass_of(kR1)};
    const ContactLoad c = plate_contact(plate, b, nullptr);
    EXPECT_EQ(c.force_on_i_N.norm(), 0.0) << "gap " << gap;
    EXPECT_EQ(c.torque_on_i_N_m.norm(), 0.0);
    EXPECT_EQ(c.dissipated_power_W, 0.0);
  }
  // Damping: approaching (v_z < 0) pushes harder than separating; both dissipate; the damping term
  // uses the sphere's mass (a fixed plate: m* = m, VALIDATION.md). Separating fast: clamped at 0.
  Plate damped = plate;
  damped.law.damping_normal = 0.25;
  const double xi = 1e-6;
  const Vec3 x(0, 0, plate.top_z_m + kR1 - xi);
  const double xi_r = kR1 - (x.z() - plate.top_z_m);
  const double kH = 4.0 / 3.0 * E_star * std::sqrt(kR1);
  const double Fe = kH * std::pow(xi_r, 1.5);
  for (double speed : {0.1, 1.0, 1000.0}) {
    const Vec3 down(0, 0, -speed), up(0, 0, speed);
    const ContactBody app{x, down, zero, kR1, mass_of(kR1)};
    const ContactBody sep{x, up, zero, kR1, mass_of(kR1)};
    const ContactLoad a = plate_contact(damped, app, nullptr);
    const ContactLoad s = plate_contact(damped, sep, nullptr);
    const double Fd = 0.25 * std::sqrt(mass_of(kR1) * kH) * std::pow(xi_r, 0.25) * speed;
    EXPECT_NEAR(a.force_on_i_N.z(), Fe + Fd, 32.0 * kEps * (Fe + Fd));
    EXPECT_NEAR(s.force_on_i_N.z(), std::max(Fe - Fd, 0.0), 32.0 * kEps * (Fe + Fd));
    EXPECT_GE(s.force_on_i_N.z(), 0.0);
    EXPECT_GT(a.dissipated_power_W, 0.0);
    EXPECT_GT(s.dissipated_power_W, 0.0);
    EXPECT_NEAR(a.dissipated_power_W, Fd * speed, 32.0 * kEps * (Fe + Fd) * speed);
    EXPECT_NEAR(s.dissipated_power_W, std::min(Fd, Fe) * speed, 32.0 * kEps * (Fe + Fd) * speed);
  }
}


