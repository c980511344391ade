// spatial_order (particles.hpp): a permutation of the slots in Z order of cells, so that spheres
// near in space are near in memory (the packing sorts its store with it).
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "fragsim/engine/particles.hpp"

using namespace fragsim;

namespace {
ParticleStore random_gas(int n, double box_m, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, box_m);
  ParticleStore p;
  for (int k = 0; k < n; ++k) p.add_sphere(Vec3(u(rng), u(rng), u(rng)), 0.25e-3, 2600.0);
  return p;
}
}  // namespace

TEST(SpatialOrder, IsAPermutation) {
  const ParticleStore p = random_gas(5000, 10e-3, 1);
  std::vector<std::size_t> perm = spatial_order(p, 0.5e-3);
  ASSERT_EQ(perm.size(), p.size());
  std::sort(perm.begin(), perm.end());
  std::vector<std::size_t> slots(p.size());
  std::iota(slots.begin(), slots.end(), 0);
  EXPECT_EQ(perm, slots);
}

TEST(SpatialOrder, ZOrderOfCellsTiesInSlotOrder) {
  // Cells of 1 mm from the bounding box's corner: (0,0,0) < (1,0,0) < (0,1,0) < (1,1,0) < (0,0,1).
  ParticleStore p;
  for (const Vec3& x : {Vec3(0.2, 1.5, 0), Vec3(0, 0, 1.5), Vec3(1.5, 0.2, 0), Vec3(0, 0, 0),
                        Vec3(1.5, 1.5, 0), Vec3(0.5, 0.5, 0.5)})
    p.add_sphere(1e-3 * x, 0.1e-3, 2600.0);
  EXPECT_EQ(spatial_order(p, 1e-3), (std::vector<std::size_t>{3, 5, 2, 0, 4, 1}));
}

TEST(SpatialOrder, SortedNeighboursAreNearInMemory) {
  // After the sort, consecutive slots are mostly in the same or adjacent cells: the mean distance
  // between slot k and k + 1 falls from ~the box's mean pair distance (0.66 box) to a few cells.
  ParticleStore p = random_gas(20000, 20e-3, 2);
  auto mean_step = [](const ParticleStore& q) {
    double sum = 0.0;
    for (std::size_t k = 1; k < q.size(); ++k) sum += (q.position_m[k] - q.position_m[k - 1]).norm();
    return sum / static_cast<double>(q.size() - 1);
  };
  EXPECT_GT(mean_step(p), 0.6 * 20e-3);
  p.reorder(spatial_order(p, 0.5e-3));
  EXPECT_LT(mean_step(p), 4 * 0.5e-3);
}
