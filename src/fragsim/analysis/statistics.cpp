#include "fragsim/analysis/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

namespace fragsim::analysis {

MeanSe mean_and_se(std::span<const double> v) {
  MeanSe r;
  r.n = v.size();
  if (v.empty()) return r;
  double sum = 0.0;
  for (double x : v) sum += x;
  r.mean = sum / static_cast<double>(v.size());
  if (v.size() >= 2) {
    double ss = 0.0;
    for (double x : v) ss += (x - r.mean) * (x - r.mean);
    r.se = std::sqrt(ss / static_cast<double>(v.size() - 1) / static_cast<double>(v.size()));
  }
  return r;
}

std::vector<double> log_bin_edges(double lo, double hi, int per_decade) {
  if (!(lo > 0.0) || !(hi >= lo) || !std::isfinite(hi) || per_decade < 1)
    throw std::invalid_argument("log_bin_edges: need 0 < lo <= hi and at least one bin per decade");
  const double b = per_decade;
  const auto edge = [&](long j) { return std::pow(10.0, static_cast<double>(j) / b); };
  long j0 = static_cast<long>(std::floor(b * std::log10(lo)));
  long j1 = static_cast<long>(std::ceil(b * std::log10(hi)));
  while (edge(j0) > lo) --j0;  // guard against rounding of log10
  while (edge(j1) < hi) ++j1;
  if (j1 == j0) ++j1;
  std::vector<double> e;
  for (long j = j0; j <= j1; ++j) e.push_back(edge(j));
  return e;
}

std::ptrdiff_t bin_index(std::span<const double> edges, double x) {
  if (edges.size() < 2 || !(x >= edges.front()) || !(x <= edges.back())) return -1;
  const auto it = std::upper_bound(edges.begin(), edges.end(), x);
  const auto k = static_cast<std::ptrdiff_t>(it - edges.begin()) - 1;
  return std::min<std::ptrdiff_t>(k, static_cast<std::ptrdiff_t>(edges.size()) - 2);
}

MassHistogram mass_histogram(const std::vector<std::vector<double>>& realizations, std::span<const double> edges) {
  if (edges.size() < 2) throw std::invalid_argument("mass_histogram: need at least one bin");
  MassHistogram h;
  h.edges.assign(edges.begin(), edges.end());
  const std::size_t nb = edges.size() - 1;
  h.counts.assign(nb, 0);
  for (const auto& masses : realizations) {
    for (double m : masses) {
      const auto k = bin_index(edges, m);
      if (k < 0) throw std::invalid_argument("mass_histogram: mass " + std::to_string(m) + " outside the bins");
      ++h.counts[static_cast<std::size_t>(k)];
      ++h.n_fragments;
    }
  }
  h.centre.resize(nb);
  h.density.assign(nb, 0.0);
  h.density_se.assign(nb, 0.0);
  for (std::size_t k = 0; k < nb; ++k) {
    h.centre[k] = std::sqrt(edges[k] * edges[k + 1]);
    if (h.n_fragments == 0) continue;
    const double norm = static_cast<double>(h.n_fragments) * (edges[k + 1] - edges[k]);
    h.density[k] = static_cast<double>(h.counts[k]) / norm;
    h.density_se[k] = std::sqrt(static_cast<double>(h.counts[k])) / norm;
  }
  return h;
}

Q3Curve q3_curve(const std::vector<std::vector<double>>& sizes, const std::vector<std::vector<double>>& weights) {
  if (sizes.size() != weights.size()) throw std::invalid_argument("q3_curve: sizes and weights differ in length");
  std::map<double, double> by_size;  // ascending, equal sizes merged
  double total = 0.0;
  for (std::size_t r = 0; r < sizes.size(); ++r) {
    if (sizes[r].size() != weights[r].size()) throw std::invalid_argument("q3_curve: sizes and weights differ in length");
    for (std::size_t k = 0; k < sizes[r].size(); ++k) {
      by_size[sizes[r][k]] += weights[r][k];
      total += weights[r][k];
    }
  }
  Q3Curve c;
  if (!(total > 0.0)) return c;
  double below = 0.0;
  for (const auto& [s, w] : by_size) {
    c.size.push_back(s);
    c.mid.push_back((below + 0.5 * w) / total);
    below += w;
    c.q3.push_back(below / total);
  }
  c.q3.back() = 1.0;  // exactly, whatever the rounding of the sum
  return c;
}

std::size_t uniform_index(Rng& rng, std::size_t n) {
  if (n == 0) throw std::invalid_argument("uniform_index: empty range");
  const std::uint64_t m = n;
  const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % m;
  std::uint64_t x;
  do x = rng.next_u64();
  while (x >= limit);
  return static_cast<std::size_t>(x % m);
}

std::vector<std::size_t> resample(Rng& rng, std::size_t n) {
  std::vector<std::size_t> idx(n);
  for (auto& i : idx) i = uniform_index(rng, n);
  return idx;
}

Interval percentile_interval(std::vector<double> v, double confidence) {
  Interval r;
  r.n = v.size();
  if (v.empty()) return r;
  std::sort(v.begin(), v.end());
  const auto quantile = [&](double p) {
    const double h = p * static_cast<double>(v.size() - 1);
    const auto k = static_cast<std::size_t>(std::floor(h));
    if (k + 1 >= v.size()) return v.back();
    return v[k] + (h - static_cast<double>(k)) * (v[k + 1] - v[k]);
  };
  r.lo = quantile(0.5 * (1.0 - confidence));
  r.hi = quantile(0.5 * (1.0 + confidence));
  const MeanSe m = mean_and_se(v);
  r.se = m.se * std::sqrt(static_cast<double>(m.n));  // the replicates' standard deviation
  return r;
}

std::string_view to_string(ThresholdRule rule) {
  return rule == ThresholdRule::m2m1_peak ? "m2m1_peak" : "largest_level";
}

std::string_view to_string(ThresholdStatus s) {
  switch (s) {
    case ThresholdStatus::ok: return "ok";
    case ThresholdStatus::at_lower_edge: return "at_lower_edge";
    case ThresholdStatus::at_upper_edge: return "at_upper_edge";
    case ThresholdStatus::undefined: return "undefined";
  }
  return "undefined";
}

namespace {
void require_ascending(std::span<const double> v) {
  for (std::size_t k = 1; k < v.size(); ++k)
    if (!(v[k] > v[k - 1])) throw std::invalid_argument("threshold: speeds not strictly ascending");
}
}  // namespace

ThresholdEstimate level_crossing_speed(std::span<const double> v, std::span<const double> curve, double level) {
  const std::size_t n = v.size();
  if (curve.size() != n) throw std::invalid_argument("level_crossing_speed: curve and speeds differ in length");
  require_ascending(v);
  if (n == 0) return {};
  if (curve[0] < level) return {ThresholdStatus::at_lower_edge, v[0]};
  for (std::size_t k = 0; k + 1 < n; ++k) {
    if (curve[k] >= level && curve[k + 1] < level) {
      const double f = (curve[k] - level) / (curve[k] - curve[k + 1]);
      return {ThresholdStatus::ok, v[k] + f * (v[k + 1] - v[k])};
    }
  }
  return {ThresholdStatus::at_upper_edge, v[n - 1]};
}

ThresholdEstimate peak_speed(std::span<const double> v, std::span<const double> curve) {
  const std::size_t n = v.size();
  if (curve.size() != n) throw std::invalid_argument("peak_speed: curve and speeds differ in length");
  require_ascending(v);
  if (n < 2) return {};
  const auto top = static_cast<std::size_t>(std::max_element(curve.begin(), curve.end()) - curve.begin());
  const double lowest = *std::min_element(curve.begin(), curve.end());
  if (!(curve[top] > lowest)) return {};  // flat: no peak
  if (top == 0) return {ThresholdStatus::at_lower_edge, v[0]};
  if (top == n - 1) return {ThresholdStatus::at_upper_edge, v[n - 1]};
  // Newton form of the parabola through (v0,y0), (v1,y1), (v2,y2); its vertex.
  const double v0 = v[top - 1], v1 = v[top], v2 = v[top + 1];
  const double y0 = curve[top - 1], y1 = curve[top], y2 = curve[top + 1];
  const double d1 = (y1 - y0) / (v1 - v0);
  const double d2 = ((y2 - y1) / (v2 - v1) - d1) / (v2 - v0);
  double vertex = d2 < 0.0 ? 0.5 * (v0 + v1) - d1 / (2.0 * d2) : v1;
  vertex = std::clamp(vertex, v0, v2);  // y1 >= y0, y2 puts it there already; guards rounding
  return {ThresholdStatus::ok, vertex};
}

ThresholdEstimate threshold_velocity(std::span<const double> v, std::span<const double> largest,
                                     std::span<const double> m2m1, ThresholdRule rule, double level) {
  if (largest.size() != v.size() || m2m1.size() != v.size())
    throw std::invalid_argument("threshold_velocity: curves differ in length");
  return rule == ThresholdRule::largest_level ? level_crossing_speed(v, largest, level) : peak_speed(v, m2m1);
}

}  // namespace fragsim::analysis
