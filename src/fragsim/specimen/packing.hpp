// Making a specimen, step 1–2 of SPEC §2: a gas of spheres in a periodic box, then centripetal
// compaction into a nearly spherical agglomerate. Physics only; the pack stage does the I/O.
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "fragsim/engine/contact.hpp"
#include "fragsim/engine/forces.hpp"
#include "fragsim/engine/particles.hpp"

namespace fragsim::specimen {

/// Called every few steps: phase name, steps done, steps planned.
using ProgressFn = std::function<void(std::string_view phase, std::int64_t done, std::int64_t total)>;

struct SphereMix {
  int count;                 ///< N0
  double diameter_large_m;   ///< D1
  double diameter_ratio;     ///< D2 / D1 (0.95); each sphere draws D1 or D2 with probability 1/2
  double density_kg_m3;
};

struct GasPhase {
  double box_volume_factor = 8.0;  ///< box volume / total sphere volume
  double speed_m_s = 10.0;         ///< initial speed of every sphere, random direction
  std::int64_t steps = 50000;
  double dt_fraction = 0.5;  ///< of the critical Verlet step for collisions at 4x the speed
  double skin_diameters = 1.0;  ///< neighbour-list skin / D1: a fast sparse gas needs a wide one
  std::int64_t sort_interval_steps = 1000;  ///< spatial sort of the store (speed only; 0: once)
};

struct CompactionPhase {
  double acceleration_m_s2 = 2e4;  ///< centripetal field ...
  double core_radius_diameters = 1.0;  ///< ... falling linearly to 0 inside this radius / D1
  double damping_normal = 0.5;     ///< gamma_n during compaction
  double friction_coefficient = 0.0;  ///< frictionless compaction packs densest
  double drag_rate_1_s = 2e3;      ///< background dissipation
  double stop_speed_m_s = 0.01;    ///< settled when the rms speed is below this ...
  std::int64_t min_steps = 10000;  ///< ... but not before
  std::int64_t max_steps = 400000;
  double dt_fraction = 0.5;
  double skin_diameters = 0.2;  ///< neighbour-list skin / D1
  std::int64_t sort_interval_steps = 2000;  ///< spatial sort of the store (speed only; 0: once)
};

struct PackingResult {
  ParticleStore particles;   ///< at rest (velocities zeroed), not bonded
  CentralField compaction_field;  ///< the field it settled under, centred on the box (bond lowers it)
  double box_length_m;
  double dt_gas_s, dt_compaction_s;
  std::int64_t gas_steps, compaction_steps;
  double final_max_speed_m_s;  ///< before zeroing
  double final_rms_speed_m_s;
  bool settled;               ///< final rms speed below stop_speed
  PhaseTimes phase_times;     ///< wall time per phase, both phases (the cost record's)
};

/// Settings under which the packing cannot work (refused before the phase they spoil runs), or a
/// result that shows it did not (an agglomerate that never gathered). `field` names the setting
/// at fault as "gas.<member>" or "compaction.<member>"; the stage maps it to its parameter key.
class PackingError : public std::invalid_argument {
 public:
  PackingError(std::string field, const std::string& what) : std::invalid_argument(what), field_(std::move(field)) {}
  [[nodiscard]] const std::string& field() const { return field_; }

 private:
  std::string field_;
};

/// Runs the gas and compaction phases with velocity Verlet (each phase with its own time step
/// and only the contact physics it needs). `contact.effective_modulus_Pa` is the spheres' E*.
/// Throws PackingError when the initial lattice overlaps (box too small), a phase's hardest
/// collision would overlap a sphere by its radius (Hertz cannot hold), its damping or drag is
/// too strong for its time step, or a settled agglomerate is far larger or looser than a packing.
PackingResult pack(const SphereMix& mix, double contact_modulus_Pa, const GasPhase& gas,
                   const CompactionPhase& compaction, std::uint64_t seed, const ProgressFn& progress);

}  // namespace fragsim::specimen
