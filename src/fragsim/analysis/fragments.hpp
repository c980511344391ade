// Fragments of one impact (SPEC §5, last paragraph; §5.8): the connected components of the spheres
// joined by intact beams, a sphere without an intact beam being a fragment of its own, and the
// per-impact moments of the fragment masses; and the same summary as it stood at earlier times,
// from the impact's break events (the run length: what the stop rule cuts off).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "fragsim/engine/vec.hpp"

namespace fragsim::analysis {

/// Component of every sphere of the graph whose edges are the intact beams (union-find with
/// path halving and union by size). Components are numbered 0, 1, ... in the order of their
/// lowest sphere index. `end_i`, `end_j`, `intact` are per beam; ends must lie in [0, n).
std::vector<std::int32_t> connected_components(std::size_t n, std::span<const std::int32_t> end_i,
                                               std::span<const std::int32_t> end_j,
                                               std::span<const std::uint8_t> intact,
                                               std::size_t* count = nullptr);

/// The spheres and beams of a finished impact (views into the impact artifact's data).
struct ImpactState {
  std::span<const double> mass_kg;               ///< (N)
  std::span<const Vec3> initial_position_m;      ///< (N), at t = 0
  std::span<const Vec3> final_position_m;        ///< (N)
  std::span<const Vec3> final_velocity_m_s;      ///< (N)
  std::span<const std::int32_t> end_i, end_j;    ///< (M)
  std::span<const std::uint8_t> intact;          ///< (M), 1 intact
};

struct Fragment {
  std::int64_t particles = 0;
  double mass_kg = 0.0;
  double mass_fraction = 0.0;  ///< m = M / M_tot
  /// Diameter of the sphere of equal mass over D, at the solid's bulk density rho_b: the sphere
  /// of diameter D has mass M_tot = rho_b pi D^3/6, so s = (6M/(pi rho_b))^(1/3) / D = m^(1/3).
  double size = 0.0;
  Vec3 centre_of_mass_m = Vec3::Zero();    ///< final configuration
  Vec3 velocity_m_s = Vec3::Zero();        ///< momentum / mass
  Vec3 initial_centroid_m = Vec3::Zero();  ///< mass-weighted, initial configuration
};

/// Per-impact figures of SPEC §5.8, masses as fractions m = M/M_tot.
struct FragmentSummary {
  std::int64_t n_fragments = 0;
  std::int64_t n_singletons = 0;  ///< fragments of one sphere
  double largest = 0.0;           ///< m_max
  double second = 0.0;            ///< second-largest (0 with a single fragment)
  double moment_1 = 0.0;          ///< M_1 = sum m_i - m_max
  double moment_2 = 0.0;          ///< M_2 = sum m_i^2 - m_max^2
  /// M_2/M_1, the mass-weighted mean mass of the fragments other than the largest. With one
  /// fragment it is 0/0; we take 0, its limit (M_2/M_1 <= second -> 0), so the regime curve
  /// (§5.8) is continuous where the sphere stays whole.
  double m2_over_m1 = 0.0;
};

struct Labelling {
  /// Fragment of every sphere: the row in `fragments`, which are sorted by mass, largest first
  /// (ties: the fragment holding the lower sphere index first).
  std::vector<std::int32_t> fragment;
  std::vector<Fragment> fragments;
  double total_mass_kg = 0.0;
  FragmentSummary summary;
};

/// Labels the fragments of an impact and computes their properties and the summary.
Labelling label_fragments(const ImpactState& state);

/// The fragments as they stood at time `time_s`: the components of the beams not broken by then.
struct FragmentsAtTime {
  double time_s = 0.0;
  std::int64_t n_breaks = 0;  ///< break events with time <= time_s
  FragmentSummary summary;    ///< of label_fragments on the beams intact at time_s
};

/// The fragment summary at each time of `times_s` (any order; rows in that order), from the
/// end state `end` and the run's break events (`break_time_s`, `break_beam`: beam rows, any order):
/// a beam is intact at t when it is intact at the end or breaks after t (time > t). So a beam broken
/// at the end without a break event counts as broken from the start, and a time at or after the
/// last break gives the end's own labelling. Each time is labelled by label_fragments (the same
/// components, masses and summary). Throws std::invalid_argument for break arrays of different
/// lengths, a break of a beam outside [0, M), one intact at the end, or one beam broken twice.
std::vector<FragmentsAtTime> fragments_at_times(const ImpactState& end, std::span<const double> break_time_s,
                                                std::span<const std::int32_t> break_beam,
                                                std::span<const double> times_s);

/// M_k = sum_i m_i^k - m_max^k (SPEC §5.8: the largest excluded). Empty input: 0.
double moment_excluding_largest(std::span<const double> mass_fractions, int k);

/// The summary from fragment masses (fractions, any order) and particle counts.
FragmentSummary summarize(std::span<const double> mass_fractions, std::span<const std::int64_t> particles);

}  // namespace fragsim::analysis
