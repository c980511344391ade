// Validation of the rotational dynamics (SPEC §1.4; VALIDATION.md "Quaternions", "The 3D
// Euler–Bernoulli frame element"): a torque-free spinning sphere, and two spheres joined by one
// beam oscillating in torsion (P4) and in bending (P3) at the frequencies of the linearised
// two-sphere + one-beam system, with both integrators.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include <Eigen/Dense>

#include "fragsim/engine/beams.hpp"
#include "fragsim/engine/forces.hpp"
#include "fragsim/engine/integrators.hpp"
#include "fragsim/engine/lattice.hpp"
#include "fragsim/engine/particles.hpp"
#include "fragsim/engine/simulation.hpp"
#include "fragsim/engine/timestep.hpp"
#include "support/study_constants.hpp"

using namespace fragsim;
using namespace fragsim::test;  // the study's constants (support/study_constants.hpp)

namespace {

// The study's values (SPEC §3): support/study_constants.hpp.

const char* name(IntegratorKind k) { return k == IntegratorKind::velocity_verlet ? "verlet" : "gear_pc6"; }

class RotationIntegrator : public ::testing::TestWithParam<IntegratorKind> {};

// ---------------------------------------------------------------------------------------------
// Torque-free spin. For a sphere (isotropic inertia) w is constant and q(t) = exp(w t) q0 exactly
// (VALIDATION.md "Quaternions"). |w| = 1e6 rad/s, dt = 1e-8 s (the study's step), 20 000 steps:
// 200 rad, 32 turns; the angle error is measured against exp(w t) q0 at every step, so the angle
// cannot slip by a turn unseen. Tolerances:
//  * Verlet updates q <- exp(w dt) q, exact for constant w: the only error is round-off, a few ulp
//    per step, ~1e-16 x 2e4 steps ~ 1e-12 in the angle; bound 1e-10. w is untouched (no torque):
//    bound 1e-12 relative. |q| is renormalised every step: 1e-12.
//  * Gear PC6 integrates qddot = -|qdot|^2 q, i.e. q moves harmonically at w/2 with
//    (w/2) dt = 0.005. A fifth-order method has a global error C (w t/2) ((w/2) dt)^5 = C 3e-10;
//    the bound 1e-6 rad on the angle allows C up to ~3000, and 1e-8 on |w - w0|/|w0| (a conserved
//    quantity). Its order is checked directly as well: halving dt must cut the angle error at a
//    fixed time by at least 16 (2^4; 2^5 = 32 for order 5).
struct SpinErrors {
  double angle = 0.0, omega = 0.0, norm = 0.0, final_angle = 0.0;
  bool stayed_put = true;
};

SpinErrors run_spin(IntegratorKind kind, double dt, double t_end) {
  ParticleStore p;
  p.add_sphere(Vec3(0, 0, 0), kR1_m, kDensity_kg_m3);
  const Vec3 w0 = 1e6 * Vec3(1.0, -2.0, 3.0).normalized();
  p.angular_velocity_rad_s[0] = w0;
  const Quat q0 = quat_from_rotation_vector(Vec3(0.3, 0.1, -0.2));  // not the identity
  p.orientation[0] = q0;
  SimulationConfig cfg;
  cfg.integrator = kind;
  cfg.dt_s = dt;
  Simulation sim(std::move(p), BeamStore{}, ForceModel{}, cfg);
  SpinErrors e;
  const auto steps = static_cast<std::int64_t>(std::llround(t_end / dt));
  for (std::int64_t s = 1; s <= steps; ++s) {
    sim.step();
    const ParticleStore& q = sim.particles();
    const Quat exact = quat_from_rotation_vector(w0 * sim.time_s()) * q0;
    e.final_angle = Eigen::AngleAxisd(q.orientation[0] * exact.conjugate()).angle();
    e.final_angle = std::min(e.final_angle, 2.0 * std::numbers::pi - e.final_angle);
    e.angle = std::max(e.angle, e.final_angle);
    e.omega = std::max(e.omega, (q.angular_velocity_rad_s[0] - w0).norm() / w0.norm());
    e.norm = std::max(e.norm, std::abs(q.orientation[0].norm() - 1.0));
    if (!q.position_m[0].isZero()) e.stayed_put = false;
  }
  return e;
}

TEST_P(RotationIntegrator, TorqueFreeSphereKeepsSpinAndUnitQuaternion) {
  const bool verlet = GetParam() == IntegratorKind::velocity_verlet;
  const double dt = 1e-8, t_end = 2e-4;  // w t = 200 rad
  const SpinErrors e = run_spin(GetParam(), dt, t_end);
  std::printf("[spin %s] dt=%.0e s, w dt=0.01, %.0f steps, w t=200 rad (31.8 turns): max angle error "
              "%.3e rad, max |w-w0|/|w0| %.3e, max ||q|-1| %.3e\n",
              name(GetParam()), dt, t_end / dt, e.angle, e.omega, e.norm);
  EXPECT_TRUE(e.stayed_put) << "a torque-free, force-free sphere must not move";
  EXPECT_LT(e.angle, verlet ? 1e-10 : 1e-6) << "orientation vs exp(w t) q0";
  EXPECT_LT(e.omega, verlet ? 1e-12 : 1e-8) << "angular velocity of a torque-free sphere";
  EXPECT_LT(e.norm, 1e-12) << "unit quaternion";
  if (!verlet) {
    const SpinErrors half = run_spin(GetParam(), 0.5 * dt, t_end);
    const double ratio = e.final_angle / half.final_angle;
    std::printf("[spin %s] angle error at t=%.0e s: %.3e (dt) vs %.3e (dt/2), ratio %.2f "
                "(order %.2f); |w-w0|/|w0| %.3e vs %.3e\n",
                name(GetParam()), t_end, e.final_angle, half.final_angle, ratio, std::log2(ratio),
                e.omega, half.omega);
    EXPECT_GT(ratio, 16.0) << "Gear PC6 must be at least 4th order on a free spin";
  }
}

// ---------------------------------------------------------------------------------------------
// Two spheres, one beam: linearised normal modes.
//
// Torsion (P4): I_i phi_i'' = (GJ/L)(phi_j - phi_i), I_j phi_j'' = -(GJ/L)(phi_j - phi_i)
//   => omega_t^2 = (GJ/L)(1/I_i + 1/I_j).
// Bending in x–y (P3) on u = (v_i, theta_i, v_j, theta_j) with M = diag(m_i, I_i, m_j, I_j) and the
// frame-element K of VALIDATION.md:
//   K = (EI/L^3) [[12, 6L, -12, 6L], [6L, 4L^2, -6L, 2L^2], [-12, -6L, 12, -6L], [6L, 2L^2, -6L, 4L^2]]
// K u = omega^2 M u has two zero modes (translation, rigid rotation) and two elastic ones. For
// equal spheres they separate by the mirror symmetry about the mid-plane:
//   symmetric   (v_i = v_j = 0, theta_j = -theta_i): omega_s^2 = 2 EI/(L I)
//   antisymmetric (v_j = -v_i, theta_i = theta_j = m L v_i/(2I), zero angular momentum):
//                                                   omega_a^2 = 24 EI/(m L^3) + 6 EI/(L I).
// The x–z plane is the same with theta -> -theta_y (VALIDATION.md sign flip).
//
// Measurement: only one mode is excited (initial velocities along its eigenvector); the signal is
// the modal velocity eta'(t) = phi^T M u'(t) (for torsion the beam's twist from BeamLaw), whose zero
// crossings are interpolated linearly; the period is 2 (t_last - t_first)/(crossings - 1) over
// >= 10 periods.
// Error budget: dt = 0.05/omega_max (omega_max the engine's bound, the stiffest mode), so
// omega dt <= 0.05 in every mode. Verlet's frequency error is (omega dt)^2/24 <= 1.1e-4; Gear PC6's
// is far smaller (5th order), its slight damping does not move zero crossings. Linear interpolation
// of a crossing errs by O((omega dt)^3)/omega per crossing, ~1e-5 of a period, divided by the number
// of periods. Amplitudes are 1e-4 rad, so geometric nonlinearity shifts the frequency by ~1e-8.
// Tolerance 1e-3 (10x the budget; the task allows 1 %).
constexpr double kFrequencyTol = 1e-3;

struct Pair {
  BondedSpecimen s;
  BeamLaw law{kBeamYoungsModulus_Pa, kBeamShearModulus_Pa, BeamSection{kBeamDiameter_m}};
  double m_i, m_j, I_i, I_j, L;
};

Pair make_pair(double radius_j) {
  Pair pr;
  pr.s.particles.add_sphere(Vec3(0, 0, 0), kR1_m, kDensity_kg_m3);
  pr.s.particles.add_sphere(Vec3(kBeamLength_m, 0, 0), radius_j, kDensity_kg_m3);
  pr.s.beams.add_beam_at_rest(pr.s.particles, 0, 1, 1e9, 1e9);
  const ParticleStore& p = pr.s.particles;
  pr.m_i = p.mass_kg[0];
  pr.m_j = p.mass_kg[1];
  pr.I_i = p.inertia_kg_m2[0];
  pr.I_j = p.inertia_kg_m2[1];
  pr.L = kBeamLength_m;
  return pr;
}

Simulation make_simulation(Pair& pr, IntegratorKind kind) {
  ForceModel model;
  model.beams = pr.law;
  model.breaking = false;
  const FrequencyBound bound = estimate_max_frequency(pr.s.particles, pr.s.beams, model, 0.0, 1);
  SimulationConfig cfg;
  cfg.integrator = kind;
  cfg.dt_s = 0.05 / bound.omega_max_rad_s;
  return Simulation(pr.s.particles, pr.s.beams, model, cfg);
}

/// Period from the linearly interpolated zero crossings of a sampled signal.
struct Crossings {
  std::vector<double> times;
  double last_value = 0.0, last_time = 0.0;
  bool started = false;
  void add(double t, double value) {
    if (started && ((last_value < 0.0 && value >= 0.0) || (last_value > 0.0 && value <= 0.0)))
      times.push_back(last_time + (t - last_time) * last_value / (last_value - value));
    last_value = value;
    last_time = t;
    started = true;
  }
  [[nodiscard]] double period() const {
    return 2.0 * (times.back() - times.front()) / static_cast<double>(times.size() - 1);
  }
};

/// Runs for `periods` theoretical periods, sampling signal(sim) every step.
template <class Signal>
double measure_omega(Simulation& sim, double omega_theory, double periods, Signal signal) {
  Crossings c;
  const auto steps = static_cast<std::int64_t>(periods * 2.0 * std::numbers::pi / omega_theory /
                                               sim.config().dt_s);
  for (std::int64_t s = 0; s < steps; ++s) {
    sim.step();
    c.add(sim.time_s(), signal(sim));
  }
  EXPECT_GE(c.times.size(), static_cast<std::size_t>(2.0 * periods) - 2);
  return 2.0 * std::numbers::pi / c.period();
}

TEST_P(RotationIntegrator, TorsionOscillatesAtAnalyticFrequency) {
  for (double radius_j : {kR1_m, 0.95 * kR1_m}) {
    Pair pr = make_pair(radius_j);
    const double GJ = kBeamShearModulus_Pa * pr.law.section.polar_moment_m4();
    const double omega_t = std::sqrt(GJ / pr.L * (1.0 / pr.I_i + 1.0 / pr.I_j));  // (P4)
    // Twist amplitude 1e-4 rad with zero total angular momentum: I_i w_i + I_j w_j = 0.
    const double rate = 1e-4 * omega_t;  // relative twist rate w_j - w_i
    pr.s.particles.angular_velocity_rad_s[0] = Vec3(-rate * pr.I_j / (pr.I_i + pr.I_j), 0, 0);
    pr.s.particles.angular_velocity_rad_s[1] = Vec3(rate * pr.I_i / (pr.I_i + pr.I_j), 0, 0);
    Simulation sim = make_simulation(pr, GetParam());
    const BeamLaw law = pr.law;
    double max_bend = 0.0;
    const double omega = measure_omega(sim, omega_t, 12.0, [&](const Simulation& s) {
      const ParticleStore& p = s.particles();
      const BeamStore& b = s.beams();
      const auto r = law.evaluate(p.position_m[0], p.position_m[1], p.orientation[0] * b.rest_frame_i[0],
                                  p.orientation[1] * b.rest_frame_j[0], b.rest_length_m[0]);
      max_bend = std::max({max_bend, r.deformation.angle_i_rad, r.deformation.angle_j_rad});
      return r.deformation.twist_rad;
    });
    std::printf("[torsion %s R_j/R_i=%.2f] omega %.6e rad/s (theory %.6e, rel %+.2e), dt %.3e s, "
                "max bending angle %.1e rad\n",
                name(GetParam()), radius_j / kR1_m, omega, omega_t, omega / omega_t - 1.0,
                sim.config().dt_s, max_bend);
    EXPECT_NEAR(omega / omega_t, 1.0, kFrequencyTol);
    EXPECT_LT(max_bend, 1e-12) << "pure torsion must not bend the beam";
  }
}

/// Frame-element bending block (VALIDATION.md) on (v_i, theta_i, v_j, theta_j).
Eigen::Matrix4d bending_stiffness(double EI, double L) {
  Eigen::Matrix4d K;
  K << 12, 6 * L, -12, 6 * L,            //
      6 * L, 4 * L * L, -6 * L, 2 * L * L,  //
      -12, -6 * L, 12, -6 * L,              //
      6 * L, 2 * L * L, -6 * L, 4 * L * L;
  return (EI / (L * L * L)) * K;
}

/// Closed forms for equal spheres are the eigenvalues of the 4x4 problem (a check of the derivation).
TEST(RotationModes, ClosedFormsMatchFourByFourEigenvalues) {
  const Pair pr = make_pair(kR1_m);
  const double EI = kBeamYoungsModulus_Pa * pr.law.section.second_moment_m4();
  const Eigen::Matrix4d K = bending_stiffness(EI, pr.L);
  const Eigen::Vector4d M(pr.m_i, pr.I_i, pr.m_j, pr.I_j);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix4d> es(K, Eigen::Matrix4d(M.asDiagonal()));
  const Eigen::Vector4d lambda = es.eigenvalues();  // ascending
  const double sym = 2.0 * EI / (pr.L * pr.I_i);
  const double anti = 24.0 * EI / (pr.m_i * std::pow(pr.L, 3)) + 6.0 * EI / (pr.L * pr.I_i);
  std::printf("[4x4 bending] eigenvalues %.6e %.6e %.6e %.6e; closed forms %.6e %.6e\n", lambda[0],
              lambda[1], lambda[2], lambda[3], sym, anti);
  EXPECT_LT(std::abs(lambda[0]), 1e-10 * lambda[3]);
  EXPECT_LT(std::abs(lambda[1]), 1e-10 * lambda[3]);
  EXPECT_NEAR(lambda[2] / sym, 1.0, 1e-12);
  EXPECT_NEAR(lambda[3] / anti, 1.0, 1e-12);
}

/// Each elastic bending mode, in both planes, for equal and unequal spheres.
TEST_P(RotationIntegrator, BendingModesOscillateAtAnalyticFrequency) {
  for (double radius_j : {kR1_m, 0.95 * kR1_m}) {
    for (int plane : {1, 2}) {  // 1: x–y (v = y, theta = w_z); 2: x–z (v = z, theta = -w_y)
      for (int mode : {2, 3}) {
        Pair pr = make_pair(radius_j);
        const double EI = kBeamYoungsModulus_Pa * pr.law.section.second_moment_m4();
        const Eigen::Matrix4d K = bending_stiffness(EI, pr.L);
        const Eigen::Vector4d Mdiag(pr.m_i, pr.I_i, pr.m_j, pr.I_j);
        const Eigen::Matrix4d M = Mdiag.asDiagonal();
        Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix4d> es(K, M);
        const double omega_theory = std::sqrt(es.eigenvalues()[mode]);
        Eigen::Vector4d phi = es.eigenvectors().col(mode);  // M-orthonormal
        phi *= 1e-4 / std::max(std::abs(phi[1]), std::abs(phi[3]));  // rotations of 1e-4 rad
        if (radius_j == kR1_m) {  // check the closed forms of the equal-sphere modes
          const double closed = mode == 2 ? 2.0 * EI / (pr.L * pr.I_i)
                                          : 24.0 * EI / (pr.m_i * std::pow(pr.L, 3)) + 6.0 * EI / (pr.L * pr.I_i);
          EXPECT_NEAR(omega_theory * omega_theory / closed, 1.0, 1e-12);
        }
        // Initial velocities u' = omega phi (displacements zero): a pure mode.
        const int rot_axis = plane == 1 ? 2 : 1;
        const double rot_sign = plane == 1 ? 1.0 : -1.0;
        ParticleStore& p = pr.s.particles;
        p.velocity_m_s[0][plane] = omega_theory * phi[0];
        p.angular_velocity_rad_s[0][rot_axis] = rot_sign * omega_theory * phi[1];
        p.velocity_m_s[1][plane] = omega_theory * phi[2];
        p.angular_velocity_rad_s[1][rot_axis] = rot_sign * omega_theory * phi[3];
        Simulation sim = make_simulation(pr, GetParam());
        double max_other = 0.0;
        const double omega = measure_omega(sim, omega_theory, 12.0, [&](const Simulation& s) {
          const ParticleStore& q = s.particles();
          const Eigen::Vector4d du(q.velocity_m_s[0][plane],
                                   rot_sign * q.angular_velocity_rad_s[0][rot_axis],
                                   q.velocity_m_s[1][plane],
                                   rot_sign * q.angular_velocity_rad_s[1][rot_axis]);
          // Out-of-plane motion and twist must stay at zero.
          max_other = std::max({max_other, std::abs(q.velocity_m_s[0][3 - plane]),
                                std::abs(q.velocity_m_s[1][3 - plane]),
                                std::abs(q.angular_velocity_rad_s[0][0]) * kBeamLength_m,
                                std::abs(q.angular_velocity_rad_s[1][0]) * kBeamLength_m});
          return phi.dot(M * du);
        });
        std::printf("[bending %s R_j/R_i=%.2f plane x-%c %s] omega %.6e rad/s (theory %.6e, rel %+.2e)\n",
                    name(GetParam()), radius_j / kR1_m, plane == 1 ? 'y' : 'z',
                    mode == 2 ? "lower (symmetric)" : "upper (antisymmetric)", omega, omega_theory,
                    omega / omega_theory - 1.0);
        EXPECT_NEAR(omega / omega_theory, 1.0, kFrequencyTol)
            << "plane " << plane << " mode " << mode << " R_j/R_i " << radius_j / kR1_m;
        const double v_scale = omega_theory * phi.cwiseAbs().maxCoeff() * kBeamLength_m;
        EXPECT_LT(max_other, 1e-9 * v_scale) << "in-plane bending must not leave its plane";
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Rotation, RotationIntegrator,
                         ::testing::Values(IntegratorKind::velocity_verlet, IntegratorKind::gear_pc6),
                         [](const auto& info) { return std::string(name(info.param)); });

}  // namespace
