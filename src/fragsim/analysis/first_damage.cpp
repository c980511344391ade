#include "fragsim/analysis/first_damage.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace fragsim::analysis {

std::string_view to_string(FirstDamageStatus s) {
  switch (s) {
    case FirstDamageStatus::ok: return "ok";
    case FirstDamageStatus::too_few_breaks: return "too_few_breaks";
  }
  return "?";
}

FirstDamage locate_first_damage(const FirstDamageInput& in, const FirstDamageConfig& c) {
  if (!(c.break_fraction > 0.0 && c.break_fraction <= 1.0))
    throw std::invalid_argument("first damage: break_fraction must be in (0, 1]");
  if (c.min_breaks < 1) throw std::invalid_argument("first damage: min_breaks must be >= 1");
  if (!(in.diameter_m > 0.0) || !std::isfinite(in.diameter_m))
    throw std::invalid_argument("first damage: the specimen's diameter must be > 0");
  const LoadAxis axis = load_axis(in, "first damage");
  FirstDamage d;
  d.axis_x_m = axis.x_m;
  d.axis_y_m = axis.y_m;
  const std::size_t b = in.break_time_s.size();
  d.n_breaks = static_cast<std::int64_t>(b);
  if (d.n_breaks < c.min_breaks) return d;
  const auto k = std::min(
      b, static_cast<std::size_t>(std::max<double>(std::ceil(c.break_fraction * static_cast<double>(b)), c.min_breaks)));
  std::vector<std::int64_t> order(b);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::int64_t i, std::int64_t j) { return in.break_time_s[i] < in.break_time_s[j]; });
  order.resize(k);
  d.first_break = order;
  Vec3 sum{0.0, 0.0, 0.0};
  double r2 = 0.0, t_sum = 0.0;
  for (std::int64_t r : order) {
    const Vec3& x = in.break_midpoint_m[static_cast<std::size_t>(r)];
    sum += x;
    r2 += (x.x() - axis.x_m) * (x.x() - axis.x_m) + (x.y() - axis.y_m) * (x.y() - axis.y_m);
    t_sum += in.break_time_s[static_cast<std::size_t>(r)];
  }
  const double kd = static_cast<double>(k), D = in.diameter_m;
  d.status = FirstDamageStatus::ok;
  d.centroid_m = sum / kd;
  d.height_m = d.centroid_m.z() - in.plate_z_m;
  d.radial_offset_m = std::hypot(d.centroid_m.x() - axis.x_m, d.centroid_m.y() - axis.y_m);
  d.radial_spread_m = std::sqrt(r2 / kd);
  d.height_diameters = d.height_m / D;
  d.radial_offset_diameters = d.radial_offset_m / D;
  d.radial_spread_diameters = d.radial_spread_m / D;
  d.time_s = in.break_time_s[static_cast<std::size_t>(order.back())];
  if (in.first_contact_time_s >= 0.0) {
    d.time_after_contact_s = d.time_s - in.first_contact_time_s;
    d.mean_time_after_contact_s = t_sum / kd - in.first_contact_time_s;
  }
  return d;
}

}  // namespace fragsim::analysis
