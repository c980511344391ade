// The analysis of a whole velocity scan: regimes, F(m), Q3 and every fit per speed with their
// bootstrap, and the threshold speeds (SPEC §5.8–5.10) with theirs.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "fragsim/analysis/fits_internal.hpp"

namespace fragsim::analysis {

using detail::refused;

namespace {

struct Pooled {
  std::vector<std::vector<double>> masses, sizes;
  std::int64_t n_multi = 0;  ///< realizations with two or more fragments
};

Pooled pool(const std::vector<const ImpactFragments*>& rs, std::span<const std::size_t> pick) {
  Pooled p;
  for (std::size_t i : pick) {
    const ImpactFragments& r = *rs[i];
    p.masses.push_back(r.mass_fraction);
    std::vector<double> s;
    for (double m : r.mass_fraction) s.push_back(std::cbrt(m));
    p.sizes.push_back(std::move(s));
    p.n_multi += r.mass_fraction.size() >= 2;
  }
  return p;
}

VelocityFits fit_velocity(const Pooled& p, std::span<const double> edges, double n_particles, const AnalysisConfig& c,
                          const VelocityFits* start) {
  VelocityFits f;
  const double lo = c.range_min_particles / n_particles, hi = c.range_max_mass;
  if (p.n_multi == 0) {
    const std::string note = "no realization broke into two or more fragments";
    for (FitResult* r : f.all()) *r = refused(FitStatus::not_fragmented, note);
    return f;
  }
  const MassHistogram h = mass_histogram(p.masses, edges);
  const BinnedCounts counts{h.edges, h.counts, h.n_fragments};
  const auto has = [](const VelocityFits* s, FitResult VelocityFits::*m) { return s && (s->*m).has_values(); };
  const double tau0 = has(start, &VelocityFits::power_law) ? start->power_law.param("tau").value : c.combined_start.tau;
  f.power_law = fit_power_law_binned(counts, lo, hi, c.min_fragments, tau0, c.max_iterations);
  // The MLE on the same bins' range as the binned fit (or the rule's range when that is empty).
  const auto [first, last] = bins_within(edges, lo, hi);
  const double mlo = last > first ? edges[first] : lo, mhi = last > first ? edges[last] : hi;
  std::vector<double> all;
  for (const auto& m : p.masses) all.insert(all.end(), m.begin(), m.end());
  f.power_law_mle = power_law_mle(all, mlo, mhi, c.min_fragments);
  const double k0 = has(start, &VelocityFits::q3_weibull) ? start->q3_weibull.param("k_s").value : c.q3_shape_start;
  const Q3Curve q3 = q3_curve(p.sizes, p.masses);
  f.q3_weibull = fit_q3_weibull(q3, k0, c.max_iterations, c.q3_limits);
  const double kl0 =
      has(start, &VelocityFits::q3_weibull_large) ? start->q3_weibull_large.param("k_s").value : c.q3_shape_start;
  f.q3_weibull_large = fit_q3_weibull(q3, kl0, c.max_iterations, c.q3_limits, c.q3_large_size_lo, c.q3_large_size_hi);
  CombinedStart cs = c.combined_start;
  if (has(start, &VelocityFits::combined)) {
    const FitResult& s = start->combined;
    cs = {s.param("tau").value, s.param("m_o").value, s.param("m_l").value, s.param("k_l").value};
  }
  f.combined = fit_combined(counts, c.combined_min_particles / n_particles, c.min_fragments, cs, c.combined_limits,
                            c.max_iterations, start != nullptr);
  CombinedStart ts = c.combined_start;
  if (has(start, &VelocityFits::two_part)) {
    const FitResult& s = start->two_part;
    ts = {s.param("tau").value, s.param("m_o").value, s.param("m_l").value, s.param("k_l").value};
  }
  f.two_part = fit_two_part(counts, c.two_part_min_particles / n_particles, c.two_part_split_mass, c.min_fragments,
                            c.two_part_min_large_fragments, ts, c.combined_limits, c.max_iterations, start != nullptr);
  return f;
}

Regimes regimes_of(const std::vector<const ImpactFragments*>& rs, std::span<const std::size_t> pick, double level) {
  Regimes g;
  std::vector<double> largest, second, m2m1, count;
  for (std::size_t i : pick) {
    const FragmentSummary s = summarize(rs[i]->mass_fraction, rs[i]->particles);
    largest.push_back(s.largest);
    second.push_back(s.second);
    m2m1.push_back(s.m2_over_m1);
    count.push_back(static_cast<double>(s.n_fragments));
    g.n_not_fragmented += s.n_fragments < 2;
    g.n_below_level += s.largest < level;
  }
  g.n_realizations = static_cast<std::int64_t>(pick.size());
  g.largest = mean_and_se(largest);
  g.second = mean_and_se(second);
  g.m2_over_m1 = mean_and_se(m2m1);
  g.n_fragments = mean_and_se(count);
  return g;
}

std::vector<std::size_t> all_of(std::size_t n) {
  std::vector<std::size_t> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = i;
  return v;
}

}  // namespace

StudyAnalysis analyze_study(std::vector<ImpactFragments> impacts, const AnalysisConfig& c) {
  if (impacts.empty()) throw std::invalid_argument("analyze_study: no impacts");
  std::sort(impacts.begin(), impacts.end(), [](const ImpactFragments& a, const ImpactFragments& b) {
    return a.speed_m_s != b.speed_m_s ? a.speed_m_s < b.speed_m_s : a.realization_seed < b.realization_seed;
  });
  const std::int64_t n_particles = impacts.front().n_particles;
  double smallest = 1.0;
  for (const ImpactFragments& r : impacts) {
    if (r.n_particles != n_particles)
      throw std::invalid_argument("analyze_study: impacts of specimens with different particle counts (" +
                                  std::to_string(n_particles) + ", " + std::to_string(r.n_particles) + ")");
    if (r.mass_fraction.empty() || r.mass_fraction.size() != r.particles.size())
      throw std::invalid_argument("analyze_study: an impact without fragments");
    for (double m : r.mass_fraction) {
      if (!(m > 0.0 && m <= 1.0)) throw std::invalid_argument("analyze_study: mass fraction outside (0, 1]");
      smallest = std::min(smallest, m);
    }
  }
  StudyAnalysis out;
  out.n_impacts = static_cast<std::int64_t>(impacts.size());
  out.edges = log_bin_edges(smallest, 1.0, c.bins_per_decade);
  // Group by speed.
  std::vector<std::vector<const ImpactFragments*>> groups;
  for (const ImpactFragments& r : impacts) {
    if (groups.empty() || groups.back().front()->speed_m_s != r.speed_m_s) groups.emplace_back();
    groups.back().push_back(&r);
  }
  const auto N = static_cast<double>(n_particles);
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const auto& rs = groups[g];
    VelocityAnalysis va;
    va.speed_m_s = rs.front()->speed_m_s;
    const auto every = all_of(rs.size());
    va.regimes = regimes_of(rs, every, c.largest_level);
    const Pooled p = pool(rs, every);
    va.histogram = mass_histogram(p.masses, out.edges);
    va.q3 = q3_curve(p.sizes, p.masses);
    VelocityFits full = fit_velocity(p, out.edges, N, c, nullptr);
    const auto min_r = static_cast<std::size_t>(std::max<std::int64_t>(2, c.bootstrap_min_realizations));
    if (rs.size() >= min_r && c.bootstrap_resamples > 0 && p.n_multi > 0) {
      Rng rng(stream_seed(c.bootstrap_seed, g));
      const std::vector<FitResult*> targets = full.all();
      bootstrap_fits(targets, rs.size(), c.bootstrap_resamples, rng, c.confidence, [&](std::span<const std::size_t> pick) {
        VelocityFits f = fit_velocity(pool(rs, pick), out.edges, N, c, &full);
        std::vector<FitResult> fits;
        for (FitResult* r : f.all()) fits.push_back(std::move(*r));
        return fits;
      });
    }
    static_cast<VelocityFits&>(va) = std::move(full);
    out.velocities.push_back(std::move(va));
  }
  // v_th by both rules and the study's definitions, bootstrap over the realizations of every
  // speed at once (the same replicates for all).
  std::vector<double> speeds, largest, second, m2m1;
  for (const VelocityAnalysis& v : out.velocities) {
    speeds.push_back(v.speed_m_s);
    largest.push_back(v.regimes.largest.mean);
    second.push_back(v.regimes.second.mean);
    m2m1.push_back(v.regimes.m2_over_m1.mean);
  }
  ThresholdDefinitions& defs = out.definitions;
  defs.onset.estimate = level_crossing_speed(speeds, largest, c.onset_level);
  defs.second_peak.estimate = peak_speed(speeds, second);
  defs.m2m1_peak.estimate = peak_speed(speeds, m2m1);
  out.two_part_split_edge = split_edge(out.edges, c.two_part_split_mass);
  const ThresholdRule other = c.rule == ThresholdRule::m2m1_peak ? ThresholdRule::largest_level : ThresholdRule::m2m1_peak;
  out.threshold.rule = c.rule;
  out.threshold_other.rule = other;
  out.threshold.estimate = threshold_velocity(speeds, largest, m2m1, c.rule, c.largest_level);
  out.threshold_other.estimate = threshold_velocity(speeds, largest, m2m1, other, c.largest_level);
  const auto min_r = static_cast<std::size_t>(std::max<std::int64_t>(2, c.bootstrap_min_realizations));
  const bool resamplable = std::all_of(groups.begin(), groups.end(), [&](const auto& g) { return g.size() >= min_r; });
  if (resamplable && c.bootstrap_resamples > 0) {
    Rng rng(stream_seed(c.bootstrap_seed, groups.size()));
    std::vector<double> a, b, onset, second_peak, m2m1_peak;
    const auto keep = [](const ThresholdEstimate& e, std::vector<double>& v) {
      if (e.status == ThresholdStatus::ok) v.push_back(e.speed_m_s);
    };
    for (std::int64_t k = 0; k < c.bootstrap_resamples; ++k) {
      std::vector<double> L, S, M;
      for (const auto& rs : groups) {
        const Regimes r = regimes_of(rs, resample(rng, rs.size()), c.largest_level);
        L.push_back(r.largest.mean);
        S.push_back(r.second.mean);
        M.push_back(r.m2_over_m1.mean);
      }
      keep(threshold_velocity(speeds, L, M, c.rule, c.largest_level), a);
      keep(threshold_velocity(speeds, L, M, other, c.largest_level), b);
      keep(level_crossing_speed(speeds, L, c.onset_level), onset);
      keep(peak_speed(speeds, S), second_peak);
      keep(peak_speed(speeds, M), m2m1_peak);
    }
    for (auto [t, v] : {std::pair<ScanSpeed*, std::vector<double>*>{&out.threshold, &a}, {&out.threshold_other, &b},
                        {&defs.onset, &onset}, {&defs.second_peak, &second_peak}, {&defs.m2m1_peak, &m2m1_peak}}) {
      t->boot_resamples = c.bootstrap_resamples;
      t->boot_valid = static_cast<std::int64_t>(v->size());
      if (t->estimate.status == ThresholdStatus::ok && v->size() >= 2) {
        t->bootstrapped = true;
        t->boot = percentile_interval(*v, c.confidence);
      }
    }
  }
  return out;
}

}  // namespace fragsim::analysis
