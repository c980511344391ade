#include "fragsim/analysis/tradeoff.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace fragsim::analysis {

double interpolate(std::span<const double> t, std::span<const double> y, double t_query) {
  if (t.empty() || t.size() != y.size() || !(t_query >= t.front() && t_query <= t.back())) return NAN;
  const auto hi = std::lower_bound(t.begin(), t.end(), t_query);
  const auto k = static_cast<std::size_t>(hi - t.begin());
  if (t[k] == t_query || k == 0) return y[k];
  const double w = (t_query - t[k - 1]) / (t[k] - t[k - 1]);
  return y[k - 1] + w * (y[k] - y[k - 1]);
}

double release_time_s(std::span<const double> time_s, std::span<const double> force_N, double fraction) {
  if (force_N.empty() || time_s.size() != force_N.size()) return NAN;
  const auto peak = static_cast<std::size_t>(std::max_element(force_N.begin(), force_N.end()) - force_N.begin());
  const double level = fraction * force_N[peak];
  for (std::size_t k = peak + 1; k < force_N.size(); ++k)
    if (force_N[k] < level) {
      const double w = (force_N[k - 1] - level) / (force_N[k - 1] - force_N[k]);
      return time_s[k - 1] + w * (time_s[k] - time_s[k - 1]);
    }
  return NAN;
}

double richardson(double coarse, double fine, int order) {
  const double f = std::ldexp(1.0, order);  // 2^p
  return (f * fine - coarse) / (f - 1.0);
}

namespace {
double rms(std::span<const double> v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return v.empty() ? 0.0 : std::sqrt(s / static_cast<double>(v.size()));
}

/// rms(a - b) / rms(b) and max |a - b| over the samples where both are defined.
struct SeriesDifference {
  double rms_relative = 0.0, max_abs = 0.0;
};
SeriesDifference difference(const std::vector<double>& t, const std::vector<double>& a, const ElasticRun& ref,
                            const std::vector<double> ElasticRun::*series) {
  std::vector<double> diff, base;
  double max_abs = 0.0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    const double r = interpolate(ref.time_s, ref.*series, t[k]);
    if (std::isnan(r)) continue;
    diff.push_back(a[k] - r);
    base.push_back(r);
    max_abs = std::max(max_abs, std::abs(a[k] - r));
  }
  const double scale = rms(base);
  return {scale > 0.0 ? rms(diff) / scale : 0.0, max_abs};
}

double relative(double value, double reference) {
  return reference != 0.0 ? std::abs(value - reference) / std::abs(reference) : std::abs(value);
}
}  // namespace

ElasticReference richardson_reference(const ElasticRun& coarse, const ElasticRun& fine, int order) {
  ElasticReference out;
  ElasticRun& r = out.run;
  r.diameter_m = fine.diameter_m;
  r.energy_balance_error = fine.energy_balance_error;
  for (std::size_t k = 0; k < fine.time_s.size(); ++k) {
    const double t = fine.time_s[k];
    const double f = interpolate(coarse.time_s, coarse.plate_force_N, t);
    if (std::isnan(f)) continue;  // beyond the coarse run's end
    r.time_s.push_back(t);
    r.plate_force_N.push_back(richardson(f, fine.plate_force_N[k], order));
    r.center_of_mass_z_m.push_back(
        richardson(interpolate(coarse.time_s, coarse.center_of_mass_z_m, t), fine.center_of_mass_z_m[k], order));
    r.elastic_J.push_back(richardson(interpolate(coarse.time_s, coarse.elastic_J, t), fine.elastic_J[k], order));
  }
  if (r.time_s.size() < 2) throw std::invalid_argument("the reference runs share fewer than two samples");
  r.contact_time_s = richardson(coarse.contact_time_s, fine.contact_time_s, order);
  r.peak_elastic_J = richardson(coarse.peak_elastic_J, fine.peak_elastic_J, order);
  const ElasticErrors floor = elastic_errors(fine, r);
  out.floor_force_rms = floor.force_rms;
  out.floor_com_max_D = floor.com_max_D;
  out.floor_contact_time = floor.contact_time;
  out.floor_peak_elastic = floor.peak_elastic;
  return out;
}

ElasticErrors elastic_errors(const ElasticRun& run, const ElasticRun& reference) {
  ElasticErrors e;
  e.force_rms = difference(run.time_s, run.plate_force_N, reference, &ElasticRun::plate_force_N).rms_relative;
  e.com_max_D =
      difference(run.time_s, run.center_of_mass_z_m, reference, &ElasticRun::center_of_mass_z_m).max_abs / run.diameter_m;
  e.contact_time = relative(run.contact_time_s, reference.contact_time_s);
  e.peak_elastic = relative(run.peak_elastic_J, reference.peak_elastic_J);
  e.energy_balance = run.energy_balance_error;
  return e;
}

double difference_in_se(const MeanSe& a, const MeanSe& b) {
  const double se = std::hypot(a.se, b.se);
  const double d = a.mean - b.mean;
  if (se > 0.0) return d / se;
  return d == 0.0 ? 0.0 : std::copysign(HUGE_VAL, d);
}

std::vector<double> mass_histogram(std::span<const double> mass_fractions, double m_min, int bins_per_decade) {
  if (!(m_min > 0.0 && m_min <= 1.0) || bins_per_decade < 1)
    throw std::invalid_argument("mass_histogram: needs 0 < m_min <= 1 and bins_per_decade >= 1");
  const std::vector<double> edges = log_bin_edges(m_min, 1.0, bins_per_decade);
  std::vector<double> counts(edges.size(), 0.0);  // the bins below m = 1, then m = 1 alone
  for (double m : mass_fractions) {
    if (!(m >= m_min)) continue;
    counts[m >= 1.0 ? counts.size() - 1 : static_cast<std::size_t>(bin_index(edges, m))] += 1.0;
  }
  return counts;
}

double histogram_distance(const std::vector<EnsembleMember>& a, const std::vector<EnsembleMember>& b, double m_min,
                          int bins_per_decade) {
  const auto counts = [&](const std::vector<EnsembleMember>& e) {
    std::vector<std::vector<double>> out;
    for (const EnsembleMember& m : e) out.push_back(mass_histogram(m.mass_fractions, m_min, bins_per_decade));
    return out;
  };
  const auto ha = counts(a), hb = counts(b);
  const std::size_t bins = ha.front().size();
  double sum = 0.0;
  std::size_t used = 0;
  for (std::size_t j = 0; j < bins; ++j) {
    std::vector<double> ca, cb;
    for (const auto& h : ha) ca.push_back(h[j]);
    for (const auto& h : hb) cb.push_back(h[j]);
    const MeanSe sa = mean_and_se(ca), sb = mean_and_se(cb);
    if (sa.mean == 0.0 && sb.mean == 0.0) continue;
    const double z = difference_in_se(sa, sb);
    sum += z * z;  // z = +-inf (counts differ, neither ensemble spreads): the distance is inf
    ++used;
  }
  return used ? std::sqrt(sum / static_cast<double>(used)) : 0.0;
}

namespace {
template <class F>
MeanSe field_mean_and_se(const std::vector<EnsembleMember>& e, F field) {
  std::vector<double> v;
  for (const EnsembleMember& m : e) v.push_back(field(m));
  return mean_and_se(v);
}
}  // namespace

EnsembleComparison compare_ensembles(const std::vector<EnsembleMember>& setting,
                                     const std::vector<EnsembleMember>& reference, double m_min,
                                     int bins_per_decade) {
  EnsembleComparison c;
  const auto compare = [&](auto field, MeanSe& stats, double& z) {
    stats = field_mean_and_se(setting, field);
    z = difference_in_se(stats, field_mean_and_se(reference, field));
    c.max_abs_z = std::max(c.max_abs_z, std::abs(z));
  };
  compare([](const EnsembleMember& m) { return m.largest; }, c.largest, c.z_largest);
  compare([](const EnsembleMember& m) { return m.broken_fraction; }, c.broken_fraction, c.z_broken_fraction);
  compare([](const EnsembleMember& m) { return m.fragments; }, c.fragments, c.z_fragments);
  compare([](const EnsembleMember& m) { return m.dissipated_fraction; }, c.dissipated_fraction, c.z_dissipated_fraction);
  c.histogram_distance = histogram_distance(setting, reference, m_min, bins_per_decade);
  return c;
}

std::vector<RealizationRow> realization_curve(const std::vector<EnsembleMember>& reference) {
  std::vector<RealizationRow> rows;
  std::vector<std::size_t> counts;
  for (std::size_t n = 2; n < reference.size(); n *= 2) counts.push_back(n);
  if (reference.size() >= 2) counts.push_back(reference.size());
  for (std::size_t n : counts) {
    const std::vector<EnsembleMember> first(reference.begin(), reference.begin() + static_cast<std::ptrdiff_t>(n));
    RealizationRow r;
    r.realizations = n;
    r.largest = field_mean_and_se(first, [](const EnsembleMember& m) { return m.largest; });
    r.broken_fraction = field_mean_and_se(first, [](const EnsembleMember& m) { return m.broken_fraction; });
    r.fragments = field_mean_and_se(first, [](const EnsembleMember& m) { return m.fragments; });
    r.dissipated_fraction = field_mean_and_se(first, [](const EnsembleMember& m) { return m.dissipated_fraction; });
    rows.push_back(r);
  }
  return rows;
}

std::int64_t realizations_for(double sample_sd, double target_se) {
  if (!(target_se > 0.0)) throw std::invalid_argument("realizations_for: target standard error must be > 0");
  return std::max<std::int64_t>(2, static_cast<std::int64_t>(std::ceil(std::pow(sample_sd / target_se, 2))));
}

std::vector<std::size_t> pareto_front(std::span<const double> cost, std::span<const double> error) {
  std::vector<std::size_t> order(cost.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return cost[a] != cost[b] ? cost[a] < cost[b] : error[a] < error[b];
  });
  std::vector<std::size_t> front;
  double best = HUGE_VAL;
  for (std::size_t k : order)
    if (error[k] < best) {
      front.push_back(k);
      best = error[k];
    }
  return front;
}

}  // namespace fragsim::analysis
