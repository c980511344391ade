// Structure-of-arrays store of rigid spheres. One array per quantity, walked in slot order by the
// hot loops; `id` is a stable identity kept separate from the storage slot (HOOMD-blue, miniMD).
#pragma once

#include <cstdint>
#include <vector>

#include "fragsim/engine/vec.hpp"

namespace fragsim {

/// How the integrator treats a sphere.
enum class Mobility : std::uint8_t {
  free = 0,    ///< integrated from forces and torques
  driven = 1,  ///< moves with its prescribed velocity, does not rotate (clamps, loading platens)
};

struct ParticleStore {
  std::vector<std::int64_t> id;
  std::vector<Vec3> position_m;
  std::vector<Vec3> velocity_m_s;
  std::vector<Quat> orientation;            ///< unit quaternion, body -> space
  std::vector<Vec3> angular_velocity_rad_s;  ///< space frame
  std::vector<double> radius_m;
  std::vector<double> mass_kg;
  std::vector<double> inertia_kg_m2;  ///< solid sphere: (2/5) m R^2
  std::vector<Mobility> mobility;
  // Accumulated by the force field each step.
  std::vector<Vec3> force_N;
  std::vector<Vec3> torque_N_m;

  [[nodiscard]] std::size_t size() const { return id.size(); }

  /// Appends a solid sphere of the given density at rest; returns its slot.
  std::size_t add_sphere(const Vec3& position, double radius, double density_kg_m3,
                         std::int64_t stable_id = -1);

  /// Applies `perm` (new slot k holds old slot perm[k]) to every array. `perm` may list a
  /// subset of the slots: the others are dropped.
  void reorder(const std::vector<std::size_t>& perm);
};

/// The slots in Z order (Morton) of cubic cells of side `cell_m` over the spheres' bounding box,
/// ties in slot order: for reorder(), so that spheres near in space are near in memory and the
/// contact loops walk their neighbours in cache (LAMMPS' atom_modify sort, HOOMD's SFC sorter).
/// Speed only: a reordered store evolves to the same physics, not the same bits.
std::vector<std::size_t> spatial_order(const ParticleStore& p, double cell_m);

/// Largest and root-mean-square sphere speed (m/s): settle and rest criteria.
double max_speed(const ParticleStore& p);
double rms_speed(const ParticleStore& p);

}  // namespace fragsim
