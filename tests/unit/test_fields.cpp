// The compaction's centripetal field (SPEC §2.2, CentralField): constant magnitude outside its
// core, linear inside; and why the core exists: under the bare field a damped sphere never comes
// to rest at the centre.
#include <gtest/gtest.h>

#include <cmath>

#include "fragsim/engine/forces.hpp"
#include "fragsim/engine/simulation.hpp"

using namespace fragsim;

namespace {
constexpr double kField = 2.0e4, kCore = 0.5e-3;
const Vec3 kCentre(1e-3, -2e-3, 3e-3);
}  // namespace

TEST(CentralField, ConstantMagnitudeTowardsTheCentreOutsideTheCore) {
  const CentralField field{kCentre, kField, kCore};
  for (const Vec3& offset : {Vec3(3e-3, 0, 0), Vec3(-1e-3, 2e-3, 0.5e-3), Vec3(0, 0, -kCore)}) {
    const Vec3 a = field.acceleration_at(kCentre + offset);
    EXPECT_NEAR(a.norm(), kField, 1e-12 * kField);
    EXPECT_NEAR(a.dot(-offset.normalized()), kField, 1e-12 * kField);
  }
}

TEST(CentralField, LinearInsideTheCoreAndZeroAtTheCentre) {
  const CentralField field{kCentre, kField, kCore};
  const Vec3 offset(0.1e-3, -0.2e-3, 0.05e-3);
  const Vec3 a = field.acceleration_at(kCentre + offset);
  EXPECT_NEAR((a + (kField / kCore) * offset).norm(), 0.0, 1e-12 * kField);
  EXPECT_EQ(field.acceleration_at(kCentre).norm(), 0.0);
  // The bare field (core 0) keeps its full magnitude however close to the centre.
  const CentralField bare{kCentre, kField, 0.0};
  EXPECT_NEAR(bare.acceleration_at(kCentre + 1e-9 * offset).norm(), kField, 1e-9 * kField);
}

namespace {
/// rms speed over the last 2000 of 40000 steps of a sphere released 2 mm from the centre, under the
/// field and a drag of rate 5e3 / s (the compaction's), dt 5e-7 s.
double late_rms_speed(double core_radius_m) {
  ParticleStore p;
  p.add_sphere(kCentre + Vec3(2e-3, 0.5e-3, -1e-3), 0.25e-3, 2600.0);
  ForceModel model;
  model.central_field = CentralField{kCentre, kField, core_radius_m};
  model.drag_rate_1_s = 5e3;
  SimulationConfig cfg;
  cfg.dt_s = 5e-7;
  Simulation sim(std::move(p), BeamStore{}, model, cfg);
  double sum = 0.0;
  for (int s = 0; s < 40000; ++s) {
    sim.step();
    if (s >= 38000) sum += sim.particles().velocity_m_s[0].squaredNorm();
  }
  return std::sqrt(sum / 2000);
}
}  // namespace

TEST(CentralField, ADampedSphereComesToRestOnlyWithACore) {
  // With the core the motion near the centre is a damped oscillator (w^2 = a / core = 4e7 / s^2,
  // drag 5e3 / s: overdamped, slowest rate ~4e3 / s), so after 20 ms the speed is ~e^-80 of the
  // terminal speed a / rate = 4 m/s. The bare field flips its full magnitude across the centre
  // every step or few: the sphere jitters there at a speed of order a dt = 1e-2 m/s for ever.
  EXPECT_LT(late_rms_speed(kCore), 1e-12);
  EXPECT_GT(late_rms_speed(0.0), 1e-3);
}
