// The force field: which interactions a scene runs, and the per-step force/torque assembly.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "fragsim/engine/beams.hpp"
#include "fragsim/engine/contact.hpp"
#include "fragsim/engine/neighbors.hpp"
#include "fragsim/engine/particles.hpp"
#include "fragsim/engine/phase_times.hpp"

namespace fragsim {

/// Constant-magnitude acceleration towards a centre (SPEC §2.2 compaction field).
/// Centripetal field of SPEC §2.2: magnitude acceleration_m_s2 towards centre_m, falling linearly
/// to zero inside core_radius_m (a constant magnitude flips direction as a sphere crosses the
/// centre, and the caged central spheres then never come to rest).
struct CentralField {
  Vec3 centre_m = Vec3::Zero();
  double acceleration_m_s2 = 0.0;
  double core_radius_m = 0.0;
  /// Acceleration of a sphere at `position_m`.
  [[nodiscard]] Vec3 acceleration_at(const Vec3& position_m) const {
    const Vec3 to_centre = centre_m - position_m;
    const double d = to_centre.norm();
    if (d <= 0.0) return Vec3::Zero();
    return (acceleration_m_s2 / std::max(d, core_radius_m)) * to_centre;
  }
};

/// Which interactions run. A scene sets only those it needs ("each scene computes only the
/// physics it needs"): the choice is made once here, never per element in the loops.
struct ForceModel {
  std::optional<BeamLaw> beams;
  bool breaking = true;  ///< apply (P5) each step
  std::optional<HertzContactLaw> contacts;
  bool contacts_between_bonded = false;  ///< pairs joined by an intact beam interact by the beam only
  std::optional<Plate> plate;
  std::optional<CentralField> central_field;
  /// Periodic box for contacts (the gas phase of the packing); beams are never periodic.
  std::optional<PeriodicBox> periodic_box;
  /// Viscous drag on every sphere, F = -rate m v and tau = -rate I w (relaxation phases only).
  double drag_rate_1_s = 0.0;
};

struct BreakEvent {
  double time_s;
  std::int32_t beam;
  Vec3 midpoint_m;
  double strain;
  double angle_rad;  ///< max(theta_i, theta_j)
  BreakMode mode;
  double released_energy_J;  ///< elastic energy the beam held when it broke (lost with it)
  /// Hertz energy the now unbonded pair holds at once if its spheres overlap (bonded pairs
  /// interact by the beam only): energy the break puts into the contacts.
  double contact_energy_J;
};

/// Energy stored in the elastic elements (J).
struct ElasticEnergy {
  double beams_J = 0.0;
  double contacts_J = 0.0;  ///< sphere–sphere and sphere–plate Hertz energy
};

class ForceField {
 public:
  ForceField(ForceModel model, const ParticleStore& p, const BeamStore& b, double skin_m);

  /// The beam batches walk the beams intact at the last sort; a beam broken since idles its lane
  /// until more than 1/kResortFraction of them are, and then the lists are sorted again.
  static constexpr std::int64_t kResortFraction = 64;

  /// Rebuilds the contact neighbour list when a sphere has moved more than half the skin since
  /// the last build, without the pairs a beam joins (intact or broken: the beam phase handles
  /// those, so a pair's path never depends on when the list was built). Call before compute().
  /// (The beams' pairs are those of the store the field was built with: fixed for its life.)
  void update_neighbors(const ParticleStore& p);

  /// Fills p.force_N and p.torque_N_m from the list update_neighbors() left: beams and breaking
  /// (with the Hertz of the pairs they join), then per sphere its contacts, the plate and the
  /// fields. With breaking on, beams that meet (P5) break now, transmit nothing from this
  /// evaluation on, and are appended to `breaks` in ascending beam order.
  void compute(ParticleStore& p, BeamStore& b, double time_s, std::vector<BreakEvent>* breaks);

  /// Re-reads which beams are intact, after they were set from outside (a restored state, in
  /// which beams broken since may be intact again). The constructor does it too.
  void sort_beams_by_state(const BeamStore& b);

  /// Power dissipated by contact damping and friction at the last compute (W), summed in slot
  /// order so that it does not depend on the thread count.
  [[nodiscard]] double dissipated_power_W() const { return dissipated_power_W_; }
  /// Power the non-conservative part of a beam law (the printed (P3)) puts into the spheres at
  /// the last compute (W; 0 for the conservative laws), summed in slot order: its forces there
  /// times the velocities the store holds then.
  [[nodiscard]] double beam_nonconservative_power_W() const { return beam_nonconservative_power_W_; }
  /// The same velocities times the non-conservative forces of the compute before: with Verlet's
  /// half-step velocities, (this + the above) dt / 2 is the work over the step's displacement.
  [[nodiscard]] double beam_nonconservative_power_previous_forces_W() const {
    return beam_nonconservative_power_previous_W_;
  }
  [[nodiscard]] std::size_t contact_count() const { return contact_count_; }
  /// Total force of the plate on the spheres at the last compute (N, along +z), summed in slot order.
  [[nodiscard]] double plate_force_N() const { return plate_force_N_; }

  [[nodiscard]] ElasticEnergy elastic_energy(const ParticleStore& p, const BeamStore& b) const;

  /// Wall time of compute()'s phases so far (beams, neighbours, contacts; never reset).
  [[nodiscard]] const PhaseTimes& phase_times() const { return times_; }

  [[nodiscard]] const ForceModel& model() const { return model_; }
  /// Changes the beam law between steps (e.g. the stiffening ramp of SPEC §2.3). The caller keeps
  /// the time step valid for the stiffest law it will set.
  void set_beam_law(const BeamLaw& law) { model_.beams = law; }
  void set_central_field(const std::optional<CentralField>& field) { model_.central_field = field; }
  void set_drag_rate(double rate_1_s) { model_.drag_rate_1_s = rate_1_s; }
  void set_breaking(bool on) { model_.breaking = on; }
  /// For a restored checkpoint: the power of the evaluation the state was saved after.
  void restore_dissipated_power(double power_W) { dissipated_power_W_ = power_W; }
  void restore_beam_nonconservative_power(double power_W) { beam_nonconservative_power_W_ = power_W; }
  [[nodiscard]] const NeighborList& neighbor_list() const { return neighbors_; }

  /// Beams incident to a sphere: entry = 2 * beam + (0 if the sphere is end i, 1 if end j).
  [[nodiscard]] std::span<const std::int32_t> incident_beams(std::size_t sphere) const {
    return {incidence_.data() + incidence_offsets_[sphere],
            incidence_.data() + incidence_offsets_[sphere + 1]};
  }

 private:
  PhaseTimes times_;
  void build_incidence(std::size_t n_particles, const BeamStore& b);
  /// Breaks beam k (P5): clears it, zeroes its loads, and describes the break.
  BreakEvent break_beam(const ParticleStore& p, BeamStore& b, std::int32_t k, double time_s);
  /// Drops from `list` the pairs a beam joins.
  void drop_joined_pairs(NeighborList& list) const;
  /// Beams and breaking; returns how many beams' ends touch (Hertz in the beam phase).
  std::size_t beam_phase(ParticleStore& p, BeamStore& b, double time_s, std::vector<BreakEvent>* breaks);
  /// Per sphere: beam slots, contacts, plate, fields; sums the power and the plate force.
  void sphere_phase(ParticleStore& p, std::size_t pair_contacts_seen);
  /// Sums sphere i's beam loads into f, t (fixed incidence order), and half of each beam's pair
  /// contact damping into power; with kNonconservative also the non-conservative part of its
  /// beams' forces into f_nc.
  template <bool kNonconservative>
  void gather_beam_loads(std::int64_t i, Vec3& f, Vec3& t, Vec3& f_nc, double& power) const;
  /// Hertz energy (2/5) k_H xi^{5/2} of spheres i and j (0 apart).
  [[nodiscard]] double pair_contact_energy_J(const ParticleStore& p, std::int32_t i, std::int32_t j) const;
  /// Hertz (P1) between the ends of beam k, added to its loads: once per pair, for both ends.
  /// Broken beams always; intact ones with contacts_between_bonded. Returns whether they overlap.
  bool add_pair_contact(const ParticleStore& p, const BeamStore& b, std::int64_t k, BeamLoad& load);

  ForceModel model_;
  NeighborList neighbors_;
  std::vector<std::int32_t> live_beams_;    ///< intact at the last sort, ascending: the batches' beams
  std::vector<std::int32_t> broken_beams_;  ///< broken at the last sort, ascending: Hertz only
  std::int64_t breaks_since_sort_ = 0;      ///< live_beams_ entries broken since (idle lanes)
  std::vector<std::int64_t> incidence_offsets_;
  std::vector<std::int32_t> incidence_;
  std::vector<std::int32_t> partners_;  ///< per incidence entry, the beam's other end; ascending per sphere
  std::vector<BeamLoad> beam_loads_;
  std::vector<Vec3> beam_nonconservative_force_N_;  ///< per beam, on end j; only for such a law
  std::vector<double> beam_pair_power_W_;  ///< per beam, its ends' contact damping (add_pair_contact)
  std::vector<double> sphere_power_W_;
  std::vector<double> sphere_nonconservative_power_W_, sphere_nonconservative_power_previous_W_;
  std::vector<Vec3> sphere_nonconservative_force_N_;  ///< per sphere, at the last compute
  std::vector<double> sphere_plate_force_N_;
  double plate_force_N_ = 0.0;
  double dissipated_power_W_ = 0.0;
  double beam_nonconservative_power_W_ = 0.0, beam_nonconservative_power_previous_W_ = 0.0;
  std::size_t contact_count_ = 0;
};

}  // namespace fragsim
