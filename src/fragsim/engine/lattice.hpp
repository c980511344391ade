// Regular specimens for tests, benchmarks and the demo (the stochastic specimen is pack/bond's).
#pragma once

#include <cstdint>

#include "fragsim/engine/beams.hpp"
#include "fragsim/engine/particles.hpp"

namespace fragsim {

struct BondedSpecimen {
  ParticleStore particles;
  BeamStore beams;
};

/// Face-centred cubic block of nx*ny*nz unit cells (4 spheres each), nearest-neighbour distance
/// `spacing_m`, every nearest-neighbour pair joined by a beam at rest (12 per sphere inside,
/// i.e. 6 beams per sphere). Thresholds are set to `eps_th`, `theta_th`.
BondedSpecimen fcc_block(int nx, int ny, int nz, double spacing_m, double radius_m,
                         double density_kg_m3, double eps_th = 1e9, double theta_th = 1e9);

/// n spheres along +x at `spacing_m`, consecutive ones joined by beams at rest.
BondedSpecimen straight_chain(int n, double spacing_m, double radius_m, double density_kg_m3,
                              double eps_th = 1e9, double theta_th = 1e9);

/// Beams between every pair closer than `cutoff_m` (ascending (i, j), i < j), at rest.
BeamStore bond_pairs_within(const ParticleStore& p, double cutoff_m, double eps_th, double theta_th);

}  // namespace fragsim
