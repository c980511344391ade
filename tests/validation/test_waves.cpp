// Validation of wave propagation along a bonded chain (SPEC §5.2 "elastic wave"; VALIDATION.md
// "Waves and time steps"): a straight chain of spheres joined by beams, pushed at one end, carries
// a longitudinal front at the long-wave speed c = l0 sqrt(k_axial/m), k_axial = E_b A/l0 (P2).
//
// Set-up. Sphere 0 is driven (Mobility::driven) at a small constant velocity v_p along the chain
// axis (strain v_p/c ~ 6e-5); the others start at rest. Along a straight chain an axial motion
// exerts only axial forces (no bending, no torsion), so this is exactly the 1D mass–spring chain
// with k = EA/l0: omega(q) = 2 sqrt(k/m) |sin(q l0/2)|.
//
// Arrival. The step response of that chain is v_n(t) = v_p int_0^{2 w0 t} (2n/s) J_{2n}(s) ds
// (w0 = sqrt(k/m); Schrödinger's solution). Dispersion spreads the front: near s = 2n it is the
// Airy integral v_n ~ v_p int_z^inf Ai, with z ~ (n - w0 t)/n^{1/3}. The level v_p/3 is reached at
// z = 0 (int_0^inf Ai = 1/3), i.e. at t = n/w0 exactly to leading order, whereas the half level sits
// at z ~ -0.4, i.e. lags by ~ n^{1/3}/w0 and would bias a linear fit of t_n versus distance. So the
// arrival is the first time v_n >= v_p/3 (interpolated linearly between steps), and the speed is
// the slope of a least-squares line through (n l0, t_n) for n = 100..500, so that any start-up
// offset drops out. The half-level fit is printed for comparison.
//
// Error budget: the next term of the Airy expansion shifts the 1/3 crossing by an offset that
// falls as n^{-1/3} (measured: t w0 - n = -0.024 at n = 100, -0.014 at n = 500), so it tilts the
// fitted line by at most ~0.1/400 = 2.5e-4 over n = 100..500 (measured 2e-5); the step
// interpolation error is below dt ~ 0.03/w0 per arrival, < 1e-4 of the 400/w0 baseline; the
// integrators leave the long-wave speed unchanged (Verlet: omega_num = omega (1 + (omega dt)^2/24),
// no relative shift as q -> 0). Tolerance 5e-4 (the task allows 2 %). The half-level fit lags as
// n^{1/3} and is ~1.7e-3 slow: it is printed, not asserted.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "fragsim/engine/beams.hpp"
#include "fragsim/engine/forces.hpp"
#include "fragsim/engine/integrators.hpp"
#include "fragsim/engine/lattice.hpp"
#include "fragsim/engine/simulation.hpp"
#include "fragsim/engine/timestep.hpp"
#include "support/study_constants.hpp"

using namespace fragsim;
using namespace fragsim::test;  // the study's constants (support/study_constants.hpp)

namespace {

// The study's values (SPEC §3): support/study_constants.hpp.
constexpr double kSpeedTol = 5e-4;  // see the error budget above

const char* name(IntegratorKind k) { return k == IntegratorKind::velocity_verlet ? "verlet" : "gear_pc6"; }

/// Least-squares slope of y against x.
double slope(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    sx += x[k];
    sy += y[k];
    sxx += x[k] * x[k];
    sxy += x[k] * y[k];
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

class WaveChain : public ::testing::TestWithParam<IntegratorKind> {};

TEST_P(WaveChain, FrontTravelsAtLongWaveSpeed) {
  const int n_spheres = 560;
  const std::vector<int> monitors = {100, 150, 200, 250, 300, 350, 400, 450, 500};
  BondedSpecimen s = straight_chain(n_spheres, kBeamLength_m, kR1_m, kDensity_kg_m3);
  const BeamLaw law{kBeamYoungsModulus_Pa, kBeamShearModulus_Pa, BeamSection{kBeamDiameter_m}};
  const double m = s.particles.mass_kg[0];
  const double k_axial = kBeamYoungsModulus_Pa * law.section.area_m2() / kBeamLength_m;  // (P2): F = EA eps = (EA/l0) dL
  const double w0 = std::sqrt(k_axial / m);
  const double c = kBeamLength_m * w0;  // long-wave speed
  const double v_push = 0.1;  // m/s: strain v_push/c ~ 6e-5

  s.particles.mobility[0] = Mobility::driven;
  s.particles.velocity_m_s[0] = Vec3(v_push, 0, 0);
  ForceModel model;
  model.beams = law;
  model.breaking = false;
  const FrequencyBound bound = estimate_max_frequency(s.particles, s.beams, model, 0.0, 1);
  SimulationConfig cfg;
  cfg.integrator = GetParam();
  cfg.dt_s = 0.1 / bound.omega_max_rad_s;  // omega dt <= 0.1 for every mode (Gear limit 0.313)
  Simulation sim(std::move(s.particles), std::move(s.beams), model, cfg);

  const std::vector<double> levels = {1.0 / 3.0, 0.5};
  std::vector<std::vector<double>> arrival(levels.size(), std::vector<double>(monitors.size(), -1.0));
  std::vector<double> prev_v(monitors.size(), 0.0);
  double prev_t = 0.0;
  const auto max_steps = static_cast<std::int64_t>(1.3 * monitors.back() / w0 / cfg.dt_s);
  double max_lateral = 0.0;
  for (std::int64_t step = 0; step < max_steps && arrival[1].back() < 0.0; ++step) {
    sim.step();
    const ParticleStore& p = sim.particles();
    const double t = sim.time_s();
    for (std::size_t k = 0; k < monitors.size(); ++k) {
      const double v = p.velocity_m_s[monitors[k]].x();
      for (std::size_t l = 0; l < levels.size(); ++l) {
        const double level = levels[l] * v_push;
        if (arrival[l][k] < 0.0 && v >= level)
          arrival[l][k] = prev_t + (t - prev_t) * (level - prev_v[k]) / (v - prev_v[k]);
      }
      prev_v[k] = v;
      max_lateral = std::max({max_lateral, p.velocity_m_s[monitors[k]].tail<2>().norm(),
                              p.angular_velocity_rad_s[monitors[k]].norm() * kBeamLength_m});
    }
    prev_t = t;
  }

  std::vector<double> distance;
  for (int n : monitors) distance.push_back(n * kBeamLength_m);
  std::printf("[wave %s] %d spheres, dt=%.3e s (omega_max dt=0.1), c theory = l0 sqrt(k/m) = %.4f m/s\n",
              name(GetParam()), n_spheres, cfg.dt_s, c);
  double fitted[2] = {0.0, 0.0};
  for (std::size_t l = 0; l < levels.size(); ++l) {
    for (std::size_t k = 0; k < monitors.size(); ++k)
      ASSERT_GT(arrival[l][k], 0.0) << "front never reached sphere " << monitors[k];
    fitted[l] = 1.0 / slope(distance, arrival[l]);
    std::printf("[wave %s] level %.3f v_p: arrivals", name(GetParam()), levels[l]);
    for (std::size_t k = 0; k < monitors.size(); ++k)
      std::printf(" n=%d:%.4f", monitors[k], arrival[l][k] * w0 - monitors[k]);
    std::printf(" (t w0 - n); fitted c = %.4f m/s (rel %+.2e)\n", fitted[l], fitted[l] / c - 1.0);
  }
  EXPECT_NEAR(fitted[0] / c, 1.0, kSpeedTol) << "front speed from the v_p/3 arrivals";
  EXPECT_LT(max_lateral, 1e-12 * v_push) << "axial push must not excite lateral or rotational motion";
}

INSTANTIATE_TEST_SUITE_P(Wave, WaveChain,
                         ::testing::Values(IntegratorKind::velocity_verlet, IntegratorKind::gear_pc6),
                         [](const auto& info) { return std::string(name(info.param)); });

}  // namespace
