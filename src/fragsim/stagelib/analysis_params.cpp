#include "fragsim/stagelib/analysis_params.hpp"

#include <optional>
#include <string>
#include <tuple>
#include <utility>

#include "fragsim/util/number_text.hpp"

namespace fragsim::stagelib {

using io::Range;

namespace {

/// [lower, upper] from a two-element array, lower < upper, `start` (if any) inside it.
std::pair<double, double> limits(io::ParamReader& r, const std::string& key, std::optional<double> start,
                                 Range range, const std::string& start_key = {}) {
  const auto v = r.require<std::vector<double>>(key, range);
  if (v.size() != 2 || !(v[0] < v[1])) r.refuse(key, "expected [lower, upper] with lower < upper");
  if (start && !(*start >= v[0] && *start <= v[1]))
    r.refuse(key, "expected limits around the start value " + start_key + " = " + number_text(*start) + ", got [" +
                     number_text(v[0]) + ", " + number_text(v[1]) + "]");
  return {v[0], v[1]};
}

}  // namespace

analysis::AnalysisConfig read_analysis_config(io::ParamReader& r) {
  analysis::AnalysisConfig c;
  c.rule = r.choice<analysis::ThresholdRule>("analysis.regimes.vth_rule", {{"m2m1_peak", analysis::ThresholdRule::m2m1_peak},
                                                                           {"largest_level", analysis::ThresholdRule::largest_level}});
  c.largest_level = r.require<double>("analysis.regimes.largest_level", Range::open(0.0, 1.0));
  c.onset_level = r.require<double>("analysis.regimes.onset_level", Range::open(0.0, 1.0));
  c.bins_per_decade = static_cast<int>(r.require<std::int64_t>("analysis.bins.per_decade", Range::closed(1, 100)));
  c.range_min_particles = r.require<double>("analysis.power_law.min_particles", Range::greater_than(0.0));
  c.range_max_mass = r.require<double>("analysis.power_law.max_mass", Range{0.0, 1.0, false, true});
  c.min_fragments = r.require<std::int64_t>("analysis.power_law.min_fragments", Range::at_least(2));
  c.combined_min_particles = r.require<double>("analysis.combined.min_particles", Range::greater_than(0.0));
  auto& s = c.combined_start;
  s.tau = r.require<double>("analysis.combined.tau_start", Range::any());
  s.m_o = r.require<double>("analysis.combined.m_o_start", Range::greater_than(0.0));
  s.m_l = r.require<double>("analysis.combined.m_l_start", Range::greater_than(0.0));
  s.k_l = r.require<double>("analysis.combined.k_l_start", Range::greater_than(0.0));
  auto& l = c.combined_limits;
  std::tie(l.tau_min, l.tau_max) = limits(r, "analysis.combined.tau_limits", s.tau, Range::any(), "analysis.combined.tau_start");
  std::tie(l.m_o_min, l.m_o_max) = limits(r, "analysis.combined.m_o_limits", s.m_o, Range::greater_than(0.0), "analysis.combined.m_o_start");
  std::tie(l.m_l_min, l.m_l_max) = limits(r, "analysis.combined.m_l_limits", s.m_l, Range::greater_than(0.0), "analysis.combined.m_l_start");
  std::tie(l.k_l_min, l.k_l_max) = limits(r, "analysis.combined.k_l_limits", s.k_l, Range::greater_than(0.0), "analysis.combined.k_l_start");
  c.q3_shape_start = r.require<double>("analysis.q3.shape_start", Range::greater_than(0.0));
  std::tie(c.q3_limits.s_c_min, c.q3_limits.s_c_max) =
      limits(r, "analysis.q3.s_c_limits", std::nullopt, Range::greater_than(0.0));  // s_c starts from the data
  std::tie(c.q3_limits.k_s_min, c.q3_limits.k_s_max) =
      limits(r, "analysis.q3.k_s_limits", c.q3_shape_start, Range::greater_than(0.0));
  {
    const auto v = r.require<std::vector<double>>("analysis.q3.large_size_range", Range{0.0, 1.0, false, true});
    if (v.size() != 2 || !(v[0] < v[1]))
      r.refuse("analysis.q3.large_size_range", "expected [lower, upper] sizes with 0 < lower < upper <= 1");
    c.q3_large_size_lo = v[0];
    c.q3_large_size_hi = v[1];
  }
  c.two_part_split_mass = r.require<double>("analysis.two_part.split_mass", Range::open(0.0, 1.0));
  c.two_part_min_particles = r.require<double>("analysis.two_part.min_particles", Range::greater_than(0.0));
  c.two_part_min_large_fragments = r.require<std::int64_t>("analysis.two_part.min_large_fragments", Range::at_least(3));
  c.max_iterations = static_cast<int>(r.require<std::int64_t>("analysis.solver.max_iterations", Range::closed(1, 100000)));
  c.bootstrap_resamples = r.require<std::int64_t>("analysis.bootstrap.resamples", Range::closed(0, 1000000));
  c.bootstrap_seed = static_cast<std::uint64_t>(r.require<std::int64_t>("analysis.bootstrap.seed", Range::at_least(0)));
  c.confidence = r.require<double>("analysis.bootstrap.confidence", Range::open(0.0, 1.0));
  c.bootstrap_min_realizations = r.require<std::int64_t>("analysis.bootstrap.min_realizations", Range::at_least(2));
  return c;
}

analysis::ImpactFragments impact_fragments(const FragmentsRecord& f) {
  return {f.speed_m_s, static_cast<std::uint64_t>(f.realization_seed), static_cast<std::int64_t>(f.particle_id.size()),
          f.mass_fraction, f.particles};
}

LabelStageConfig read_label_config(io::ParamReader& r) {
  LabelStageConfig out;
  out.cracks = read_cracks_params(r);
  out.run_length = read_run_length_params(r);
  r.finish();
  return out;
}

FitStageConfig read_fit_config(io::ParamReader& r) {
  FitStageConfig out;
  out.analysis = read_analysis_config(r);
  // Then label's sections, which finish r: the run length is checked here, used by label only.
  out.cracks = read_label_config(r).cracks;
  return out;
}

TradeoffStageConfig read_tradeoff_config(io::ParamReader& r) {
  using io::Range;
  TradeoffStageConfig out;
  out.bins_per_decade =
      static_cast<int>(r.require<std::int64_t>("tradeoff.analysis.mass_bins_per_decade", Range::closed(1, 100)));
  out.significance = r.require<double>("tradeoff.analysis.significance", Range::greater_than(0));
  out.vth_se_targets_m_s = r.require<std::vector<double>>("tradeoff.analysis.vth_se_targets_m_s", Range::greater_than(0));
  out.tau_se_targets = r.require<std::vector<double>>("tradeoff.analysis.tau_se_targets", Range::greater_than(0));
  out.scan_realizations = r.require<std::int64_t>("tradeoff.scan.realizations", Range::closed(2, 1e6));
  out.scan_subsets = r.require<std::vector<std::int64_t>>("tradeoff.scan.subsets", Range::closed(2, 1e6));
  out.fit = read_analysis_config(r);
  (void)read_cracks_params(r);  // label's sections of the same file: checked, not used
  (void)read_run_length_params(r);
  for (std::int64_t n : out.scan_subsets) {
    if (n < out.fit.bootstrap_min_realizations)
      r.refuse("tradeoff.scan.subsets", "a subset of " + std::to_string(n) + " realizations: below "
               "analysis.bootstrap.min_realizations = " + std::to_string(out.fit.bootstrap_min_realizations) +
               ", it gets no bootstrap of v_th and tau");
    if (n > out.scan_realizations)
      r.refuse("tradeoff.scan.subsets", "a subset of " + std::to_string(n) + " realizations, more than "
               "tradeoff.scan.realizations = " + std::to_string(out.scan_realizations));
  }
  r.finish();
  return out;
}

}  // namespace fragsim::stagelib
