// Analytic validation of the Hertz contact (SPEC (P1), §1.1) against Hertz impact theory
// (VALIDATION.md "Hertz normal impact", Johnson 1985 §11.4): contact time, peak force, restitution
// and the v0^(-1/5) scaling of the contact time, for sphere–sphere (equal and unequal radii) and
// sphere–plate impacts, with both integrators.
//
// Measurement. After every step the test reads the contact force on sphere 0 (p.force_N, evaluated
// by the step at the new positions) and the overlap xi from the positions. The first and the last
// step with nonzero force bracket the contact; the start and end times are interpolated linearly
// in xi between the bracketing steps (xi is linear in t there because the force, and so xi'', goes
// to zero as xi^(3/2) at both ends). Resolution: without interpolation each end is known to one dt,
// i.e. t_c to 2 dt = 2/steps_per_contact of t_c (0.2 % at t_c/1000, 0.4 % at t_c/500); with the
// interpolation the residual is O(dt^2 xi''), below 1e-6 t_c. The peak force is the largest sampled
// force: a sample misses the true peak by at most (1/2)(pi dt/t_c)^2 ~ 2e-5 F_max at t_c/500.
// Integrator error at dt = t_c/500: Verlet is second order, its relative error in delta_max and
// t_c is O((omega dt)^2) with omega ~ pi/t_c, about 4e-5; Gear PC6 smaller. The sum, ~6e-5, with a
// factor 3 of slack gives the tolerance 2e-4 used below (the task's bound is 0.5 %; measured
// errors are ~5e-6).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "fragsim/engine/contact.hpp"
#include "fragsim/engine/forces.hpp"
#include "fragsim/engine/integrators.hpp"
#include "fragsim/engine/particles.hpp"
#include "fragsim/engine/simulation.hpp"
#include "support/study_constants.hpp"

using namespace fragsim;
using namespace fragsim::test;  // the study's constants (support/study_constants.hpp)

namespace {

// The study's values (SPEC §3, Table 1): support/study_constants.hpp. The Poisson ratios are not
// in Table 1; params/particles.toml gives 0.2 to both (a glass-like 0.2 for the plate).
constexpr double kRadiusSmall = kDiameterRatio * kR1_m;  // D2 = 0.95 D1

// (P1) between two spheres: F = (4/3) E_p/(1-nu_p^2) sqrt(R_eff) xi^(3/2), i.e. E* = E_p/(1-nu_p^2)
// (the study's reading, documented in contact.hpp). Sphere–plate: 1/E* = (1-nu_p^2)/E_p + (1-nu_w^2)/E_w.
double sphere_sphere_modulus() { return kParticleHertzModulus_Pa / (1.0 - kParticlePoisson * kParticlePoisson); }
double sphere_plate_modulus() { return effective_modulus(kParticleHertzModulus_Pa, kParticlePoisson, kPlateModulus_Pa, kPlatePoisson); }

double sphere_mass(double r) { return kDensity_kg_m3 * 4.0 / 3.0 * std::numbers::pi * r * r * r; }

/// Hertz impact theory (VALIDATION.md): k_H = (4/3) E* sqrt(R*),
/// delta_max = (5 m* v0^2 / (4 k_H))^(2/5), F_max = k_H delta_max^(3/2), t_c = 2.943275 delta_max / v0.
struct HertzTheory {
  double k_hertz, delta_max, peak_force, contact_time;
  HertzTheory(double e_star, double r_eff, double m_eff, double v0) {
    k_hertz = (4.0 / 3.0) * e_star * std::sqrt(r_eff);
    delta_max = std::pow(5.0 * m_eff * v0 * v0 / (4.0 * k_hertz), 0.4);
    peak_force = k_hertz * std::pow(delta_max, 1.5);
    contact_time = 2.943275 * delta_max / v0;
  }
};

struct Impact {
  enum class Target { sphere, plate } target = Target::sphere;
  double radius_1 = kR1_m;
  double radius_2 = kR1_m;  // sphere target only
  double v0 = 10.0;           // approach speed (relative speed for two spheres)
  double damping_normal = 0.0;
  IntegratorKind integrator = IntegratorKind::velocity_verlet;
  double steps_per_contact = 500.0;  // dt = t_c(theory) / steps_per_contact  (<= t_c/200)
  double dt = 0.0;                   // if > 0, overrides steps_per_contact
};

struct ImpactResult {
  HertzTheory theory{1.0, 1.0, 1.0, 1.0};
  double dt = 0.0;
  double contact_time = 0.0;
  double peak_force = 0.0;
  double restitution = 0.0;
  int contact_steps = 0;
  bool force_matches_overlap = true;  // F > 0 exactly where xi > 0 (undamped only)
};

ImpactResult run_impact(const Impact& c) {
  ParticleStore p;
  ForceModel model;
  double r_eff = 0.0, m_eff = 0.0, e_star = 0.0;
  const double m1 = sphere_mass(c.radius_1);
  if (c.target == Impact::Target::sphere) {
    const double m2 = sphere_mass(c.radius_2);
    r_eff = 1.0 / (1.0 / c.radius_1 + 1.0 / c.radius_2);
    m_eff = m1 * m2 / (m1 + m2);
    e_star = sphere_sphere_modulus();
    HertzContactLaw law{e_star};
    law.damping_normal = c.damping_normal;
    model.contacts = law;
  } else {
    r_eff = c.radius_1;  // flat: R* = R1
    m_eff = m1;          // fixed plate: m* = m1
    e_star = sphere_plate_modulus();
    Plate plate;
    plate.top_z_m = 0.0;
    plate.law = HertzContactLaw{e_star};
    plate.law.damping_normal = c.damping_normal;
    model.plate = plate;
  }
  ImpactResult out;
  out.theory = HertzTheory(e_star, r_eff, m_eff, c.v0);
  out.dt = c.dt > 0.0 ? c.dt : out.theory.contact_time / c.steps_per_contact;
  const double gap = 5.5 * c.v0 * out.dt;  // a few free steps before contact, none at t = 0

  if (c.target == Impact::Target::sphere) {
    const double m2 = sphere_mass(c.radius_2);
    p.add_sphere(Vec3(0, 0, 0), c.radius_1, kDensity_kg_m3);
    p.add_sphere(Vec3(c.radius_1 + c.radius_2 + gap, 0, 0), c.radius_2, kDensity_kg_m3);
    // Zero total momentum, relative approach speed v0 along x.
    p.velocity_m_s[0] = Vec3(c.v0 * m2 / (m1 + m2), 0, 0);
    p.velocity_m_s[1] = Vec3(-c.v0 * m1 / (m1 + m2), 0, 0);
  } else {
    p.add_sphere(Vec3(0, 0, c.radius_1 + gap), c.radius_1, kDensity_kg_m3);
    p.velocity_m_s[0] = Vec3(0, 0, -c.v0);
  }

  SimulationConfig cfg;
  cfg.integrator = c.integrator;
  cfg.dt_s = out.dt;
  cfg.contact_overlap_ref_m = out.theory.delta_max;  // the engine checks dt against the contact mode
  Simulation sim(std::move(p), BeamStore{}, model, cfg);

  auto overlap = [&](const ParticleStore& s) {
    if (c.target == Impact::Target::sphere)
      return s.radius_m[0] + s.radius_m[1] - (s.position_m[1] - s.position_m[0]).norm();
    return s.radius_m[0] - (s.position_m[0].z() - 0.0);
  };

  double prev_xi = overlap(sim.particles());
  double prev_t = sim.time_s();
  bool in_contact = false, done = false;
  double t_start = 0.0, last_xi = 0.0, last_t = 0.0;
  const auto max_steps = static_cast<std::int64_t>(3.0 * out.theory.contact_time / out.dt) + 100;
  for (std::int64_t s = 0; s < max_steps && !done; ++s) {
    sim.step();
    const ParticleStore& q = sim.particles();
    const double force = q.force_N[0].norm();
    const double xi = overlap(q);
    const double t = sim.time_s();
    if (c.damping_normal == 0.0 && ((force > 0.0) != (xi > 0.0))) out.force_matches_overlap = false;
    if (force > 0.0) {
      if (!in_contact) {  // first step with nonzero force: interpolate xi = 0 between prev and now
        in_contact = true;
        t_start = prev_t + (t - prev_t) * (-prev_xi) / (xi - prev_xi);
      }
      ++out.contact_steps;
      out.peak_force = std::max(out.peak_force, force);
      last_xi = xi;
      last_t = t;
    } else if (in_contact) {  // first step after the last one with nonzero force
      const double t_end = last_t + (t - last_t) * last_xi / (last_xi - xi);
      out.contact_time = t_end - t_start;
      done = true;
    }
    prev_xi = xi;
    prev_t = t;
  }
  EXPECT_TRUE(done) << "contact did not end within " << max_steps << " steps";
  const ParticleStore& q = sim.particles();
  if (c.target == Impact::Target::sphere)
    out.restitution = (q.velocity_m_s[1] - q.velocity_m_s[0]).x() / c.v0;  // separation / approach
  else
    out.restitution = q.velocity_m_s[0].z() / c.v0;
  return out;
}

const char* name(IntegratorKind k) { return k == IntegratorKind::velocity_verlet ? "verlet" : "gear_pc6"; }

constexpr double kHertzTolerance = 2e-4;  // error budget at the top, at t_c/500 (task bound: 0.5 %)
/// The budget's terms are all O((dt/t_c)^2): the tolerance at another step scales accordingly.
double hertz_tolerance(double steps_per_contact) {
  const double r = 500.0 / steps_per_contact;
  return kHertzTolerance * std::max(1.0, r * r);
}

/// Undamped restitution tolerance. The only energy error of the collision is the integrator's
/// over the contact; for a second-order method it is bounded by C (omega dt)^2 with
/// omega = pi / t_c the contact's half-period frequency. With C = 1 (measured ~1e-6 at t_c/500,
/// well below) this is (pi/500)^2 = 4e-5.
double restitution_tolerance(double steps_per_contact) {
  const double w_dt = std::numbers::pi / steps_per_contact;
  return w_dt * w_dt;
}

void expect_matches_theory(const Impact& c, const char* label) {
  const ImpactResult r = run_impact(c);
  const double e_tc = r.contact_time / r.theory.contact_time - 1.0;
  const double e_f = r.peak_force / r.theory.peak_force - 1.0;
  std::printf(
      "[%s %s] v0=%.3g m/s dt=%.3e s (t_c/%.0f): t_c=%.6e s (theory %.6e, rel %+.2e), "
      "F_max=%.6e N (theory %.6e, rel %+.2e), e=%.8f, %d contact steps\n",
      label, name(c.integrator), c.v0, r.dt, c.steps_per_contact, r.contact_time,
      r.theory.contact_time, e_tc, r.peak_force, r.theory.peak_force, e_f, r.restitution,
      r.contact_steps);
  EXPECT_TRUE(r.force_matches_overlap) << "force nonzero exactly while overlapping (no damping)";
  EXPECT_NEAR(e_tc, 0.0, hertz_tolerance(c.steps_per_contact)) << label;
  EXPECT_NEAR(e_f, 0.0, hertz_tolerance(c.steps_per_contact)) << label;
  EXPECT_NEAR(r.restitution, 1.0, restitution_tolerance(c.steps_per_contact)) << label;
}

class HertzImpact : public ::testing::TestWithParam<IntegratorKind> {};

TEST_P(HertzImpact, EqualSpheresMatchTheory) {
  Impact c;
  c.integrator = GetParam();
  c.v0 = 10.0;
  expect_matches_theory(c, "sphere-sphere equal");
}

TEST_P(HertzImpact, UnequalSpheresMatchTheory) {
  Impact c;
  c.integrator = GetParam();
  c.radius_2 = kRadiusSmall;  // R* and m* both change
  c.v0 = 30.0;
  expect_matches_theory(c, "sphere-sphere unequal");
}

TEST_P(HertzImpact, SpherePlateMatchesTheory) {
  Impact c;
  c.target = Impact::Target::plate;
  c.integrator = GetParam();
  c.v0 = 100.0;  // the study's impact speeds
  expect_matches_theory(c, "sphere-plate");
  c.steps_per_contact = 200.0;  // the coarsest step the task allows: tolerance 1.25e-3
  expect_matches_theory(c, "sphere-plate");
}

/// t_c = 2.868266 (m*^2/(R* E*^2 v0))^(1/5): t_c(v_a)/t_c(v_b) = (v_b/v_a)^(1/5). With each t_c
/// measured to the budget at the top (< 1e-4 each at t_c/1000), the ratio holds to kHertzTolerance;
/// the fitted exponent ln(t_a/t_b)/ln(v_b/v_a) then holds to kHertzTolerance/ln(25) absolute.
TEST_P(HertzImpact, ContactTimeScalesAsVelocityToMinusOneFifth) {
  Impact slow, fast;
  slow.target = fast.target = Impact::Target::plate;
  slow.integrator = fast.integrator = GetParam();
  slow.steps_per_contact = fast.steps_per_contact = 1000.0;
  slow.v0 = 2.0;
  fast.v0 = 50.0;
  const ImpactResult a = run_impact(slow), b = run_impact(fast);
  const double ratio = a.contact_time / b.contact_time;
  const double expected = std::pow(fast.v0 / slow.v0, 0.2);
  const double exponent = std::log(ratio) / std::log(fast.v0 / slow.v0);
  std::printf("[t_c scaling %s] t_c(%.0f)=%.6e s, t_c(%.0f)=%.6e s, ratio %.6f (theory %.6f, rel %+.2e), "
              "exponent %.6f (theory 0.2)\n",
              name(GetParam()), slow.v0, a.contact_time, fast.v0, b.contact_time, ratio, expected,
              ratio / expected - 1.0, exponent);
  EXPECT_NEAR(ratio / expected, 1.0, kHertzTolerance);
  EXPECT_NEAR(exponent, 0.2, kHertzTolerance / std::log(fast.v0 / slow.v0));
}

/// Reference restitution of the documented damped law (contact.hpp), m xi'' = -max(k xi^1.5 +
/// gamma sqrt(m k) xi^(1/4) xi', 0), made dimensionless (m = k = v0 = 1, which removes every
/// parameter but gamma) and integrated by classical RK4 with h = 2e-5 (~1.6e5 steps per contact;
/// the xi^(1/4) onset limits RK4 to an error ~ gamma h^(5/4) ~ 1e-6).
double tsuji_restitution_reference(double gamma) {
  auto accel = [gamma](double x, double v) {
    if (x <= 0.0) return 0.0;
    const double f = std::pow(x, 1.5) + gamma * std::pow(x, 0.25) * v;
    return f > 0.0 ? -f : 0.0;
  };
  double x = 0.0, v = 1.0;
  const double h = 2e-5;
  for (int s = 0; s < 10000000; ++s) {
    const double k1x = v, k1v = accel(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = accel(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = accel(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = accel(x + h * k3x, v + h * k3v);
    x += h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
    v += h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (x <= 0.0 && v < 0.0) break;
  }
  return -v;
}

/// With the Tsuji damping of contact.hpp the restitution is below 1, falls as gamma_n rises,
/// equals the reference of the documented law, and does not depend on v0 (the damped equation is
/// v0-free after scaling xi by delta_max and t by t_c). The two speeds run with the SAME dt
/// (t_c(80 m/s)/500 = t_c(10 m/s)/757), so they are different discrete problems.
/// Tolerance: velocity Verlet evaluates the damping force with the half-step velocity v(t + dt/2),
/// so a velocity-dependent force makes it first order in dt; Gear PC6 also drops to about first
/// order here because of the xi^(1/4) onset and the clamp (measured on refinement t_c/250 ->
/// t_c/4000: Verlet errors halve, Gear's fall by ~2.5 per halving). Bound used: gamma_n dt/t_c per
/// run (measured 0.15-0.2 gamma_n dt/t_c for Verlet, <= 0.03 for Gear), plus 1e-5 for the reference.
TEST_P(HertzImpact, DampingGivesRestitutionBelowOneDecreasingWithGamma) {
  const double gammas[] = {0.05, 0.25, 0.5};
  const double undamped_tol = restitution_tolerance(500.0);
  for (auto target : {Impact::Target::sphere, Impact::Target::plate}) {
    double previous = 1.0;
    for (double g : gammas) {
      Impact c;
      c.target = target;
      c.integrator = GetParam();
      c.damping_normal = g;
      c.v0 = 80.0;
      const ImpactResult fast = run_impact(c);
      c.dt = fast.dt;  // same step for the slow impact
      c.v0 = 10.0;
      const ImpactResult slow = run_impact(c);
      const double reference = tsuji_restitution_reference(g);
      const double err_fast = g * fast.dt / fast.theory.contact_time + 1e-5;
      const double err_slow = g * slow.dt / slow.theory.contact_time + 1e-5;
      std::printf("[restitution %s %s] gamma_n=%.2f dt=%.3e s: e(10 m/s)=%.6f e(80 m/s)=%.6f "
                  "reference %.6f (rel %+.2e, %+.2e)\n",
                  target == Impact::Target::sphere ? "sphere-sphere" : "sphere-plate",
                  name(GetParam()), g, fast.dt, slow.restitution, fast.restitution, reference,
                  slow.restitution / reference - 1.0, fast.restitution / reference - 1.0);
      const double e = slow.restitution;
      EXPECT_LT(e, 1.0 - 100.0 * undamped_tol) << "gamma_n " << g;
      EXPECT_LT(e, previous) << "restitution must fall as gamma_n rises (gamma_n " << g << ")";
      EXPECT_NEAR(slow.restitution, reference, err_slow) << "gamma_n " << g;
      EXPECT_NEAR(fast.restitution, reference, err_fast) << "gamma_n " << g;
      EXPECT_NEAR(fast.restitution, slow.restitution, err_fast + err_slow)
          << "Tsuji damping: restitution independent of v0";
      previous = e;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Hertz, HertzImpact,
                         ::testing::Values(IntegratorKind::velocity_verlet, IntegratorKind::gear_pc6),
                         [](const auto& info) { return std::string(name(info.param)); });

}  // namespace
