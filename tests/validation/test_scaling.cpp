// Dimensional scaling of a whole impact (STYLE.md: "scale lengths, masses and times by constants,
// and the results scale as dimensional analysis says"). A bonded fcc block with (P6) thresholds
// hits the plate; beams break (P5), Hertz contacts (P1) with Tsuji damping and Coulomb friction
// act between spheres and with the plate. The model has no length, mass or time of its own:
//  * lengths x L at fixed moduli and density (masses x L^3, inertias x L^5), velocities unchanged,
//    dt x L: forces scale as L^2 (Hertz E sqrt(R) xi^1.5, beams EA eps, EI theta / L), every
//    acceleration as 1/L, so the run is the same with positions x L and times x L;
//  * masses x M (the density), velocities / sqrt(M), dt x sqrt(M): forces unchanged (the Tsuji
//    damping sqrt(m k) v is), so positions are unchanged and times x sqrt(M).
// The study's viscous damping F = -gamma m v (gamma in 1/s as printed) carries a time of its own,
// 1/gamma: it scales only with gamma / (L sqrt(M)), which the third test checks (and without
// which the first two fail for it).
// With powers of two (L = 16, M = 4) every multiplication, division and square root of the step
// scales exactly in IEEE arithmetic, so the expectation is bit for bit, breaks included: any
// length, mass or time hidden in the engine (a tolerance in metres, a floor in newtons, a
// quantity added to one of another dimension) shows up as a difference.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "fragsim/engine/contact.hpp"
#include "fragsim/engine/lattice.hpp"
#include "fragsim/engine/simulation.hpp"
#include "fragsim/engine/weibull.hpp"
#include "support/study_constants.hpp"

using namespace fragsim;
using namespace fragsim::test;  // the study's constants (support/study_constants.hpp)

namespace {

// SPEC §3 (Table 1): support/study_constants.hpp.
constexpr double kSpeed = 150.0;
constexpr long kSteps = 1500;

struct Scaling {
  double length = 1.0, mass = 1.0;  ///< L and M; times scale by L sqrt(M), velocities by 1/sqrt(M)
  [[nodiscard]] double time() const { return length * std::sqrt(mass); }
  [[nodiscard]] double velocity() const { return 1.0 / std::sqrt(mass); }
};

/// The scene at scale `k`: a 4 x 4 x 4-cell fcc block (256 spheres) of two sphere sizes, jittered
/// and tilted, its beams at rest there, thresholds from (P6) (k = 3), moving at -kSpeed along z just
/// above the plate.
Simulation make_impact(const Scaling& k, IntegratorKind integrator, DampingLaw damping) {
  const double L = k.length;
  BondedSpecimen s = fcc_block(4, 4, 4, L * kD1_m, L * 0.5 * kD1_m, kDensity_kg_m3);
  auto& p = s.particles;
  std::mt19937_64 gen(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Quat tilt = quat_from_rotation_vector(Vec3(0.12, 0.17, 0.05));
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double r = L * ((gen() & 1) ? 0.5 * kD1_m : 0.475 * kD1_m);
    p.radius_m[i] = r;
    p.mass_kg[i] = k.mass * kDensity_kg_m3 * (4.0 / 3.0) * std::numbers::pi * r * r * r;
    p.inertia_kg_m2[i] = 0.4 * p.mass_kg[i] * r * r;
    const Vec3 jitter(u(gen), u(gen), u(gen));
    p.position_m[i] = tilt * (p.position_m[i] + (L * 0.02 * kD1_m) * jitter);
    p.velocity_m_s[i] = Vec3(0.0, 0.0, -kSpeed * k.velocity());
  }
  s.beams.reset_rest_state(p);
  draw_thresholds(s.beams, WeibullDistribution{kStrainScale, kWeibullShapeStrong},
                  WeibullDistribution{kRotationScale_rad, kWeibullShapeStrong}, 5);
  double z_min = 1e300;
  for (std::size_t i = 0; i < p.size(); ++i) z_min = std::min(z_min, p.position_m[i].z() - p.radius_m[i]);

  ForceModel model;
  model.beams = BeamLaw{kBeamYoungsModulus_Pa, kBeamShearModulus_Pa, BeamSection{L * kBeamDiameter_m}};
  // gamma_n, gamma_t: dimensionless for Tsuji; in 1/s for the viscous law, so scaled with 1/time
  const double rate = damping == DampingLaw::viscous ? 1.0 / k.time() : 1.0;
  model.contacts = HertzContactLaw{kParticleHertzModulus_Pa / (1.0 - kParticlePoisson * kParticlePoisson), 0.25 * rate, 0.05 * rate, 1.0, damping};
  model.plate = Plate{z_min - L * 1e-3 * kD1_m,
                      HertzContactLaw{effective_modulus(kParticleHertzModulus_Pa, kParticlePoisson, kPlateModulus_Pa, kPlatePoisson), 0.25 * rate,
                                      0.05 * rate, 1.0, damping}};
  SimulationConfig cfg;
  cfg.integrator = integrator;
  cfg.dt_s = k.time() * 5.0e-9;  // half the unscaled block's Gear critical step: 7.5 us of impact
  return Simulation(std::move(s.particles), std::move(s.beams), model, cfg);
}

void expect_scaled(IntegratorKind integrator, const Scaling& k, DampingLaw damping = DampingLaw::tsuji) {
  Simulation ref = make_impact({}, integrator, damping);
  Simulation scaled = make_impact(k, integrator, damping);
  ref.run(kSteps);
  scaled.run(kSteps);
  const auto& a = ref.particles();
  const auto& b = scaled.particles();
  ASSERT_EQ(a.size(), b.size());
  const double L = k.length, V = k.velocity(), W = 1.0 / k.time();  // angular velocity: 1/time
  std::size_t position_diffs = 0, velocity_diffs = 0, rotation_diffs = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (int d = 0; d < 3; ++d) {
      position_diffs += (L * a.position_m[i][d] != b.position_m[i][d]);
      velocity_diffs += (V * a.velocity_m_s[i][d] != b.velocity_m_s[i][d]);
      rotation_diffs += (W * a.angular_velocity_rad_s[i][d] != b.angular_velocity_rad_s[i][d]);
    }
    rotation_diffs += (a.orientation[i].coeffs() != b.orientation[i].coeffs());
  }
  EXPECT_EQ(position_diffs, 0u) << "positions must be the reference's x L";
  EXPECT_EQ(velocity_diffs, 0u) << "velocities must be the reference's / sqrt(M)";
  EXPECT_EQ(rotation_diffs, 0u) << "orientations unchanged, angular velocities / (L sqrt(M))";
  // the same beams break, at the scaled times
  const auto& ba = ref.break_events();
  const auto& bb = scaled.break_events();
  ASSERT_EQ(ba.size(), bb.size());
  EXPECT_GT(ba.size(), 20u) << "the scene must break beams to test (P5) under scaling";
  std::size_t break_diffs = 0;
  for (std::size_t e = 0; e < ba.size(); ++e)
    break_diffs += ba[e].beam != bb[e].beam || k.time() * ba[e].time_s != bb[e].time_s || ba[e].strain != bb[e].strain;
  EXPECT_EQ(break_diffs, 0u);
  EXPECT_EQ(ref.beams().intact, scaled.beams().intact);
  EXPECT_GT(ref.forces().contact_count(), 0u) << "the scene must have unbonded contacts";
}

TEST(DimensionalScaling, LengthsTimesSixteenScaleTheImpactExactly) {
  expect_scaled(IntegratorKind::velocity_verlet, {16.0, 1.0});
  expect_scaled(IntegratorKind::gear_pc6, {16.0, 1.0});
}

TEST(DimensionalScaling, MassesTimesFourSlowTheImpactByTwoExactly) {
  expect_scaled(IntegratorKind::velocity_verlet, {1.0, 4.0});
  expect_scaled(IntegratorKind::gear_pc6, {1.0, 4.0});
}

TEST(DimensionalScaling, ViscousDampingScalesWithItsRate) {
  expect_scaled(IntegratorKind::velocity_verlet, {16.0, 1.0}, DampingLaw::viscous);
  expect_scaled(IntegratorKind::velocity_verlet, {1.0, 4.0}, DampingLaw::viscous);
}

}  // namespace
