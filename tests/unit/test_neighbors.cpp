// Unit tests of NeighborList (neighbors.hpp): the cell-grid Verlet list must equal the brute-force
// O(N^2) list (j neighbour of i iff |x_j - x_i| < R_i + R_j + skin, j != i), per sphere in ascending
// slot order, for any cloud the scenes reach; it must ask for a rebuild exactly when a sphere has
// moved more than skin/2 since the last build (the Verlet-list guarantee that no contact is missed).
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "fragsim/engine/neighbors.hpp"
#include "fragsim/engine/particles.hpp"
#include "support/study_constants.hpp"

using namespace fragsim;

namespace {

constexpr double kR = test::kR1_m;  // D1/2 (SPEC §3)

/// Brute-force list, with the same comparison as the definition (squared distance of x_j - x_i
/// against the squared cut-off), so that ties round identically.
std::vector<std::vector<std::int32_t>> brute_force(const ParticleStore& p, double skin) {
  const std::size_t n = p.size();
  std::vector<std::vector<std::int32_t>> out(n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) {
      if (i == j) continue;
      const double cut = p.radius_m[i] + p.radius_m[j] + skin;
      if ((p.position_m[j] - p.position_m[i]).squaredNorm() < cut * cut)
        out[i].push_back(static_cast<std::int32_t>(j));
    }
  return out;
}

/// Compares the list with brute force; returns the number of pairs (directed entries).
std::size_t expect_equal_to_brute_force(const NeighborList& list, const ParticleStore& p,
                                        double skin, const std::string& what) {
  const auto ref = brute_force(p, skin);
  std::size_t total = 0, mismatched = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto got = list.neighbors(i);
    const std::vector<std::int32_t> v(got.begin(), got.end());
    total += ref[i].size();
    if (v != ref[i]) {  // ref is ascending by construction: equality also checks the order
      if (++mismatched <= 5)
        ADD_FAILURE() << what << ": sphere " << i << " has " << v.size() << " neighbours, brute force "
                      << ref[i].size();
    }
  }
  EXPECT_EQ(mismatched, 0u) << what;
  EXPECT_EQ(list.total_entries(), total) << what;
  return total;
}

ParticleStore cloud(std::mt19937_64& rng, int n, const Vec3& box, double r_min, double r_max) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ParticleStore p;
  for (int k = 0; k < n; ++k) {
    const Vec3 x(box.x() * u(rng), box.y() * u(rng), box.z() * u(rng));
    p.add_sphere(x, r_min + (r_max - r_min) * u(rng), 3000.0);
  }
  return p;
}

}  // namespace

TEST(NeighborList, MatchesBruteForceOnRandomClouds) {
  std::mt19937_64 rng(99);
  struct Case {
    const char* name;
    int n;
    Vec3 box;
    double r_min, r_max, skin;
  };
  const double D = 2 * kR;
  const Case cases[] = {
      {"dense (overlapping, nominal solid fraction 0.9)", 3000, Vec3(12, 12, 12) * D, kR, kR, 0.1 * D},
      {"packing-like, two sizes", 2000, Vec3(12, 12, 12) * D, 0.95 * kR, kR, 0.1 * D},
      {"mixed radii 0.1..1 R", 2000, Vec3(9, 9, 9) * D, 0.1 * kR, kR, 0.05 * D},
      {"sparse (fragments flying apart)", 1500, Vec3(100, 100, 100) * D, kR, kR, 0.1 * D},
      {"very sparse (no pairs at all)", 1000, Vec3(1000, 1000, 1000) * D, kR, kR, 0.1 * D},
      {"flat slab", 1500, Vec3(60, 60, 0.5) * D, kR, kR, 0.1 * D},
      {"thin needle", 1000, Vec3(0, 0, 200) * D, kR, kR, 0.1 * D},
      {"large skin", 800, Vec3(10, 10, 10) * D, kR, kR, 2.0 * D},
  };
  for (const Case& c : cases) {
    const ParticleStore p = cloud(rng, c.n, c.box, c.r_min, c.r_max);
    NeighborList list(c.skin);
    list.build(p);
    const std::size_t pairs = expect_equal_to_brute_force(list, p, c.skin, c.name);
    std::printf("[neighbours] %-48s N = %4d: %6zu directed entries (%.2f per sphere), equal to "
                "brute force\n",
                c.name, c.n, pairs, static_cast<double>(pairs) / c.n);
    // Exercised: a random cloud of number density n has 4/3 pi (1.1 D)^3 n = 9.7 neighbours per
    // sphere in the dense case (boundary spheres have fewer).
    if (std::string(c.name).rfind("dense", 0) == 0) {
      EXPECT_GT(pairs, 7u * c.n);
    }
  }
}

// Extreme shapes: two clusters a kilometre apart (the grid must coarsen without missing pairs),
// one very large sphere among small ones, all spheres at one point, one sphere, none.
TEST(NeighborList, MatchesBruteForceOnDegenerateClouds) {
  std::mt19937_64 rng(5);
  const double skin = 0.05e-3;
  {
    ParticleStore p = cloud(rng, 400, Vec3(5e-3, 5e-3, 5e-3), kR, kR);
    ParticleStore q = cloud(rng, 400, Vec3(5e-3, 5e-3, 5e-3), kR, kR);
    for (std::size_t k = 0; k < q.size(); ++k)
      p.add_sphere(q.position_m[k] + Vec3(1000.0, -500.0, 2000.0), kR, 3000.0);
    NeighborList list(skin);
    list.build(p);
    const std::size_t pairs = expect_equal_to_brute_force(list, p, skin, "two far clusters");
    EXPECT_GT(pairs, 400u);
  }
  {
    ParticleStore p = cloud(rng, 1500, Vec3(8e-3, 8e-3, 8e-3), 0.2 * kR, kR);
    p.add_sphere(Vec3(4e-3, 4e-3, 4e-3), 20.0 * kR, 3000.0);  // a boulder: 5 mm radius
    NeighborList list(skin);
    list.build(p);
    expect_equal_to_brute_force(list, p, skin, "one large sphere");
    EXPECT_GT(list.neighbors(p.size() - 1).size(), 500u);
  }
  {
    ParticleStore p;
    for (int k = 0; k < 50; ++k) p.add_sphere(Vec3(1e-3, 2e-3, 3e-3), kR, 3000.0);
    NeighborList list(skin);
    list.build(p);
    expect_equal_to_brute_force(list, p, skin, "coincident");
    for (std::size_t i = 0; i < p.size(); ++i) EXPECT_EQ(list.neighbors(i).size(), 49u);
  }
  {
    ParticleStore p;
    p.add_sphere(Vec3(1, 2, 3), kR, 3000.0);
    NeighborList list(skin);
    list.build(p);
    EXPECT_EQ(list.neighbors(0).size(), 0u);
    EXPECT_EQ(list.total_entries(), 0u);
  }
  {
    ParticleStore p;
    NeighborList list(skin);
    list.build(p);
    EXPECT_EQ(list.total_entries(), 0u);
    EXPECT_FALSE(list.needs_rebuild(p));
  }
}

// The late stage of an impact: fragments (tight clumps of spheres) scattered over a slab whose
// bounding box is ~40 times the clumps' cells, so the grid hashes its occupied cells (more than 4
// cells per sphere) at the natural cell size; clumps touch each other here and there.
// With 240 clumps the occupied cells pass kMinParallelLoop, so at 2 threads each walks its own share
// of them (the sorted-key walk starts at a binary search there); 1 thread walks them all.
TEST(NeighborList, SpreadingFragmentsMatchBruteForce) {
  const int saved_threads = omp_get_max_threads();
  for (const int threads : {1, 2}) {
    for (const int clumps : {60, 240}) {
      omp_set_num_threads(threads);
      std::mt19937_64 rng(8);
      std::uniform_real_distribution<double> u(0.0, 1.0);
      const double D = 2 * kR, skin = 0.2 * D;
      ParticleStore p;
      for (int clump = 0; clump < clumps; ++clump) {
        const Vec3 centre(100 * D * u(rng), 100 * D * u(rng), 8 * D * u(rng));
        for (int k = 0; k < 30; ++k)
          p.add_sphere(centre + 3 * D * Vec3(u(rng), u(rng), u(rng)), (0.8 + 0.2 * u(rng)) * kR, 3000.0);
      }
      NeighborList list(skin);
      list.build(p);
      const std::size_t pairs = expect_equal_to_brute_force(list, p, skin, "spreading fragments");
      EXPECT_GT(pairs, 2u * p.size());  // the clumps give the test neighbours to find
    }
  }
  omp_set_num_threads(saved_threads);
}

// Periodic box (the gas phase of the packing, SPEC §2.1): the list equals brute force through the
// minimum image, for positions stored unwrapped (several box lengths outside), in boxes with many
// cells per axis and with too few (a single cell along an axis).
TEST(NeighborList, PeriodicMatchesBruteForceMinimumImage) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_int_distribution<int> shift(-3, 3);
  const double D = 2 * kR, skin = 0.1 * D;
  // The last box is dilute (2 500 spheres, ~140 000 cells): its occupied cells are hashed.
  const Vec3 lengths[] = {Vec3(14, 14, 14) * D, Vec3(20, 9, 2.5) * D, Vec3(2.2, 2.2, 30) * D,
                          Vec3(60, 55, 50) * D};
  for (const Vec3& len : lengths) {
    PeriodicBox box;
    box.lo_m = Vec3(-1e-3, 2e-3, 0.5e-3);
    box.length_m = len;
    const int n = static_cast<int>(0.5 * len.prod() / (D * D * D)) + 2;  // ~ solid fraction 0.26
    ParticleStore p;
    for (int k = 0; k < std::min(n, 2500); ++k) {
      Vec3 x = box.lo_m + Vec3(u(rng) * len.x(), u(rng) * len.y(), u(rng) * len.z());
      for (int d = 0; d < 3; ++d) x[d] += shift(rng) * len[d];  // unwrapped
      p.add_sphere(x, (0.95 + 0.05 * u(rng)) * kR, 3000.0);
    }
    NeighborList list(skin, box);
    list.build(p);
    std::vector<std::vector<std::int32_t>> ref(p.size());
    std::size_t total = 0, mismatched = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      for (std::size_t j = 0; j < p.size(); ++j) {
        if (i == j) continue;
        const double cut = p.radius_m[i] + p.radius_m[j] + skin;
        if (box.minimum_image(p.position_m[j] - p.position_m[i]).squaredNorm() < cut * cut)
          ref[i].push_back(static_cast<std::int32_t>(j));
      }
      total += ref[i].size();
      const auto got = list.neighbors(i);
      if (std::vector<std::int32_t>(got.begin(), got.end()) != ref[i] && ++mismatched <= 5)
        ADD_FAILURE() << "box " << len.transpose() / D << " D: sphere " << i << " has " << got.size()
                      << " neighbours, brute force " << ref[i].size();
    }
    EXPECT_EQ(mismatched, 0u);
    EXPECT_EQ(list.total_entries(), total);
    std::printf("[neighbours periodic] box %.1f x %.1f x %.1f D, N = %zu: %zu directed entries, "
                "equal to minimum-image brute force\n",
                len.x() / D, len.y() / D, len.z() / D, p.size(), total);
    // Moving a sphere by a whole box length changes nothing: no rebuild needed.
    ParticleStore q = p;
    q.position_m[0] += Vec3(len.x(), 0, -2 * len.z());
    EXPECT_FALSE(list.needs_rebuild(q));
    q.position_m[0] += Vec3(0.51 * skin, 0, 0);
    EXPECT_TRUE(list.needs_rebuild(q));
  }
}

// Exactly at the cut-off the pair is excluded (strict <), just inside it is included.
TEST(NeighborList, CutoffIsStrict) {
  // Powers of two, so that the distance, the cut-off and their squares are exact in binary.
  const double R = 0x1.0p-12, skin = 0x1.0p-13, dist = 2 * R + skin;
  ParticleStore p;
  p.add_sphere(Vec3(0, 0, 0), R, 3000.0);
  p.add_sphere(Vec3(dist, 0, 0), R, 3000.0);           // distance = R + R + skin exactly
  p.add_sphere(Vec3(0, 0.999 * dist, 0), R, 3000.0);   // just inside
  NeighborList list(skin);
  list.build(p);
  const auto n0 = list.neighbors(0);
  EXPECT_EQ(std::vector<std::int32_t>(n0.begin(), n0.end()), std::vector<std::int32_t>{2});
  expect_equal_to_brute_force(list, p, skin, "cut-off");
}

// needs_rebuild: false while every sphere stays within skin/2 of its position at the last build,
// true as soon as one moves further; and the list built before such moves still holds every pair
// in actual contact (|x_i - x_j| < R_i + R_j), which is why skin/2 is the right trigger.
TEST(NeighborList, RebuildTriggerIsHalfSkin) {
  std::mt19937_64 rng(3);
  const double skin = 0.05e-3;
  ParticleStore p = cloud(rng, 2000, Vec3(7e-3, 7e-3, 7e-3), 0.95 * kR, kR);  // dense, overlapping
  NeighborList list(skin);
  EXPECT_TRUE(list.needs_rebuild(p));  // never built
  list.build(p);
  EXPECT_EQ(list.builds(), 1u);
  EXPECT_FALSE(list.needs_rebuild(p));

  const ParticleStore at_build = p;
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // Every sphere moves by up to 0.49 skin in a random direction.
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 d = Vec3(g(rng), g(rng), g(rng)).normalized();
    p.position_m[i] += (0.49 * skin * (i % 7 == 0 ? 1.0 : u(rng))) * d;
  }
  EXPECT_FALSE(list.needs_rebuild(p));
  // No contact missed by the stale list.
  std::size_t contacts = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto nb = list.neighbors(i);
    for (std::size_t j = 0; j < p.size(); ++j) {
      if (i == j) continue;
      const double reach = p.radius_m[i] + p.radius_m[j];
      if ((p.position_m[j] - p.position_m[i]).squaredNorm() < reach * reach) {
        ++contacts;
        EXPECT_TRUE(std::binary_search(nb.begin(), nb.end(), static_cast<std::int32_t>(j)))
            << "contact " << i << "-" << j << " missing from the stale list";
      }
    }
  }
  std::printf("[neighbours] after moves <= 0.49 skin: %zu contacts, all in the stale list\n", contacts);
  EXPECT_GT(contacts, 1000u);

  // One sphere goes to 0.51 skin from its build position: rebuild needed.
  for (std::size_t probe : {std::size_t{0}, std::size_t{1234}, p.size() - 1}) {
    ParticleStore q = p;
    q.position_m[probe] = at_build.position_m[probe] + Vec3(0, 0.51 * skin, 0);
    EXPECT_TRUE(list.needs_rebuild(q)) << "sphere " << probe;
    q.position_m[probe] = at_build.position_m[probe] + Vec3(0, 0.49 * skin, 0);
    EXPECT_FALSE(list.needs_rebuild(q)) << "sphere " << probe;
  }
  // A sphere added: rebuild needed.
  {
    ParticleStore q = at_build;
    q.add_sphere(Vec3(0, 0, 0), kR, 3000.0);
    EXPECT_TRUE(list.needs_rebuild(q));
  }
  // After a rebuild the reference positions are the new ones.
  ParticleStore q = p;
  q.position_m[7] += Vec3(0.6 * skin, 0, 0);
  ASSERT_TRUE(list.needs_rebuild(q));
  list.build(q);
  EXPECT_EQ(list.builds(), 2u);
  EXPECT_FALSE(list.needs_rebuild(q));
  expect_equal_to_brute_force(list, q, skin, "rebuilt");
}

// A non-finite position is reported with the sphere's stable id instead of corrupting the grid.
TEST(NeighborList, NonFinitePositionThrows) {
  ParticleStore p;
  p.add_sphere(Vec3(0, 0, 0), kR, 3000.0, 10);
  p.add_sphere(Vec3(1e-3, 0, 0), kR, 3000.0, 77);
  p.position_m[1].y() = std::nan("");
  NeighborList list(0.05e-3);
  try {
    list.build(p);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("77"), std::string::npos) << e.what();
  }
}
