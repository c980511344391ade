// Fragment labelling (SPEC §5, last paragraph) on hand-built beam graphs, the per-fragment
// properties, the moments M_k with the largest fragment excluded (SPEC §5.8), and the summary
// against the cut-off time from break events (fragments_at_times, the run length).
#include <gtest/gtest.h>

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/connected_components.hpp>
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <utility>
#include <vector>

#include "fragsim/analysis/fragments.hpp"
#include "fragsim/engine/weibull.hpp"

using namespace fragsim;
using namespace fragsim::analysis;

namespace {

/// n spheres with the given masses (default 1 kg), at x = k, initially at x = -k, moving at v_x = k.
struct Scene {
  std::vector<double> mass;
  std::vector<Vec3> initial, final, velocity;
  std::vector<std::int32_t> end_i, end_j;
  std::vector<std::uint8_t> intact;

  explicit Scene(std::size_t n, std::vector<double> masses = {}) : mass(std::move(masses)) {
    if (mass.empty()) mass.assign(n, 1.0);
    for (std::size_t k = 0; k < n; ++k) {
      const double x = static_cast<double>(k);
      initial.emplace_back(-x, 0.0, 0.0);
      final.emplace_back(x, 1.0, 0.0);
      velocity.emplace_back(x, 0.0, -1.0);
    }
  }
  void beam(int i, int j, bool ok = true) {
    end_i.push_back(i);
    end_j.push_back(j);
    intact.push_back(ok ? 1 : 0);
  }
  [[nodiscard]] Labelling label() const { return label_fragments({mass, initial, final, velocity, end_i, end_j, intact}); }
  [[nodiscard]] std::vector<FragmentsAtTime> at(const std::vector<double>& break_time,
                                                const std::vector<std::int32_t>& break_beam,
                                                const std::vector<double>& times) const {
    return fragments_at_times({mass, initial, final, velocity, end_i, end_j, intact}, break_time, break_beam, times);
  }
};

/// The partition as sets of spheres, independent of the numbering.
std::map<std::int32_t, std::vector<int>> groups(const std::vector<std::int32_t>& label) {
  std::map<std::int32_t, std::vector<int>> g;
  for (std::size_t k = 0; k < label.size(); ++k) g[label[k]].push_back(static_cast<int>(k));
  return g;
}

}  // namespace

TEST(Fragments, IntactChainIsOneFragment) {
  Scene s(5);
  for (int k = 0; k < 4; ++k) s.beam(k, k + 1);
  const Labelling l = s.label();
  ASSERT_EQ(l.fragments.size(), 1u);
  EXPECT_EQ(l.fragments[0].particles, 5);
  EXPECT_DOUBLE_EQ(l.fragments[0].mass_fraction, 1.0);
  EXPECT_DOUBLE_EQ(l.fragments[0].size, 1.0);
  for (std::int32_t f : l.fragment) EXPECT_EQ(f, 0);
  // Not fragmented: one fragment, M_1 = M_2 = 0, M2/M1 taken as 0, no second fragment.
  EXPECT_EQ(l.summary.n_fragments, 1);
  EXPECT_EQ(l.summary.n_singletons, 0);
  EXPECT_DOUBLE_EQ(l.summary.largest, 1.0);
  EXPECT_EQ(l.summary.second, 0.0);
  EXPECT_EQ(l.summary.moment_1, 0.0);
  EXPECT_EQ(l.summary.moment_2, 0.0);
  EXPECT_EQ(l.summary.m2_over_m1, 0.0);
  // Centre of mass (x = 0..4 -> 2), velocity (2, 0, -1), initial centroid (-2, 0, 0).
  EXPECT_NEAR((l.fragments[0].centre_of_mass_m - Vec3(2, 1, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((l.fragments[0].velocity_m_s - Vec3(2, 0, -1)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((l.fragments[0].initial_centroid_m - Vec3(-2, 0, 0)).norm(), 0.0, 1e-15);
}

TEST(Fragments, ChainBrokenInTwo) {
  Scene s(5, {1.0, 1.0, 1.0, 2.0, 3.0});
  s.beam(0, 1);
  s.beam(1, 2);
  s.beam(2, 3, false);  // broken
  s.beam(3, 4);
  const Labelling l = s.label();
  ASSERT_EQ(l.fragments.size(), 2u);
  // {3, 4} has mass 5 of 8: the largest, fragment 0; {0, 1, 2} mass 3: fragment 1.
  EXPECT_EQ(l.fragment, (std::vector<std::int32_t>{1, 1, 1, 0, 0}));
  EXPECT_EQ(l.fragments[0].particles, 2);
  EXPECT_EQ(l.fragments[1].particles, 3);
  EXPECT_DOUBLE_EQ(l.fragments[0].mass_kg, 5.0);
  EXPECT_DOUBLE_EQ(l.fragments[0].mass_fraction, 5.0 / 8.0);
  EXPECT_DOUBLE_EQ(l.fragments[1].mass_fraction, 3.0 / 8.0);
  EXPECT_DOUBLE_EQ(l.fragments[1].size, std::cbrt(3.0 / 8.0));
  // Mass-weighted: x = (2*3 + 3*4)/5 = 3.6; initial -3.6; v_x = 3.6.
  EXPECT_NEAR(l.fragments[0].centre_of_mass_m.x(), 3.6, 1e-15);
  EXPECT_NEAR(l.fragments[0].initial_centroid_m.x(), -3.6, 1e-15);
  EXPECT_NEAR(l.fragments[0].velocity_m_s.x(), 3.6, 1e-15);
  EXPECT_NEAR(l.fragments[1].centre_of_mass_m.x(), 1.0, 1e-15);
  EXPECT_DOUBLE_EQ(l.summary.largest, 5.0 / 8.0);
  EXPECT_DOUBLE_EQ(l.summary.second, 3.0 / 8.0);
  // Largest excluded: M_1 = 3/8, M_2 = 9/64, M2/M1 = 3/8 (one remaining fragment).
  EXPECT_DOUBLE_EQ(l.summary.moment_1, 3.0 / 8.0);
  EXPECT_DOUBLE_EQ(l.summary.moment_2, 9.0 / 64.0);
  EXPECT_DOUBLE_EQ(l.summary.m2_over_m1, 3.0 / 8.0);
}

TEST(Fragments, TwoClustersAndSingletons) {
  // Triangle {0, 1, 2}, pair {3, 4}, sphere 5 without beams, sphere 6 with only broken beams.
  Scene s(7);
  s.beam(0, 1);
  s.beam(1, 2);
  s.beam(2, 0);
  s.beam(4, 3);
  s.beam(6, 0, false);
  s.beam(6, 4, false);
  const Labelling l = s.label();
  ASSERT_EQ(l.fragments.size(), 4u);
  const auto g = groups(l.fragment);
  EXPECT_EQ(g.at(0), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(g.at(1), (std::vector<int>{3, 4}));
  EXPECT_EQ(g.at(2), (std::vector<int>{5}));  // equal masses: the lower sphere index first
  EXPECT_EQ(g.at(3), (std::vector<int>{6}));
  EXPECT_EQ(l.summary.n_singletons, 2);
  EXPECT_EQ(l.summary.n_fragments, 4);
  std::int64_t count = 0;
  double mass = 0.0;
  for (const Fragment& f : l.fragments) {
    count += f.particles;
    mass += f.mass_fraction;
  }
  EXPECT_EQ(count, 7);
  EXPECT_NEAR(mass, 1.0, 1e-15);
  // m = 3/7, 2/7, 1/7, 1/7: M_1 = 4/7, M_2 = 6/49, M2/M1 = 3/14.
  EXPECT_NEAR(l.summary.moment_1, 4.0 / 7.0, 1e-15);
  EXPECT_NEAR(l.summary.moment_2, 6.0 / 49.0, 1e-15);
  EXPECT_NEAR(l.summary.m2_over_m1, 3.0 / 14.0, 1e-15);
}

TEST(Fragments, AllBrokenGivesSingletons) {
  Scene s(6);
  for (int k = 0; k < 5; ++k) s.beam(k, k + 1, false);
  s.beam(0, 5, false);
  const Labelling l = s.label();
  ASSERT_EQ(l.fragments.size(), 6u);
  EXPECT_EQ(l.summary.n_singletons, 6);
  for (std::size_t k = 0; k < 6; ++k) {
    EXPECT_EQ(l.fragment[k], static_cast<std::int32_t>(k));  // equal masses: sphere order
    EXPECT_EQ(l.fragments[k].particles, 1);
    EXPECT_NEAR((l.fragments[k].centre_of_mass_m - s.final[k]).norm(), 0.0, 1e-15);
  }
  // Five remaining spheres of 1/6: M_1 = 5/6, M_2 = 5/36, M2/M1 = 1/6.
  EXPECT_NEAR(l.summary.m2_over_m1, 1.0 / 6.0, 1e-15);
  EXPECT_NEAR(l.summary.second, 1.0 / 6.0, 1e-15);
}

TEST(Fragments, NoBeamsAtAll) {
  Scene s(3, {1.0, 2.0, 3.0});
  const Labelling l = s.label();
  ASSERT_EQ(l.fragments.size(), 3u);
  EXPECT_EQ(l.fragment, (std::vector<std::int32_t>{2, 1, 0}));  // by mass, largest first
}

TEST(Fragments, MomentsExcludeOneCopyOfTheLargest) {
  const std::vector<double> m{0.2, 0.5, 0.3};
  EXPECT_DOUBLE_EQ(moment_excluding_largest(m, 1), 0.5);
  EXPECT_DOUBLE_EQ(moment_excluding_largest(m, 2), 0.2 * 0.2 + 0.3 * 0.3);
  EXPECT_DOUBLE_EQ(moment_excluding_largest(m, 0), 2.0);  // M_0: the number of the others
  // A tie for the largest: one copy is excluded, the other counts.
  const std::vector<double> tie{0.4, 0.2, 0.4};
  EXPECT_DOUBLE_EQ(moment_excluding_largest(tie, 1), 0.6);
  EXPECT_DOUBLE_EQ(moment_excluding_largest(tie, 2), 0.16 + 0.04);
  // Equal to sum m^k - m_max^k.
  const std::vector<double> many{0.01, 0.3, 0.07, 0.22, 0.4};
  for (int k = 1; k <= 3; ++k) {
    double sum = 0.0;
    for (double x : many) sum += std::pow(x, k);
    EXPECT_NEAR(moment_excluding_largest(many, k), sum - std::pow(0.4, k), 1e-15);
  }
  EXPECT_EQ(moment_excluding_largest(std::vector<double>{}, 1), 0.0);
  const FragmentSummary s = summarize(many, std::vector<std::int64_t>{1, 30, 7, 22, 40});
  EXPECT_DOUBLE_EQ(s.m2_over_m1, moment_excluding_largest(many, 2) / moment_excluding_largest(many, 1));
  EXPECT_DOUBLE_EQ(s.largest, 0.4);
  EXPECT_DOUBLE_EQ(s.second, 0.3);
  EXPECT_EQ(s.n_singletons, 1);
}

using Graph = boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS>;

/// A random sparse scene for the checks against Boost.Graph: n_min + U n_span spheres and up to 2n
/// beams, each between two random spheres; add(s, b, i, j) adds beam b, drawing what else it needs.
template <class AddBeam>
Scene random_scene(Rng& rng, std::size_t n_min, double n_span, AddBeam add) {
  const std::size_t n = n_min + static_cast<std::size_t>(rng.uniform() * n_span);
  const std::size_t m = static_cast<std::size_t>(rng.uniform() * 2.0 * static_cast<double>(n));
  Scene s(n);
  for (std::size_t b = 0; b < m; ++b) {
    const auto i = static_cast<int>(rng.uniform() * static_cast<double>(n));
    const auto j = static_cast<int>(rng.uniform() * static_cast<double>(n));
    add(s, b, i, j);
  }
  return s;
}

TEST(Fragments, MatchesBoostGraphOnRandomGraphs) {
  // Random sparse graphs with random broken beams: the same partition as Boost.Graph's
  // connected_components, and a labelling independent of the beam order.
  Rng rng(12345);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<std::pair<int, int>> intact_beams;
    const Scene s = random_scene(rng, 50, 200, [&](Scene& sc, std::size_t, int i, int j) {
      const bool ok = rng.uniform() < 0.6;
      sc.beam(i, j, ok);
      if (ok) intact_beams.emplace_back(i, j);
    });
    const std::size_t n = s.mass.size();
    Graph g(n);
    for (const auto& [i, j] : intact_beams) boost::add_edge(static_cast<std::size_t>(i), static_cast<std::size_t>(j), g);
    std::vector<int> component(n);
    const int count = boost::connected_components(g, component.data());
    const Labelling l = s.label();
    ASSERT_EQ(static_cast<int>(l.fragments.size()), count) << "trial " << trial;
    // Same partition: the map between labellings is a bijection.
    std::map<int, std::int32_t> to_ours;
    std::map<std::int32_t, int> to_boost;
    for (std::size_t k = 0; k < n; ++k) {
      EXPECT_EQ(to_ours.emplace(component[k], l.fragment[k]).first->second, l.fragment[k]);
      EXPECT_EQ(to_boost.emplace(l.fragment[k], component[k]).first->second, component[k]);
    }
    // Reversed beam order (another union order): identical labels.
    Scene r = s;
    std::reverse(r.end_i.begin(), r.end_i.end());
    std::reverse(r.end_j.begin(), r.end_j.end());
    std::reverse(r.intact.begin(), r.intact.end());
    EXPECT_EQ(r.label().fragment, l.fragment);
    // Fragments sorted by mass, largest first; counts add up to n.
    std::int64_t total = 0;
    for (std::size_t f = 0; f < l.fragments.size(); ++f) {
      total += l.fragments[f].particles;
      if (f > 0) {
        EXPECT_GE(l.fragments[f - 1].mass_kg, l.fragments[f].mass_kg);
      }
    }
    EXPECT_EQ(total, static_cast<std::int64_t>(n));
  }
}

TEST(Fragments, RefusesBadInput) {
  Scene s(3);
  s.beam(0, 3);  // sphere 3 does not exist
  EXPECT_THROW(s.label(), std::invalid_argument);
  Scene z(2, {1.0, 0.0});  // massless sphere
  EXPECT_THROW(z.label(), std::invalid_argument);
  Scene e(0);
  EXPECT_THROW(e.label(), std::invalid_argument);
}

TEST(RunLength, ChainBreakingAtKnownTimes) {
  // Spheres 0-1-2-3-4 of masses 1..5 (15 kg) in a chain; beams 0 (0-1), 1 (1-2), 2 (2-3), 3 (3-4).
  // Beam 1 breaks at 1 us, beam 2 at 2 us, beam 0 at 3 us (events out of time order); beam 3
  // holds. At the end: {0}, {1}, {2}, {3, 4}.
  Scene s(5, {1.0, 2.0, 3.0, 4.0, 5.0});
  s.beam(0, 1, false);
  s.beam(1, 2, false);
  s.beam(2, 3, false);
  s.beam(3, 4, true);
  const std::vector<double> when = {2e-6, 1e-6, 3e-6};
  const std::vector<std::int32_t> beam = {2, 1, 0};
  // Cut-offs before any break, at a break (counted: time <= t), between breaks, after the last,
  // not in order.
  const std::vector<double> cut = {0.5e-6, 1e-6, 2.5e-6, 10e-6, 0.0};
  const auto at = s.at(when, beam, cut);
  ASSERT_EQ(at.size(), cut.size());
  struct Want {
    std::int64_t breaks, fragments, singletons;
    double largest, second;
  };
  const Want want[] = {
      {0, 1, 0, 1.0, 0.0},                // whole
      {1, 2, 0, 12.0 / 15, 3.0 / 15},     // {0,1} 3 kg | {2,3,4} 12 kg
      {2, 3, 1, 9.0 / 15, 3.0 / 15},      // {0,1} 3 | {2} 3 | {3,4} 9
      {3, 4, 3, 9.0 / 15, 3.0 / 15},      // {0} 1 | {1} 2 | {2} 3 | {3,4} 9
      {0, 1, 0, 1.0, 0.0},                // t = 0: whole
  };
  for (std::size_t k = 0; k < cut.size(); ++k) {
    SCOPED_TRACE("cut-off " + std::to_string(cut[k]));
    EXPECT_EQ(at[k].time_s, cut[k]);
    EXPECT_EQ(at[k].n_breaks, want[k].breaks);
    EXPECT_EQ(at[k].summary.n_fragments, want[k].fragments);
    EXPECT_EQ(at[k].summary.n_singletons, want[k].singletons);
    EXPECT_DOUBLE_EQ(at[k].summary.largest, want[k].largest);
    EXPECT_DOUBLE_EQ(at[k].summary.second, want[k].second);
  }
  // M2/M1 at 2.5 us: others 3/15, 3/15 -> M1 = 6/15, M2 = 18/225, M2/M1 = 0.2.
  EXPECT_DOUBLE_EQ(at[2].summary.m2_over_m1, 0.2);
  // After the last break: the end's own labelling, exactly.
  const FragmentSummary end = s.label().summary;
  EXPECT_EQ(at[3].summary.n_fragments, end.n_fragments);
  EXPECT_EQ(at[3].summary.largest, end.largest);
  EXPECT_EQ(at[3].summary.second, end.second);
  EXPECT_EQ(at[3].summary.m2_over_m1, end.m2_over_m1);
  // The end state itself is not changed.
  EXPECT_EQ(s.intact, (std::vector<std::uint8_t>{0, 0, 0, 1}));
}

TEST(RunLength, BeamBrokenWithoutEventIsBrokenFromTheStart) {
  // 0-1-2 with beam 0 broken at the end but no break event (e.g. broken in the specimen), beam 1
  // breaking at 5 us: before it, {0} | {1, 2}.
  Scene s(3);
  s.beam(0, 1, false);
  s.beam(1, 2, false);
  const auto at = s.at({5e-6}, {1}, {1e-6, 5e-6});
  EXPECT_EQ(at[0].summary.n_fragments, 2);
  EXPECT_DOUBLE_EQ(at[0].summary.largest, 2.0 / 3);
  EXPECT_EQ(at[1].summary.n_fragments, 3);
  EXPECT_EQ(at[1].n_breaks, 1);
  EXPECT_TRUE(s.at({}, {}, {}).empty());
}

TEST(RunLength, MatchesBoostGraphAtEveryCutoff) {
  // Random graphs, random break times: at each cut-off, the component count of the graph of the
  // beams not broken by then (Boost.Graph).
  Rng rng(777);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> when;
    std::vector<std::int32_t> beam;
    std::vector<double> broke;  // -1: intact at the end
    const Scene s = random_scene(rng, 30, 100, [&](Scene& sc, std::size_t b, int i, int j) {
      const bool breaks = rng.uniform() < 0.5;
      sc.beam(i, j, !breaks);
      broke.push_back(-1.0);
      if (breaks) {
        broke[b] = rng.uniform();
        when.push_back(broke[b]);
        beam.push_back(static_cast<std::int32_t>(b));
      }
    });
    const std::size_t n = s.mass.size(), m = broke.size();
    const std::vector<double> cut = {0.1, 0.3, 0.6, 0.9, 1.0};
    const auto at = s.at(when, beam, cut);
    for (std::size_t c = 0; c < cut.size(); ++c) {
      Graph g(n);
      std::int64_t breaks = 0;
      for (std::size_t b = 0; b < m; ++b) {
        if (broke[b] >= 0.0 && broke[b] <= cut[c]) {
          ++breaks;
          continue;
        }
        boost::add_edge(static_cast<std::size_t>(s.end_i[b]), static_cast<std::size_t>(s.end_j[b]), g);
      }
      std::vector<int> component(n);
      const int count = boost::connected_components(g, component.data());
      EXPECT_EQ(at[c].summary.n_fragments, count) << "trial " << trial << " cut-off " << cut[c];
      EXPECT_EQ(at[c].n_breaks, breaks);
    }
    EXPECT_EQ(at.back().summary.n_fragments, s.label().summary.n_fragments);
  }
}

TEST(RunLength, RefusesInconsistentBreaks) {
  Scene s(3);
  s.beam(0, 1, false);
  s.beam(1, 2, true);
  EXPECT_THROW(s.at({1e-6}, {1}, {0.0}), std::invalid_argument);         // beam 1 is intact at the end
  EXPECT_THROW(s.at({1e-6, 2e-6}, {0, 0}, {0.0}), std::invalid_argument);  // beam 0 breaks twice
  EXPECT_THROW(s.at({1e-6}, {2}, {0.0}), std::invalid_argument);         // no beam 2
  EXPECT_THROW(s.at({1e-6}, {}, {0.0}), std::invalid_argument);          // lengths differ
}
