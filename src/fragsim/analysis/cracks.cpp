#include "fragsim/analysis/cracks.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace fragsim::analysis {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

void check_config(const CrackConfig& c) {
  const auto bad = [](const std::string& what) { throw std::invalid_argument("crack analysis: " + what); };
  if (c.theta_bins < 1) bad("theta_bins must be >= 1");
  if (!(c.peak_smoothing_deg > 0.0 && c.peak_smoothing_deg <= 90.0)) bad("peak_smoothing_deg must be in (0, 90]");
  if (!(c.peak_prominence > 0.0) || !std::isfinite(c.peak_prominence)) bad("peak_prominence must be > 0");
  if (!(c.axis_exclusion_fraction >= 0.0 && c.axis_exclusion_fraction < 1.0))
    bad("axis_exclusion_fraction must be in [0, 1)");
  if (!(c.plate_exclusion_fraction >= 0.0 && c.plate_exclusion_fraction < 1.0))
    bad("plate_exclusion_fraction must be in [0, 1)");
  if (c.min_breaks < 2) bad("min_breaks must be >= 2");
  if (c.onset_min_cracks < 1) bad("onset_min_cracks must be >= 1");
  for (std::size_t k = 0; k < c.times_contact_times.size(); ++k)
    if (!(c.times_contact_times[k] > 0.0) || !std::isfinite(c.times_contact_times[k]) ||
        (k > 0 && !(c.times_contact_times[k] > c.times_contact_times[k - 1])))
      bad("times_contact_times must be finite, > 0 and ascending");
}

}  // namespace

std::vector<double> separation_bin_edges(int bins) {
  if (bins < 1) throw std::invalid_argument("separation_bin_edges: need at least one bin");
  std::vector<double> e(static_cast<std::size_t>(bins) + 1);
  for (int k = 0; k <= bins; ++k) e[static_cast<std::size_t>(k)] = std::numbers::pi * k / bins;
  e.back() = std::numbers::pi;
  return e;
}

std::vector<double> separation_bin_centres(int bins) {
  if (bins < 1) throw std::invalid_argument("separation_bin_centres: need at least one bin");
  std::vector<double> c(static_cast<std::size_t>(bins));
  for (int k = 0; k < bins; ++k) c[static_cast<std::size_t>(k)] = std::numbers::pi * (k + 0.5) / bins;
  return c;
}

AngularPairs angular_pairs(std::span<const double> azimuth_rad, int bins) {
  if (bins < 1) throw std::invalid_argument("angular_pairs: need at least one bin");
  AngularPairs r;
  const std::size_t n = azimuth_rad.size();
  const auto g_bins = static_cast<std::size_t>(bins);
  r.n = static_cast<std::int64_t>(n);
  r.pairs.assign(g_bins, 0);
  r.g.assign(g_bins, 0.0);
  const std::int64_t total = r.n * (r.n - 1) / 2;
  if (n < 2) return r;

  std::vector<double> a(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(azimuth_rad[i])) throw std::invalid_argument("angular_pairs: non-finite azimuth");
    double x = azimuth_rad[i] - kTwoPi * std::floor(azimuth_rad[i] / kTwoPi);
    if (x >= kTwoPi || x < 0.0) x = 0.0;
    a[i] = x;
  }
  std::sort(a.begin(), a.end());
  // ext(j): the sorted azimuths continued once around the circle.
  const auto ext = [&](std::size_t j) { return j < n ? a[j] : a[j - n] + kTwoPi; };
  // K(b): unordered pairs with separation <= b, for 0 < b < pi. Exactly one of a pair's two
  // forward gaps (i -> j and j -> i, summing to 2 pi) can be <= b < pi, so K(b) is the number of
  // (i, j != i) with forward gap <= b: a sweep whose end pointer only moves forward.
  const auto within = [&](double b) {
    std::int64_t count = 0;
    std::size_t p = 1;
    for (std::size_t i = 0; i < n; ++i) {
      p = std::max(p, i + 1);
      while (p < i + n && ext(p) - a[i] <= b) ++p;
      count += static_cast<std::int64_t>(p - i - 1);
    }
    return count;
  };
  std::int64_t below = 0;  // K(previous edge)
  for (std::size_t c = 0; c + 1 < g_bins; ++c) {
    const std::int64_t k = within(std::numbers::pi * static_cast<double>(c + 1) / bins);
    r.pairs[c] = k - below;
    below = k;
  }
  r.pairs.back() = total - below;
  const double expected = static_cast<double>(total) / bins;
  for (std::size_t c = 0; c < g_bins; ++c) r.g[c] = static_cast<double>(r.pairs[c]) / expected;
  r.null_se = std::sqrt(static_cast<double>(bins - 1) / static_cast<double>(total));
  return r;
}

std::vector<double> azimuth_bin_centres() {
  std::vector<double> c(kAzimuthBins);
  for (int k = 0; k < kAzimuthBins; ++k) c[static_cast<std::size_t>(k)] = kTwoPi * (k + 0.5) / kAzimuthBins;
  return c;
}

AzimuthProfile azimuth_profile(std::span<const double> azimuth_rad, double smoothing_deg, double min_prominence) {
  if (!(smoothing_deg > 0.0) || !std::isfinite(smoothing_deg) || !(min_prominence > 0.0))
    throw std::invalid_argument("azimuth_profile: need a smoothing > 0 and a prominence > 0");
  constexpr int m = kAzimuthBins;
  const auto mz = static_cast<std::size_t>(m);
  AzimuthProfile p;
  p.density.assign(mz, 0.0);
  if (azimuth_rad.empty()) return p;
  std::vector<double> count(mz, 0.0);
  for (double t : azimuth_rad) {
    if (!std::isfinite(t)) throw std::invalid_argument("azimuth_profile: non-finite azimuth");
    auto k = static_cast<long>(std::floor((t - kTwoPi * std::floor(t / kTwoPi)) / kTwoPi * m));
    count[static_cast<std::size_t>(std::clamp(k, 0L, static_cast<long>(m) - 1))] += 1.0;
  }
  // circular Gaussian kernel on the bins, normalised to sum 1
  std::vector<double> w(mz);
  const double sigma_bins = smoothing_deg / (360.0 / m);
  double sum = 0.0, sum2 = 0.0;
  for (int k = 0; k < m; ++k) {
    const int d = k <= m / 2 ? k : k - m;
    w[static_cast<std::size_t>(k)] = std::exp(-0.5 * (d / sigma_bins) * (d / sigma_bins));
    sum += w[static_cast<std::size_t>(k)];
  }
  for (double& x : w) {
    x /= sum;
    sum2 += x * x;
  }
  const double lambda = static_cast<double>(azimuth_rad.size()) / m;
  for (std::size_t j = 0; j < mz; ++j) {
    double s = 0.0;
    for (std::size_t k = 0; k < mz; ++k) s += w[k] * count[(j + mz - k) % mz];
    p.density[j] = s / lambda;
  }
  p.null_se = std::sqrt(sum2 / lambda);
  // peaks (the first bin of a plateau) and their prominence on the circle
  const std::vector<double>& f = p.density;
  for (std::size_t j = 0; j < mz; ++j) {
    if (!(f[j] > f[(j + mz - 1) % mz] && f[j] >= f[(j + 1) % mz])) continue;
    double base = -INFINITY;  // the higher of the two sides' lowest points
    for (const std::size_t step : {std::size_t{1}, mz - 1}) {
      double low = f[j];
      std::size_t i = j;
      for (std::size_t n = 1; n < mz; ++n) {
        i = (i + step) % mz;
        if (f[i] > f[j] || (f[i] == f[j] && i < j)) break;  // (equal heights: the lower bin counts as higher)
        low = std::min(low, f[i]);
      }
      base = std::max(base, low);
    }
    const double prominence = (f[j] - base) / p.null_se;
    if (prominence >= min_prominence) {
      p.crack_azimuth_rad.push_back(kTwoPi * (static_cast<double>(j) + 0.5) / m);
      p.crack_prominence.push_back(prominence);
    }
  }
  return p;
}

std::string_view to_string(SpacingStatus s) {
  switch (s) {
    case SpacingStatus::ok: return "ok";
    case SpacingStatus::too_few_breaks: return "too_few_breaks";
    case SpacingStatus::single_crack: return "single_crack";
    case SpacingStatus::no_crack: return "no_crack";
  }
  return "?";
}

SpacingEstimate crack_spacing(const AzimuthProfile& profile, std::int64_t n_azimuths, const CrackConfig& config) {
  check_config(config);
  SpacingEstimate e;
  if (n_azimuths < config.min_breaks) return e;
  e.cracks = static_cast<int>(profile.crack_azimuth_rad.size());
  e.status = e.cracks >= 2 ? SpacingStatus::ok : e.cracks == 1 ? SpacingStatus::single_crack : SpacingStatus::no_crack;
  if (e.status == SpacingStatus::ok) e.spacing_rad = kTwoPi / e.cracks;
  return e;
}

SpacingEstimate crack_spacing(std::span<const double> azimuth_rad, const CrackConfig& config) {
  return crack_spacing(azimuth_profile(azimuth_rad, config.peak_smoothing_deg, config.peak_prominence),
                       static_cast<std::int64_t>(azimuth_rad.size()), config);
}

CrackAnalysis analyze_cracks(const CrackInput& in, const CrackConfig& config) {
  check_config(config);
  const LoadAxis axis = load_axis(in, "analyze_cracks");
  const std::size_t n = in.mass_kg.size();
  if (in.radius_m.size() != n) throw std::invalid_argument("analyze_cracks: one radius per sphere expected");
  CrackAnalysis a;
  a.axis_x_m = axis.x_m;
  a.axis_y_m = axis.y_m;
  double top = -INFINITY;
  for (std::size_t i = 0; i < n; ++i) {
    const double rho = std::hypot(in.initial_position_m[i].x() - a.axis_x_m, in.initial_position_m[i].y() - a.axis_y_m);
    a.horizontal_radius_m = std::max(a.horizontal_radius_m, rho + in.radius_m[i]);
    top = std::max(top, in.initial_position_m[i].z() + in.radius_m[i]);
  }
  a.height_m = std::max(top - in.plate_z_m, 0.0);
  a.exclusion_radius_m = config.axis_exclusion_fraction * a.horizontal_radius_m;
  a.exclusion_height_m = config.plate_exclusion_fraction * a.height_m;
  a.theta_edges_rad = separation_bin_edges(config.theta_bins);
  a.theta_centre_rad = separation_bin_centres(config.theta_bins);
  a.azimuth_centre_rad = azimuth_bin_centres();

  // Times: multiples of the contact time after first contact, before the end; then the end.
  if (in.first_contact_time_s >= 0.0 && in.contact_time_s > 0.0)
    for (double f : config.times_contact_times) {
      const double t = in.first_contact_time_s + f * in.contact_time_s;
      if (t < in.end_time_s) a.time_s.push_back(t);
    }
  double last_break = -INFINITY;
  for (double t : in.break_time_s) last_break = std::max(last_break, t);
  a.time_s.push_back(std::max(in.end_time_s, last_break));

  // Azimuths of the kept breaks (outside both exclusion zones), with their times.
  std::vector<double> theta, when;
  for (std::size_t b = 0; b < in.break_time_s.size(); ++b) {
    const Vec3& x = in.break_midpoint_m[b];
    const double dx = x.x() - a.axis_x_m, dy = x.y() - a.axis_y_m;
    if (std::hypot(dx, dy) < a.exclusion_radius_m || x.z() - in.plate_z_m < a.exclusion_height_m) continue;
    theta.push_back(std::atan2(dy, dx));
    when.push_back(in.break_time_s[b]);
  }
  for (std::size_t k = 0; k < a.time_s.size(); ++k) {
    const bool end = k + 1 == a.time_s.size();
    const double t = a.time_s[k];
    std::int64_t broken = 0;
    for (double tb : in.break_time_s) broken += end || tb <= t;
    std::vector<double> kept;
    for (std::size_t j = 0; j < theta.size(); ++j)
      if (end || when[j] <= t) kept.push_back(theta[j]);
    a.n_breaks.push_back(broken);
    a.pairs.push_back(angular_pairs(kept, config.theta_bins));
    a.profile.push_back(azimuth_profile(kept, config.peak_smoothing_deg, config.peak_prominence));
    a.spacing.push_back(crack_spacing(a.profile.back(), static_cast<std::int64_t>(kept.size()), config));
  }
  a.onset_row = crack_onset_row(a.spacing, config.onset_min_cracks);
  return a;
}

std::ptrdiff_t crack_onset_row(std::span<const SpacingEstimate> spacing, int min_cracks) {
  if (min_cracks < 1) throw std::invalid_argument("crack_onset_row: min_cracks must be >= 1");
  for (std::size_t k = 0; k < spacing.size(); ++k)
    if (spacing[k].status != SpacingStatus::too_few_breaks && spacing[k].cracks >= min_cracks)
      return static_cast<std::ptrdiff_t>(k);
  return -1;
}

LoadAxis load_axis(std::span<const double> mass_kg, std::span<const Vec3> initial_position_m) {
  if (mass_kg.size() != initial_position_m.size())
    throw std::invalid_argument("load_axis: one initial position per mass expected");
  double mass = 0.0, cx = 0.0, cy = 0.0;
  for (std::size_t i = 0; i < mass_kg.size(); ++i) {
    mass += mass_kg[i];
    cx += mass_kg[i] * initial_position_m[i].x();
    cy += mass_kg[i] * initial_position_m[i].y();
  }
  if (!(mass > 0.0)) throw std::invalid_argument("load_axis: total mass must be > 0");
  return {cx / mass, cy / mass};
}

LoadAxis load_axis(const ImpactBreaks& in, std::string_view who) {
  if (in.mass_kg.empty() || in.initial_position_m.size() != in.mass_kg.size())
    throw std::invalid_argument(std::string(who) + ": need spheres with a mass and an initial position each");
  if (in.break_time_s.size() != in.break_midpoint_m.size())
    throw std::invalid_argument(std::string(who) + ": one time per break midpoint expected");
  return load_axis(in.mass_kg, in.initial_position_m);
}

SpacingSummary summarize_spacing(std::span<const std::int64_t> cracks, std::span<const double> spacing_rad) {
  if (cracks.size() != spacing_rad.size()) throw std::invalid_argument("summarize_spacing: one spacing per count expected");
  std::vector<double> s, n;
  for (std::size_t k = 0; k < cracks.size(); ++k)
    if (spacing_rad[k] > 0.0) {
      s.push_back(spacing_rad[k]);
      n.push_back(static_cast<double>(cracks[k]));
    }
  SpacingSummary r;
  r.n_defined = static_cast<std::int64_t>(s.size());
  r.spacing_rad = mean_and_se(s);
  r.cracks = mean_and_se(n);
  return r;
}

}  // namespace fragsim::analysis
