// Determinism of a full impact step (SPEC §4 impact scene, in miniature): a bonded fcc block of
// 5324 spheres with Weibull thresholds (P6) hits a plate at 100 m/s; beams break (P5), broken pairs
// and the plate interact by Hertz contact (P1). After 1000 steps the whole state must be
//  * bit-identical for 1 and 2 OpenMP threads, and for two runs built from the same seed, for both
//    integrators (every parallel loop writes its own slot, per-sphere sums run in a fixed order,
//    neighbour lists are sorted, break events are sorted by beam);
//  * unchanged to rounding, per stable id, when the particle storage is permuted
//    (ParticleStore::reorder + BeamStore::renumber_ends) and when every beam's ends i, j are swapped
//    (the beam law is symmetric in its ends). Those change the order of floating-point sums
//    (contacts are summed in slot order; the beam's force is computed as -dU/dx_j from the other
//    end), so they agree to rounding amplified by the dynamics, and must break the same beams.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <optional>
#include <random>
#include <vector>

#include "fragsim/engine/beams.hpp"
#include "fragsim/engine/contact.hpp"
#include "fragsim/engine/forces.hpp"
#include "fragsim/engine/lattice.hpp"
#include "fragsim/engine/simulation.hpp"
#include "fragsim/engine/weibull.hpp"
#include "support/study_constants.hpp"

using namespace fragsim;
using namespace fragsim::test;  // the study's constants (support/study_constants.hpp)

namespace {

// SPEC §3 (Table 1): support/study_constants.hpp.
constexpr double kImpactSpeed = 100.0;
constexpr int kCells = 11;  // 4 * 11^3 = 5324 spheres
constexpr long kSteps = 1000;

struct Scene {
  ParticleStore particles;
  BeamStore beams;
  ForceModel model;
};

/// The specimen, entirely from `seed`: fcc block, two sphere sizes D1 and 0.95 D1 (SPEC §1), centres
/// jittered by 2 % of D1, the block tilted by ~10 deg so that an edge lands first, beams reset to
/// rest in that configuration (SPEC §2.3), thresholds from (P6) with k = 3, then every sphere
/// moving at -100 m/s along z just above the plate.
Scene make_scene(std::uint64_t seed) {
  BondedSpecimen s = fcc_block(kCells, kCells, kCells, kD1_m, 0.5 * kD1_m, kDensity_kg_m3);
  auto& p = s.particles;
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Quat tilt = quat_from_rotation_vector(Vec3(0.12, 0.17, 0.05));
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double r = (gen() & 1) ? 0.5 * kD1_m : 0.475 * kD1_m;
    p.radius_m[i] = r;
    p.mass_kg[i] = kDensity_kg_m3 * (4.0 / 3.0) * std::numbers::pi * r * r * r;
    p.inertia_kg_m2[i] = 0.4 * p.mass_kg[i] * r * r;
    p.position_m[i] = tilt * (p.position_m[i] + 0.02 * kD1_m * Vec3(u(gen), u(gen), u(gen)));
  }
  s.beams.reset_rest_state(p);
  draw_thresholds(s.beams, WeibullDistribution{kStrainScale, kWeibullShapeStrong},
                  WeibullDistribution{kRotationScale_rad, kWeibullShapeStrong}, seed);
  double z_min = 1e300;
  for (std::size_t i = 0; i < p.size(); ++i) z_min = std::min(z_min, p.position_m[i].z() - p.radius_m[i]);
  for (auto& v : p.velocity_m_s) v = Vec3(0.0, 0.0, -kImpactSpeed);

  Scene scene{std::move(s.particles), std::move(s.beams), {}};
  scene.model.beams = BeamLaw{kBeamYoungsModulus_Pa, kBeamShearModulus_Pa, BeamSection{kBeamDiameter_m}};
  scene.model.breaking = true;
  HertzContactLaw contact{kParticleHertzModulus_Pa / (1.0 - kParticlePoisson * kParticlePoisson), 0.25, 0.05, 1.0};
  scene.model.contacts = contact;
  Plate plate;
  plate.top_z_m = z_min - 1e-3 * kD1_m;  // first touch after ~5 ns
  plate.law = HertzContactLaw{effective_modulus(kParticleHertzModulus_Pa, kParticlePoisson, kPlateModulus_Pa, kPlatePoisson), 0.25, 0.05, 1.0};
  scene.model.plate = plate;
  return scene;
}

/// Both integrators run at half the Gear critical step (~5 ns, the study's 1e-8 s scale), so that
/// the 1000 steps cover the same 5 us of impact (0.5 mm of travel: the first layers crush, beams
/// break, broken neighbours collide) and the neighbour list is rebuilt a few tens of times.
SimulationConfig config_for(const Scene& s, IntegratorKind kind) {
  SimulationConfig cfg;
  cfg.integrator = IntegratorKind::gear_pc6;
  cfg.contact_overlap_ref_m = 0.05 * kD1_m;  // contacts up to 5 % of D1 enter the critical step
  cfg.contacts_per_sphere = 2;
  cfg.dt_s = 1e-15;
  const Simulation probe(s.particles, s.beams, s.model, cfg);
  cfg.dt_s = 0.5 * probe.time_step().dt_critical_s;
  cfg.integrator = kind;
  return cfg;
}

struct Outcome {
  ParticleStore particles;
  BeamStore beams;
  std::vector<BreakEvent> breaks;
  double dt = 0.0, seconds = 0.0;
  std::size_t contacts = 0;
  int threads_used = 0;  ///< team size of a parallel region under the run's setting
};

Outcome run(const Scene& s, IntegratorKind kind, int threads) {
  const int saved = omp_get_max_threads();
  omp_set_dynamic(0);
  omp_set_num_threads(threads);
  int team = 0;
#pragma omp parallel
  {
#pragma omp single
    team = omp_get_num_threads();
  }
  const SimulationConfig cfg = config_for(s, kind);
  Simulation sim(s.particles, s.beams, s.model, cfg);
  const auto t0 = std::chrono::steady_clock::now();
  sim.run(kSteps);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  omp_set_num_threads(saved);
  return Outcome{sim.particles(), sim.beams(), sim.break_events(), cfg.dt_s, seconds,
                 sim.forces().contact_count(), team};
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// Bitwise equality of everything the step produces. BreakEvent has padding, so field by field.
void expect_bit_identical(const Outcome& a, const Outcome& b, const char* what) {
  EXPECT_TRUE(same_bits(a.particles.position_m, b.particles.position_m)) << what;
  EXPECT_TRUE(same_bits(a.particles.velocity_m_s, b.particles.velocity_m_s)) << what;
  EXPECT_TRUE(same_bits(a.particles.orientation, b.particles.orientation)) << what;
  EXPECT_TRUE(same_bits(a.particles.angular_velocity_rad_s, b.particles.angular_velocity_rad_s)) << what;
  EXPECT_TRUE(same_bits(a.particles.force_N, b.particles.force_N)) << what;
  EXPECT_TRUE(same_bits(a.particles.torque_N_m, b.particles.torque_N_m)) << what;
  EXPECT_TRUE(same_bits(a.beams.intact, b.beams.intact)) << what;
  ASSERT_EQ(a.breaks.size(), b.breaks.size()) << what;
  bool events_equal = true;
  for (std::size_t k = 0; k < a.breaks.size(); ++k) {
    const BreakEvent &x = a.breaks[k], &y = b.breaks[k];
    events_equal = events_equal && x.beam == y.beam && x.mode == y.mode && same_bits(x.time_s, y.time_s) &&
                   same_bits(x.strain, y.strain) && same_bits(x.angle_rad, y.angle_rad) &&
                   same_bits(x.released_energy_J, y.released_energy_J) &&
                   std::memcmp(x.midpoint_m.data(), y.midpoint_m.data(), sizeof(double) * 3) == 0;
  }
  EXPECT_TRUE(events_equal) << what;
}

/// Agreement per stable id to a tolerance: positions within `tol_x` m, velocities within `tol_v` m/s,
/// orientations within `tol_q` rad, angular velocities within `tol_w` rad/s, same intact beams and
/// the same break events (beam and step).
struct Deviation {
  double x = 0, v = 0, q = 0, w = 0;
};
Deviation compare_by_id(const Outcome& ref, const Outcome& other) {
  std::vector<std::size_t> slot_of(ref.particles.size());
  for (std::size_t k = 0; k < other.particles.size(); ++k) slot_of[other.particles.id[k]] = k;
  Deviation d;
  for (std::size_t i = 0; i < ref.particles.size(); ++i) {
    const std::size_t k = slot_of[ref.particles.id[i]];
    d.x = std::max(d.x, (ref.particles.position_m[i] - other.particles.position_m[k]).norm());
    d.v = std::max(d.v, (ref.particles.velocity_m_s[i] - other.particles.velocity_m_s[k]).norm());
    const Quat dq = ref.particles.orientation[i] * other.particles.orientation[k].conjugate();
    d.q = std::max(d.q, 2.0 * std::atan2(dq.vec().norm(), std::abs(dq.w())));
    d.w = std::max(d.w, (ref.particles.angular_velocity_rad_s[i] - other.particles.angular_velocity_rad_s[k]).norm());
  }
  return d;
}
void expect_same_breaks(const Outcome& a, const Outcome& b, const char* what) {
  EXPECT_TRUE(same_bits(a.beams.intact, b.beams.intact)) << what;
  ASSERT_EQ(a.breaks.size(), b.breaks.size()) << what;
  std::size_t mismatched = 0;
  for (std::size_t k = 0; k < a.breaks.size(); ++k)
    mismatched += a.breaks[k].beam != b.breaks[k].beam ||
                  std::abs(a.breaks[k].time_s - b.breaks[k].time_s) > 0.5 * a.dt;
  EXPECT_EQ(mismatched, 0u) << what;
}

// Tolerances for "unchanged to rounding": each reordered sum differs by a few ulp of its terms
// (relative 1e-16 of forces ~ EA * eps ~ 1e3 N); through 1000 steps the difference is carried and
// amplified by the lattice dynamics. We allow 1e-9 of the scene's own scales (D1 for positions,
// the impact speed for velocities, 1 rad, and impact speed / D1 for angular velocities): 6-7 orders
// above double rounding, yet a genuine dependence on storage order or beam orientation (any
// missed, double-counted or mis-signed load) shows up at the scale of the loads themselves.
constexpr double kRoundingTol = 1e-9;

/// The reference runs of each integrator (seed 1234) on 2 threads and on 1 thread, computed once
/// for all tests below. The other runs use 1 thread: their comparisons are about the seed and the
/// storage order, not threads, and a single thread keeps the file fast on a loaded 2-core machine
/// (two OpenMP threads wait at every barrier for whichever one the OS has descheduled).
const Outcome& baseline(IntegratorKind kind, int threads) {
  static std::optional<Outcome> cache[2][2];
  auto& slot = cache[static_cast<int>(kind)][threads == 1 ? 0 : 1];
  if (!slot) {
    const Scene scene = make_scene(1234);
    slot = run(scene, kind, threads);
    std::printf("[Determinism %s] %zu spheres, %zu beams, dt = %.3e s, %ld steps: %zu beams broken, "
                "%zu sphere-sphere contacts at the end; %.2f s on %d thread(s)\n",
                to_string(kind).data(), scene.particles.size(), scene.beams.size(), slot->dt, kSteps,
                slot->breaks.size(), slot->contacts, slot->seconds, threads);
  }
  return *slot;
}

constexpr IntegratorKind kKinds[] = {IntegratorKind::velocity_verlet, IntegratorKind::gear_pc6};

}  // namespace

TEST(DeterminismImpact, SceneBreaksBeamsAndMakesContacts) {
  for (IntegratorKind kind : kKinds) {
    const Outcome& base = baseline(kind, 1);
    // The scene must exercise what it claims to: breaking, and contacts between unbonded spheres
    // (contact_count counts sphere-sphere contacts; intact bonded pairs are skipped).
    EXPECT_GT(base.breaks.size(), 10u) << to_string(kind);
    EXPECT_GT(base.contacts, 0u) << to_string(kind);
  }
  // A different seed gives different thresholds (the comparisons below are not vacuous).
  EXPECT_FALSE(same_bits(make_scene(4321).beams.strain_threshold, make_scene(1234).beams.strain_threshold));
}

TEST(DeterminismImpact, BitIdenticalForOneAndTwoThreads) {
  for (IntegratorKind kind : kKinds) {
    ASSERT_EQ(baseline(kind, 2).threads_used, 2) << "the 2-thread run must really use two threads";
    ASSERT_EQ(baseline(kind, 1).threads_used, 1);
    expect_bit_identical(baseline(kind, 1), baseline(kind, 2),
                         kind == IntegratorKind::velocity_verlet ? "verlet: 1 vs 2 threads" : "gear: 1 vs 2 threads");
  }
}

TEST(DeterminismImpact, BitIdenticalForTwoRunsWithSameSeed) {
  for (IntegratorKind kind : kKinds) {
    const Outcome again = run(make_scene(1234), kind, 1);  // scene rebuilt from the seed
    expect_bit_identical(baseline(kind, 1), again,
                         kind == IntegratorKind::velocity_verlet ? "verlet: same seed" : "gear: same seed");
  }
}

TEST(DeterminismImpact, InvariantUnderReorderAndEndSwap) {
  for (IntegratorKind kind : kKinds) {
    const Scene scene = make_scene(1234);
    const Outcome& base = baseline(kind, 1);

    // Storage permuted at random; stable ids travel with the spheres, beams keep their order.
    Scene reordered = scene;
    std::vector<std::size_t> perm(scene.particles.size());
    for (std::size_t k = 0; k < perm.size(); ++k) perm[k] = k;
    std::shuffle(perm.begin(), perm.end(), std::mt19937_64(99));
    reordered.particles.reorder(perm);
    reordered.beams.renumber_ends(perm);
    const Outcome r = run(reordered, kind, 1);

    // Every beam rebuilt with its ends swapped, at rest in the same configuration, same thresholds.
    Scene swapped = scene;
    swapped.beams = BeamStore{};
    for (std::size_t b = 0; b < scene.beams.size(); ++b)
      swapped.beams.add_beam_at_rest(scene.particles, scene.beams.end_j[b], scene.beams.end_i[b],
                                     scene.beams.strain_threshold[b], scene.beams.rotation_threshold_rad[b]);
    const Outcome s = run(swapped, kind, 1);

    const Deviation dr = compare_by_id(base, r), ds = compare_by_id(base, s);
    std::printf("[Determinism %s] reordered: max |dx| %.3e m, |dv| %.3e m/s, |dq| %.3e rad, |dw| %.3e rad/s; "
                "ends swapped: %.3e, %.3e, %.3e, %.3e; breaks %zu / %zu / %zu\n",
                to_string(kind).data(), dr.x, dr.v, dr.q, dr.w, ds.x, ds.v, ds.q, ds.w, base.breaks.size(),
                r.breaks.size(), s.breaks.size());
    for (const Deviation& d : {dr, ds}) {
      EXPECT_LT(d.x, kRoundingTol * kD1_m);
      EXPECT_LT(d.v, kRoundingTol * kImpactSpeed);
      EXPECT_LT(d.q, kRoundingTol);
      EXPECT_LT(d.w, kRoundingTol * kImpactSpeed / kD1_m);
    }
    // Permuting storage must actually change the arithmetic somewhere (else "to rounding" is untested).
    EXPECT_GT(dr.v + ds.v, 0.0);
    expect_same_breaks(base, r, "reordered");
    expect_same_breaks(base, s, "ends swapped");
  }
}

// The force field keeps which beams are intact (its batches walk only those) and re-sorts them as
// beams break. Restoring an earlier state, in which beams broken since are intact again, must
// bring them back into the batches: the restored run repeats the first continuation bit for bit.
TEST(DeterminismImpact, RestoringAnEarlierStateRepeatsItsSteps) {
  Scene scene = make_scene(1234);
  for (double& t : scene.beams.strain_threshold) t *= 0.1;  // weaker beams: breaks go on all run
  for (double& t : scene.beams.rotation_threshold_rad) t *= 0.1;
  const SimulationConfig cfg = config_for(scene, IntegratorKind::velocity_verlet);
  Simulation sim(scene.particles, scene.beams, scene.model, cfg);
  sim.run(kSteps / 2);
  const SimulationState half = sim.capture();
  const std::size_t broken_at_half = half.breaks.size();
  sim.run(kSteps / 2);
  const Outcome first{sim.particles(), sim.beams(), sim.break_events(), cfg.dt_s, 0.0, 0, 1};
  // Not vacuous: enough beams broke after the capture for the field to re-sort its lists.
  ASSERT_GT(first.breaks.size() - broken_at_half, scene.beams.size() / ForceField::kResortFraction)
      << "too few breaks in the second half to re-sort the beam lists (" << broken_at_half << " before)";
  sim.restore(half);
  sim.run(kSteps / 2);
  const Outcome again{sim.particles(), sim.beams(), sim.break_events(), cfg.dt_s, 0.0, 0, 1};
  expect_bit_identical(first, again, "restored in the same simulation");
}
