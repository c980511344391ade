// Unit tests of the Hertz contact law's viscous damping reading (DampingLaw::viscous; SPEC §1.1,
// (P1); contact.hpp): its normal and tangential forces, a plate rebound against RK4, the study's
// damping and the speed for a given overlap.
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

// ---------------------------------------------------------------------------------------------
// DampingLaw::viscous (contact.hpp; SPEC §1.1, the study's gamma_n = 0.25 1/s, gamma_t = 0.05 1/s as
// printed): F_n = max(k_H xi^{3/2} + gamma_n m_eff dxi/dt, 0), |F_t| = min(gamma_t m_eff |v_t|, mu F_n).

// The normal damping force is gamma_n m_eff times the approach speed, whatever the overlap (no
// xi^{1/4}), the sphere's own mass on the plate; the dissipated power is that force times the
// approach speed (the elastic power F_e dxi/dt once the force is clamped at 0).
TEST(HertzContact, ViscousNormalDampingIsGammaMeffV) {
  const Vec3 zero = Vec3::Zero();
  const double m_eff = mass_of(kR1) * mass_of(kR2) / (mass_of(kR1) + mass_of(kR2));
  const double kH = k_hertz(kEp / (1 - kNup * kNup), kR1, kR2);
  for (double gn : {0.25, 1e5}) {  // the study's value, and one where damping rivals the elastic force
    const HertzContactLaw law = viscous_law(gn);
    for (double speed : {0.01, 0.1, 1.0, 10.0}) {
      const double Fd = gn * m_eff * speed;
      double damping_at_first_overlap = -1.0;
      for (double xi : {1e-8, 2e-6}) {
        const Vec3 xj(kR1 + kR2 - xi, 0, 0), toward(speed, 0, 0), away(-speed, 0, 0);
        const ContactBody i_app{zero, toward, zero, kR1, mass_of(kR1)};
        const ContactBody i_sep{zero, away, zero, kR1, mass_of(kR1)};
        const ContactBody j{xj, zero, zero, kR2, mass_of(kR2)};
        const ContactLoad app = sphere_contact(law, i_app, j, Vec3::UnitX(), xi);
        const ContactLoad sep = sphere_contact(law, i_sep, j, Vec3::UnitX(), xi);
        const double Fe = kH * std::pow(xi, 1.5);
        // A handful of roundings on F_e and F_d: 32 eps of their sum.
        const double tol = 32.0 * kEps * (Fe + Fd);
        EXPECT_NEAR(app.force_on_i_N.norm(), Fe + Fd, tol) << "gamma " << gn << " v " << speed << " xi " << xi;
        EXPECT_NEAR(sep.force_on_i_N.norm(), std::max(Fe - Fd, 0.0), tol) << "gamma " << gn << " v " << speed;
        EXPECT_NEAR(app.dissipated_power_W, Fd * speed, tol * speed);
        EXPECT_NEAR(sep.dissipated_power_W, std::min(Fd, Fe) * speed, tol * speed);
        EXPECT_GE(sep.dissipated_power_W, 0.0);
        // The same damping force at both overlaps.
        const double damping = app.force_on_i_N.norm() - Fe;
        if (damping_at_first_overlap < 0.0) damping_at_first_overlap = damping;
        else EXPECT_NEAR(damping, damping_at_first_overlap, 64.0 * kEps * (Fe + Fd));
      }
      std::printf("[viscous damping] gamma_n = %g 1/s, v = %5.2f m/s: F_d = %.6e N = gamma m_eff v "
                  "(%.6e N) at both overlaps\n",
                  gn, speed, damping_at_first_overlap, Fd);
    }
  }
  // Random states with spin: F_n = max(F_e - gamma_n m_eff v_n, 0), v_n = (v_cj - v_ci) . n from
  // independent contact-point kinematics; rounding of v_n is eps of the summed speeds V.
  std::mt19937_64 rng(31);
  const double gn = 1e5;
  const HertzContactLaw law = viscous_law(gn);
  const double E_star = kEp / (1 - kNup * kNup);
  int clamped = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const PairState s = random_pair(rng, 5.0, 2e4);
    const ContactLoad c = eval_ij(law, s);
    const double arm_i = s.Ri - 0.5 * s.overlap, arm_j = s.Rj - 0.5 * s.overlap;
    const Vec3 vci = s.vi + s.wi.cross(arm_i * s.n), vcj = s.vj + s.wj.cross(-arm_j * s.n);
    const double vn = (vcj - vci).dot(s.n);
    const double V = s.vi.norm() + s.vj.norm() + s.wi.norm() * arm_i + s.wj.norm() * arm_j;
    const double m_eff = s.mi * s.mj / (s.mi + s.mj);
    const double Fe = k_hertz(E_star, s.Ri, s.Rj) * std::pow(s.overlap, 1.5);
    const double expected = std::max(Fe - gn * m_eff * vn, 0.0);
    const double tol = 64.0 * kEps * (Fe + gn * m_eff * V);
    EXPECT_NEAR(-c.force_on_i_N.dot(s.n), expected, tol) << "trial " << trial;
    // Dissipated power (no friction here): damping force x approach speed -v_n.
    EXPECT_NEAR(c.dissipated_power_W, (expected - Fe) * (-vn), tol * V) << "trial " << trial;
    clamped += expected == 0.0;
  }
  EXPECT_GT(clamped, 10);
  // Plate: F = k_H xi^{3/2} + gamma_n m v_approach, with the sphere's mass.
  Plate plate;
  plate.top_z_m = 0.0;
  plate.law = HertzContactLaw{effective_modulus(kEp, kNup, kEw, kNuw), 0.25, 0.0, 0.0, DampingLaw::viscous};
  const double xi = 1e-6;
  const Vec3 x(0, 0, kR1 - xi), down(0, 0, -100.0);
  const ContactBody b{x, down, zero, kR1, mass_of(kR1)};
  const double xi_r = kR1 - x.z();
  const double Fe = 4.0 / 3.0 * plate.law.effective_modulus_Pa * std::sqrt(kR1) * std::pow(xi_r, 1.5);
  const double Fd = 0.25 * mass_of(kR1) * 100.0;
  const ContactLoad c = plate_contact(plate, b, nullptr);
  EXPECT_NEAR(c.force_on_i_N.z(), Fe + Fd, 32.0 * kEps * (Fe + Fd));
  EXPECT_NEAR(c.dissipated_power_W, Fd * 100.0, 32.0 * kEps * (Fe + Fd) * 100.0);
  std::printf("[viscous plate] gamma_n = 0.25 1/s at 100 m/s: F_d = %.4e N against F_e = %.4e N at xi = 1 um "
              "(F_d/F_e = %.2e); %d of 2000 random pair states clamped at gamma_n = 1e5 1/s\n",
              c.force_on_i_N.z() - Fe, Fe, (c.force_on_i_N.z() - Fe) / Fe, clamped);
}

// Tangential: |F_t| = min(gamma_t m_eff |v_t|, mu F_n) against the sliding, at the contact point;
// total dissipated power = normal damping power + |F_t| |v_t|. gamma_t = 1e5 1/s exercises both
// branches; with the study's 0.05 1/s the viscous branch is far below the cap (reported).
TEST(HertzContact, ViscousFrictionIsCappedByCoulomb) {
  const double E_star = kEp / (1 - kNup * kNup);
  const double mu = 0.7;
  for (double gt : {1e5, 0.05}) {
    std::mt19937_64 rng(37);
    const double gn = 1e4;
    const HertzContactLaw law = viscous_law(gn, gt, mu);
    int capped = 0, viscous_branch = 0;
    double worst_cap = 0.0, smallest_cap_margin = 1e300;
    for (int trial = 0; trial < 2000; ++trial) {
      const PairState s = random_friction_pair(rng, trial);
      const ContactLoad c = eval_ij(law, s);
      const double Fn = -c.force_on_i_N.dot(s.n);
      const Vec3 Ft = c.force_on_i_N + Fn * s.n;
      const Vec3 slide = contact_slide(s);
      const double arm_i = s.Ri - 0.5 * s.overlap, arm_j = s.Rj - 0.5 * s.overlap;  // its lever arms
      const Vec3 slide_t = slide - slide.dot(s.n) * s.n;
      const double vn = -slide.dot(s.n);  // (v_cj - v_ci) . n
      const double m_eff = s.mi * s.mj / (s.mi + s.mj);
      const double viscous = gt * m_eff * slide_t.norm();
      const double expected = std::min(viscous, mu * Fn);
      const double V = s.vi.norm() + s.vj.norm() + s.wi.norm() * arm_i + s.wj.norm() * arm_j;
      const double Fe = k_hertz(E_star, s.Ri, s.Rj) * std::pow(s.overlap, 1.5);
      // Rounding: a dozen operations on |v| -> 64 eps of the force scale (as the Tsuji test).
      const double tol = 64.0 * kEps * (c.force_on_i_N.norm() + viscous + gt * m_eff * V);
      EXPECT_LE(Ft.norm(), mu * Fn * (1.0 + 8.0 * kEps) + 4.0 * kEps * Fn) << "trial " << trial;
      EXPECT_NEAR(Ft.norm(), expected, tol) << "trial " << trial;
      if (Ft.norm() > 0.0) {
        EXPECT_LT(Ft.dot(slide_t), 0.0) << "trial " << trial;  // opposes i's sliding
        EXPECT_LE((c.torque_on_i_N_m - (arm_i * s.n).cross(Ft)).norm(), 64.0 * kEps * arm_i * c.force_on_i_N.norm());
        (viscous >= mu * Fn ? capped : viscous_branch)++;
      }
      // Dissipated power: (F_n - F_e) x approach speed + |F_t| |v_t|.
      const double p_expected = (Fn - Fe) * (-vn) + expected * slide_t.norm();
      EXPECT_NEAR(c.dissipated_power_W, p_expected, tol * V + 64.0 * kEps * (Fe + gn * m_eff * V) * V)
          << "trial " << trial;
      EXPECT_GE(c.dissipated_power_W, 0.0);
      if (Fn > 0.0) {
        worst_cap = std::max(worst_cap, Ft.norm() / (mu * Fn));
        smallest_cap_margin = std::min(smallest_cap_margin, mu * Fn / std::max(viscous, 1e-300));
      }
    }
    std::printf("[viscous friction] gamma_t = %g 1/s: capped in %d, viscous in %d of 2000; max |F_t|/(mu F_n) = "
                "%.15f; smallest mu F_n / (gamma_t m_eff |v_t|) = %.3e\n",
                gt, capped, viscous_branch, worst_cap, smallest_cap_margin);
    if (gt > 1.0) {
      EXPECT_GT(capped, 100);
      EXPECT_GT(viscous_branch, 100);
    }
  }
}

namespace {

/// Restitution of m xi'' = -max(k xi^{3/2} + gamma m xi', 0) (the viscous law on the plate), made
/// dimensionless by delta = (m v0^2/k)^{2/5} and T = delta/v0: X'' = -max(X^{3/2} + g X', 0),
/// g = gamma T, X(0) = 0, X'(0) = 1; classical RK4 with step h. The damping force is on from the
/// first instant (the right limit at X = 0: X^{3/2} is clamped at 0 only, so the start is not a
/// discontinuity of the integrand), and the clamp ends the contact before X returns to 0, so the
/// right-hand side is continuous along the orbit: RK4 is at least second order (the kink of the
/// clamp), error estimated by halving h. Also returns int (X')^2 ds / s_c for g = 0.
struct ViscousReference {
  double restitution, error, contact_time, mean_square_speed;
};
ViscousReference viscous_reference(double g) {
  auto solve = [g](double h, double* s_contact, double* int_v2) {
    auto accel = [g](double x, double v) {
      const double f = std::pow(std::max(x, 0.0), 1.5) + g * v;
      return f > 0.0 ? -f : 0.0;
    };
    double x = 0.0, v = 1.0, s = 0.0, v2 = 0.0;
    for (long k = 0; k < 100000000; ++k) {
      const double k1x = v, k1v = accel(x, v);
      const double k2x = v + 0.5 * h * k1v, k2v = accel(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
      const double k3x = v + 0.5 * h * k2v, k3v = accel(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
      const double k4x = v + h * k3v, k4v = accel(x + h * k3x, v + h * k3v);
      v2 += 0.5 * h * v * v;
      x += h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
      v += h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
      v2 += 0.5 * h * v * v;
      s += h;
      if (x <= 0.0 && v < 0.0) break;
    }
    if (s_contact) *s_contact = s;
    if (int_v2) *int_v2 = v2;
    return -v;
  };
  double s_c = 0.0, v2 = 0.0;
  const double coarse = solve(4e-5, nullptr, nullptr);
  const double fine = solve(2e-5, &s_c, &v2);
  return {fine, std::abs(fine - coarse), s_c, v2 / s_c};
}

struct PlateImpact {
  double restitution, dt, contact_time, dissipated_J, kinetic_0, kinetic_end;
};

/// A sphere (R1) falls on the plate at v0 with the viscous law (gamma in 1/s), velocity Verlet at
/// dt = t_c / steps_per_contact (t_c of undamped Hertz theory), until it has left the plate.
PlateImpact plate_impact(double gamma, double v0, double steps_per_contact) {
  Plate plate;
  plate.top_z_m = 0.0;
  plate.law = HertzContactLaw{effective_modulus(kEp, kNup, kEw, kNuw), gamma, 0.0, 0.0, DampingLaw::viscous};
  const double m = mass_of(kR1), k = plate.law.hertz_stiffness(kR1);
  const double delta_max = hertz_max_overlap(k, m, v0);
  const double t_c = 2.943275 * delta_max / v0;  // Hertz (VALIDATION.md)
  const double dt = t_c / steps_per_contact;
  ParticleStore p;
  p.add_sphere(Vec3(0, 0, kR1 + 5.5 * v0 * dt), kR1, kRho);
  p.velocity_m_s[0] = Vec3(0, 0, -v0);
  ForceModel model;
  model.plate = plate;
  SimulationConfig cfg;
  cfg.dt_s = dt;
  cfg.contact_overlap_ref_m = delta_max;
  Simulation sim(std::move(p), BeamStore{}, model, cfg);
  const double k0 = sim.kinetic_energy().total();
  bool touched = false;
  for (long s = 0; s < static_cast<long>(4.0 * steps_per_contact) + 100; ++s) {
    sim.step();
    const ParticleStore& q = sim.particles();
    const double overlap = kR1 - q.position_m[0].z();
    touched = touched || overlap > 0.0;
    if (touched && overlap < 0.0) break;
  }
  EXPECT_TRUE(touched);
  const ParticleStore& q = sim.particles();
  return {q.velocity_m_s[0].z() / v0, dt, t_c, sim.dissipated_J(), k0, sim.kinetic_energy().total()};
}

}  // namespace

// Sphere on the plate with the viscous law: the restitution equals the independent RK4 solution of
// m xi'' = -k xi^{3/2} - gamma m xi' (clamped at 0) in its dimensionless form, g = gamma delta/v0.
// Error budget of the engine's run (velocity Verlet, t_c/2000): the undamped Verlet error (pi dt /
// t_c)^2 (test_hertz); the damping force uses the half-step velocity, off by (dt/2)|a|, an impulse
// error <= gamma m (dt/2) int|a| dt <= gamma m dt v0, i.e. gamma dt in e; the onset (the damping
// force switches on within one step) another gamma dt; plus twice RK4's estimated error.
// Unlike the Tsuji law, e depends on v0 (g ~ gamma t_c ~ v0^{-1/5}).
TEST(HertzContact, ViscousPlateRestitutionMatchesRK4) {
  const double steps = 2000.0;
  const double m = mass_of(kR1);
  const double k = HertzContactLaw{effective_modulus(kEp, kNup, kEw, kNuw)}.hertz_stiffness(kR1);
  struct Case {
    double gamma, v0;
  };
  // gamma t_c ~ 0.01, 0.1, 0.3 at 10 m/s (t_c ~ 3.1 us), and the middle one again at 100 m/s.
  const Case cases[] = {{3.2e3, 10.0}, {3.2e4, 10.0}, {1e5, 10.0}, {3.2e4, 100.0}};
  double e_slow = 0.0, e_fast = 0.0;
  for (const Case& c : cases) {
    const PlateImpact r = plate_impact(c.gamma, c.v0, steps);
    const double delta = std::pow(m * c.v0 * c.v0 / k, 0.4);
    const ViscousReference ref = viscous_reference(c.gamma * delta / c.v0);
    const double undamped = std::pow(std::numbers::pi / steps, 2);
    const double tol = undamped + 2.0 * c.gamma * r.dt + 2.0 * ref.error;
    // Energy: after the contact the kinetic energy lost is what the engine tallied as dissipated.
    const double balance = (r.kinetic_end + r.dissipated_J - r.kinetic_0) / (r.kinetic_0 - r.kinetic_end);
    std::printf("[viscous restitution] gamma_n = %.2e 1/s, v0 = %5.1f m/s (gamma t_c = %.4f, g = %.4f): "
                "e = %.7f, RK4 %.7f (+- %.1e), |diff| = %.2e (budget %.2e); (K_end + D - K_0)/(K_0 - "
                "K_end) = %+.2e\n",
                c.gamma, c.v0, c.gamma * r.contact_time, c.gamma * delta / c.v0, r.restitution, ref.restitution,
                ref.error, std::abs(r.restitution - ref.restitution), tol, balance);
    EXPECT_NEAR(r.restitution, ref.restitution, tol) << "gamma " << c.gamma << " v0 " << c.v0;
    EXPECT_LT(r.restitution, 1.0 - 100.0 * undamped);
    if (c.gamma == 3.2e4) (c.v0 == 10.0 ? e_slow : e_fast) = r.restitution;
  }
  // Same gamma, faster impact, shorter contact: less damping (Tsuji's law would give the same e).
  EXPECT_GT(e_fast, e_slow + 0.01);
}

// The study's gamma_n = 0.25 1/s (SPEC §3, as printed) in the viscous law: 1 - e^2 = 2 gamma int v^2
// dt / v0^2 <= 2 gamma t_c (|v| <= v0 throughout), so 0 < 1 - e <= gamma t_c (1 + gamma t_c): about
// 5e-7 at 100 m/s, i.e. the contacts are practically elastic. To first order 1 - e = gamma
// int (v/v0)^2 dt = c gamma t_c with c = <(X')^2> over the Hertz contact: by the virial theorem for
// a potential ~ xi^{5/2}, <K> = (5/4)<U>, so c = 5/9 (checked on the RK4 orbit, g = 0, to its
// resolution h/s_c ~ 1e-5: the last step overshoots the end of contact by < h). Measured as
// e(0) - e(gamma) at the same dt, which cancels Verlet's undamped error (the two runs differ by
// O(gamma)); budget: 2 gamma dt (the half-step velocity and the onset, as above) + (gamma t_c)^2
// (second order) + rounding of e (1e-12: 1e4 steps of relative eps on v).
TEST(HertzContact, StudyViscousDampingIsNegligible) {
  const double steps = 2000.0;
  const ViscousReference hertz = viscous_reference(0.0);
  EXPECT_NEAR(hertz.mean_square_speed, 5.0 / 9.0, 1e-5);
  EXPECT_NEAR(hertz.restitution, 1.0, 1e-9);
  for (double v0 : {10.0, 100.0}) {
    const PlateImpact undamped = plate_impact(0.0, v0, steps);
    const PlateImpact damped = plate_impact(0.25, v0, steps);
    const double loss = undamped.restitution - damped.restitution;
    const double gt_c = 0.25 * damped.contact_time;
    const double predicted = hertz.mean_square_speed * gt_c;
    const double tol = 2.0 * 0.25 * damped.dt + gt_c * gt_c + 1e-12;
    std::printf("[study gamma_n] v0 = %5.1f m/s: t_c = %.4e s, gamma t_c = %.3e; 1 - e(0.25 1/s) = %.4e "
                "(undamped Verlet e = 1 %+.1e), e(0) - e(gamma) = %.4e, first order %.4f gamma t_c = %.4e "
                "(rel %+.2e), dissipated %.3e of K_0\n",
                v0, damped.contact_time, gt_c, 1.0 - damped.restitution, undamped.restitution - 1.0, loss,
                hertz.mean_square_speed, predicted, loss / predicted - 1.0, damped.dissipated_J / damped.kinetic_0);
    EXPECT_GT(loss, 0.0);
    EXPECT_LE(loss, gt_c * (1.0 + gt_c));
    EXPECT_NEAR(loss, predicted, tol) << "v0 " << v0;
  }
}

// hertz_speed_for_overlap inverts hertz_max_overlap (the impact's "these moduli resolve impacts up
// to v" bound): round trip to rounding over seven decades of speed, and the overlap grows as v^(4/5).
TEST(HertzContact, SpeedForOverlapInvertsMaxOverlap) {
  const double k = HertzContactLaw{3.0e9}.hertz_stiffness(kR1), m = mass_of(kR1);
  for (double v : {1e-3, 1.0, 120.0, 5000.0}) {
    const double overlap = hertz_max_overlap(k, m, v);
    EXPECT_NEAR(hertz_speed_for_overlap(k, m, overlap) / v, 1.0, 1e-14) << v;
  }
  EXPECT_NEAR(hertz_max_overlap(k, m, 200.0) / hertz_max_overlap(k, m, 100.0), std::pow(2.0, 0.8), 1e-14);
}
