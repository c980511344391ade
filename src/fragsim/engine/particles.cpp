#include "fragsim/engine/particles.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "fragsim/util/gather.hpp"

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

void ParticleStore::reorder(const std::vector<std::size_t>& perm) {
  gather(id, perm);
  gather(position_m, perm);
  gather(velocity_m_s, perm);
  gather(orientation, perm);
  gather(angular_velocity_rad_s, perm);
  gather(radius_m, perm);
  gather(mass_kg, perm);
  gather(inertia_kg_m2, perm);
  gather(mobility, perm);
  gather(force_N, perm);
  gather(torque_N_m, perm);
}

namespace {
/// The bits of v (< 2^21) spread to every third bit.
std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}
}  // namespace

std::vector<std::size_t> spatial_order(const ParticleStore& p, double cell_m) {
  const std::size_t n = p.size();
  Vec3 lo = Vec3::Constant(HUGE_VAL);
  for (const Vec3& x : p.position_m) lo = lo.cwiseMin(x);
  std::vector<std::pair<std::uint64_t, std::size_t>> keyed(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 c = (p.position_m[i] - lo) / cell_m;
    std::uint64_t key = 0;
    for (int a = 0; a < 3; ++a)
      key |= spread_bits(static_cast<std::uint64_t>(std::min(c[a], 2097151.0))) << a;
    keyed[i] = {key, i};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::size_t> perm(n);
  for (std::size_t k = 0; k < n; ++k) perm[k] = keyed[k].second;
  return perm;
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
