// Engine demo scene: a small bonded FCC block with Weibull thresholds hits the plate.
// Prints what it did. Replaced by the stage pipeline (pack -> bond -> calibrate -> impact).
#include <cstdio>
#include <omp.h>

#include "fragsim/engine/lattice.hpp"
#include "fragsim/engine/simulation.hpp"
#include "fragsim/engine/weibull.hpp"

using namespace fragsim;

int main() {
  const double d = 0.5e-3, rho = 3000.0, v_impact = 100.0;
  BondedSpecimen s = fcc_block(6, 6, 6, d, 0.5 * d, rho);
  draw_thresholds(s.beams, {0.02, 3.0}, {3.0 * M_PI / 180.0, 3.0}, 42);
  double z_min = 1e9;
  for (auto& x : s.particles.position_m) z_min = std::min(z_min, x.z());
  for (std::size_t i = 0; i < s.particles.size(); ++i) s.particles.velocity_m_s[i] = Vec3(0, 0, -v_impact);

  ForceModel model;
  model.beams = BeamLaw{6e9, 6e9, BeamSection{d}};
  model.contacts = HertzContactLaw{3e9 / (1 - 0.2 * 0.2), 0.25, 0.05, 1.0};
  model.plate = Plate{z_min - 0.5 * d, HertzContactLaw{effective_modulus(3e9, 0.2, 70e9, 0.2), 0.25, 0, 0}};
  SimulationConfig cfg;
  cfg.integrator = IntegratorKind::velocity_verlet;
  cfg.dt_s = 1e-8;
  cfg.contact_overlap_ref_m = 0.05 * d;
  Simulation sim(std::move(s.particles), std::move(s.beams), model, cfg);
  std::printf("demo: %zu spheres, %zu beams, %d threads\n", sim.particles().size(), sim.beams().size(),
              omp_get_max_threads());
  std::printf("demo: dt = %.3g s, critical dt (verlet) = %.3g s, stiffest beam mode: %s\n", cfg.dt_s,
              sim.time_step().dt_critical_s, sim.time_step().bound.beam_mode.c_str());
  const double e0 = sim.kinetic_energy().total();
  const int steps = 3000;
  for (int k = 1; k <= steps; ++k) {
    sim.step();
    if (k % 1000 == 0) {
      const auto el = sim.elastic_energy();
      std::printf("demo: t = %5.2f us  kinetic %.4e J  beams %.3e J  contacts %.3e J  dissipated %.3e J  broken %zu\n",
                  sim.time_s() * 1e6, sim.kinetic_energy().total(), el.beams_J, el.contacts_J,
                  sim.dissipated_J(), sim.break_events().size());
    }
  }
  std::printf("demo: initial kinetic energy %.4e J; %zu of %zu beams broken after %d steps\n", e0,
              sim.break_events().size(), sim.beams().size(), steps);
  return 0;
}
