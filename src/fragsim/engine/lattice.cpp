#include "fragsim/engine/lattice.hpp"

#include <cmath>

#include "fragsim/engine/neighbors.hpp"

namespace fragsim {

BeamStore bond_pairs_within(const ParticleStore& p, double cutoff_m, double eps_th, double theta_th) {
  double r_max = 0.0;
  for (double r : p.radius_m) r_max = std::max(r_max, r);
  NeighborList list(std::max(0.0, cutoff_m - 2.0 * r_max) + 1e-12);
  list.build(p);
  BeamStore beams;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::int32_t j : list.neighbors(i))
      if (static_cast<std::size_t>(j) > i && (p.position_m[j] - p.position_m[i]).norm() < cutoff_m)
        beams.add_beam_at_rest(p, static_cast<std::int32_t>(i), j, eps_th, theta_th);
  return beams;
}

BondedSpecimen fcc_block(int nx, int ny, int nz, double spacing_m, double radius_m,
                         double density_kg_m3, double eps_th, double theta_th) {
  BondedSpecimen s;
  const double a = spacing_m * std::sqrt(2.0);  // cubic cell edge
  const Vec3 basis[4] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x)
        for (const Vec3& b : basis)
          s.particles.add_sphere(a * (Vec3(x, y, z) + b), radius_m, density_kg_m3);
  s.beams = bond_pairs_within(s.particles, 1.05 * spacing_m, eps_th, theta_th);
  return s;
}

BondedSpecimen straight_chain(int n, double spacing_m, double radius_m, double density_kg_m3,
                              double eps_th, double theta_th) {
  BondedSpecimen s;
  for (int k = 0; k < n; ++k) s.particles.add_sphere(Vec3(k * spacing_m, 0, 0), radius_m, density_kg_m3);
  for (int k = 0; k + 1 < n; ++k) s.beams.add_beam_at_rest(s.particles, k, k + 1, eps_th, theta_th);
  return s;
}

}  // namespace fragsim
