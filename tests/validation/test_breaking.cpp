// The breaking rule (P5), checked every step in ForceField::compute (SPEC §1.3):
//   (max(eps, 0)/eps_th)^2 + max(theta_i, theta_j)/theta_th >= 1,   cos theta_k = e_x^k . e_x.
// One beam between two spheres. Both ends are Mobility::driven: they move with their prescribed
// velocity and the integrators never touch a driven sphere's orientation (VelocityVerlet::pre_force
// and GearPC6::pre_force rotate free spheres only), so an end rotation is imposed cleanly by setting
// the driven sphere's orientation before each step: the deformation at every evaluation is then
// known exactly (eps = v t / L, theta = w t), independent of the beam's stiffness and of the
// integrator. The P5 value is recomputed in the test from the recorded strain and angle with its own
// formula, not only with fragsim::breaking_measure.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>

#include "fragsim/engine/beams.hpp"
#include "fragsim/engine/forces.hpp"
#include "fragsim/engine/lattice.hpp"
#include "fragsim/engine/simulation.hpp"
#include "support/study_constants.hpp"
#include "support/study_models.hpp"

using namespace fragsim;
using namespace fragsim::test;  // the study's constants (support/study_constants.hpp)

namespace {

// The study's beams, spheres and threshold scales (SPEC §3): support/study_constants.hpp. The
// thresholds here are eps0 and theta0 themselves (kStrainScale, kRotationScale_rad).
constexpr double kSpacing = 0.5e-3;  // lattice spacing (m): spheres of D1 that touch

ForceModel breakable_beams() { return study_beam_model(true); }

/// (P5) written out independently of the engine.
double p5(double strain, double angle) {
  const double s = strain > 0.0 ? strain / kStrainScale : 0.0;
  return s * s + angle / kRotationScale_rad;
}

/// A pair along x joined by one beam with thresholds (kStrainScale, kRotationScale_rad).
BondedSpecimen pair(Mobility end_j) {
  BondedSpecimen s = straight_chain(2, kSpacing, kR1_m, kDensity_kg_m3, kStrainScale, kRotationScale_rad);
  s.particles.mobility[0] = Mobility::driven;
  s.particles.mobility[1] = end_j;
  return s;
}

double half_critical_step(const BondedSpecimen& s, IntegratorKind kind) {
  SimulationConfig probe;
  probe.integrator = kind;
  probe.dt_s = 1e-15;
  const Simulation sim(s.particles, s.beams, breakable_beams(), probe);
  return 0.5 * sim.time_step().dt_critical_s;
}

/// Loads both ends with a constant pull rate along the chord (strain rate `eps_rate`) and a constant
/// end rotation rate `theta_rate` of sphere j about z, until the beam breaks (or `max_steps`).
struct LoadResult {
  std::optional<BreakEvent> event;
  long break_step = -1;
  double dt = 0.0;
  BeamDeformation last_intact{};  ///< deformation at the last evaluation with the beam intact
  double measure_last_intact = 0.0;
  double engine_measure_last_intact = 0.0;
  double final_strain = 0.0, final_angle = 0.0;
  std::size_t events = 0;
  std::uint8_t intact = 1;
};
LoadResult load_until_break(IntegratorKind kind, double eps_per_step, double theta_per_step,
                            long max_steps, const Vec3& rotation_axis = Vec3::UnitZ()) {
  BondedSpecimen s = pair(Mobility::driven);
  LoadResult out;
  out.dt = half_critical_step(s, kind);
  s.particles.velocity_m_s[1] = Vec3(eps_per_step * kSpacing / out.dt, 0.0, 0.0);
  SimulationConfig cfg;
  cfg.integrator = kind;
  cfg.dt_s = out.dt;
  Simulation sim(s.particles, s.beams, breakable_beams(), cfg);
  sim.evaluate_forces();  // the t = 0 evaluation, at rest
  const BeamLaw law = study_beam();
  auto deformation = [&] {
    const auto& p = sim.particles();
    const auto& b = sim.beams();
    return law
        .evaluate(p.position_m[0], p.position_m[1], p.orientation[0] * b.rest_frame_i[0],
                  p.orientation[1] * b.rest_frame_j[0], b.rest_length_m[0])
        .deformation;
  };
  for (long n = 1; n <= max_steps; ++n) {
    // Orientation of the driven end at the coming evaluation (t_n = n dt).
    sim.mutable_particles().orientation[1] = quat_from_rotation_vector((n * theta_per_step) * rotation_axis);
    sim.particles_changed();
    sim.step();
    if (!sim.break_events().empty()) {
      out.event = sim.break_events().front();
      out.break_step = n;
      break;
    }
    out.last_intact = deformation();
    out.measure_last_intact = p5(out.last_intact.strain, std::max(out.last_intact.angle_i_rad, out.last_intact.angle_j_rad));
    out.engine_measure_last_intact = breaking_measure(out.last_intact, kStrainScale, kRotationScale_rad);
  }
  const BeamDeformation d = deformation();
  out.final_strain = d.strain;
  out.final_angle = std::max(d.angle_i_rad, d.angle_j_rad);
  out.events = sim.break_events().size();
  out.intact = sim.beams().intact[0];
  return out;
}

// Slightly irrational step counts so that no break lands on an exact multiple of the increment.
constexpr double kStepsToThreshold = 997.3;

}  // namespace

TEST(BreakingRule, PureTensionBreaksAtStrainThreshold) {
  for (IntegratorKind kind : {IntegratorKind::velocity_verlet, IntegratorKind::gear_pc6}) {
    const double d_eps = kStrainScale / kStepsToThreshold;
    const LoadResult r = load_until_break(kind, d_eps, 0.0, 2000);
    ASSERT_TRUE(r.event.has_value()) << to_string(kind);
    std::printf("[Breaking tension %s] break at step %ld, strain %.8f (eps_th %.8f, increment %.3e), "
                "last intact strain %.8f, mode %s, released %.4e J\n",
                to_string(kind).data(), r.break_step, r.event->strain, kStrainScale, d_eps, r.last_intact.strain,
                r.event->mode == BreakMode::stretching ? "stretching" : "bending", r.event->released_energy_J);
    // Within one step's strain increment (rounding of x ~ L: 1e-13 of the increment, allowed 1e-9).
    EXPECT_GE(r.event->strain, kStrainScale);
    EXPECT_LT(r.event->strain, kStrainScale + d_eps * (1.0 + 1e-9));
    EXPECT_LT(r.last_intact.strain, kStrainScale);
    EXPECT_EQ(r.break_step, static_cast<long>(std::ceil(kStepsToThreshold)));
    EXPECT_LT(r.event->angle_rad, 1e-12);
    EXPECT_EQ(r.event->mode, BreakMode::stretching);
    EXPECT_NEAR(r.event->time_s, r.break_step * r.dt, 1e-9 * r.break_step * r.dt);
    EXPECT_EQ(r.event->beam, 0);
    // Released energy = EA/(2L) (eps L)^2 (P2), the axial energy at the breaking evaluation.
    const double ea = kBeamYoungsModulus_Pa * BeamSection{kBeamDiameter_m}.area_m2();
    EXPECT_NEAR(r.event->released_energy_J, 0.5 * ea / kSpacing * std::pow(r.event->strain * kSpacing, 2),
                1e-9 * r.event->released_energy_J);
    EXPECT_EQ(r.intact, 0);
  }
}

TEST(BreakingRule, PureEndRotationBreaksAtAngleThreshold) {
  const double d_theta = kRotationScale_rad / kStepsToThreshold;
  const LoadResult r = load_until_break(IntegratorKind::velocity_verlet, 0.0, d_theta, 2000);
  ASSERT_TRUE(r.event.has_value());
  std::printf("[Breaking rotation] break at step %ld, angle %.10f rad (theta_th %.10f, increment %.3e), "
              "last intact %.10f, strain %.3e, mode %s\n",
              r.break_step, r.event->angle_rad, kRotationScale_rad, d_theta,
              std::max(r.last_intact.angle_i_rad, r.last_intact.angle_j_rad), r.event->strain,
              r.event->mode == BreakMode::stretching ? "stretching" : "bending");
  // The recorded angle is atan2(|n x a_j|, n . a_j) of the imposed rotation n d_theta (rounding 1e-16).
  EXPECT_GE(r.event->angle_rad, kRotationScale_rad);
  EXPECT_LT(r.event->angle_rad, kRotationScale_rad + d_theta * (1.0 + 1e-9));
  EXPECT_LT(std::max(r.last_intact.angle_i_rad, r.last_intact.angle_j_rad), kRotationScale_rad);
  EXPECT_EQ(r.break_step, static_cast<long>(std::ceil(kStepsToThreshold)));
  EXPECT_EQ(r.event->strain, 0.0);  // driven ends at rest: the chord length never changes
  EXPECT_EQ(r.event->mode, BreakMode::bending);
}

// Combined load on the (P5) boundary: pull and rotate at rates chosen so that at the crossing time
// the two terms are (share, 1 - share); the breaking evaluation and the last intact one bracket 1,
// and the measure grows by at most one step's increment in between.
TEST(BreakingRule, CombinedLoadBreaksOnP5Boundary) {
  for (double share : {0.7, 0.2}) {
    // (eps(t*)/eps_th)^2 = share and theta(t*)/theta_th = 1 - share at t* = kStepsToThreshold dt.
    const double d_eps = std::sqrt(share) * kStrainScale / kStepsToThreshold;
    const double d_theta = (1.0 - share) * kRotationScale_rad / kStepsToThreshold;
    const LoadResult r = load_until_break(IntegratorKind::velocity_verlet, d_eps, d_theta, 2000);
    ASSERT_TRUE(r.event.has_value()) << share;
    const double at_break = p5(r.event->strain, r.event->angle_rad);
    BeamDeformation ev{r.event->strain, 0.0, r.event->angle_rad, 0.0};
    // Largest increase of f(t) = (t/t*)^2 share + (t/t*)(1 - share) over one step near t*.
    const double df = (2.0 * share + (1.0 - share)) / kStepsToThreshold * 1.01;
    std::printf("[Breaking combined %.1f/%.1f] break at step %ld: strain %.6f, angle %.6f rad, P5 = %.6f "
                "(engine %.6f); last intact P5 = %.6f (engine %.6f); mode %s\n",
                share, 1.0 - share, r.break_step, r.event->strain, r.event->angle_rad, at_break,
                breaking_measure(ev, kStrainScale, kRotationScale_rad), r.measure_last_intact, r.engine_measure_last_intact,
                r.event->mode == BreakMode::stretching ? "stretching" : "bending");
    EXPECT_GE(at_break, 1.0);
    EXPECT_LT(r.measure_last_intact, 1.0);
    EXPECT_LT(at_break - r.measure_last_intact, df);
    EXPECT_EQ(r.break_step, static_cast<long>(std::ceil(kStepsToThreshold)));
    EXPECT_NEAR(breaking_measure(ev, kStrainScale, kRotationScale_rad), at_break, 1e-12);
    // Dominant mode: the larger of the two terms at the break.
    EXPECT_EQ(r.event->mode, share > 0.5 ? BreakMode::stretching : BreakMode::bending) << share;
  }
}

// Compression does not count in (P5): squeezed to eps = -5 eps_th (the first term would be 25), the
// beam stays intact; with an end rotation of 0.5 theta_th on top it still does (P5 = 0.5).
TEST(BreakingRule, CompressionDoesNotBreak) {
  for (double theta_final : {0.0, 0.5 * kRotationScale_rad}) {
    const long steps = 1000;
    const LoadResult r = load_until_break(IntegratorKind::velocity_verlet, -5.0 * kStrainScale / steps,
                                          theta_final / steps, steps);
    std::printf("[Breaking compression] after %ld steps: strain %.5f (%.1f eps_th), angle %.5f rad, "
                "intact %d, events %zu, last P5 %.4f\n",
                steps, r.final_strain, r.final_strain / kStrainScale, r.final_angle, r.intact, r.events,
                r.engine_measure_last_intact);
    EXPECT_FALSE(r.event.has_value());
    EXPECT_EQ(r.intact, 1);
    EXPECT_LT(r.final_strain, -4.99 * kStrainScale);
    EXPECT_NEAR(r.engine_measure_last_intact, theta_final / kRotationScale_rad, 1e-9);
  }
}

// (P5) measures the tilt of the end's axis against the chord (cos theta = e_x^k . e_x): a twist about
// the chord leaves e_x^k on e_x, so even 10 theta_th of twist does not break the beam (SPEC §1.3;
// torsion (P4) loads it but is not a breaking criterion).
TEST(BreakingRule, TwistAboutChordIsNotABreakingAngle) {
  const long steps = 1000;
  const LoadResult r = load_until_break(IntegratorKind::velocity_verlet, 0.0, 10.0 * kRotationScale_rad / steps, steps,
                                        Vec3::UnitX());
  std::printf("[Breaking twist] twist 10 theta_th: intact %d, angle %.3e rad\n", r.intact, r.final_angle);
  EXPECT_FALSE(r.event.has_value());
  EXPECT_LT(r.final_angle, 1e-12);
}

// After breaking, a beam transmits nothing: the free end feels zero force and torque (exactly), keeps
// its velocity and flies freely, whatever the ends do afterwards (here sphere 0 is driven back
// through the rest distance into compression). Verlet keeps v bit-identical with zero force; Gear's
// history relaxes to the force-free motion within a few steps.
TEST(BreakingRule, BrokenBeamTransmitsNothing) {
  for (IntegratorKind kind : {IntegratorKind::velocity_verlet, IntegratorKind::gear_pc6}) {
    BondedSpecimen s = pair(Mobility::free);
    s.beams.strain_threshold[0] = 0.002;  // breaks after a short pull
    const double dt = 0.1 * half_critical_step(s, kind);  // resolve the pull (~20 steps to break)
    // Sphere 0 moves away along -x at 5 m/s; the free sphere follows with a strain oscillation of
    // amplitude v/(w L) = 5/(3.5e6 * 5e-4) = 2.9e-3 > 0.002: the beam breaks within a quarter period.
    const double v_pull = 5.0;
    s.particles.velocity_m_s[0] = Vec3(-v_pull, 0.0, 0.0);
    s.particles.angular_velocity_rad_s[1] = Vec3(0.0, 0.0, 0.0);
    SimulationConfig cfg;
    cfg.integrator = kind;
    cfg.dt_s = dt;
    Simulation sim(s.particles, s.beams, breakable_beams(), cfg);
    long n = 0;
    while (sim.break_events().empty() && n < 200000) {
      sim.step();
      ++n;
    }
    ASSERT_EQ(sim.break_events().size(), 1u) << to_string(kind);
    const Vec3 v_after = sim.particles().velocity_m_s[1];
    const Vec3 w_after = sim.particles().angular_velocity_rad_s[1];
    // Drive sphere 0 back towards sphere 1 so that in 400 steps it closes twice the gap: the ends
    // end up as far inside the rest distance as they were outside it.
    const long after = 400;
    const double open = (sim.particles().position_m[1] - sim.particles().position_m[0]).norm() - kSpacing;
    const double approach = 2.0 * open / (after * dt);
    sim.mutable_particles().velocity_m_s[0] = Vec3(v_after.x() + approach, 0.0, 0.0);
    sim.particles_changed();
    double max_force = 0.0, max_torque = 0.0;
    Vec3 v_prev = v_after;
    double late_dv = 0.0;
    for (long k = 1; k <= after; ++k) {
      sim.step();
      max_force = std::max(max_force, sim.particles().force_N[1].norm());
      max_torque = std::max(max_torque, sim.particles().torque_N_m[1].norm());
      if (k > after / 2) late_dv = std::max(late_dv, (sim.particles().velocity_m_s[1] - v_prev).norm());
      v_prev = sim.particles().velocity_m_s[1];
    }
    const double gap = (sim.particles().position_m[1] - sim.particles().position_m[0]).norm() / kSpacing - 1.0;
    std::printf("[Breaking broken %s] broke at step %ld (strain %.5f); %ld steps later: relative gap %.4f, "
                "max |F| %.3e N, max |tau| %.3e N m, |v - v_break| %.3e m/s, late |dv| per step %.3e, "
                "beam energy %.3e J, events %zu\n",
                to_string(kind).data(), n, sim.break_events().front().strain, after, gap, max_force,
                max_torque, (sim.particles().velocity_m_s[1] - v_after).norm(), late_dv,
                sim.elastic_energy().beams_J, sim.break_events().size());
    EXPECT_LT(gap, 0.0);  // the ends were pushed into (what would be) compression
    EXPECT_EQ(max_force, 0.0);
    EXPECT_EQ(max_torque, 0.0);
    EXPECT_EQ(sim.elastic_energy().beams_J, 0.0);
    EXPECT_EQ(sim.beams().count_intact(), 0u);
    EXPECT_EQ(sim.break_events().size(), 1u);  // broken once, never again
    if (kind == IntegratorKind::velocity_verlet) {
      EXPECT_EQ(sim.particles().velocity_m_s[1], v_after);  // zero force: v unchanged to the bit
      EXPECT_EQ(sim.particles().angular_velocity_rad_s[1], w_after);
    } else {
      // The corrector pulls r2..r5 to zero geometrically; in the second half the velocity is steady
      // to 1e-9 of the break velocity.
      EXPECT_LT(late_dv, 1e-9 * v_after.norm());
    }
  }
}
