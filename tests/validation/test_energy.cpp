// Conservation laws of an undamped, unbreakable bonded cluster (SPEC §1.2, §1.4; VALIDATION.md
// "Waves and time steps"): total energy (kinetic + Simulation::elastic_energy), linear momentum and
// angular momentum over 1e5 steps, for both integrators. No plate, no contacts, no external body.
//
// Energy bounds, per linear normal mode of frequency w (z = w dt), summed over modes (the cluster is
// perturbed by ~1e-3 of L and rad, where the beams (P2)-(P4) are linear to that order):
//  * Velocity Verlet conserves K = v^2/(1-a) + w^2 x^2, a = z^2/4, exactly, so the mode's energy
//    E = (v^2 + w^2 x^2)/2 stays in [(1-a) K/2, K/2]: |E(t) - E(0)| <= a/(1-a) E(0) (oscillation
//    of order z^2/8 about its mean, no drift).
//  * Gear PC6 multiplies a mode's amplitude by the principal root |lambda(z)| <= 1 per step
//    (dissipative below 0.313; VALIDATION.md: -1e-4 per 100 periods at z = 0.1): E(N)/E(0) >=
//    min_z |lambda(z)|^(2N). The engine's start (r3..r5 of the translation history at zero) adds a
//    one-off offset of O(z^2) per mode, bounded here by running the scalar Gear recursion from the
//    same start (tests/validation/test_integrators: this start makes the method 2nd order).
// Both bounds use z_max = omega_max * dt with omega_max the highest frequency of the linearised
// cluster (eigenvalues of its stiffness, computed below; the engine's bound in
// Simulation::time_step() is an upper bound on it, checked too), so they hold for every mode.
#include <gtest/gtest.h>
#include <omp.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>

#include "fragsim/engine/beams.hpp"
#include "fragsim/engine/forces.hpp"
#include "fragsim/engine/integrators.hpp"
#include "fragsim/engine/lattice.hpp"
#include "fragsim/engine/simulation.hpp"
#include "support/study_constants.hpp"
#include "support/study_models.hpp"

using namespace fragsim;
using namespace fragsim::test;  // the study's constants (support/study_constants.hpp)

namespace {

// The study's beams and spheres (SPEC §3): support/study_constants.hpp.
constexpr double kSpacing = 0.5e-3;  // lattice spacing (m): spheres of D1 that touch
constexpr long kSteps = 100000;
constexpr long kSampleEvery = 50;

ForceModel unbreakable_beams() { return study_beam_model(false); }

/// fcc 3x3x3 cells = 108 spheres, bonded at rest, then every sphere displaced by up to 1e-3 L,
/// rotated by up to 1e-3 rad and given random linear and angular velocities of the same order
/// (kinetic ~ elastic energy), from a fixed seed.
BondedSpecimen unit_rest() { return fcc_block(3, 3, 3, kSpacing, kR1_m, kDensity_kg_m3); }
BondedSpecimen perturbed_cluster(double omega_ref) {
  BondedSpecimen s = unit_rest();
  std::mt19937_64 gen(77);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto rnd = [&] { return Vec3(u(gen), u(gen), u(gen)); };
  auto& p = s.particles;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.position_m[i] += 1e-3 * kSpacing * rnd();
    p.orientation[i] = quat_from_rotation_vector(1e-3 * rnd()) * p.orientation[i];
    p.velocity_m_s[i] = 1e-3 * kSpacing * omega_ref * rnd();
    p.angular_velocity_rad_s[i] = 1e-3 * omega_ref * rnd();
  }
  return s;
}

double total_energy(Simulation& sim) { return sim.kinetic_energy().total() + sim.elastic_energy().beams_J; }

Vec3 momentum(const ParticleStore& p) {
  Vec3 m = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) m += p.mass_kg[i] * p.velocity_m_s[i];
  return m;
}
// angular_momentum (about the origin, orbital plus spin): support/study_models.hpp.
/// Scales against which the momenta are compared: sum of |m v|, and of (|x - x_c| + |x_c|) |m v| +
/// |I w| (x_c the centroid: L about the origin carries x_c × P).
double momentum_scale(const ParticleStore& p) {
  double s = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) s += p.mass_kg[i] * p.velocity_m_s[i].norm();
  return s;
}
double angular_momentum_scale(const ParticleStore& p) {
  Vec3 c = Vec3::Zero();
  for (const Vec3& x : p.position_m) c += x;
  c /= static_cast<double>(p.size());
  double s = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    s += p.mass_kg[i] * (p.position_m[i] - c).norm() * p.velocity_m_s[i].norm() +
         p.inertia_kg_m2[i] * p.angular_velocity_rad_s[i].norm() + p.mass_kg[i] * c.norm() * p.velocity_m_s[i].norm();
  return s;
}

// Scalar Gear recursion on x'' = -x with step z (VALIDATION.md), as the engine runs it.
using Mat6 = Eigen::Matrix<double, 6, 6>;
Mat6 gear_step_matrix(double z) {
  Mat6 P = Mat6::Zero();
  const double C[6][6] = {{1, 1, 1, 1, 1, 1}, {0, 1, 2, 3, 4, 5}, {0, 0, 1, 3, 6, 10},
                          {0, 0, 0, 1, 4, 10}, {0, 0, 0, 0, 1, 5}, {0, 0, 0, 0, 0, 1}};
  for (int k = 0; k < 6; ++k)
    for (int j = 0; j < 6; ++j) P(k, j) = C[k][j];
  Eigen::Matrix<double, 6, 1> c, g = Eigen::Matrix<double, 6, 1>::Zero();
  for (int k = 0; k < 6; ++k) c(k) = GearPC6::corrector[k];
  g(0) = -0.5 * z * z;
  g(2) = -1.0;
  return (Mat6::Identity() + c * g.transpose()) * P;
}
std::complex<double> principal_root(double z) { return principal_root_of(gear_step_matrix(z), z); }
double principal_modulus(double z) { return std::abs(principal_root(z)); }

/// One mode (w = 1, unit amplitude) started as GearPC6::initialize starts it (r3 = r4 = r5 = 0),
/// over 32 initial phases and the first 2000 steps (start-up transient and offset):
///  energy: the largest |E_n/E_0 - |lambda|^(2n)|;
///  state: the largest |(x_n, v_n) - exact(n z)|, then extended to N steps by the per-step amplitude
///         and phase errors of the principal root, (N - 2000)(|1 - |lambda|| + |arg lambda - z|).
struct StartupBound {
  double energy = 0.0, state = 0.0;
};
StartupBound gear_startup_bound(double z, long total_steps) {
  const Mat6 A = gear_step_matrix(z);
  const std::complex<double> lam = principal_root(z);
  const double lam2 = std::norm(lam);
  constexpr int kStart = 2000;
  StartupBound b;
  for (int k = 0; k < 32; ++k) {
    const double phase = std::numbers::pi * k / 32.0;
    const double x0 = std::cos(phase), v0 = std::sin(phase);
    Eigen::Matrix<double, 6, 1> r;
    r << x0, z * v0, -0.5 * z * z * x0, 0.0, 0.0, 0.0;
    double decay = 1.0;
    for (int n = 1; n <= kStart; ++n) {
      r = A * r;
      decay *= lam2;
      const double x = r(0), v = r(1) / z, t = n * z;
      b.energy = std::max(b.energy, std::abs(x * x + v * v - decay));  // E_0 = 1
      const double xe = x0 * std::cos(t) + v0 * std::sin(t), ve = -x0 * std::sin(t) + v0 * std::cos(t);
      b.state = std::max(b.state, std::hypot(x - xe, v - ve));
    }
  }
  b.state += static_cast<double>(total_steps - kStart) *
             (std::abs(1.0 - std::abs(lam)) + std::abs(std::arg(lam) - z));
  return b;
}

/// Highest natural frequency of the bonded cluster at rest: the largest eigenvalue of the
/// mass-normalised stiffness M^-1/2 K M^-1/2, K = -d(F, tau)/d(x, phi) by central differences of
/// ForceField::compute over the 6N coordinates (translations, space-frame rotation vectors).
double highest_frequency(const BondedSpecimen& rest) {
  ParticleStore p = rest.particles;
  BeamStore b = rest.beams;
  ForceField ff(unbreakable_beams(), p, b, default_skin(p));
  const Eigen::Index n = static_cast<Eigen::Index>(p.size());
  Eigen::MatrixXd K(6 * n, 6 * n);
  const double hx = 1e-7 * kSpacing, hr = 1e-7;
  auto generalized_force = [&](Eigen::VectorXd& out) {
    ff.update_neighbors(p);
    ff.compute(p, b, 0.0, nullptr);
    for (Eigen::Index i = 0; i < n; ++i) {
      out.segment<3>(6 * i) = p.force_N[i];
      out.segment<3>(6 * i + 3) = p.torque_N_m[i];
    }
  };
  Eigen::VectorXd fp(6 * n), fm(6 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int d = 0; d < 6; ++d) {
      const Vec3 x0 = p.position_m[i];
      const Quat q0 = p.orientation[i];
      const double h = d < 3 ? hx : hr;
      for (int sign : {+1, -1}) {
        if (d < 3) {
          p.position_m[i][d] = x0[d] + sign * h;
        } else {
          p.orientation[i] = quat_from_rotation_vector(sign * h * Vec3::Unit(d - 3)) * q0;
        }
        generalized_force(sign > 0 ? fp : fm);
        p.position_m[i] = x0;
        p.orientation[i] = q0;
      }
      K.col(6 * i + d) = -(fp - fm) / (2.0 * h);
    }
  }
  Eigen::VectorXd inv_sqrt_m(6 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    inv_sqrt_m.segment<3>(6 * i).setConstant(1.0 / std::sqrt(p.mass_kg[i]));
    inv_sqrt_m.segment<3>(6 * i + 3).setConstant(1.0 / std::sqrt(p.inertia_kg_m2[i]));
  }
  Eigen::MatrixXd D = inv_sqrt_m.asDiagonal() * K * inv_sqrt_m.asDiagonal();
  D = 0.5 * (D + D.transpose()).eval();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(D, Eigen::EigenvaluesOnly);
  return std::sqrt(es.eigenvalues().maxCoeff());
}

struct Conservation {
  double energy_drift_final;  ///< E(N)/E(0) - 1
  double energy_dev_min, energy_dev_max;  ///< extremes of E(t)/E(0) - 1 over the samples
  double momentum_dev;        ///< max |P(t) - P(0)| / sum |m v|
  double angular_dev;         ///< max |L(t) - L(0)| / scale
  double z_bound;             ///< engine bound omega_max * dt
  double z_max;               ///< true highest frequency of the linearised cluster * dt
};

Conservation run_cluster(IntegratorKind kind, double fraction_of_critical) {
  // 108 spheres: OpenMP fork/join would cost more than the work; one thread, restored after.
  const int saved_threads = omp_get_max_threads();
  omp_set_num_threads(1);
  // Probe the engine's critical step with a tiny dt, then run at a fraction of it.
  const BondedSpecimen unit = perturbed_cluster(0.0);
  SimulationConfig probe;
  probe.integrator = kind;
  probe.dt_s = 1e-15;
  const Simulation probe_sim(unit.particles, unit.beams, unbreakable_beams(), probe);
  const double omega_max = probe_sim.time_step().bound.omega_max_rad_s;
  const double dt = fraction_of_critical * probe_sim.time_step().dt_critical_s;

  const BondedSpecimen s = perturbed_cluster(0.25 * omega_max);
  SimulationConfig cfg;
  cfg.integrator = kind;
  cfg.dt_s = dt;
  Simulation sim(s.particles, s.beams, unbreakable_beams(), cfg);
  const double e0 = total_energy(sim);
  const Vec3 p0 = momentum(sim.particles()), l0 = angular_momentum(sim.particles());
  const double p_scale = momentum_scale(sim.particles());
  const double l_scale = angular_momentum_scale(sim.particles());
  const double omega_true = highest_frequency(unit_rest());
  Conservation c{0.0, 0.0, 0.0, 0.0, 0.0, omega_max * dt, omega_true * dt};
  for (long n = 1; n <= kSteps; ++n) {
    sim.step();
    if (n % kSampleEvery != 0) continue;
    const double d = total_energy(sim) / e0 - 1.0;
    c.energy_dev_min = std::min(c.energy_dev_min, d);
    c.energy_dev_max = std::max(c.energy_dev_max, d);
    c.energy_drift_final = d;
    c.momentum_dev = std::max(c.momentum_dev, (momentum(sim.particles()) - p0).norm() / p_scale);
    c.angular_dev = std::max(c.angular_dev, (angular_momentum(sim.particles()) - l0).norm() / l_scale);
  }
  omp_set_num_threads(saved_threads);
  std::printf("[Energy %s] 108 spheres, %zu beams, %ld steps at dt = %.3e s = %.2f dt_crit "
              "(omega_max dt = %.4f; engine bound %.4f): E(N)/E(0)-1 = %.3e, E/E0-1 in [%.3e, %.3e]; "
              "|dP|/sum|mv| <= %.3e, |dL|/scale <= %.3e\n",
              to_string(kind).data(), s.beams.size(), kSteps, dt, fraction_of_critical, c.z_max, c.z_bound,
              c.energy_drift_final, c.energy_dev_min, c.energy_dev_max, c.momentum_dev, c.angular_dev);
  return c;
}

// Rounding: every step rounds each velocity (and position) once per update, relative 2^-53; a
// worst-case (linear, not random-walk) accumulation over N steps of a few updates per step gives
// N * 8 * eps of the momentum scale. Angular momentum adds the rounding of x in x × mv, same order.
constexpr double kRoundingPerStep = 8.0 * std::numeric_limits<double>::epsilon();

}  // namespace

TEST(EnergyConservation, VelocityVerletBondedCluster) {
  // dt = 0.1 dt_crit: engine bound z = 0.2.
  const Conservation c = run_cluster(IntegratorKind::velocity_verlet, 0.1);
  EXPECT_LE(c.z_max, c.z_bound);  // the engine's frequency bound is an upper bound
  const double a = 0.25 * c.z_max * c.z_max;
  const double bound = a / (1.0 - a);
  std::printf("[Energy verlet] bound |E/E0 - 1| <= a/(1-a) = %.3e\n", bound);
  EXPECT_LT(c.energy_dev_max, bound);
  EXPECT_GT(c.energy_dev_min, -bound);
  // Symplectic: no secular drift. The final value obeys the same per-mode bound.
  EXPECT_LT(std::abs(c.energy_drift_final), bound);
  // Beam loads are exact action-reaction pairs (force on i = -force on j) and torques of an energy
  // invariant under rigid rotation; Verlet's kicks and drifts then keep P and L to rounding.
  EXPECT_LT(c.momentum_dev, kSteps * kRoundingPerStep);
  EXPECT_LT(c.angular_dev, kSteps * kRoundingPerStep);
}

TEST(EnergyConservation, GearPC6BondedCluster) {
  // dt = 0.3 dt_crit: engine bound z = 0.3 * 0.313 = 0.094.
  const Conservation c = run_cluster(IntegratorKind::gear_pc6, 0.3);
  EXPECT_LE(c.z_max, c.z_bound);
  double min_decay = 1.0;
  StartupBound worst;
  for (int k = 1; k <= 40; ++k) {  // every mode has z in (0, z_max]
    const double z = c.z_max * k / 40.0;
    min_decay = std::min(min_decay, std::pow(principal_modulus(z), 2.0 * kSteps));
    const StartupBound b = gear_startup_bound(z, kSteps);
    worst.energy = std::max(worst.energy, b.energy);
    worst.state = std::max(worst.state, b.state);
  }
  const double loss_bound = 1.0 - min_decay;
  std::printf("[Energy gear_pc6] dissipation bound 1 - min|lambda|^(2N) = %.3e, start-up energy offset "
              "bound %.3e, state error bound %.3e\n",
              loss_bound, worst.energy, worst.state);
  // Dissipative scheme: energy may only fall, by at most the highest mode's decay, apart from the
  // one-off start-up offset; 1e-6 of slack for the geometric nonlinearity at 1e-3 amplitudes.
  EXPECT_LT(c.energy_dev_max, worst.energy + 1e-6);
  EXPECT_GT(c.energy_dev_min, -(loss_bound + worst.energy + 1e-6));
  EXPECT_LT(c.energy_drift_final, worst.energy + 1e-6);
  // Linear momentum is a linear invariant, which the Gear recursion (linear in the forces) keeps
  // exactly: sum_i m_i r_k,i stays zero for k >= 2 when the forces sum to zero. Rounding only.
  EXPECT_LT(c.momentum_dev, kSteps * kRoundingPerStep);
  // Angular momentum: its part linear in the displacements (sum x0 × m v + I w about the rest
  // configuration) is again a linear invariant, kept exactly; the rest, sum u × m v, is bilinear in
  // the state, so it changes by at most twice the relative state error of a mode (start-up offset
  // plus amplitude and phase errors over N steps, from the scalar recursion), times its scale.
  EXPECT_LT(c.angular_dev, 2.0 * worst.state + kSteps * kRoundingPerStep);
}
