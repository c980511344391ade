// First diffuse damage of one impact (SPEC §5.3): where and when the sphere starts to
// break. The study locates it on the load axis, as a distance above the plate in units of D. No I/O.
//
// The first breaks are the k earliest break events of the impact (by time of breaking, ties in
// event order), k = max(ceil(break_fraction * B), min_breaks), B the final broken count; fewer than
// min_breaks breaks in all: "too_few_breaks" (nothing located). Their centroid (the mean of their
// midpoints at the time of breaking, each break weighted alike) gives
//   height above the plate   h = z_c - z_plate                  (also h / D)
//   radial offset            rho = |(x_c, y_c) - load axis|       (also rho / D)
//   radial spread            sqrt(mean |(x_b, y_b) - axis|^2)     (also / D): large against rho
//                            when the first breaks ring the axis rather than sit on it
//   time after first contact t_k - t_fc, t_k the k-th break's time (when the first breaks are
//                            complete), and the mean of their times - t_fc (both -1 when the
//                            impact never touched).
// The load axis is the cracks' (cracks.hpp, load_axis); D the specimen's diameter.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "fragsim/analysis/cracks.hpp"  // ImpactBreaks, load_axis
#include "fragsim/engine/vec.hpp"

namespace fragsim::analysis {

struct FirstDamageConfig {
  double break_fraction = 0.01;  ///< of the final broken count, in (0, 1]
  std::int64_t min_breaks = 5;   ///< at least this many first breaks (>= 1)
};

/// What the first damage reads beyond the breaks.
struct FirstDamageInput : ImpactBreaks {
  double diameter_m = 0.0;  ///< D, > 0
};

enum class FirstDamageStatus { ok, too_few_breaks };
std::string_view to_string(FirstDamageStatus status);

struct FirstDamage {
  FirstDamageStatus status = FirstDamageStatus::too_few_breaks;
  double axis_x_m = 0.0, axis_y_m = 0.0;
  std::int64_t n_breaks = 0;                     ///< B
  std::vector<std::int64_t> first_break;         ///< (k) rows of the break events, by time
  Vec3 centroid_m{0.0, 0.0, 0.0};
  double height_m = 0.0, height_diameters = 0.0;
  double radial_offset_m = 0.0, radial_offset_diameters = 0.0;
  double radial_spread_m = 0.0, radial_spread_diameters = 0.0;
  double time_s = -1.0;                          ///< t_k (absolute); -1 when not ok
  double time_after_contact_s = -1.0;            ///< t_k - t_fc; -1 when not ok or never touched
  double mean_time_after_contact_s = -1.0;       ///< mean of their times - t_fc; likewise
};
FirstDamage locate_first_damage(const FirstDamageInput& input, const FirstDamageConfig& config);

}  // namespace fragsim::analysis
