// A scene's state and its step (Simulation::step): integrate (first half) -> neighbours -> beams and
// breaking -> pair contacts, plate and fields -> integrate (second half) -> energy accounts.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <utility>
#include <variant>
#include <vector>

#include "fragsim/engine/beams.hpp"
#include "fragsim/engine/forces.hpp"
#include "fragsim/engine/integrators.hpp"
#include "fragsim/engine/particles.hpp"
#include "fragsim/engine/timestep.hpp"

namespace fragsim {

struct SimulationConfig {
  IntegratorKind integrator = IntegratorKind::velocity_verlet;
  double dt_s = 1e-8;
  double neighbor_skin_m = 0.0;  ///< 0: 20 % of the mean sphere diameter
  /// Contact overlap at which the contact stiffness enters the critical step (0: ignore contacts),
  /// and how many such contacts a sphere may carry at once.
  double contact_overlap_ref_m = 0.0;
  int contacts_per_sphere = 1;
};

class NonFiniteState : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct KineticEnergy {
  double translation_J = 0.0;
  double rotation_J = 0.0;
  [[nodiscard]] double total() const { return translation_J + rotation_J; }
};

/// Everything that determines a run's future, for checkpoints (restore -> identical steps).
/// Neighbour lists are not part of it: forces do not depend on when a list was built.
struct SimulationState {
  ParticleStore particles;  ///< includes the last forces (Verlet's first half-kick uses them)
  std::vector<std::uint8_t> intact;
  IntegratorState integrator;  ///< the integrator's own history (opaque; empty for Verlet)
  double time_s = 0.0;
  std::int64_t step_index = 0;
  double dissipated_J = 0.0;
  double dissipated_power_W = 0.0;  ///< at the last force evaluation (trapezoidal rule)
  double beam_nonconservative_work_J = 0.0;
  double beam_nonconservative_power_W = 0.0;
  bool forces_current = false;
  std::vector<BreakEvent> breaks;
};

class Simulation {
 public:
  /// Checks the time step against the critical one (throws UnstableTimeStep).
  Simulation(ParticleStore particles, BeamStore beams, ForceModel model, SimulationConfig config);

  void step();
  void run(std::int64_t steps);

  [[nodiscard]] const ParticleStore& particles() const { return particles_; }
  /// Write access for scenes (driven layers, prescribed velocities). After writing, call
  /// particles_changed(): the next step then checks the store for non-finite values and re-seeds
  /// Gear's history of the changed spheres. Steps without it skip both (they check their own
  /// results).
  [[nodiscard]] ParticleStore& mutable_particles() { return particles_; }
  void particles_changed() { store_changed_ = true; }
  /// The store, moved out at the end of a run (the simulation is not stepped again).
  [[nodiscard]] ParticleStore release_particles() { return std::move(particles_); }
  /// Read only: the force field keeps which beams are intact (restore() re-reads it), so the
  /// flags change through steps and restore() alone.
  [[nodiscard]] const BeamStore& beams() const { return beams_; }
  /// The beams, moved out at the end of a run (the simulation is not stepped again).
  [[nodiscard]] BeamStore release_beams() { return std::move(beams_); }
  [[nodiscard]] ForceField& forces() { return forces_; }
  [[nodiscard]] const ForceField& forces() const { return forces_; }
  [[nodiscard]] const SimulationConfig& config() const { return config_; }
  [[nodiscard]] const TimeStepCheck& time_step() const { return time_step_; }
  [[nodiscard]] double time_s() const { return time_s_; }
  /// Wall time per phase of the steps so far: the force field's phases and the integrator's.
  [[nodiscard]] PhaseTimes phase_times() const {
    PhaseTimes t = forces_.phase_times();
    t.integration_s = integration_s_;
    return t;
  }
  [[nodiscard]] std::int64_t step_index() const { return step_index_; }
  [[nodiscard]] double dissipated_J() const { return dissipated_J_; }
  /// Work done on the spheres by the part of a beam law that derives from no energy (the printed
  /// (P3)); 0 for conservative laws. Energy balance: kinetic + elastic + dissipated - this = E(0).
  [[nodiscard]] double beam_nonconservative_work_J() const { return beam_nonconservative_work_J_; }
  [[nodiscard]] const std::vector<BreakEvent>& break_events() const { return breaks_; }

  [[nodiscard]] KineticEnergy kinetic_energy() const;
  [[nodiscard]] ElasticEnergy elastic_energy() const { return forces_.elastic_energy(particles_, beams_); }

  /// Forces at the current state without stepping (before the first step, for analysis).
  void evaluate_forces();

  [[nodiscard]] SimulationState capture() const;
  /// Gear's start-up: r_0..r_2 follow from the state and forces, r_3..r_5 do not. Two passes of
  /// three steps forward and three back in time (breaking off, state restored after each pass)
  /// make them consistent, so that the global order is 5 from any start (without it: 2 whenever
  /// the initial jerk is non-zero). Called by the first step.
  void start_gear();
  /// Restores a captured state of a simulation built from the same specimen and model.
  void restore(const SimulationState& state);

 private:
  /// Neighbours, then the force field's phases, at the store's state.
  void compute_forces(double time_s, std::vector<BreakEvent>* breaks);

  ParticleStore particles_;
  BeamStore beams_;
  SimulationConfig config_;
  ForceField forces_;
  TimeStepCheck time_step_;
  std::variant<VelocityVerlet, GearPC6> integrator_;
  bool forces_current_ = false;
  bool store_changed_ = true;  ///< the store was handed out for writing since the last step
  double time_s_ = 0.0;
  double integration_s_ = 0.0;  ///< wall time of the integrator's passes (phase_times)
  std::int64_t step_index_ = 0;
  double dissipated_J_ = 0.0;
  double beam_nonconservative_work_J_ = 0.0;
  std::vector<BreakEvent> breaks_;
};

/// Default neighbour skin: 20 % of the mean diameter (fewer rebuilds in a translating impact).
double default_skin(const ParticleStore& p);

}  // namespace fragsim
