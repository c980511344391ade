// The impact scene (SPEC §4 "Impact", §5.2): a bonded sphere hits a fixed frictionless plate.
// Sets up a realization (random orientation, redrawn thresholds), steps the engine, and records
// what the study measures. No I/O: the impact stage saves results and checkpoints.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fragsim/engine/lattice.hpp"
#include "fragsim/engine/simulation.hpp"
#include "fragsim/engine/weibull.hpp"

namespace fragsim::scenes {

struct ImpactMaterial {
  BeamLaw beam;
  WeibullDistribution strain_threshold;
  WeibullDistribution rotation_threshold_rad;
  HertzContactLaw sphere_contact;
  HertzContactLaw plate_contact;
  double macro_youngs_modulus_Pa;  ///< calibrated E of the solid, for the Hertz reference
  double macro_poisson_ratio;
  double plate_modulus_Pa, plate_poisson_ratio;
  bool contacts_between_bonded = false;  ///< Hertz (P1) between bonded spheres too (SPEC §1.1)
};

struct ImpactConfig {
  double speed_m_s = 100.0;
  std::uint64_t realization_seed = 0;  ///< orientation and thresholds of this realization
  bool random_orientation = true;
  IntegratorKind integrator = IntegratorKind::velocity_verlet;
  double dt_s = 1e-8;
  /// > 0: the step is this fraction of the integrator's critical step, replacing dt_s (ImpactRun's
  /// config() then holds the resolved dt_s)
  double dt_fraction = 0.0;
  bool breaking = true;  ///< (P5) on; off: unbreakable beams, the speed-accuracy map's elastic scene
  double neighbor_skin_diameters = 0.4;  ///< neighbour-list skin over the mean sphere diameter (cost only)
  double quiet_time_s = 50e-6;  ///< end when no beam broke for this long after first contact
  /// ... and the plate force is below this fraction of its recorded peak (the contact is over)
  double quiet_force_fraction = 0.01;
  double max_time_s = 1e-3;     ///< ... or at this time at the latest
  double initial_gap_m = 0.0;   ///< lowest sphere surface above the plate at t = 0
  /// The specimen's diameter D (carving diameter: sphere centres lie within D/2). 0: from the
  /// extent of the spheres' surfaces (which overshoots D by about one sphere diameter).
  double specimen_diameter_m = 0.0;
  std::int64_t series_interval_steps = 100;
  std::int64_t snapshot_interval_steps = 0;  ///< 0: no snapshots
  double wave_axis_radius_m = 1e-3;  ///< spheres this close to the load axis time the wave front
  double wave_threshold_fraction = 0.01;  ///< front: |a| > fraction * v_i c0 / D, c0 = sqrt(E/rho)
};

/// Sampled every series_interval_steps (SPEC §5.2); energies in J.
struct ImpactSeries {
  std::vector<double> time_s, kinetic_J, beam_elastic_J, contact_elastic_J, dissipated_J,
      broken_released_J, break_contact_J, plate_force_N;
  std::vector<double> center_of_mass_z_m;  ///< of all spheres (the trajectory the map compares)
  /// Work of a non-conservative beam law on the spheres (Simulation::beam_nonconservative_work_J).
  std::vector<double> beam_nonconservative_work_J;
  std::vector<std::int64_t> broken_count;
};

struct ImpactSnapshot {
  double time_s;
  std::vector<Vec3> position_m, velocity_m_s;
  std::vector<double> acceleration_m_s2;  ///< |F| / m
};

/// Everything an interrupted run needs to continue exactly as if never stopped.
struct ImpactRunState {
  SimulationState simulation;
  ImpactSeries series;
  std::vector<ImpactSnapshot> snapshots;
  std::vector<double> arrival_time_s;  ///< wave-front arrival per sphere, -1 if none yet
  double first_contact_time_s = -1.0;
  double released_J = 0.0;       ///< sum of the broken beams' elastic energy
  double break_contact_J = 0.0;  ///< sum of the Hertz energy that breaking switched on
  std::size_t breaks_counted = 0;
};

struct ImpactSummary {
  std::string end_reason;  ///< "quiet" (no break for quiet_time, contact over) or "max_time"
  double end_time_s, first_contact_time_s;
  std::int64_t steps;
  std::size_t broken, beams;
  double peak_plate_force_N;
  double contact_time_s;  ///< first contact until the plate force falls below 1 % of its peak
  /// Duration of the main force pulse: its full width at half maximum (the first up-crossing of
  /// half the peak force before the peak to the first down-crossing after it, interpolated).
  double pulse_fwhm_s;
  double wave_speed_m_s, wave_speed_stderr_m_s;
  std::size_t wave_points;
  /// max |E(t) - E(0)| / E(0) over the series, E = kinetic + beam + contact elastic + dissipated
  /// + released by broken beams - Hertz energy switched on by breaks.
  double energy_balance_max_rel_error;
  double initial_kinetic_J;
  double dissipated_J;                  ///< by contact damping and friction, at the end
  double beam_nonconservative_work_J;   ///< done by a non-conservative beam law, at the end
};

class ImpactRun {
 public:
  ImpactRun(BondedSpecimen specimen, const ImpactMaterial& material, const ImpactConfig& config);

  void step();
  /// The stop rule, as evaluated after the last step (quiet, or max_time_s reached).
  [[nodiscard]] bool finished() const { return finished_; }
  [[nodiscard]] std::int64_t max_steps() const;

  [[nodiscard]] Simulation& simulation() { return sim_; }
  [[nodiscard]] const Simulation& simulation() const { return sim_; }
  /// Positions after the realization's rotation and placement, before the impact.
  [[nodiscard]] const std::vector<Vec3>& initial_positions_m() const { return initial_positions_m_; }
  [[nodiscard]] const ImpactSeries& series() const { return state_.series; }
  [[nodiscard]] const std::vector<ImpactSnapshot>& snapshots() const { return state_.snapshots; }
  [[nodiscard]] const std::vector<double>& arrival_time_s() const { return state_.arrival_time_s; }
  [[nodiscard]] double plate_z_m() const { return plate_z_m_; }
  [[nodiscard]] double wave_threshold_m_s2() const { return wave_threshold_m_s2_; }
  [[nodiscard]] double diameter_m() const { return diameter_m_; }
  [[nodiscard]] const ImpactConfig& config() const { return config_; }

  [[nodiscard]] ImpactSummary summarize() const;
  /// Wall time per phase of this process's steps: the simulation's and the recording's.
  [[nodiscard]] PhaseTimes phase_times() const {
    PhaseTimes t = sim_.phase_times();
    t.recording_s = recording_s_;
    return t;
  }

  [[nodiscard]] ImpactRunState capture() const;
  void restore(const ImpactRunState& state);

 private:
  void record();
  void track_wave_front();
  /// The stop rule on the current state: max_time_s, or quiet (no break for quiet_time_s after
  /// first contact, and the plate force below quiet_force_fraction of its recorded peak).
  [[nodiscard]] bool end_reached() const;

  ImpactConfig config_;
  Simulation sim_;
  std::vector<Vec3> initial_positions_m_;
  double plate_z_m_ = 0.0;
  double diameter_m_ = 0.0;
  double bar_wave_speed_m_s_ = 0.0;
  double wave_threshold_m_s2_ = 0.0;
  double mass_kg_ = 0.0;
  double recording_s_ = 0.0;
  ImpactRunState state_;
  // Derived from state_ (recomputed by restore, not checkpointed):
  double recorded_peak_plate_force_N_ = 0.0;  ///< max of state_.series.plate_force_N
  bool finished_ = false;                     ///< end_reached() after the last step
};

/// The hardest plate collision of an impact, a bound: the smallest (lightest) sphere hitting the
/// plate freely at v_i (in the specimen its beams hold it back). Hertz (P1) holds while
/// overlap_m < radius_m, i.e. up to max_speed_m_s.
struct PlateCollisionBound {
  double overlap_m, radius_m, max_speed_m_s;
};
PlateCollisionBound plate_collision_bound(const ParticleStore& p, const HertzContactLaw& plate, double speed_m_s);

/// Builds the scene's simulation inputs: the specimen rotated at random about its centre of mass
/// (Shoemake's uniform rotation), thresholds redrawn (P6), all spheres at -v_i along z, and the
/// plate just below. Exposed for tests.
struct PreparedImpact {
  BondedSpecimen specimen;
  ForceModel model;
  SimulationConfig config;
  double plate_z_m;
};
PreparedImpact prepare_impact(BondedSpecimen specimen, const ImpactMaterial& material,
                              const ImpactConfig& config);

using fragsim::stream_seed;  // engine/weibull.hpp: the streams of one realization

}  // namespace fragsim::scenes
