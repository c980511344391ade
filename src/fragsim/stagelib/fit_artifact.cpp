#include "fragsim/stagelib/fit_artifact.hpp"

#include <cstdio>
#include <stdexcept>
#include <utility>

namespace fragsim::stagelib {

namespace {
using analysis::FitStatus;
using analysis::ThresholdRule;
using analysis::ThresholdStatus;

// ---- the schema (SPEC §5.4, §5.8–5.10) --------------------------------------------------------

/// A fitted parameter `p`: attributes `<p>`, `<p>_se`, ... of its fit's group.
template <class V, class E>
void describe_estimate(V& v, E& p) {
  v.attr("", p.value, "the value (fits with values only: `ok`, `out_of_limits`)");
  v.attr("_se", p.se, "from the covariance");
  v.attr("_bootstrapped", p.bootstrapped, "0/1");
  v.attr("_boot_se", p.boot_se, "bootstrap standard error (0 unless bootstrapped)");
  v.attr("_boot_lo", p.boot_lo, "bootstrap interval");
  v.attr("_boot_hi", p.boot_hi, "bootstrap interval");
}

template <class V, class F>
void describe_fit_result(V& v, F& e) {
  v.attr_enum("status", e.status,
              {FitStatus::ok, FitStatus::not_fragmented, FitStatus::insufficient_data, FitStatus::failed,
               FitStatus::out_of_limits},
              "");
  v.attr("note", e.note, "why, when not ok");
  v.attr("range_lo", e.range_lo, "fit range (m, or s for Q3)");
  v.attr("range_hi", e.range_hi, "fit range (m, or s for Q3)");
  v.attr("range_split", e.range_split, "`two_part`: `e_s`; 0 for the others");
  v.attr("objective", e.objective, "deviance, SSR, or -log-likelihood up to a constant");
  v.attr("n_points", e.n_points, "bins, sizes or fragments");
  v.attr("n_fragments", e.n_fragments, "in range");
  v.attr("dof", e.dof, "");
  v.attr("boot_valid", e.boot_valid, "bootstrap replicates that gave ok");
  v.attr("boot_resamples", e.boot_resamples, "bootstrap replicates drawn");
  v.named("parameters", "<p>", e.params, [](auto& p) -> auto& { return p.name; },
          [&](auto& p) { describe_estimate(v, p); });
}

template <class V, class S>
void describe_scan_speed(V& v, S& t) {
  v.attr_enum("status", t.estimate.status,
              {ThresholdStatus::ok, ThresholdStatus::at_lower_edge, ThresholdStatus::at_upper_edge,
               ThresholdStatus::undefined},
              "");
  v.attr("speed_m_s", t.estimate.speed_m_s, "the speed (the edge speed at an edge; 0 when undefined)");
  v.attr("bootstrapped", t.bootstrapped, "0/1");
  v.attr("boot_lo_m_s", t.boot.lo, "bootstrap interval");
  v.attr("boot_hi_m_s", t.boot.hi, "bootstrap interval");
  v.attr("boot_se_m_s", t.boot.se, "bootstrap standard error (0 unless bootstrapped)");
  v.attr("boot_valid", t.boot_valid, "replicates whose status is ok");
  v.attr("boot_resamples", t.boot_resamples, "replicates drawn");
}

/// The fits of a speed, each a group of /distributions/v<speed>: the project's four, then the
/// study's Q3 over the large fragments and its two-part F(m).
using analysis::VelocityAnalysis;
constexpr std::pair<const char*, analysis::FitResult VelocityAnalysis::*> kFits[] = {
    {"power_law", &VelocityAnalysis::power_law},   {"power_law_mle", &VelocityAnalysis::power_law_mle},
    {"q3_weibull", &VelocityAnalysis::q3_weibull}, {"combined", &VelocityAnalysis::combined},
    {"q3_weibull_large", &VelocityAnalysis::q3_weibull_large}, {"two_part", &VelocityAnalysis::two_part}};

template <class V, class VA>
void describe_velocity(V& v, VA& x) {
  v.data("counts", "1", x.histogram.counts, "B", "fragments per bin, realizations pooled");
  v.data("density", "1", x.histogram.density, "B", "`F(m)`");
  v.data("density_se", "1", x.histogram.density_se, "B", "its Poisson error");
  v.data("q3_size", "1", x.q3.size, "S", "`Q3(s)`: the distinct sizes");
  v.data("q3", "1", x.q3.q3, "S", "the step's upper value");
  v.data("q3_mid", "1", x.q3.mid, "S", "the step's middle (what the fits use)");
  v.attr("speed_m_s", x.speed_m_s, "");
  v.attr("n_realizations", x.regimes.n_realizations, "");
  v.attr("n_fragments", x.histogram.n_fragments, "all fragments of the speed");
  for (const auto& fit : kFits) v.group(fit.first, "<fit>", [&] { describe_fit_result(v, x.*fit.second); });
}

template <class V, class R>
void describe_fit(V& v, R& f) {
  auto& s = f.study;
  v.group("realizations", [&] {
    auto& r = f.realizations;
    v.template column<double>("speed_m_s", "m/s", r, [](auto& x) -> auto& { return x.speed_m_s; }, "I",
                              "per impact, sorted by speed and seed");
    v.template column<std::int64_t>("realization_seed", "1", r, [](auto& x) -> auto& { return x.realization_seed; }, "I", "");
    v.template column<std::int64_t>("n_fragments", "1", r, [](auto& x) -> auto& { return x.summary.n_fragments; }, "I", "");
    v.template column<std::int64_t>("n_singletons", "1", r, [](auto& x) -> auto& { return x.summary.n_singletons; }, "I", "");
    v.template column<double>("largest", "1", r, [](auto& x) -> auto& { return x.summary.largest; }, "I",
                              "as in the fragments artifact");
    v.template column<double>("second", "1", r, [](auto& x) -> auto& { return x.summary.second; }, "I", "");
    v.template column<double>("m2_over_m1", "1", r, [](auto& x) -> auto& { return x.summary.m2_over_m1; }, "I", "");
    v.template column<std::int64_t>("n_cracks", "1", r, [](auto& x) -> auto& { return x.n_cracks; }, "I",
                                    "the fragments artifact's `/cracks@n_cracks`");
    v.template column<double>("crack_spacing_rad", "rad", r, [](auto& x) -> auto& { return x.crack_spacing_rad; }, "I",
                              "its `/cracks@spacing_rad` (0: undefined)");
  });
  v.group("regimes", [&] {
    auto& u = s.velocities;
    v.template column<double>("speed_m_s", "m/s", u, [](auto& x) -> auto& { return x.speed_m_s; }, "V", "the speeds, ascending");
    v.template column<std::int64_t>("n_realizations", "1", u, [](auto& x) -> auto& { return x.regimes.n_realizations; }, "V", "");
    v.template column<std::int64_t>("n_not_fragmented", "1", u, [](auto& x) -> auto& { return x.regimes.n_not_fragmented; },
                                    "V", "realizations in one piece");
    v.template column<std::int64_t>("n_below_level", "1", u, [](auto& x) -> auto& { return x.regimes.n_below_level; }, "V",
                                    "with `m_1 < largest_level`");
    v.template column<double>("largest_mean", "1", u, [](auto& x) -> auto& { return x.regimes.largest.mean; }, "V",
                              "mean and standard error over the realizations");
    v.template column<double>("largest_se", "1", u, [](auto& x) -> auto& { return x.regimes.largest.se; }, "V", "");
    v.template column<double>("second_mean", "1", u, [](auto& x) -> auto& { return x.regimes.second.mean; }, "V", "");
    v.template column<double>("second_se", "1", u, [](auto& x) -> auto& { return x.regimes.second.se; }, "V", "");
    v.template column<double>("m2_over_m1_mean", "1", u, [](auto& x) -> auto& { return x.regimes.m2_over_m1.mean; }, "V", "");
    v.template column<double>("m2_over_m1_se", "1", u, [](auto& x) -> auto& { return x.regimes.m2_over_m1.se; }, "V", "");
    v.template column<double>("n_fragments_mean", "1", u, [](auto& x) -> auto& { return x.regimes.n_fragments.mean; }, "V", "");
    v.template column<double>("n_fragments_se", "1", u, [](auto& x) -> auto& { return x.regimes.n_fragments.se; }, "V", "");
  });
  v.group("cracks", [&] {
    auto& c = f.crack_spacing;
    v.template column<std::int64_t>("n_defined", "1", c, [](auto& x) -> auto& { return x.n_defined; }, "V",
                                    "realizations with a defined crack spacing (rows of `/regimes`)");
    v.template column<double>("spacing_mean_rad", "rad", c, [](auto& x) -> auto& { return x.spacing_rad.mean; }, "V",
                              "mean of `2 pi/n` over them (0 when none)");
    v.template column<double>("spacing_se_rad", "rad", c, [](auto& x) -> auto& { return x.spacing_rad.se; }, "V",
                              "its standard error");
    v.template column<double>("n_cracks_mean", "1", c, [](auto& x) -> auto& { return x.cracks.mean; }, "V",
                              "mean of `n` over them");
    v.template column<double>("n_cracks_se", "1", c, [](auto& x) -> auto& { return x.cracks.se; }, "V", "its standard error");
    describe_cracks_settings(v, f.cracks);
  });
  v.group("threshold", [&] {
    v.attr_enum("rule", s.threshold.rule, {ThresholdRule::m2m1_peak, ThresholdRule::largest_level}, "the quoted rule");
  });
  if constexpr (V::reads)
    s.threshold_other.rule =
        s.threshold.rule == ThresholdRule::m2m1_peak ? ThresholdRule::largest_level : ThresholdRule::m2m1_peak;
  for (auto* t : {&s.threshold, &s.threshold_other})
    v.group("threshold/" + std::string(to_string(t->rule)), "threshold/<rule>", [&] { describe_scan_speed(v, *t); });
  v.group("threshold_definitions", [&] { v.attr("onset_level", f.onset_level, ""); });
  v.group("threshold_definitions/onset", "threshold_definitions/<definition>",
          [&] { describe_scan_speed(v, s.definitions.onset); });
  v.group("threshold_definitions/second_peak", "threshold_definitions/<definition>",
          [&] { describe_scan_speed(v, s.definitions.second_peak); });
  v.group("threshold_definitions/m2m1_peak", "threshold_definitions/<definition>",
          [&] { describe_scan_speed(v, s.definitions.m2m1_peak); });
  v.group("distributions", [&] {
    v.data("mass_bin_edges", "1", s.edges, "B+1", "F(m) bin edges");
    v.template shared<double>("mass_bin_centre", "1", s.velocities, [](auto& x) -> auto& { return x.histogram.centre; },
                              "B", "geometric centres");
    v.each("v<speed>", s.velocities, [](std::size_t, const auto& x) { return "v" + speed_key(x.speed_m_s); },
           [&](auto& x) { describe_velocity(v, x); });
  });
  v.attr("n_particles", f.n_particles, "");
  v.attr("n_impacts", s.n_impacts, "");
  v.derived("n_speeds", static_cast<std::int64_t>(s.velocities.size()), "");
  v.attr("bins_per_decade", f.bins_per_decade, "");
  v.attr("bootstrap_resamples", f.bootstrap_resamples, "");
  v.attr("bootstrap_min_realizations", f.bootstrap_min_realizations, "");
  v.attr("confidence", f.confidence, "");
  v.attr("largest_level", f.largest_level, "");
  v.attr("range_min_particles", f.range_min_particles, "");
  v.attr("range_max_mass", f.range_max_mass, "");
  v.attr("combined_min_particles", f.combined_min_particles, "");
  v.attr("onset_level", f.onset_level, "the study's definitions");
  v.attr("q3_large_size_lo", f.q3_large_size_lo, "");
  v.attr("q3_large_size_hi", f.q3_large_size_hi, "");
  v.attr("two_part_split_mass", f.two_part_split_mass, "");
  v.attr("two_part_split_edge", s.two_part_split_edge, "`e_s`");
  v.attr("two_part_min_particles", f.two_part_min_particles, "");
  v.attr("two_part_min_large_fragments", f.two_part_min_large_fragments, "");
  v.attr("two_part_speed_m_s", f.two_part_speed_m_s,
         "the speed `fit --two-part-speed` named (impact.toml `[design] two_part_speed_m_s`; 0 when none)");
}

constexpr auto kDescribe = [](auto& v, auto& r) { describe_fit(v, r); };
}  // namespace

std::string speed_key(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void write_fit(const std::filesystem::path& target, const FitRecord& f, io::Provenance provenance) {
  if (f.crack_spacing.size() != f.study.velocities.size())
    throw std::invalid_argument("write_fit: one crack spacing per speed expected");
  io::schema::write_artifact(target, std::move(provenance), kFitSchema, kFitVersion, f, kDescribe);
}

FitRecord read_fit(const io::ArtifactReader& r) {
  FitRecord f = io::schema::read_record<FitRecord>(r, kDescribe);
  for (auto& x : f.study.velocities) x.histogram.edges = f.study.edges;
  return f;
}

std::vector<io::schema::Field> fit_fields() { return io::schema::fields_of<FitRecord>(kDescribe); }

}  // namespace fragsim::stagelib
