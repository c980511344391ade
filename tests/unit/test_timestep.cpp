// Unit tests of the critical time step (timestep.hpp) and of Simulation's guards (simulation.hpp):
// estimate_max_frequency against eigenvalues computed here independently (finite-difference
// stiffness of the actual force field, mass-normalised, Eigen), check_time_step and the integrator
// limits (VALIDATION.md "Waves and time steps"), UnstableTimeStep and NonFiniteState.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <regex>
#include <string>
#include <vector>

#include "fragsim/engine/beams.hpp"
#include "fragsim/engine/forces.hpp"
#include "fragsim/engine/integrators.hpp"
#include "fragsim/engine/lattice.hpp"
#include "fragsim/engine/particles.hpp"
#include "fragsim/engine/simulation.hpp"
#include "fragsim/engine/timestep.hpp"
#include "support/study_constants.hpp"

using namespace fragsim;

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
// Study values (SPEC §3, support/study_constants.hpp), short names for the formulas below.
constexpr double kD = test::kBeamDiameter_m, kE = test::kBeamYoungsModulus_Pa, kG = test::kBeamShearModulus_Pa;
constexpr double kL = test::kBeamLength_m, kR = test::kR1_m, kRho = test::kDensity_kg_m3;

BeamLaw study_law(BendingVariant v) { return BeamLaw{kE, kG, BeamSection{kD}, v}; }
const char* name_of(BendingVariant v) {
  return v == BendingVariant::euler_bernoulli ? "euler_bernoulli" : "study_literal";
}
constexpr BendingVariant kVariants[2] = {BendingVariant::euler_bernoulli,
                                         BendingVariant::study_literal};

ForceModel beam_model(BendingVariant v) {
  ForceModel m;
  m.beams = study_law(v);
  m.breaking = false;
  return m;
}

/// Stiffness of the whole assembly by central differences of the loads the ForceField computes:
/// K_ab = -(f_a(u + h e_b) - f_a(u - h e_b)) / (2h), DOFs (x_i, phi_i) per sphere, rotations
/// applied as q -> quat_from_rotation_vector(phi) q; h = h_hat L for translations, h_hat for
/// rotations.
Eigen::MatrixXd fd_stiffness(const ParticleStore& p0, const BeamStore& b, const ForceModel& model,
                             double h_hat) {
  const int n = static_cast<int>(p0.size());
  Eigen::MatrixXd K(6 * n, 6 * n);
  ParticleStore p = p0;
  BeamStore beams = b;
  ForceField field(model, p, beams, 0.1 * kL);
  auto loads = [&](ParticleStore& q) {
    field.update_neighbors(q);
    field.compute(q, beams, 0.0, nullptr);
    Eigen::VectorXd f(6 * n);
    for (int i = 0; i < n; ++i) {
      f.segment<3>(6 * i) = q.force_N[i];
      f.segment<3>(6 * i + 3) = q.torque_N_m[i];
    }
    return f;
  };
  for (int col = 0; col < 6 * n; ++col) {
    const int i = col / 6, k = col % 6;
    const double h = k < 3 ? h_hat * kL : h_hat;
    Eigen::VectorXd fp, fm;
    for (int sign : {+1, -1}) {
      p = p0;
      if (k < 3) p.position_m[i][k] += sign * h;
      else p.orientation[i] = quat_from_rotation_vector(sign * h * Vec3::Unit(k - 3)) * p0.orientation[i];
      (sign > 0 ? fp : fm) = loads(p);
    }
    K.col(col) = -(fp - fm) / (2.0 * h);
  }
  return K;
}

struct Spectrum {
  double lambda_max;   ///< largest eigenvalue of M^-1/2 K M^-1/2 (omega^2)
  double lambda_tol;   ///< bound on its FD error (Weyl: |d lambda| <= ||dK~||_F)
  double asymmetry;    ///< max |K~ - K~^T| relative to lambda_max
};

/// Mass-normalised spectrum of the FD stiffness with an FD error bound. Per-entry error of one beam
/// in energy units K_hat_ab = K_ab l_a l_b (l = L or 1 rad), from tests/unit/test_beam.cpp:
/// 2 (h_hat^2/6 · 100 S + 8 eps S / h_hat), S = EA L; an entry collects at most `max_degree` beams.
Spectrum spectrum(const ParticleStore& p, const Eigen::MatrixXd& K, double h_hat, int max_degree) {
  const int N = static_cast<int>(K.rows());
  Eigen::VectorXd inv_sqrt_m(N), l(N);
  for (int a = 0; a < N; ++a) {
    const int i = a / 6;
    const bool tr = (a % 6) < 3;
    inv_sqrt_m[a] = 1.0 / std::sqrt(tr ? p.mass_kg[i] : p.inertia_kg_m2[i]);
    l[a] = tr ? kL : 1.0;
  }
  const Eigen::MatrixXd Kt = inv_sqrt_m.asDiagonal() * K * inv_sqrt_m.asDiagonal();
  const Eigen::MatrixXd Ks = 0.5 * (Kt + Kt.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Ks, Eigen::EigenvaluesOnly);
  const double S = kE * (std::numbers::pi * kD * kD / 4.0) * kL;
  const double h = h_hat;
  const double e_hat = max_degree * 2.0 * (h * h / 6.0 * 100.0 * S + 8.0 * kEps * S / h);
  double frob2 = 0.0;
  for (int a = 0; a < N; ++a)
    for (int c = 0; c < N; ++c) {
      const double e = e_hat / (l[a] * l[c]) * inv_sqrt_m[a] * inv_sqrt_m[c];
      frob2 += e * e;
    }
  Spectrum s;
  s.lambda_max = es.eigenvalues().maxCoeff();
  s.lambda_tol = std::sqrt(frob2);
  s.asymmetry = (Kt - Kt.transpose()).cwiseAbs().maxCoeff() / s.lambda_max;
  return s;
}

int max_beams_per_sphere(const ParticleStore& p, const BeamStore& b) {
  std::vector<int> deg(p.size(), 0);
  for (std::size_t k = 0; k < b.size(); ++k) {
    ++deg[b.end_i[k]];
    ++deg[b.end_j[k]];
  }
  return *std::max_element(deg.begin(), deg.end());
}

/// Two spheres (D1 and D2 = 0.95 D1, SPEC §2) joined by one beam of length L in a random direction,
/// with random orientations (the rest frames absorb them).
BondedSpecimen one_beam(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  BondedSpecimen s;
  const Vec3 n = Vec3(g(rng), g(rng), g(rng)).normalized();
  s.particles.add_sphere(Vec3(1e-4, 2e-4, -3e-4), kR, kRho);
  s.particles.add_sphere(Vec3(1e-4, 2e-4, -3e-4) + kL * n, 0.95 * kR, kRho);
  for (auto& q : s.particles.orientation)
    q = quat_from_rotation_vector(Vec3(g(rng), g(rng), g(rng)));
  s.beams.add_beam_at_rest(s.particles, 0, 1, 1e9, 1e9);
  return s;
}

/// All decimal numbers in a message.
std::vector<double> numbers_in(const std::string& text) {
  static const std::regex number(R"([-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?)");
  std::vector<double> out;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), number); it != std::sregex_iterator(); ++it)
    out.push_back(std::stod(it->str()));
  return out;
}
bool contains_number(const std::string& text, double value, double rel) {
  for (double x : numbers_in(text))
    if (std::abs(x - value) <= rel * std::abs(value)) return true;
  return false;
}

/// Spectral radius of a real matrix.
template <class M>
double spectral_radius(const M& A) {
  return Eigen::EigenSolver<M>(A, false).eigenvalues().cwiseAbs().maxCoeff();
}

/// Velocity Verlet on x'' = -w^2 x with w dt = z: one step as a 2x2 matrix on (x, v dt).
Eigen::Matrix2d verlet_step(double z) {
  Eigen::Matrix2d kick_half, drift;
  kick_half << 1, 0, -0.5 * z * z, 1;
  drift << 1, 1, 0, 1;
  return kick_half * drift * kick_half;
}

/// 6-value Gear predictor–corrector on x'' = -w^2 x, w dt = z (VALIDATION.md): predictor
/// r_k <- sum_{j>=k} C(j,k) r_j, Delta = a dt^2/2 - r_2 with a = -w^2 r_0(predicted),
/// corrector r_k <- r_k + c_k Delta.
Eigen::Matrix<double, 6, 6> gear_step(double z) {
  Eigen::Matrix<double, 6, 6> P = Eigen::Matrix<double, 6, 6>::Zero();
  for (int k = 0; k < 6; ++k)
    for (int j = k; j < 6; ++j) {
      double binom = 1.0;
      for (int t = 1; t <= k; ++t) binom = binom * (j - k + t) / t;
      P(k, j) = binom;
    }
  Eigen::Matrix<double, 6, 1> c, g = Eigen::Matrix<double, 6, 1>::Zero();
  c << 3.0 / 16.0, 251.0 / 360.0, 1.0, 11.0 / 18.0, 1.0 / 6.0, 1.0 / 60.0;
  g[0] = -0.5 * z * z;
  g[2] = -1.0;
  return (Eigen::Matrix<double, 6, 6>::Identity() + c * g.transpose()) * P;
}

/// Largest z such that the step matrix has spectral radius <= 1 + 1e-12 on (0, z]: scan, bisect.
template <class F>
double stability_threshold(F step, double z_max) {
  const double dz = 1e-3;
  double z = dz;
  while (z < z_max && spectral_radius(step(z)) <= 1.0 + 1e-12) z += dz;
  double lo = z - dz, hi = z;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (spectral_radius(step(mid)) <= 1.0 + 1e-12 ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace

// One beam between two spheres: omega_beam is the highest mode of the 12x12 single-beam problem.
TEST(TimeStep, SingleBeamFrequencyIsLargestEigenvalue) {
  std::mt19937_64 rng(41);
  const double h_hat = 1e-5;
  for (BendingVariant variant : kVariants) {
    for (int trial = 0; trial < 3; ++trial) {
      const BondedSpecimen s = one_beam(rng);
      const ForceModel model = beam_model(variant);
      const FrequencyBound bound = estimate_max_frequency(s.particles, s.beams, model, 0.0, 1);
      const Eigen::MatrixXd K = fd_stiffness(s.particles, s.beams, model, h_hat);
      const Spectrum sp = spectrum(s.particles, K, h_hat, 1);
      const double lambda = bound.omega_beam_rad_s * bound.omega_beam_rad_s;
      // The engine's own rounding is eps-level; the FD error bound dominates.
      EXPECT_NEAR(lambda, sp.lambda_max, sp.lambda_tol + 64.0 * kEps * lambda)
          << name_of(variant) << " trial " << trial;
      EXPECT_LE(sp.asymmetry, 2.0 * sp.lambda_tol / sp.lambda_max);
      // Two spheres, one beam: the per-sphere sum is that beam's eigenvalue.
      EXPECT_EQ(bound.omega_max_rad_s, bound.omega_beam_rad_s);
      EXPECT_EQ(bound.omega_contact_rad_s, 0.0);
      if (trial == 0)
        std::printf("[timestep one beam %s] omega_beam = %.9e rad/s (%s), FD eigen-solve %.9e rad/s, "
                    "relative difference %.1e (bound %.1e)\n",
                    name_of(variant), bound.omega_beam_rad_s, bound.beam_mode.c_str(),
                    std::sqrt(sp.lambda_max), std::abs(lambda - sp.lambda_max) / sp.lambda_max,
                    sp.lambda_tol / sp.lambda_max);
    }
  }
  // VALIDATION.md: for a sphere of diameter d on a beam of diameter d, length d, rotational modes
  // set the time step.
  const BondedSpecimen s = one_beam(rng);
  const FrequencyBound eb =
      estimate_max_frequency(s.particles, s.beams, beam_model(BendingVariant::euler_bernoulli), 0.0, 1);
  EXPECT_NE(eb.beam_mode, "axial");
}

// A bonded FCC block (2x2x2 cells, 32 spheres): the bound omega_max is >= the true highest
// frequency of the assembly, and no more than sqrt(max beams per sphere) times it, because
// lambda_true >= max_b lambda_b (adding PSD beam stiffnesses cannot lower the top eigenvalue) and
// omega_max^2 = max_i sum_{b at i} lambda_b <= deg_max max_b lambda_b.
TEST(TimeStep, BoundHoldsForFccBlock) {
  std::mt19937_64 rng(43);
  const double h_hat = 1e-5;
  for (BendingVariant variant : kVariants) {
    for (int masses = 0; masses < 2; ++masses) {
      BondedSpecimen s = fcc_block(2, 2, 2, kL, kR, kRho);
      if (masses == 1) {  // heterogeneous masses and inertias: the bound must still hold
        std::uniform_real_distribution<double> u(0.5, 2.0);
        for (std::size_t i = 0; i < s.particles.size(); ++i) {
          s.particles.mass_kg[i] *= u(rng);
          s.particles.inertia_kg_m2[i] *= u(rng);
        }
      }
      const ForceModel model = beam_model(variant);
      const int deg = max_beams_per_sphere(s.particles, s.beams);
      const FrequencyBound bound = estimate_max_frequency(s.particles, s.beams, model, 0.0, 1);
      const Eigen::MatrixXd K = fd_stiffness(s.particles, s.beams, model, h_hat);
      const Spectrum sp = spectrum(s.particles, K, h_hat, deg);
      const double omega_true = std::sqrt(sp.lambda_max);
      const double rel = 0.5 * sp.lambda_tol / sp.lambda_max;  // relative FD error of omega
      const double ratio = bound.omega_max_rad_s / omega_true;
      EXPECT_GE(ratio, 1.0 - rel) << name_of(variant) << (masses ? " random masses" : "");
      EXPECT_LE(ratio, std::sqrt(static_cast<double>(deg)) * (1.0 + rel));
      EXPECT_LE(bound.omega_beam_rad_s, omega_true * (1.0 + rel));  // a single beam is below
      EXPECT_LE(sp.asymmetry, 2.0 * sp.lambda_tol / sp.lambda_max);
      std::printf("[timestep fcc 2x2x2 %s%s] %zu spheres, %zu beams, <= %d per sphere: omega_true = "
                  "%.6e, omega_max = %.6e rad/s, ratio %.4f (sqrt(%d) = %.3f), omega_beam/omega_true "
                  "%.4f; FD error %.1e\n",
                  name_of(variant), masses ? ", random masses" : "", s.particles.size(),
                  s.beams.size(), deg, omega_true, bound.omega_max_rad_s, ratio, deg,
                  std::sqrt(static_cast<double>(deg)), bound.omega_beam_rad_s / omega_true, rel);
    }
  }
}

// The integrators' limits on x'' = -omega^2 x: Verlet 2 (VALIDATION.md), Gear PC6 0.313
// (integrators.hpp), both recomputed here from the step matrices.
TEST(TimeStep, IntegratorStabilityLimits) {
  EXPECT_EQ(stability_limit_omega_dt(IntegratorKind::velocity_verlet), 2.0);
  EXPECT_NEAR(stability_limit_omega_dt(IntegratorKind::gear_pc6), 0.313, 5e-4);
  const double z_verlet = stability_threshold(verlet_step, 3.0);
  const double z_gear = stability_threshold(gear_step, 1.0);
  std::printf("[timestep limits] spectral radius <= 1 up to omega dt = %.5f (Verlet), %.5f (Gear "
              "PC6); engine uses %.4f and %.4f\n",
              z_verlet, z_gear, stability_limit_omega_dt(IntegratorKind::velocity_verlet),
              stability_limit_omega_dt(IntegratorKind::gear_pc6));
  // Verlet: |trace| = |2 - z^2| <= 2 exactly up to z = 2; the double root at z = 2 makes the
  // computed radius sensitive at sqrt(eps) level, so the threshold is found to ~1e-4.
  EXPECT_NEAR(z_verlet, 2.0, 1e-3);
  // Gear: the engine's constant is a lower bound of the computed threshold within its 4 digits.
  EXPECT_NEAR(z_gear, stability_limit_omega_dt(IntegratorKind::gear_pc6), 1e-3);
  EXPECT_GT(spectral_radius(gear_step(0.48)), 1.0 + 1e-6);  // "about 0.48" is not stable
}

/// The engine's velocity Verlet on x'' = -x - c v (w = 1): the force of a step is evaluated with
/// the half-step velocity and kept for the next step's first kick, so one step is a 3x3 map on
/// (x, v, a): v_h = v + dt a / 2, x' = x + dt v_h, a' = -x' - c v_h, v' = v_h + dt a' / 2.
Eigen::Matrix3d damped_verlet_step(double dt, double c) {
  Eigen::Matrix3d m;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(k);
    const double v_h = e[1] + 0.5 * dt * e[2], x = e[0] + dt * v_h, a = -x - c * v_h;
    m.col(k) << x, v_h + 0.5 * dt * a, a;
  }
  return m;
}

// The damped critical step (Belytschko, Liu & Moran, eq. 6.2.15) against the stability threshold
// of the engine's own Verlet update, computed here from its amplification matrix: the formula is
// that threshold, from undamped (zeta = 0: 2 / omega) to a dashpot-dominated step (zeta = 100).
TEST(TimeStep, DampedCriticalStepIsVerletThreshold) {
  for (double zeta : {0.0, 0.01, 0.1, 0.5, 1.0, 3.0, 10.0, 100.0}) {
    FrequencyBound bound;
    bound.omega_max_rad_s = 1.0;
    bound.damping_rate_1_s = 2.0 * zeta;
    const double formula = critical_step_s(IntegratorKind::velocity_verlet, bound);
    const double threshold =
        stability_threshold([&](double dt) { return damped_verlet_step(dt, 2.0 * zeta); }, 3.0);
    std::printf("[timestep damped] zeta %6.2f: critical step %.6f, Verlet threshold %.6f\n", zeta, formula, threshold);
    // The bisection converges to 2^-60 of the 1e-3 bracket; the radius test's 1e-12 slack moves
    // a simple root by ~1e-12 relative, 1e-6 allows for it. At zeta = 0 the double root at dt = 2
    // makes the radius sensitive at sqrt(eps) (as in IntegratorStabilityLimits): 1e-3 there.
    EXPECT_NEAR(formula, threshold, (zeta == 0.0 ? 1e-3 : 1e-6) * formula) << "zeta " << zeta;
    EXPECT_LE(spectral_radius(damped_verlet_step(0.999 * formula, 2.0 * zeta)), 1.0 + 1e-12);
    EXPECT_GT(spectral_radius(damped_verlet_step(1.01 * formula, 2.0 * zeta)), 1.0 + 1e-9);
  }
  FrequencyBound dashpot;  // no stiffness: the dashpot's own limit 2 / c
  dashpot.damping_rate_1_s = 4.0;
  EXPECT_DOUBLE_EQ(critical_step_s(IntegratorKind::velocity_verlet, dashpot), 0.5);
}

// The damping a scene brings is in the bound: a Tsuji contact of gamma_n = 1e6 (a damping ratio
// far above 1) makes the study's step unstable, and check_time_step says it is the damping.
TEST(TimeStep, ContactDampingEntersTheBound) {
  ParticleStore p;
  p.add_sphere(Vec3::Zero(), kR, kRho);
  p.add_sphere(Vec3(2 * kR, 0, 0), kR, kRho);
  ForceModel model;
  model.contacts = HertzContactLaw{3e9, 0.0, 0.0, 0.0, DampingLaw::tsuji};
  const double overlap = 1e-6;
  const FrequencyBound undamped = estimate_max_frequency(p, BeamStore{}, model, overlap, 1);
  EXPECT_EQ(undamped.damping_rate_1_s, 0.0);
  model.contacts->damping_normal = 1e6;
  const FrequencyBound damped = estimate_max_frequency(p, BeamStore{}, model, overlap, 1);
  EXPECT_EQ(damped.omega_max_rad_s, undamped.omega_max_rad_s);
  EXPECT_GT(damped.damping_ratio(), 1e5);
  EXPECT_EQ(damped.damping_source, DampingSource::normal_contact);
  const double dt = 0.5 * critical_step_s(IntegratorKind::velocity_verlet, undamped);
  try {
    (void)check_time_step(dt, IntegratorKind::velocity_verlet, damped);
    ADD_FAILURE() << "no UnstableTimeStep with gamma_n = 1e6";
  } catch (const UnstableTimeStep& e) {
    EXPECT_NE(std::string(e.what()).find("normal contact damping"), std::string::npos) << e.what();
    EXPECT_GT(e.bound().damping_ratio(), 1e5);
  }
  // The viscous law's rate is gamma itself, whatever the overlap; drag adds its rate.
  model.contacts = HertzContactLaw{3e9, 250.0, 0.0, 0.0, DampingLaw::viscous};
  model.drag_rate_1_s = 1000.0;
  const FrequencyBound viscous = estimate_max_frequency(p, BeamStore{}, model, overlap, 1);
  EXPECT_DOUBLE_EQ(viscous.damping_rate_1_s, 1250.0);
  EXPECT_EQ(viscous.damping_source, DampingSource::drag);
}

// A stability limit must not exceed the true threshold, or check_time_step accepts a step at which
// the integrator grows. The computed Gear threshold is 0.31297; the engine's 0.3130 is rounded up
// (spectral radius 1 + 1.5e-9 there: harmless in practice, but not a bound).
TEST(TimeStep, GearLimitIsConservative) {
  const double z_gear = stability_threshold(gear_step, 1.0);
  const double limit = stability_limit_omega_dt(IntegratorKind::gear_pc6);
  std::printf("[timestep gear] engine limit %.5f, threshold %.5f, spectral radius - 1 at the engine "
              "limit: %.2e\n",
              limit, z_gear, spectral_radius(gear_step(limit)) - 1.0);
  EXPECT_LE(limit, z_gear);
  EXPECT_LE(spectral_radius(gear_step(limit)) - 1.0, 1e-12);
}

// check_time_step: dt_critical = limit / omega_max; above it UnstableTimeStep names both numbers.
TEST(TimeStep, CheckTimeStepThrowsAboveCritical) {
  std::mt19937_64 rng(47);
  const BondedSpecimen s = one_beam(rng);
  const ForceModel model = beam_model(BendingVariant::euler_bernoulli);
  const FrequencyBound bound = estimate_max_frequency(s.particles, s.beams, model, 0.0, 1);
  for (IntegratorKind kind : {IntegratorKind::velocity_verlet, IntegratorKind::gear_pc6}) {
    const double dt_crit = stability_limit_omega_dt(kind) / bound.omega_max_rad_s;
    const TimeStepCheck ok = check_time_step(0.99 * dt_crit, kind, bound);
    EXPECT_EQ(ok.dt_critical_s, dt_crit);
    EXPECT_NO_THROW(check_time_step(dt_crit, kind, bound));
    const double dt = 1.01 * dt_crit;
    try {
      (void)check_time_step(dt, kind, bound);
      ADD_FAILURE() << "no UnstableTimeStep at dt = 1.01 dt_critical";
    } catch (const UnstableTimeStep& e) {
      const std::string msg = e.what();
      // Printed with 6 significant digits: relative 5e-6.
      EXPECT_TRUE(contains_number(msg, dt, 1e-5)) << msg;
      EXPECT_TRUE(contains_number(msg, dt_crit, 1e-5)) << msg;
      std::printf("[timestep] %s\n", msg.c_str());
    }
  }
  for (double bad : {0.0, -1e-9, std::nan(""), std::numeric_limits<double>::infinity()})
    EXPECT_THROW(check_time_step(bad, IntegratorKind::velocity_verlet, bound), UnstableTimeStep);
}

// Simulation checks the step at construction, with the integrator's own limit: a dt between the Gear
// and the Verlet critical steps is accepted by Verlet and refused by Gear.
TEST(TimeStep, SimulationRefusesUnstableStep) {
  std::mt19937_64 rng(53);
  const BondedSpecimen s = one_beam(rng);
  const ForceModel model = beam_model(BendingVariant::euler_bernoulli);
  const FrequencyBound bound = estimate_max_frequency(s.particles, s.beams, model, 0.0, 1);
  const double dt_verlet = 2.0 / bound.omega_max_rad_s;
  const double dt_gear = stability_limit_omega_dt(IntegratorKind::gear_pc6) / bound.omega_max_rad_s;
  SimulationConfig cfg;
  cfg.dt_s = 1.05 * dt_verlet;
  try {
    Simulation sim(s.particles, s.beams, model, cfg);
    ADD_FAILURE() << "Simulation accepted dt = 1.05 dt_critical";
  } catch (const UnstableTimeStep& e) {
    EXPECT_TRUE(contains_number(e.what(), cfg.dt_s, 1e-5)) << e.what();
    EXPECT_TRUE(contains_number(e.what(), dt_verlet, 1e-5)) << e.what();
  }
  cfg.dt_s = 0.5 * dt_verlet;  // = 3.2 dt_gear
  ASSERT_GT(cfg.dt_s, dt_gear);
  {
    Simulation sim(s.particles, s.beams, model, cfg);
    EXPECT_EQ(sim.time_step().dt_critical_s, dt_verlet);
    EXPECT_NO_THROW(sim.run(10));
  }
  cfg.integrator = IntegratorKind::gear_pc6;
  EXPECT_THROW((void)Simulation(s.particles, s.beams, model, cfg), UnstableTimeStep);
  cfg.dt_s = 0.9 * dt_gear;
  Simulation sim(s.particles, s.beams, model, cfg);
  EXPECT_NEAR(sim.time_step().dt_critical_s, dt_gear, 1e-15 * dt_gear);
  EXPECT_NO_THROW(sim.run(10));
}

namespace {
/// A straight chain of 6 spheres with stable ids 1000 + 7 slot, and a Simulation at half the
/// critical step; ids differ from slots so that the message must name the id.
Simulation chain_simulation(IntegratorKind kind) {
  BondedSpecimen s = straight_chain(6, kL, kR, kRho);
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    s.particles.id[i] = 1000 + 7 * static_cast<std::int64_t>(i);
  s.particles.velocity_m_s[5] = Vec3(0.0, 0.1, 0.0);  // something moves
  const ForceModel model = beam_model(BendingVariant::euler_bernoulli);
  const FrequencyBound b = estimate_max_frequency(s.particles, s.beams, model, 0.0, 1);
  SimulationConfig cfg;
  cfg.integrator = kind;
  cfg.dt_s = 0.5 * stability_limit_omega_dt(kind) / b.omega_max_rad_s;
  return Simulation(s.particles, s.beams, model, cfg);
}

/// Runs `before` steps, injects a NaN into the x velocity of `slot`, steps once and returns the
/// NonFiniteState message ("" if none was thrown).
std::string nan_message(IntegratorKind kind, std::size_t slot, int before) {
  Simulation sim = chain_simulation(kind);
  sim.run(before);
  sim.mutable_particles().velocity_m_s[slot].x() = std::numeric_limits<double>::quiet_NaN();
  sim.particles_changed();
  try {
    sim.step();
  } catch (const NonFiniteState& e) {
    return e.what();
  }
  return "";
}

bool names_id_and_step(const std::string& msg, std::int64_t id, std::int64_t step) {
  return std::regex_search(msg, std::regex("id " + std::to_string(id) + "\\b")) &&
         std::regex_search(msg, std::regex("step " + std::to_string(step) + "\\b"));
}
}  // namespace

// A NaN injected into a velocity makes the next step throw NonFiniteState naming the sphere's id
// and the step. Here the sphere is the chain's first slot, so it is also the first non-finite one.
TEST(Simulation, NanVelocityThrowsNonFiniteState) {
  for (IntegratorKind kind : {IntegratorKind::velocity_verlet, IntegratorKind::gear_pc6}) {
    // Before the first step (Gear builds its history from the store then).
    const std::string first = nan_message(kind, 0, 0);
    EXPECT_TRUE(names_id_and_step(first, 1000, 1)) << to_string(kind) << ": '" << first << "'";
    std::printf("[simulation %s] %s\n", std::string(to_string(kind)).c_str(), first.c_str());
  }
  // Verlet reads the store every step: a NaN injected after 3 steps is caught at step 4.
  const std::string later = nan_message(IntegratorKind::velocity_verlet, 0, 3);
  EXPECT_TRUE(names_id_and_step(later, 1000, 4)) << "'" << later << "'";
}

// The message must name the sphere the NaN was injected into, not a neighbour that the NaN reached
// through a beam during the same step. With Verlet the injected sphere's position goes NaN in the
// drift, its beams then give NaN forces to its neighbours, and the post-force kick makes their
// velocities NaN too; reporting the lowest non-finite slot names the neighbour at slot 2.
TEST(Simulation, NonFiniteStateNamesTheSphereWhereTheNaNWasInjected) {
  const std::string msg = nan_message(IntegratorKind::velocity_verlet, 3, 2);
  EXPECT_FALSE(msg.empty());
  EXPECT_TRUE(names_id_and_step(msg, 1000 + 7 * 3, 3)) << "'" << msg << "'";
}

// Gear keeps its own history (scaled derivatives) and rewrites the store's velocities from it in
// the predictor, so a NaN written into the store after the first step is silently discarded instead
// of being reported: the state the caller sees and the state that is integrated disagree.
TEST(Simulation, GearDetectsNaNInjectedAfterStart) {
  const std::string msg = nan_message(IntegratorKind::gear_pc6, 0, 3);
  EXPECT_TRUE(names_id_and_step(msg, 1000, 4)) << "no NonFiniteState (message '" << msg << "')";
}
