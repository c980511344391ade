// Validation of the two time integrators (SPEC §1.4, VALIDATION.md "Waves and time steps" and
// "Gear predictor–corrector"): measured global order on a smooth bonded problem, and the
// stability limits on a single bonded pair, held against the amplification matrix of each scheme.
//
// Theory used below (stated here once, checked numerically in the tests):
//  * Velocity Verlet is a symmetric one-step method of global order 2. On x'' = -w^2 x it conserves
//    exactly K = v^2/(1-a) + w^2 x^2, a = (w dt)^2/4, and is stable iff w dt < 2.
//  * The 6-value Gear predictor–corrector with c = (3/16, 251/360, 1, 11/18, 1/6, 1/60) applied to
//    x'' = a(x) is a Nordsieck form of a multistep method of order 5: on x'' = -w^2 x its principal
//    root lambda(z), z = w dt, satisfies |lambda - e^{iz}| = O(z^6) per step (checked in
//    GearAmplificationMatrixIsFifthOrder), so the global error at a fixed time is O(dt^5) — the
//    "about 5" of VALIDATION.md; the "6th order" of SPEC §1.4 counts the six stored values, not the
//    order. This holds only if the start values r_2..r_5 are consistent to O(dt^6): a start-up error
//    d in r_3 = x''' dt^3/6 (setting it to zero gives d = O(dt^3)) changes the scaled velocity r_1 by
//    O(d), i.e. the velocity by O(d/dt) = O(dt^2), and the principal roots carry that perturbation
//    undamped: the global error of a run started with r_3 = r_4 = r_5 = 0 is O(dt^2) whenever the
//    initial jerk is non-zero. Both are measured below.
#include <gtest/gtest.h>
#include <omp.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>
#include <cstdio>
#include <functional>
#include <numbers>
#include <random>
#include <vector>

#include "fragsim/engine/beams.hpp"
#include "fragsim/engine/forces.hpp"
#include "fragsim/engine/integrators.hpp"
#include "fragsim/engine/lattice.hpp"
#include "fragsim/engine/particles.hpp"
#include "fragsim/engine/simulation.hpp"
#include "fragsim/engine/timestep.hpp"
#include "support/study_constants.hpp"
#include "support/study_models.hpp"

using namespace fragsim;
using namespace fragsim::test;  // the study's constants (support/study_constants.hpp)

namespace {

// Study parameters (SPEC §3, Table 1): support/study_constants.hpp.
constexpr double kSpacing = 0.5e-3;  // lattice spacing (m): spheres of D1 that touch

ForceModel unbreakable_beams() { return study_beam_model(false); }

/// Small problems are dominated by the OpenMP fork cost; run them on one thread.
struct ThreadCount {
  int saved;
  explicit ThreadCount(int n) : saved(omp_get_max_threads()) { omp_set_num_threads(n); }
  ~ThreadCount() { omp_set_num_threads(saved); }
};

// ---------------------------------------------------------------------------------------------
// Amplification matrix of the engine's Gear step on x'' = -w^2 x (VALIDATION.md): predictor
// r_k <- sum_{j>=k} C(j,k) r_j, then Delta = a dt^2/2 - r_2 with a = -w^2 r_0, r <- r + c Delta.
using Mat6 = Eigen::Matrix<double, 6, 6>;
Mat6 gear_step_matrix(double z) {
  Mat6 P = Mat6::Zero();
  for (int k = 0; k < 6; ++k)
    for (int j = k; j < 6; ++j) P(k, j) = std::tgamma(j + 1.0) / (std::tgamma(k + 1.0) * std::tgamma(j - k + 1.0));
  Eigen::Matrix<double, 6, 1> c, g = Eigen::Matrix<double, 6, 1>::Zero();
  for (int k = 0; k < 6; ++k) c(k) = GearPC6::corrector[k];
  g(0) = -0.5 * z * z;
  g(2) = -1.0;
  return (Mat6::Identity() + c * g.transpose()) * P;
}
double gear_spectral_radius(double z) {
  const Eigen::EigenSolver<Mat6> es(gear_step_matrix(z), false);
  double r = 0.0;
  for (int k = 0; k < 6; ++k) r = std::max(r, std::abs(es.eigenvalues()(k)));
  return r;
}
/// The principal root: the eigenvalue closest to the exact e^{iz}.
std::complex<double> gear_principal_root(double z) { return principal_root_of(gear_step_matrix(z), z); }

// ---------------------------------------------------------------------------------------------
// Drivers that bypass Simulation's time-step check (SimulationConfig refuses dt > dt_critical).
/// `steps` steps of `integrator` (VelocityVerlet or GearPC6) from the forces of the current state,
/// `observe(n)` after step n.
template <class Integrator>
void run_steps(ParticleStore& p, BeamStore& b, ForceField& ff, Integrator& integrator, double dt, long steps,
               const std::function<void(long)>& observe) {
  for (long s = 0; s < steps; ++s) {
    integrator.pre_force(p, dt);
    ff.update_neighbors(p);
    ff.compute(p, b, (s + 1) * dt, nullptr);
    integrator.post_force(p, dt);
    if (observe) observe(s + 1);
  }
}
void run_verlet(ParticleStore& p, BeamStore& b, ForceField& ff, double dt, long steps,
                const std::function<void(long)>& observe = {}) {
  VelocityVerlet v;
  ff.update_neighbors(p);
  ff.compute(p, b, 0.0, nullptr);
  run_steps(p, b, ff, v, dt, steps, observe);
}
/// `g` must be initialised (GearPC6::initialize after a first compute, or a seeded history).
void run_gear(ParticleStore& p, BeamStore& b, ForceField& ff, GearPC6& g, double dt, long steps,
              const std::function<void(long)>& observe = {}) {
  run_steps(p, b, ff, g, dt, steps, observe);
}

double kinetic(const ParticleStore& p) {
  double k = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    k += 0.5 * p.mass_kg[i] * p.velocity_m_s[i].squaredNorm() +
         0.5 * p.inertia_kg_m2[i] * p.angular_velocity_rad_s[i].squaredNorm();
  return k;
}

// ---------------------------------------------------------------------------------------------
// The smooth problem of the order tests: three spheres on two beams, every sphere displaced,
// rotated and set moving in all six directions (translation and rotation, axial, shear, bending,
// torsion all excited). Amplitude 1 % (strain ~1e-2, angles ~1e-2 rad): smooth, far from breaking.
constexpr double kAmp = 0.01;
BondedSpecimen vibrating_chain(double omega_ref) {
  BondedSpecimen s = straight_chain(3, kSpacing, kR1_m, kDensity_kg_m3);
  std::mt19937_64 gen(20240611);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto rnd = [&] { return Vec3(u(gen), u(gen), u(gen)); };
  auto& p = s.particles;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.position_m[i] += kAmp * kSpacing * rnd();
    p.orientation[i] = quat_from_rotation_vector(kAmp * rnd()) * p.orientation[i];
    p.velocity_m_s[i] = kAmp * kSpacing * omega_ref * rnd();
    p.angular_velocity_rad_s[i] = kAmp * omega_ref * rnd();
  }
  return s;
}

struct StateError {
  double position;  ///< max |x - x_ref| over spheres, in units of the amplitude kAmp*L
  double rotation;  ///< max angle(q q_ref^*) over spheres, in units of kAmp rad
};
StateError state_error(const ParticleStore& a, const ParticleStore& ref, StateError e = {0.0, 0.0}) {
  for (std::size_t i = 0; i < a.size(); ++i) {
    e.position = std::max(e.position, (a.position_m[i] - ref.position_m[i]).norm() / (kAmp * kSpacing));
    const Quat d = a.orientation[i] * ref.orientation[i].conjugate();
    e.rotation = std::max(e.rotation, 2.0 * std::atan2(d.vec().norm(), std::abs(d.w())) / kAmp);
  }
  return e;
}

/// The error is taken as the largest over the last quarter of the run, sampled at every multiple of
/// the coarsest step (all runs pass through those instants): a single final instant can sit on an
/// accidental cancellation between modes, which biases a measured order by a few tenths.
using Trajectory = std::vector<ParticleStore>;
constexpr long kSteps0 = 400;
bool sampled(long step, int refine) {
  return step % refine == 0 && step / refine >= 3 * kSteps0 / 4;
}
StateError trajectory_error(const Trajectory& a, const Trajectory& ref) {
  StateError e{0.0, 0.0};
  for (std::size_t k = 0; k < a.size(); ++k) e = state_error(a[k], ref[k], e);
  return e;
}

void print_orders(const char* name, const std::vector<double>& dts, const std::vector<StateError>& e) {
  for (std::size_t k = 0; k < e.size(); ++k) {
    std::printf("[%s] dt = %.4e s: error position %.3e, rotation %.3e", name, dts[k], e[k].position,
                e[k].rotation);
    if (k > 0)
      std::printf("   order %.3f, %.3f", std::log2(e[k - 1].position / e[k].position),
                  std::log2(e[k - 1].rotation / e[k].rotation));
    std::printf("\n");
  }
}

double omega_bound(const BondedSpecimen& s) {
  return estimate_max_frequency(s.particles, s.beams, unbreakable_beams(), 0.0, 1).omega_max_rad_s;
}

// Final time: kSteps0 steps of the coarsest dt; z0 = omega_bound * dt0 = 0.2 (inside both stability
// limits, and small enough for the asymptotic regime: for Gear the z^7 term is ~z/2 of the z^6 one).
constexpr double kZ0 = 0.2;

/// The engine's own run (Simulation) of s with `kind` at dt0 / refine, sampled on the common grid.
Trajectory engine_run(const BondedSpecimen& s, IntegratorKind kind, double dt0, int refine) {
  SimulationConfig cfg;
  cfg.integrator = kind;
  cfg.dt_s = dt0 / refine;
  Simulation sim(s.particles, s.beams, unbreakable_beams(), cfg);
  Trajectory t;
  for (long n = 1; n <= kSteps0 * refine; ++n) {
    sim.step();
    if (sampled(n, refine)) t.push_back(sim.particles());
  }
  return t;
}

/// The errors against ref of the runs at dt0, dt0/2 and dt0/4 (run(refine) runs at dt0 / refine),
/// printed with their orders.
std::vector<StateError> level_errors(const char* name, const std::function<Trajectory(int)>& run,
                                     const Trajectory& ref, double dt0) {
  std::vector<double> dts;
  std::vector<StateError> err;
  for (int r : {1, 2, 4}) {
    dts.push_back(dt0 / r);
    err.push_back(trajectory_error(run(r), ref));
  }
  print_orders(name, dts, err);
  return err;
}

/// The order measured between successive levels, in position and rotation, within tol of `order`.
void expect_orders(const std::vector<StateError>& err, double order, double tol, const char* why = "") {
  for (std::size_t k = 1; k < err.size(); ++k) {
    EXPECT_NEAR(std::log2(err[k - 1].position / err[k].position), order, tol) << why;
    EXPECT_NEAR(std::log2(err[k - 1].rotation / err[k].rotation), order, tol);
  }
}

/// The problem the order tests integrate: the vibrating chain softened to a quarter of the stiff
/// chain's highest frequency w, and the coarsest step dt0 = kZ0 / w.
struct OrderProblem {
  double w = omega_bound(vibrating_chain(1.0));
  BondedSpecimen s = vibrating_chain(0.25 * w);
  double dt0 = kZ0 / w;
};

/// level_errors of the engine's own runs (engine_run) of the order problem with `kind`, against
/// its run `reference_refine` times finer.
std::vector<StateError> engine_level_errors(const char* name, IntegratorKind kind, int reference_refine) {
  const OrderProblem c;
  const auto run = [&](int refine) { return engine_run(c.s, kind, c.dt0, refine); };
  return level_errors(name, run, run(reference_refine), c.dt0);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
TEST(IntegratorOrder, VelocityVerletIsSecondOrder) {
  ThreadCount one(1);
  // Reference 64x finer: its own error is 64^2 = 4096x below the dt0 run and 256x below the dt0/4
  // run, which moves a measured order by at most log2(1 + 1/256) + log2(1 + 1/64) < 0.03.
  const std::vector<StateError> err = engine_level_errors("Verlet", IntegratorKind::velocity_verlet, 64);
  // Order 2 +- 0.2: the next term of the error expansion is O(dt^4) for a symmetric method,
  // i.e. relative (z/2)^2 <= 1 % at z <= 0.2: far inside the band.
  expect_orders(err, 2.0, 0.2);
}

// The engine's own path (Simulation -> GearPC6::initialize). The method's global order is 5 and
// this test asserts it (within 0.3). GearPC6::initialize starts the translation history with
// r_3 = r_4 = r_5 = 0 (and the rotation history with the torque-free spin series only), which by the
// start-up analysis in the header makes the run second order whenever the initial jerk is non-zero,
// as here. A failure with orders near 2 is that start-up defect, not the corrector: the same
// problem from a consistent history (GearPC6ConsistentStartIsFifthOrder) measures 5.
TEST(IntegratorOrder, GearPC6FromInitializeIsFifthOrder) {
  ThreadCount one(1);
  // Reference 256x finer with the same start: for any order p >= 2 its error is at most
  // (4/256)^p <= 1/4096 of the dt0/4 run's, negligible in the measured orders.
  const std::vector<StateError> err = engine_level_errors("GearPC6 engine start", IntegratorKind::gear_pc6, 256);
  expect_orders(err, 5.0, 0.3,
                "GearPC6::initialize sets r3 = r4 = r5 = 0: an O(dt^3) error in r3 is an O(dt^2) "
                "velocity error that the principal roots never damp");
}

// Same problem and same integrator core, but the run starts from a Nordsieck history that is
// consistent with the trajectory: warm up with the engine's Gear at h_w = dt0/64 for 640 steps
// (the parasitic roots decay geometrically), then give every run the warmed-up history rescaled to
// its own step, r_k(h) = r_k(h_w) (h/h_w)^k. Its derivatives x^(k) are accurate to O(h_w^(6-k)),
// so the start-up error left in the h-run is O(h_w^3 h^2): 64^3 below the defect above at dt0,
// below the O(h^5) integration error of the levels measured.
TEST(IntegratorOrder, GearPC6ConsistentStartIsFifthOrder) {
  ThreadCount one(1);
  OrderProblem c;
  BondedSpecimen& s = c.s;
  const double dt0 = c.dt0;
  const double hw = dt0 / 64;
  ForceField warm_ff(unbreakable_beams(), s.particles, s.beams, default_skin(s.particles));
  warm_ff.update_neighbors(s.particles);
  warm_ff.compute(s.particles, s.beams, 0.0, nullptr);
  GearPC6 warm;
  warm.initialize(s.particles, hw);
  run_gear(s.particles, s.beams, warm_ff, warm, hw, 640);
  const ParticleStore start = s.particles;  // state at the end of the warm-up (forces current)

  auto run = [&](int refine) {
    const double h = dt0 / refine;
    ParticleStore p = start;
    BeamStore b = s.beams;
    ForceField ff(unbreakable_beams(), p, b, default_skin(p));
    GearPC6 g;
    g.initialize(p, h);  // sizes the history; overwritten next
    for (int k = 0; k < 6; ++k) {
      const double scale = std::pow(h / hw, k);
      for (std::size_t i = 0; i < p.size(); ++i) {
        g.translation_history()[k][i] = scale * warm.translation_history()[k][i];
        g.rotation_history()[k][i] = scale * warm.rotation_history()[k][i];
      }
    }
    // Write the store exactly as GearPC6::post_force derives it from the history (x = r0,
    // v = r1/h, q = r0, w_s = 2 vec(qdot q*)), so that the integrator sees an untouched store and
    // keeps the seeded history.
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec4& q0 = g.rotation_history()[0][i];
      const Vec4 qdot = g.rotation_history()[1][i] / h;
      const Quat q(q0[3], q0[0], q0[1], q0[2]);
      p.position_m[i] = g.translation_history()[0][i];
      p.velocity_m_s[i] = g.translation_history()[1][i] / h;
      p.orientation[i] = q;
      p.angular_velocity_rad_s[i] = 2.0 * (Quat(qdot[3], qdot[0], qdot[1], qdot[2]) * q.conjugate()).vec();
    }
    Trajectory t;
    run_gear(p, b, ff, g, h, kSteps0 * refine, [&](long n) {
      if (sampled(n, refine)) t.push_back(p);
    });
    return t;
  };
  const Trajectory ref = run(64);  // the warm-up step itself; (1/16)^5 of the dt0/4 error
  expect_orders(level_errors("GearPC6 consistent start", run, ref, dt0), 5.0, 0.3);
}

// The scalar theory behind the two Gear tests: the principal root's one-step error shrinks as z^6
// (method order 5), and the engine's zero start of r_3..r_5 gives an O(z^2) global error.
TEST(IntegratorOrder, GearAmplificationMatrixIsFifthOrder) {
  double prev = 0.0;
  for (double z : {0.04, 0.02, 0.01}) {
    const double local = std::abs(gear_principal_root(z) - std::polar(1.0, z));
    if (prev > 0.0) {
      const double p = std::log2(prev / local);
      std::printf("[Gear amplification] z = %.3f: |lambda - e^{iz}| = %.3e, local order %.3f\n", z,
                  local, p);
      EXPECT_NEAR(p, 6.0, 0.1);  // local O(z^6) <=> global order 5
    }
    prev = local;
  }
  // Scalar harmonic oscillator (w = 1, x0 = 1, v0 = 0.3) over t = 20 pi, started as the engine
  // starts (r_3 = r_4 = r_5 = 0) and with exact derivatives.
  auto global_error = [](double h, bool exact_start) {
    Eigen::Matrix<double, 6, 1> r;
    const double d[6] = {1.0, 0.3, -1.0, -0.3, 1.0, 0.3};
    double f = 1.0;
    for (int k = 0; k < 6; ++k) {
      if (k > 0) f *= h / k;
      r(k) = (exact_start || k < 3) ? d[k] * f : 0.0;
    }
    const Mat6 A = gear_step_matrix(h);
    const long n = std::lround(20.0 * std::numbers::pi / h);
    for (long s = 0; s < n; ++s) r = A * r;
    const double t = n * h;
    return std::hypot(r(0) - (std::cos(t) + 0.3 * std::sin(t)), r(1) / h - (-std::sin(t) + 0.3 * std::cos(t)));
  };
  const double ex = std::log2(global_error(0.025, true) / global_error(0.0125, true));
  const double en = std::log2(global_error(0.025, false) / global_error(0.0125, false));
  std::printf("[Gear amplification] oscillator global order: exact start %.3f, engine start %.3f\n", ex, en);
  EXPECT_NEAR(ex, 5.0, 0.1);
  EXPECT_NEAR(en, 2.0, 0.1);
}

// ---------------------------------------------------------------------------------------------
// Stability limits on one bonded pair, axial mode only. Sphere 1 is displaced along the chord by
// `amplitude` L; both spheres are free. The chord stays exactly on x, no bending or torsion load
// ever appears (b = n x a = 0, P = identity), so while |s| < L the relative coordinate
// s = x1 - x0 - L obeys exactly s'' = -w^2 s with w^2 = (EA/L)(1/m + 1/m) (P2). (Beyond |s| = L
// the spheres pass through each other and the chord flips: the amplitudes below stay under it.)
namespace {
struct AxialPair {
  BondedSpecimen s = straight_chain(2, kSpacing, kR1_m, kDensity_kg_m3);
  double omega;
  explicit AxialPair(double amplitude) {
    s.particles.position_m[1].x() += amplitude * kSpacing;
    const double k = kBeamYoungsModulus_Pa * BeamSection{kBeamDiameter_m}.area_m2() / kSpacing;
    omega = std::sqrt(k * 2.0 / s.particles.mass_kg[0]);
  }
  double energy(ForceField& ff) { return kinetic(s.particles) + ff.elastic_energy(s.particles, s.beams).beams_J; }
};

/// Least-squares slope of ln E per step over the second half of a Gear run at omega*dt = z.
struct GrowthFit {
  double slope_per_step;
  double final_over_initial;
};
GrowthFit gear_energy_growth(double z, long steps) {
  // Amplitude 1e-4 L: a growth of E by 1e5 (amplitude x 316) keeps |s| < 0.04 L, linear.
  AxialPair pair(1e-4);
  auto& p = pair.s.particles;
  auto& b = pair.s.beams;
  const double dt = z / pair.omega;
  ForceField ff(unbreakable_beams(), p, b, default_skin(p));
  const double e0 = pair.energy(ff);
  ff.update_neighbors(p);
  ff.compute(p, b, 0.0, nullptr);
  GearPC6 g;
  g.initialize(p, dt);
  double sn = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, last = e0;
  run_gear(p, b, ff, g, dt, steps, [&](long n) {
    if (n < steps / 2) return;
    const double y = std::log(last = pair.energy(ff));
    const double x = static_cast<double>(n - steps / 2);
    sn += 1;
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  });
  return {(sn * sxy - sx * sy) / (sn * sxx - sx * sx), last / e0};
}
}  // namespace

// Claim in integrators.hpp: spectral radius of the Gear step matrix > 1 above omega*dt = 0.3130.
TEST(IntegratorStability, GearLimitFromAmplificationMatrix) {
  double lo = 0.2, hi = 0.5;  // rho(0.2) < 1 < rho(0.5)
  ASSERT_LT(gear_spectral_radius(lo), 1.0);
  ASSERT_GT(gear_spectral_radius(hi), 1.0);
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (gear_spectral_radius(mid) > 1.0 ? hi : lo) = mid;
  }
  std::printf("[Gear stability] spectral radius crosses 1 at omega*dt = %.6f (engine constant %.4f); "
              "growth per step at 0.40: %.3e, at 0.48: %.3e\n",
              lo, stability_limit_omega_dt(IntegratorKind::gear_pc6), gear_spectral_radius(0.40) - 1.0,
              gear_spectral_radius(0.48) - 1.0);
  // The constant is quoted to 4 decimals. dt_critical = limit / omega_max must be stable, so the
  // constant must not exceed the crossing (0.3130 would: rho(0.3130) - 1 = +1.5e-9), and it should
  // be the crossing to its 4 decimals, i.e. within 1e-4 below it.
  const double limit = stability_limit_omega_dt(IntegratorKind::gear_pc6);
  EXPECT_LE(limit, lo);
  EXPECT_GT(limit, lo - 1e-4);
  EXPECT_LE(gear_spectral_radius(limit), 1.0);
  EXPECT_DOUBLE_EQ(stability_limit_omega_dt(IntegratorKind::velocity_verlet), 2.0);
  // Below the crossing the largest root is the principal one (the instability is the physical mode
  // growing, not a parasitic one) and the scheme is dissipative, as VALIDATION.md says.
  EXPECT_NEAR(std::abs(gear_principal_root(0.40)), gear_spectral_radius(0.40), 1e-12);
  // VALIDATION.md: relative energy change after 100 periods -1e-4 at 0.1, -2e-3 at 0.2.
  for (double z : {0.1, 0.2}) {
    const double de = std::pow(std::abs(gear_principal_root(z)), 2.0 * 100.0 * 2.0 * std::numbers::pi / z) - 1.0;
    std::printf("[Gear stability] z = %.1f: energy change over 100 periods %.3e\n", z, de);
    EXPECT_LT(de, 0.0);
  }
  const double de01 = std::pow(std::abs(gear_principal_root(0.1)), 400.0 * std::numbers::pi / 0.1) - 1.0;
  const double de02 = std::pow(std::abs(gear_principal_root(0.2)), 400.0 * std::numbers::pi / 0.2) - 1.0;
  EXPECT_NEAR(de01, -1e-4, 0.1e-4);  // "about": one significant figure
  EXPECT_NEAR(de02, -2e-3, 0.25e-3);
}

// The engine's Gear on the pair: the measured energy growth rate per step equals 2 ln|lambda(z)| of
// the amplification matrix on both sides of the limit (0.30, 0.31 decay; 0.32, 0.40 grow), and the
// energy grows by orders of magnitude at 0.40 (the practical "about 0.48" of VALIDATION.md is not
// a stability limit: 0.40 is already unstable, only slowly).
TEST(IntegratorStability, GearPairStableAt030UnstableAt040) {
  ThreadCount one(1);
  for (double z : {0.30, 0.31, 0.32, 0.40}) {
    // 0.40: 2.2e5 steps, predicted growth exp(4.27e-5 * 2.2e5) = 1.2e4; others 1e5 steps.
    const long steps = z > 0.35 ? 220000 : 100000;
    const GrowthFit fit = gear_energy_growth(z, steps);
    const double predicted = 2.0 * std::log(std::abs(gear_principal_root(z)));
    std::printf("[Gear pair] omega*dt = %.2f: ln E slope %.4e per step (matrix %.4e), E_end/E_0 = %.4e "
                "after %ld steps\n",
                z, fit.slope_per_step, predicted, fit.final_over_initial, steps);
    // The fit over >= 5e4 steps (>= 2400 periods) averages the within-period oscillation of E and
    // starts long after the parasitic start-up transient has died out; 3 % is a wide margin.
    EXPECT_NEAR(fit.slope_per_step, predicted, 0.03 * std::abs(predicted)) << "z = " << z;
    if (z < stability_limit_omega_dt(IntegratorKind::gear_pc6)) {
      EXPECT_LT(fit.final_over_initial, 1.0) << "z = " << z;
    } else {
      EXPECT_GT(fit.final_over_initial, 1.0) << "z = " << z;
    }
    if (z > 0.35) {
      EXPECT_GT(fit.final_over_initial, 1e3) << "three orders of magnitude at 0.40";
    }
  }
}

// Verlet on the pair: at 1.9 the modified energy K = v^2/(1-a) + w^2 s^2 (a = (w dt)^2/4) is
// conserved to rounding and E stays in [(1-a) E0, E0] (starting at s' = 0); at 2.1 the root
// lambda = 1 - z^2/2 - sqrt((1-z^2/2)^2-1) = -1.877 makes E grow by lambda^2 = 3.52 per step.
TEST(IntegratorStability, VerletPairStableAt19UnstableAt21) {
  ThreadCount one(1);
  {
    AxialPair pair(1e-2);
    auto& p = pair.s.particles;
    const double z = 1.9, a = z * z / 4.0, dt = z / pair.omega;
    ForceField ff(unbreakable_beams(), p, pair.s.beams, default_skin(p));
    const double e0 = pair.energy(ff);
    auto invariant = [&] {
      const double s = p.position_m[1].x() - p.position_m[0].x() - kSpacing;
      const double v = p.velocity_m_s[1].x() - p.velocity_m_s[0].x();
      return v * v / (1.0 - a) + pair.omega * pair.omega * s * s;
    };
    const double k0 = invariant();
    double kdev = 0.0, emin = 1e300, emax = 0.0;
    run_verlet(p, pair.s.beams, ff, dt, 20000, [&](long) {
      kdev = std::max(kdev, std::abs(invariant() / k0 - 1.0));
      const double e = pair.energy(ff) / e0;
      emin = std::min(emin, e);
      emax = std::max(emax, e);
    });
    std::printf("[Verlet pair] omega*dt = 1.9: |K/K0 - 1| <= %.3e over 20000 steps, E/E0 in [%.4f, %.4f] "
                "(theory [%.4f, 1])\n",
                kdev, emin, emax, 1.0 - a);
    // Rounding: x1 ~ L carries 1e-16 L per step against s ~ 1e-2 L, i.e. 1e-14 relative per step;
    // a random walk over 2e4 steps times the condition 1/(1-a) = 10 gives ~1e-11. Bound 1e-9.
    EXPECT_LT(kdev, 1e-9);
    EXPECT_LT(emax, 1.0 + 1e-9);
    EXPECT_GT(emin, (1.0 - a) * (1.0 - 1e-9));
  }
  {
    // Amplitude 1e-8 L: after 20 steps |s| ~ 1e-8 * 1.877^20 = 3e-3 L, still linear; rounding of
    // x1 ~ L (1e-16 L) is 1e-8 of s.
    AxialPair pair(1e-8);
    auto& p = pair.s.particles;
    const double z = 2.1, dt = z / pair.omega;
    const double c = 1.0 - z * z / 2.0;
    const double lambda = c - std::sqrt(c * c - 1.0);
    ForceField ff(unbreakable_beams(), p, pair.s.beams, default_skin(p));
    const double e0 = pair.energy(ff);
    double e10 = 0.0, e20 = 0.0;
    run_verlet(p, pair.s.beams, ff, dt, 20, [&](long n) {
      if (n == 10) e10 = pair.energy(ff);
      if (n == 20) e20 = pair.energy(ff);
    });
    const double rate = std::pow(e20 / e10, 0.1);
    std::printf("[Verlet pair] omega*dt = 2.1: E_20/E_0 = %.3e, growth per step %.5f (theory lambda^2 = %.5f)\n",
                e20 / e0, rate, lambda * lambda);
    EXPECT_GT(e20 / e0, 1e10);
    // After 10 steps the other root's share has fallen by (1/lambda^2)^10 = 3e-6: rate = lambda^2.
    EXPECT_NEAR(rate, lambda * lambda, 1e-4 * lambda * lambda);
  }
}
