// fit: statistics and fits over the realizations of each speed and across speeds (SPEC §5.8–5.10):
// regimes (largest, second-largest, M2/M1) with standard errors, v_th with a bootstrap interval,
// F(m) on logarithmic bins with the power-law fit and MLE, Q3(s) with its Weibull fit, the
// combined fit of §5.10; beside them the study's own definitions: v_onset and the peaks
// of m_2 and M2/M1, Q3's Weibull over the large fragments, the two-part fit of F(m) (quoted at the
// design's --two-part-speed); the meridional crack spacing over realizations (§5.4). Reads fragments
// artifacts, writes the fit artifact and the LaTeX macros (names prefixed with --macro-prefix).
#include <algorithm>
#include <cstdio>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "fragsim/analysis/cracks.hpp"
#include "fragsim/analysis/fits.hpp"
#include "fragsim/stagelib/analysis_params.hpp"
#include "fragsim/stagelib/fit_artifact.hpp"
#include "fragsim/stagelib/fragments_artifact.hpp"
#include "fragsim/stagelib/stage_main.hpp"
#include "fragsim/util/number_text.hpp"

using namespace fragsim;

namespace {

stagelib::FitEntryRecord entry(const analysis::FitResult& f) {
  stagelib::FitEntryRecord e;
  e.status = std::string(analysis::to_string(f.status));
  e.note = f.note;
  for (const analysis::Estimate& p : f.params)
    e.params.push_back({p.name, p.value, p.se, p.bootstrapped, p.boot_se, p.boot_lo, p.boot_hi});
  e.range_lo = f.range_lo;
  e.range_hi = f.range_hi;
  e.objective = f.objective;
  e.n_points = f.n_points;
  e.n_fragments = f.n_fragments;
  e.dof = f.dof;
  e.boot_valid = f.boot_valid;
  e.boot_resamples = f.boot_resamples;
  return e;
}

/// The "analysis.cracks.*" lines of a canonical parameter text.
std::string cracks_lines(const std::string& params_toml) {
  std::istringstream in(params_toml);
  std::string out;
  for (std::string line; std::getline(in, line);)
    if (line.rfind("analysis.cracks.", 0) == 0) out += line + "\n";
  return out;
}

/// One impact's crack estimate, sorted with the impacts.
struct ImpactCracks {
  double speed_m_s = 0.0;
  std::uint64_t realization_seed = 0;
  std::int64_t cracks = 0;
  double spacing_rad = 0.0;  ///< 0: undefined
};

/// A speed of the scan as recorded under `name` (the rule, or the study's definition).
stagelib::ThresholdRecord speed_record(const std::string& name, const analysis::ScanSpeed& t) {
  return {name, std::string(analysis::to_string(t.estimate.status)), t.estimate.speed_m_s, t.bootstrapped,
          t.boot.lo, t.boot.hi, t.boot.se, t.boot_valid, t.boot_resamples};
}

stagelib::ThresholdRecord threshold(const analysis::ThresholdResult& t) {
  return speed_record(std::string(analysis::to_string(t.rule)), t);
}

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path macros;
  std::string macro_prefix;
  double two_part_speed_m_s = 0.0;
  return stagelib::run_stage(
      "fit", argc, argv,
      [&](CLI::App& app, stagelib::StageArgs& args) {
        app.add_option("--in", args.inputs, "fragments artifacts (repeatable)")->required();
        app.add_option("--macros", macros, "LaTeX macro file to write (results.tex)");
        app.add_option("--macro-prefix", macro_prefix,
                       "letters prepended to every macro name the macro file defines (default none)");
        app.add_option("--two-part-speed", two_part_speed_m_s,
                       "the scan speed (m/s) whose two-part fit the macros quote as {twopart} (impact.toml "
                       "[design] two_part_speed_m_s; default none)")
            ->check(CLI::PositiveNumber);
      },
      [&](const stagelib::StageArgs& args, stagelib::CostNotes& /*cost*/) {
        std::string analysis_file = "params/analysis.toml";
        if (!stagelib::valid_macro_prefix(macro_prefix))
          throw std::invalid_argument("--macro-prefix '" + macro_prefix +
                                      "': expected letters only (A-Z, a-z), e.g. 'kthree' -> \\kthreefsv, \\kthreevth");
        for (const auto& p : args.params)
          if (p.stem() == "analysis") analysis_file = p.string();  // named in the [cracks] message below
        const io::ParamSet set = stagelib::load_stage_params(args);
        io::ParamReader r(set, stagelib::FitStageConfig::scope());
        const stagelib::FitStageConfig config = stagelib::read_fit_config(r);
        const analysis::AnalysisConfig& c = config.analysis;
        const stagelib::CracksParams& cracks_params = config.cracks;
        const std::string our_cracks = cracks_lines(r.canonical_text());

        std::vector<analysis::ImpactFragments> impacts;
        std::vector<ImpactCracks> cracks;
        std::vector<io::InputArtifact> inputs;
        for (const auto& path : args.inputs) {
          const io::ArtifactReader in(path, stagelib::kFragmentsSchema, stagelib::kFragmentsVersion);
          const stagelib::FragmentsRecord f = stagelib::read_fragments(in);
          in.verify_content_hash();  // before using it; hashed once, recorded below
          for (std::size_t k = 0; k < inputs.size(); ++k)
            if (inputs[k].content_hash == in.content_hash())
              throw io::ArtifactError(path.string() + ": the same fragments artifact as input " + std::to_string(k + 1) +
                                      (inputs[k].path == path.string() ? " (given twice)" : " (" + inputs[k].path + ")") +
                                      ": one realization would count twice in the fit");
          std::int64_t spheres = 0;
          for (std::int64_t p : f.particles) spheres += p;
          if (spheres != static_cast<std::int64_t>(f.particle_id.size()))
            throw io::ArtifactError(path.string() + ": fragments hold " + std::to_string(spheres) + " spheres, not " +
                                    std::to_string(f.particle_id.size()));
          if (cracks_lines(in.provenance().params_toml) != our_cracks)
            throw io::ArtifactError(path.string() + ": labelled with other [cracks] parameters than " + analysis_file +
                                    " has (label it again, or fit with the file it was labelled with):\n" +
                                    cracks_lines(in.provenance().params_toml) + "against\n" + our_cracks);
          impacts.push_back(stagelib::impact_fragments(f));
          cracks.push_back({f.speed_m_s, static_cast<std::uint64_t>(f.realization_seed), f.cracks.estimate_cracks,
                            f.cracks.estimate_spacing_rad});
          inputs.push_back(in.as_input());
        }
        const analysis::StudyAnalysis a = analysis::analyze_study(impacts, c);
        if (two_part_speed_m_s > 0.0 &&
            std::none_of(a.velocities.begin(), a.velocities.end(),
                         [&](const analysis::VelocityAnalysis& v) { return v.speed_m_s == two_part_speed_m_s; })) {
          std::string speeds;
          for (const auto& v : a.velocities) speeds += (speeds.empty() ? "" : ", ") + number_text(v.speed_m_s);
          throw std::invalid_argument("--two-part-speed " + number_text(two_part_speed_m_s) +
                                      ": not a speed of the scan (" + speeds + ")");
        }

        stagelib::FitRecord rec;
        rec.n_particles = impacts.front().n_particles;
        rec.n_impacts = a.n_impacts;
        rec.bins_per_decade = c.bins_per_decade;
        rec.bootstrap_resamples = c.bootstrap_resamples;
        rec.bootstrap_min_realizations = c.bootstrap_min_realizations;
        rec.confidence = c.confidence;
        rec.largest_level = c.largest_level;
        rec.range_min_particles = c.range_min_particles;
        rec.range_max_mass = c.range_max_mass;
        rec.combined_min_particles = c.combined_min_particles;
        rec.onset_level = c.onset_level;
        rec.q3_large_size_lo = c.q3_large_size_lo;
        rec.q3_large_size_hi = c.q3_large_size_hi;
        rec.two_part_split_mass = c.two_part_split_mass;
        rec.two_part_split_edge = a.two_part_split_edge;
        rec.two_part_min_particles = c.two_part_min_particles;
        rec.two_part_min_large_fragments = c.two_part_min_large_fragments;
        rec.two_part_speed_m_s = two_part_speed_m_s;
        std::sort(impacts.begin(), impacts.end(), [](const auto& x, const auto& y) {
          return x.speed_m_s != y.speed_m_s ? x.speed_m_s < y.speed_m_s : x.realization_seed < y.realization_seed;
        });
        for (const auto& i : impacts) {
          const analysis::FragmentSummary s = analysis::summarize(i.mass_fraction, i.particles);
          rec.realization_speed_m_s.push_back(i.speed_m_s);
          rec.realization_seed.push_back(static_cast<std::int64_t>(i.realization_seed));
          rec.realization_n_fragments.push_back(s.n_fragments);
          rec.realization_n_singletons.push_back(s.n_singletons);
          rec.realization_largest.push_back(s.largest);
          rec.realization_second.push_back(s.second);
          rec.realization_m2_over_m1.push_back(s.m2_over_m1);
        }
        std::sort(cracks.begin(), cracks.end(), [](const auto& x, const auto& y) {
          return x.speed_m_s != y.speed_m_s ? x.speed_m_s < y.speed_m_s : x.realization_seed < y.realization_seed;
        });
        for (const ImpactCracks& i : cracks) {
          rec.realization_n_cracks.push_back(i.cracks);
          rec.realization_crack_spacing_rad.push_back(i.spacing_rad);
        }
        rec.cracks.params = cracks_params;
        rec.bin_edges = a.edges;
        for (const analysis::VelocityAnalysis& v : a.velocities) {
          const analysis::Regimes& g = v.regimes;
          rec.speed_m_s.push_back(v.speed_m_s);
          rec.n_realizations.push_back(g.n_realizations);
          rec.n_not_fragmented.push_back(g.n_not_fragmented);
          rec.n_below_level.push_back(g.n_below_level);
          rec.largest_mean.push_back(g.largest.mean);
          rec.largest_se.push_back(g.largest.se);
          rec.second_mean.push_back(g.second.mean);
          rec.second_se.push_back(g.second.se);
          rec.m2_over_m1_mean.push_back(g.m2_over_m1.mean);
          rec.m2_over_m1_se.push_back(g.m2_over_m1.se);
          rec.n_fragments_mean.push_back(g.n_fragments.mean);
          rec.n_fragments_se.push_back(g.n_fragments.se);
          std::vector<std::int64_t> counts;
          std::vector<double> spacings;
          for (const ImpactCracks& i : cracks)
            if (i.speed_m_s == v.speed_m_s) {
              counts.push_back(i.cracks);
              spacings.push_back(i.spacing_rad);
            }
          const analysis::SpacingSummary sp = analysis::summarize_spacing(counts, spacings);
          rec.cracks.n_defined.push_back(sp.n_defined);
          rec.cracks.spacing_mean_rad.push_back(sp.spacing_rad.mean);
          rec.cracks.spacing_se_rad.push_back(sp.spacing_rad.se);
          rec.cracks.cracks_mean.push_back(sp.cracks.mean);
          rec.cracks.cracks_se.push_back(sp.cracks.se);
          if (sp.n_defined == 0)
            std::fprintf(stderr, "fit: v = %g m/s: crack spacing undefined in all %zu realizations\n", v.speed_m_s,
                         counts.size());
          else
            std::fprintf(stderr,
                         "fit: v = %g m/s: crack spacing defined in %lld of %zu realizations: %.4g +- %.2g deg, %.3g cracks\n",
                         v.speed_m_s, static_cast<long long>(sp.n_defined), counts.size(),
                         sp.spacing_rad.mean * 180.0 / std::numbers::pi, sp.spacing_rad.se * 180.0 / std::numbers::pi,
                         sp.cracks.mean);
          stagelib::DistributionRecord d;
          d.speed_m_s = v.speed_m_s;
          d.n_realizations = g.n_realizations;
          d.n_fragments = v.histogram.n_fragments;
          d.counts = v.histogram.counts;
          d.density = v.histogram.density;
          d.density_se = v.histogram.density_se;
          d.q3_size = v.q3.size;
          d.q3 = v.q3.q3;
          d.q3_mid = v.q3.mid;
          d.fits = {{"power_law", entry(v.power_law)},   {"power_law_mle", entry(v.power_law_mle)},
                    {"q3_weibull", entry(v.q3_weibull)}, {"combined", entry(v.combined)},
                    {"q3_weibull_large", entry(v.q3_weibull_large)}, {"two_part", entry(v.two_part)}};
          rec.distributions.push_back(std::move(d));
          if (rec.bin_centre.empty()) rec.bin_centre = v.histogram.centre;
          std::fprintf(stderr,
                       "fit: v = %g m/s: %lld realizations (%lld in one piece), largest %.4f +- %.4f, second %.4f, "
                       "M2/M1 %.4g; fits: power law %s, MLE %s, Q3 %s, combined %s, Q3 large %s, two-part %s\n",
                       v.speed_m_s, static_cast<long long>(g.n_realizations), static_cast<long long>(g.n_not_fragmented),
                       g.largest.mean, g.largest.se, g.second.mean, g.m2_over_m1.mean,
                       std::string(analysis::to_string(v.power_law.status)).c_str(),
                       std::string(analysis::to_string(v.power_law_mle.status)).c_str(),
                       std::string(analysis::to_string(v.q3_weibull.status)).c_str(),
                       std::string(analysis::to_string(v.combined.status)).c_str(),
                       std::string(analysis::to_string(v.q3_weibull_large.status)).c_str(),
                       std::string(analysis::to_string(v.two_part.status)).c_str());
        }
        rec.threshold = threshold(a.threshold);
        rec.threshold_other = threshold(a.threshold_other);
        rec.onset = speed_record("onset", a.definitions.onset);
        rec.second_peak = speed_record("second_peak", a.definitions.second_peak);
        rec.m2m1_peak = speed_record("m2m1_peak", a.definitions.m2m1_peak);
        for (const stagelib::ThresholdRecord* t : {&rec.onset, &rec.second_peak, &rec.m2m1_peak})
          std::fprintf(stderr, "fit: study's %s = %g m/s (%s), bootstrap [%g, %g] from %lld of %lld replicates\n",
                       t->rule.c_str(), t->speed_m_s, t->status.c_str(), t->boot_lo, t->boot_hi,
                       static_cast<long long>(t->boot_valid), static_cast<long long>(t->boot_resamples));
        std::fprintf(stderr, "fit: v_th (%s) = %g m/s (%s), bootstrap [%g, %g] from %lld of %lld replicates\n",
                     rec.threshold.rule.c_str(), rec.threshold.speed_m_s, rec.threshold.status.c_str(),
                     rec.threshold.boot_lo, rec.threshold.boot_hi, static_cast<long long>(rec.threshold.boot_valid),
                     static_cast<long long>(rec.threshold.boot_resamples));
        stagelib::write_fit(args.output, rec,
                            stagelib::make_provenance("fit", r, inputs, {{"bootstrap", c.bootstrap_seed}}));
        if (!macros.empty()) {
          if (!macros.parent_path().empty()) std::filesystem::create_directories(macros.parent_path());
          const std::string scale = args.scale ? args.scale->stem().string() : "base";
          stagelib::write_results_macros(macros, rec, scale, macro_prefix);
          std::fprintf(stderr, "fit: wrote %s\n", macros.string().c_str());
        }
      });
}
