#include "fragsim/engine/particles.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace fragsim {

std::size_t ParticleStore::add_sphere(const Vec3& position, double radius, double density_kg_m3,
                                      std::int64_t stable_id) {
  const std::size_t slot = size();
  const double mass = density_kg_m3 * (4.0 / 3.0) * std::numbers::pi * radius * radius * radius;
  id.push_back(stable_id >= 0 ? stable_id : static_cast<std::int64_t>(slot));
  position_m.push_back(position);
  velocity_m_s.push_back(Vec3::Zero());
  orientation.push_back(Quat::Identity());
  angular_velocity_rad_s.push_back(Vec3::Zero());
  radius_m.push_back(radius);
  mass_kg.push_back(mass);
  inertia_kg_m2.push_back(0.4 * mass * radius * radius);
  mobility.push_back(Mobility::free);
  force_N.push_back(Vec3::Zero());
  torque_N_m.push_back(Vec3::Zero());
  return slot;
}

namespace {
template <class T>
void permute(std::vector<T>& a, const std::vector<std::size_t>& perm) {
  std::vector<T> out;
  out.reserve(a.size());
  for (std::size_t k : perm) out.push_back(a[k]);
  a.swap(out);
}
}  // namespace

void ParticleStore::reorder(const std::vector<std::size_t>& perm) {
  permute(id, perm);
  permute(position_m, perm);
  permute(velocity_m_s, perm);
  permute(orientation, perm);
  permute(angular_velocity_rad_s, perm);
  permute(radius_m, perm);
  permute(mass_kg, perm);
  permute(inertia_kg_m2, perm);
  permute(mobility, perm);
  permute(force_N, perm);
  permute(torque_N_m, perm);
}

double max_speed(const ParticleStore& p) {
  double v2 = 0.0;
  for (const Vec3& v : p.velocity_m_s) v2 = std::max(v2, v.squaredNorm());
  return std::sqrt(v2);
}

double rms_speed(const ParticleStore& p) {
  double v2 = 0.0;
  for (const Vec3& v : p.velocity_m_s) v2 += v.squaredNorm();
  return p.size() ? std::sqrt(v2 / static_cast<double>(p.size())) : 0.0;
}

}  // namespace fragsim
