// The vectorised beam law (beam_lanes.hpp) against the scalar one: the force field evaluates beams
// kBeamBatch at a time through SIMD lanes, chosen per CPU (AVX2 or the SSE2 baseline). The claim
// is bit-identity (same correctly rounded operations in the same order), so these tests compare
// bits, not tolerances.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "fragsim/engine/beam_lanes.hpp"
#include "fragsim/engine/beams.hpp"
#include "fragsim/engine/forces.hpp"
#include "fragsim/engine/lattice.hpp"
#include "support/study_constants.hpp"

using namespace fragsim;

namespace {

constexpr double kD = test::kBeamDiameter_m, kL = test::kBeamLength_m;  // the study's beam (SPEC §3)

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(const Vec3& a, const Vec3& b) {
  return same_bits(a.x(), b.x()) && same_bits(a.y(), b.y()) && same_bits(a.z(), b.z());
}

Quat random_rotation(std::mt19937_64& rng, double max_angle) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return quat_from_rotation_vector(max_angle * Vec3(u(rng), u(rng), u(rng)));
}

/// One beam in the force field's terms: end positions, end orientations and rest frames. The end
/// frames are the chord frame turned by up to `angle` rad: strains of a few %, rotations that
/// cross the (P5) limits for the thresholds used below.
struct LaneBeam {
  Vec3 xi, xj;
  Quat oi, oj, ri, rj;
  double l0;
};

LaneBeam random_beam(std::mt19937_64& rng, double angle) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  LaneBeam b;
  b.l0 = kL * (1.0 + 0.2 * u(rng));
  b.xi = kL * Vec3(u(rng), u(rng), u(rng));
  const Vec3 n = Vec3(u(rng), u(rng), u(rng)).normalized();
  b.xj = b.xi + b.l0 * (1.0 + 0.03 * u(rng)) * n;
  const Quat chord = Quat::FromTwoVectors(Vec3::UnitX(), n);
  b.oi = random_rotation(rng, 3.0);
  b.oj = random_rotation(rng, 3.0);
  // Rest frames such that oi * ri is the chord frame turned by a small rotation.
  b.ri = b.oi.conjugate() * (random_rotation(rng, angle) * chord);
  b.rj = b.oj.conjugate() * (random_rotation(rng, angle) * chord);
  return b;
}

void put(const LaneBeam& b, BeamBatch& batch, int l) {
  for (int d = 0; d < 3; ++d) {
    batch.xi[d][l] = b.xi[d];
    batch.xj[d][l] = b.xj[d];
  }
  put_quat(b.oi, batch.orientation_i, l);
  put_quat(b.oj, batch.orientation_j, l);
  put_quat(b.ri, batch.rest_frame_i, l);
  put_quat(b.rj, batch.rest_frame_j, l);
  batch.rest_length[l] = b.l0;
}

Vec3 lane_vec(const double (&a)[3][kBeamBatch], int l) { return {a[0][l], a[1][l], a[2][l]}; }

// The instruction set the law runs on is picked when the program loads; these two compile the same
// inline lanes for each ISA explicitly, so that both are checked on a CPU that has AVX2.
__attribute__((target("avx2"))) void lanes_avx2(const BeamConstants& c, BeamLanes<kBeamBatch>& L) {
  evaluate_lanes<kBeamBatch>(c, L);
}
__attribute__((noinline)) void lanes_baseline(const BeamConstants& c, BeamLanes<kBeamBatch>& L) {
  evaluate_lanes<kBeamBatch>(c, L);
}

}  // namespace

TEST(BeamLanes, BatchMatchesScalarLawBitwise) {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int broken = 0;
  for (const auto variant : {BendingVariant::euler_bernoulli, BendingVariant::study_literal, BendingVariant::printed})
   for (const bool compression : {false, true}) {
    const BeamLaw law{6e9, 5e9, BeamSection{kD}, variant, compression};
    for (int round = 0; round < 200; ++round) {
      BeamBatch batch;
      LaneBeam beams[kBeamBatch];
      double eps_th[kBeamBatch], theta_th[kBeamBatch];
      for (int l = 0; l < kBeamBatch; ++l) {
        put(beams[l] = random_beam(rng, 0.2), batch, l);
        batch.strain_threshold[l] = eps_th[l] = 0.005 + 0.05 * u(rng);
        batch.rotation_threshold_rad[l] = theta_th[l] = 0.02 + 0.4 * u(rng);
      }
      const BeamConstants constants = law.constants();
      evaluate_batch(constants, batch);
      for (int l = 0; l < kBeamBatch; ++l) {
        const LaneBeam& b = beams[l];
        const Quat fi = end_frame(b.oi, b.ri), fj = end_frame(b.oj, b.rj);
        const auto r = law.evaluate(b.xi, b.xj, fi, fj, b.l0);
        const bool breaks = law.evaluate_step(b.xi, b.xj, fi, fj, b.l0, eps_th[l], theta_th[l]).breaks;
        ASSERT_EQ(lane_breaks(batch, l, constants), breaks) << "lane " << l;
        broken += breaks;
        ASSERT_TRUE(same_bits(r.load.force_on_j_N, lane_vec(batch.force_on_j, l))) << "lane " << l;
        ASSERT_TRUE(same_bits(r.load.torque_on_i_N_m, lane_vec(batch.torque_i, l)));
        ASSERT_TRUE(same_bits(r.load.torque_on_j_N_m, lane_vec(batch.torque_j, l)));
        ASSERT_TRUE(same_bits(r.deformation.strain, batch.strain[l]));
        ASSERT_TRUE(same_bits(r.deformation.twist_rad, batch.phi[l]));
        ASSERT_TRUE(same_bits(r.nonconservative_force_on_j_N, lane_vec(batch.nonconservative_force_on_j, l)));
      }
    }
  }
  EXPECT_GT(broken, 600);  // both sides of (P5) were compared, for 6 laws
  EXPECT_LT(broken, 18000);
}

TEST(BeamLanes, Avx2AndBaselineGiveTheSameBits) {
  if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "this CPU has no AVX2";
  std::mt19937_64 rng(7);
  const BeamConstants c = BeamLaw{6e9, 6e9, BeamSection{kD}}.constants();
  for (int round = 0; round < 500; ++round) {
    BeamBatch in;
    for (int l = 0; l < kBeamBatch; ++l) {
      const LaneBeam b = random_beam(rng, 0.3);
      put(b, in, l);
      put_quat(end_frame(b.oi, b.ri), in.frame_i, l);
      put_quat(end_frame(b.oj, b.rj), in.frame_j, l);
    }
    BeamLanes<kBeamBatch> a = in, s = in;
    lanes_avx2(c, a);
    lanes_baseline(c, s);
    ASSERT_EQ(std::memcmp(&a, &s, sizeof a), 0) << "round " << round;
  }
}

TEST(BeamLanes, StepVerdictIsTheBreakingRule) {
  // evaluate_step decides (P5) from bounds where they suffice, from the end angles otherwise:
  // the decision must equal breaking_measure >= 1 on the exact angles, on both sides of the limit.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const BeamLaw law{6e9, 6e9, BeamSection{kD}};
  int broken = 0, intact = 0;
  for (int round = 0; round < 20000; ++round) {
    const LaneBeam b = random_beam(rng, 0.3);
    const Quat fi = end_frame(b.oi, b.ri), fj = end_frame(b.oj, b.rj);
    const double eps_th = 0.005 + 0.05 * u(rng), theta_th = 0.02 + 0.4 * u(rng);
    const auto full = law.evaluate(b.xi, b.xj, fi, fj, b.l0);
    const bool expected = breaking_measure(full.deformation, eps_th, theta_th) >= 1.0;
    ASSERT_EQ(law.evaluate_step(b.xi, b.xj, fi, fj, b.l0, eps_th, theta_th).breaks, expected)
        << "round " << round;
    (expected ? broken : intact) += 1;
  }
  EXPECT_GT(broken, 1000);
  EXPECT_GT(intact, 1000);
}

TEST(BeamLanes, ForceFieldSumsTheScalarLawBitwise) {
  // A jittered FCC block whose beam count is not a multiple of the batch, a few beams broken: the
  // field's forces and torques equal the scalar law summed per sphere in ascending beam order.
  BondedSpecimen s = fcc_block(3, 3, 2, kD, 0.5 * kD, 3000.0);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    s.particles.position_m[i] += 0.02 * kD * Vec3(u(rng), u(rng), u(rng));
    s.particles.orientation[i] = random_rotation(rng, 0.05);
  }
  std::vector<std::size_t> kept(s.beams.size() - 3);  // a partial last batch
  for (std::size_t k = 0; k < kept.size(); ++k) kept[k] = k;
  s.beams.select(kept);
  for (std::size_t k = 0; k < s.beams.size(); k += 7) s.beams.intact[k] = 0;
  ASSERT_NE(s.beams.size() % kBeamBatch, 0u);
  const BeamLaw law{6e9, 6e9, BeamSection{kD}};
  ForceModel model;
  model.beams = law;
  model.breaking = false;
  ForceField field(model, s.particles, s.beams, 0.05e-3);
  field.update_neighbors(s.particles);
  field.compute(s.particles, s.beams, 0.0, nullptr);

  const auto& p = s.particles;
  for (std::size_t i = 0; i < p.size(); ++i) {
    Vec3 f = Vec3::Zero(), t = Vec3::Zero();
    for (std::size_t k = 0; k < s.beams.size(); ++k) {
      const auto bi = static_cast<std::size_t>(s.beams.end_i[k]), bj = static_cast<std::size_t>(s.beams.end_j[k]);
      if (!s.beams.intact[k] || (bi != i && bj != i)) continue;
      const auto r = law.evaluate(p.position_m[bi], p.position_m[bj], end_frame(p.orientation[bi], s.beams.rest_frame_i[k]),
                                  end_frame(p.orientation[bj], s.beams.rest_frame_j[k]), s.beams.rest_length_m[k]);
      if (bi == i) {
        f -= r.load.force_on_j_N;
        t += r.load.torque_on_i_N_m;
      } else {
        f += r.load.force_on_j_N;
        t += r.load.torque_on_j_N_m;
      }
    }
    ASSERT_TRUE(same_bits(f, p.force_N[i])) << "sphere " << i;
    ASSERT_TRUE(same_bits(t, p.torque_N_m[i])) << "sphere " << i;
  }
}

TEST(BeamLanes, BondedHertzIsEvaluatedOncePerPairForBothEnds) {
  // Hertz between bonded spheres (contacts_between_bonded) runs in the beam phase, once per pair;
  // broken pairs go through the contact loop. Whatever the path, the field must equal the beam
  // law plus every overlapping pair's sphere_contact applied to both ends, up to the rounding of
  // summing the same terms in another order.
  BondedSpecimen s = fcc_block(3, 3, 2, kD, 0.51 * kD, 3000.0);  // bonded neighbours overlap
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto& p = s.particles;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.position_m[i] += 0.01 * kD * Vec3(u(rng), u(rng), u(rng));
    p.orientation[i] = random_rotation(rng, 0.05);
    p.velocity_m_s[i] = Vec3(u(rng), u(rng), u(rng));
    p.angular_velocity_rad_s[i] = 2e3 * Vec3(u(rng), u(rng), u(rng));
  }
  for (std::size_t k = 0; k < s.beams.size(); k += 5) s.beams.intact[k] = 0;
  const ParticleStore initial = p;
  for (const DampingLaw law_kind : {DampingLaw::tsuji, DampingLaw::viscous}) {
    p = initial;
    const BeamLaw beam_law{6e9, 6e9, BeamSection{kD}};
    HertzContactLaw hertz;
    hertz.effective_modulus_Pa = 6e9;
    hertz.damping_law = law_kind;
    // Damping that matters in both readings: gamma 0.3 (Tsuji) or 1e5 1/s (viscous, x m_eff v).
    hertz.damping_normal = hertz.damping_tangential = law_kind == DampingLaw::tsuji ? 0.3 : 1e5;
    hertz.friction_coefficient = 0.5;
    ForceModel beams_only;
    beams_only.beams = beam_law;
    beams_only.breaking = false;
    ForceModel with_contacts = beams_only;
    with_contacts.contacts = hertz;
    with_contacts.contacts_between_bonded = true;

    ForceField reference_field(beams_only, p, s.beams, 0.05e-3);
    reference_field.update_neighbors(p);
    reference_field.compute(p, s.beams, 0.0, nullptr);
    std::vector<Vec3> f_ref = p.force_N, t_ref = p.torque_N_m;
    // Rounding bound of a reordered sum: (number of terms) x eps x (sum of the terms' sizes), the
    // terms being each intact beam's loads on the sphere and each contact's.
    std::vector<double> f_scale(p.size(), 0.0), t_scale(p.size(), 0.0);
    std::vector<int> terms(p.size(), 0);
    for (std::size_t k = 0; k < s.beams.size(); ++k) {
      if (!s.beams.intact[k]) continue;
      const auto bi = static_cast<std::size_t>(s.beams.end_i[k]), bj = static_cast<std::size_t>(s.beams.end_j[k]);
      const auto r = beam_law.evaluate(p.position_m[bi], p.position_m[bj],
                                       end_frame(p.orientation[bi], s.beams.rest_frame_i[k]),
                                       end_frame(p.orientation[bj], s.beams.rest_frame_j[k]), s.beams.rest_length_m[k]);
      for (std::size_t e : {bi, bj}) {
        f_scale[e] += r.load.force_on_j_N.norm();
        ++terms[e];
      }
      t_scale[bi] += r.load.torque_on_i_N_m.norm();
      t_scale[bj] += r.load.torque_on_j_N_m.norm();
    }
    double power = 0.0, power_scale = 0.0, energy = 0.0;
    std::size_t overlapping = 0, bonded_overlapping = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      for (std::size_t j = i + 1; j < p.size(); ++j) {
        const Vec3 r = p.position_m[j] - p.position_m[i];
        const double reach = p.radius_m[i] + p.radius_m[j];
        if (r.squaredNorm() >= reach * reach) continue;
        const double dist = r.norm();
        const ContactBody bi{p.position_m[i], p.velocity_m_s[i], p.angular_velocity_rad_s[i], p.radius_m[i], p.mass_kg[i]};
        const ContactBody bj{p.position_m[j], p.velocity_m_s[j], p.angular_velocity_rad_s[j], p.radius_m[j], p.mass_kg[j]};
        const ContactLoad c = sphere_contact(hertz, bi, bj, r / dist, reach - dist);
        f_ref[i] += c.force_on_i_N;
        f_ref[j] -= c.force_on_i_N;
        t_ref[i] += c.torque_on_i_N_m;
        t_ref[j] += c.torque_on_j_N_m;
        for (std::size_t e : {i, j}) {
          f_scale[e] += c.force_on_i_N.norm();
          ++terms[e];
        }
        t_scale[i] += c.torque_on_i_N_m.norm();
        t_scale[j] += c.torque_on_j_N_m.norm();
        power += c.dissipated_power_W;
        power_scale += std::abs(c.dissipated_power_W);
        energy += hertz.elastic_energy(1.0 / (1.0 / p.radius_m[i] + 1.0 / p.radius_m[j]), reach - dist);
        ++overlapping;
        for (std::size_t k = 0; k < s.beams.size(); ++k)
          if (s.beams.intact[k] && static_cast<std::size_t>(s.beams.end_i[k]) == i &&
              static_cast<std::size_t>(s.beams.end_j[k]) == j)
            ++bonded_overlapping;
      }
    ASSERT_GT(bonded_overlapping, 50u);
    ASSERT_GT(overlapping - bonded_overlapping, 5u) << "broken pairs must be in contact too";

    ForceField field(with_contacts, p, s.beams, 0.05e-3);
    field.update_neighbors(p);
    field.compute(p, s.beams, 0.0, nullptr);
    const double eps = std::numeric_limits<double>::epsilon();
    for (std::size_t i = 0; i < p.size(); ++i) {
      EXPECT_LE((p.force_N[i] - f_ref[i]).norm(), terms[i] * eps * f_scale[i]) << "sphere " << i;
      EXPECT_LE((p.torque_N_m[i] - t_ref[i]).norm(), terms[i] * eps * t_scale[i]) << "sphere " << i;
    }
    EXPECT_EQ(field.contact_count(), overlapping);
    EXPECT_LE(std::abs(field.dissipated_power_W() - power), 2.0 * overlapping * eps * power_scale);
    EXPECT_GT(power, 0.0);
    EXPECT_LE(std::abs(field.elastic_energy(p, s.beams).contacts_J - energy), overlapping * eps * energy);
  }
}
