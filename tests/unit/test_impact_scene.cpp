// The impact scene on a small bonded FCC ball: a run resumed from a captured state continues
// bit-identically; the energy balance closes; the run ends by the quiet-time rule.
#include <gtest/gtest.h>

#include <cstring>

#include "fragsim/engine/lattice.hpp"
#include "fragsim/scenes/impact/hertz_reference.hpp"
#include "fragsim/scenes/impact/impact.hpp"
#include "fragsim/specimen/bonding.hpp"
#include "support/study_constants.hpp"

using namespace fragsim;
using namespace fragsim::scenes;
using namespace fragsim::test;  // the study's constants (support/study_constants.hpp)

namespace {
constexpr double kD = kD1_m;  // one sphere size, touching in the lattice

BondedSpecimen small_ball() {
  BondedSpecimen block = fcc_block(7, 7, 7, kD, 0.5 * kD, kDensity_kg_m3);
  const Vec3 c = specimen::centre_of_mass(block.particles);
  return specimen::carve(block.particles, block.beams, [&](const Vec3& x) { return (x - c).norm() < 4.2 * kD; });
}

ImpactMaterial study_material() {
  ImpactMaterial m;
  m.beam = BeamLaw{kBeamYoungsModulus_Pa, kBeamShearModulus_Pa, BeamSection{kBeamDiameter_m}};
  m.strain_threshold = {kStrainScale, kWeibullShapeStrong};
  m.rotation_threshold_rad = {kRotationScale_rad, kWeibullShapeStrong};
  m.sphere_contact = HertzContactLaw{kParticleHertzModulus_Pa / (1 - kParticlePoisson * kParticlePoisson),
                                     kViscousNormal_1_s, kViscousTangential_1_s, kFriction};
  m.plate_contact = HertzContactLaw{
      effective_modulus(kParticleHertzModulus_Pa, kParticlePoisson, kPlateModulus_Pa, kPlatePoisson),
      kViscousNormal_1_s, 0.0, 0.0};
  m.macro_youngs_modulus_Pa = 7.4e9;
  m.macro_poisson_ratio = 0.2;
  m.plate_modulus_Pa = kPlateModulus_Pa;
  m.plate_poisson_ratio = kPlatePoisson;
  return m;
}

ImpactConfig config(IntegratorKind integrator) {
  ImpactConfig c;
  c.speed_m_s = 120.0;
  c.realization_seed = 7;
  c.integrator = integrator;
  c.dt_s = integrator == IntegratorKind::gear_pc6 ? 1e-8 : 2e-8;
  c.quiet_time_s = 5e-6;
  c.max_time_s = 60e-6;
  c.series_interval_steps = 20;
  c.snapshot_interval_steps = 200;
  return c;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

class ImpactScene : public ::testing::TestWithParam<IntegratorKind> {};
}  // namespace

TEST_P(ImpactScene, ResumedRunIsBitIdentical) {
  const ImpactConfig c = config(GetParam());
  ImpactRun straight(small_ball(), study_material(), c);
  for (int k = 0; k < 1200; ++k) straight.step();

  ImpactRun first(small_ball(), study_material(), c);
  for (int k = 0; k < 537; ++k) first.step();
  const ImpactRunState saved = first.capture();
  ImpactRun resumed(small_ball(), study_material(), c);  // a fresh engine, as after a crash
  resumed.restore(saved);
  for (int k = 537; k < 1200; ++k) resumed.step();

  const ParticleStore& a = straight.simulation().particles();
  const ParticleStore& b = resumed.simulation().particles();
  EXPECT_TRUE(same_bits(a.position_m, b.position_m));
  EXPECT_TRUE(same_bits(a.velocity_m_s, b.velocity_m_s));
  EXPECT_TRUE(same_bits(a.angular_velocity_rad_s, b.angular_velocity_rad_s));
  EXPECT_TRUE(same_bits(straight.simulation().beams().intact, resumed.simulation().beams().intact));
  EXPECT_TRUE(same_bits(straight.series().kinetic_J, resumed.series().kinetic_J));
  EXPECT_TRUE(same_bits(straight.series().plate_force_N, resumed.series().plate_force_N));
  EXPECT_TRUE(same_bits(straight.arrival_time_s(), resumed.arrival_time_s()));
  EXPECT_EQ(straight.simulation().break_events().size(), resumed.simulation().break_events().size());
  EXPECT_GT(straight.simulation().break_events().size(), 0u) << "the test impact should break beams";
}

TEST_P(ImpactScene, EndsQuietAndEnergyBalanceConvergesWithTheStep) {
  // The balance E = kinetic + elastic + dissipated + released - switched-on contact energy is
  // exact bookkeeping; what remains is the integrator's error. Each beam break (and contact onset)
  // is a force discontinuity inside a step, which costs O(F dt) of work: the balance converges to
  // first order, error ~ (number of breaks) * dt. Halving dt must therefore scale the error by
  // about 0.5 * breaks(dt/2) / breaks(dt); 10 % is allowed for the pre-asymptotic rest.
  double previous_error = 0.0;
  std::size_t previous_broken = 0;
  for (int halving = 0; halving < 2; ++halving) {
    ImpactConfig c = config(GetParam());
    c.dt_s /= (1 << halving);
    c.series_interval_steps *= (1 << halving);
    ImpactRun run(small_ball(), study_material(), c);
    while (!run.finished()) run.step();
    const ImpactSummary s = run.summarize();
    std::printf("  %s dt %.2g s: %s at %.2f us, %zu/%zu broken, contact %.3g us, peak plate force %.3g N, "
                "wave %.0f +- %.0f m/s (%zu), energy balance %.3e\n",
                std::string(to_string(c.integrator)).c_str(), c.dt_s, s.end_reason.c_str(), s.end_time_s * 1e6,
                s.broken, s.beams, s.contact_time_s * 1e6, s.peak_plate_force_N, s.wave_speed_m_s,
                s.wave_speed_stderr_m_s, s.wave_points, s.energy_balance_max_rel_error);
    EXPECT_EQ(s.end_reason, "quiet");
    EXPECT_GT(s.broken, 0u);
    if (halving == 1) {
      const double first_order = 0.5 * static_cast<double>(s.broken) / static_cast<double>(previous_broken);
      EXPECT_LT(s.energy_balance_max_rel_error, 1.1 * first_order * previous_error);
    }
    previous_error = s.energy_balance_max_rel_error;
    previous_broken = s.broken;
  }
}

INSTANTIATE_TEST_SUITE_P(Integrators, ImpactScene,
                         ::testing::Values(IntegratorKind::velocity_verlet, IntegratorKind::gear_pc6),
                         [](const auto& info) { return std::string(to_string(info.param)); });

TEST(HertzReference, CvodeContactTimeMatchesClosedForm) {
  // A 16 mm sphere of 1950 kg/m^3 at 100 m/s on the 70 GPa plate with E = 7.4 GPa, nu = 0.2.
  const double R = 8e-3, M = 1950.0 * 4.0 / 3.0 * 3.14159265358979 * R * R * R;
  const HertzSphereOnPlate s{M, R, effective_modulus(7.4e9, 0.2, kPlateModulus_Pa, kPlatePoisson), 100.0};
  std::vector<double> t;
  for (int k = 0; k <= 400; ++k) t.push_back(k * 0.05e-6);
  const HertzReference h = integrate_hertz_reference(s, t);
  std::printf("  CVODE contact time %.6g s, closed form %.6g s\n", h.contact_time_s, h.contact_time_closed_form_s);
  // CVODE at rtol 1e-10 vs the 7-digit constant 2.943275: agreement to ~1e-6.
  EXPECT_NEAR(h.contact_time_s / h.contact_time_closed_form_s, 1.0, 1e-5);
  double peak = 0.0;
  for (double u : h.elastic_energy_J) peak = std::max(peak, u);
  EXPECT_NEAR(peak / (0.5 * M * 100.0 * 100.0), 1.0, 1e-3);  // all kinetic energy stored at x_max
}

// Each scene computes only what it needs: with (P5) off the run must be the run with
// thresholds no beam can reach, bit for bit; the neighbour skin is cost only; dt_fraction gives
// that fraction of the critical step.
TEST(ImpactSceneKnobs, BreakingOffEqualsUnreachableThresholds) {
  ImpactMaterial unreachable = study_material();
  unreachable.strain_threshold = {1e30, 3.0};
  unreachable.rotation_threshold_rad = {1e30, 3.0};
  ImpactConfig on = config(IntegratorKind::velocity_verlet);
  on.max_time_s = 20e-6;
  ImpactConfig off = on;
  off.breaking = false;
  ImpactRun a(small_ball(), unreachable, on), b(small_ball(), study_material(), off);
  while (!a.finished()) a.step();
  while (!b.finished()) b.step();
  EXPECT_EQ(a.simulation().break_events().size(), 0u);
  EXPECT_EQ(b.simulation().break_events().size(), 0u);
  EXPECT_TRUE(same_bits(a.series().plate_force_N, b.series().plate_force_N));
  EXPECT_TRUE(same_bits(a.series().center_of_mass_z_m, b.series().center_of_mass_z_m));
  EXPECT_TRUE(same_bits(a.simulation().particles().position_m, b.simulation().particles().position_m));
}

TEST(ImpactSceneKnobs, NeighbourSkinChangesNoResult) {
  ImpactConfig thin = config(IntegratorKind::velocity_verlet);
  thin.max_time_s = 20e-6;
  thin.neighbor_skin_diameters = 0.02;
  ImpactConfig thick = thin;
  thick.neighbor_skin_diameters = 1.0;
  ImpactRun a(small_ball(), study_material(), thin), b(small_ball(), study_material(), thick);
  while (!a.finished()) a.step();
  while (!b.finished()) b.step();
  EXPECT_GT(a.simulation().break_events().size(), 0u);
  EXPECT_EQ(a.simulation().break_events().size(), b.simulation().break_events().size());
  EXPECT_TRUE(same_bits(a.series().kinetic_J, b.series().kinetic_J));
  EXPECT_TRUE(same_bits(a.simulation().particles().position_m, b.simulation().particles().position_m));
}

TEST(ImpactSceneKnobs, DtFractionIsThatFractionOfTheCriticalStep) {
  ImpactConfig c = config(IntegratorKind::gear_pc6);
  c.dt_fraction = 0.3;
  const ImpactRun run(small_ball(), study_material(), c);
  EXPECT_NEAR(run.config().dt_s / run.simulation().time_step().dt_critical_s, 0.3, 1e-12);
  EXPECT_EQ(run.simulation().config().dt_s, run.config().dt_s);
}

TEST(ImpactSceneKnobs, CentreOfMassSeriesFollowsTheFreeFlightBeforeContact) {
  ImpactConfig c = config(IntegratorKind::velocity_verlet);
  c.initial_gap_m = 120.0 * 2e-8 * 200;  // 200 steps of free flight at 120 m/s
  c.max_time_s = 3e-6;
  ImpactRun run(small_ball(), study_material(), c);
  for (int k = 0; k < 100; ++k) run.step();
  const auto& s = run.series();
  ASSERT_GE(s.time_s.size(), 3u);
  for (std::size_t k = 1; k < s.time_s.size(); ++k)
    EXPECT_NEAR(s.center_of_mass_z_m[k] - s.center_of_mass_z_m[0], -120.0 * s.time_s[k], 1e-15);
}
