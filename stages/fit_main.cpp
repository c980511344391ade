// fit: statistics and fits over the realizations of each speed and across speeds (SPEC §5.8–5.10):
// regimes (largest, second-largest, M2/M1) with standard errors, v_th with a bootstrap interval,
// F(m) on logarithmic bins with the power-law fit and MLE, Q3(s) with its Weibull fit, the
// combined fit of §5.10; beside them the study's own definitions: v_onset and the peaks
// of m_2 and M2/M1, Q3's Weibull over the large fragments, the two-part fit of F(m) (quoted at the
// design's --two-part-speed); the meridional crack spacing over realizations (§5.4). Reads fragments
// artifacts, writes the fit artifact (the report's macros come from it: pipeline/report/results.py).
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

}  // namespace

int main(int argc, char** argv) {
  double two_part_speed_m_s = 0.0;
  return stagelib::run_stage(
      "fit", argc, argv,
      [&](CLI::App& app, stagelib::StageArgs& args) {
        app.add_option("--in", args.inputs, "fragments artifacts (repeatable)")->required();
        app.add_option("--two-part-speed", two_part_speed_m_s,
                       "the scan speed (m/s) whose two-part fit the macros quote as {twopart} (impact.toml "
                       "[design] two_part_speed_m_s; default none)")
            ->check(CLI::PositiveNumber);
      },
      [&](const stagelib::StageArgs& args, stagelib::CostNotes& /*cost*/) {
        std::string analysis_file = "params/analysis.toml";
        for (const auto& p : args.params)
          if (p.stem() == "analysis") analysis_file = p.string();  // named in the [cracks] message below
        const io::ParamSet set = stagelib::load_stage_params(args);
        io::ParamReader r(set, stagelib::FitStageConfig::scope());
        const stagelib::FitStageConfig config = stagelib::read_fit_config(r);
        const analysis::AnalysisConfig& c = config.analysis;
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
        rec.two_part_min_particles = c.two_part_min_particles;
        rec.two_part_min_large_fragments = c.two_part_min_large_fragments;
        rec.two_part_speed_m_s = two_part_speed_m_s;
        rec.cracks = config.cracks;
        const auto by_speed_and_seed = [](const auto& x, const auto& y) {
          return x.speed_m_s != y.speed_m_s ? x.speed_m_s < y.speed_m_s : x.realization_seed < y.realization_seed;
        };
        std::sort(impacts.begin(), impacts.end(), by_speed_and_seed);
        std::sort(cracks.begin(), cracks.end(), by_speed_and_seed);
        for (std::size_t k = 0; k < impacts.size(); ++k)
          rec.realizations.push_back({impacts[k].speed_m_s, static_cast<std::int64_t>(impacts[k].realization_seed),
                                      analysis::summarize(impacts[k].mass_fraction, impacts[k].particles),
                                      cracks[k].cracks, cracks[k].spacing_rad});
        for (const analysis::VelocityAnalysis& v : a.velocities) {
          const analysis::Regimes& g = v.regimes;
          std::vector<std::int64_t> counts;
          std::vector<double> spacings;
          for (const ImpactCracks& i : cracks)
            if (i.speed_m_s == v.speed_m_s) {
              counts.push_back(i.cracks);
              spacings.push_back(i.spacing_rad);
            }
          const analysis::SpacingSummary sp = analysis::summarize_spacing(counts, spacings);
          rec.crack_spacing.push_back(sp);
          if (sp.n_defined == 0)
            std::fprintf(stderr, "fit: v = %g m/s: crack spacing undefined in all %zu realizations\n", v.speed_m_s,
                         counts.size());
          else
            std::fprintf(stderr,
                         "fit: v = %g m/s: crack spacing defined in %lld of %zu realizations: %.4g +- %.2g deg, %.3g cracks\n",
                         v.speed_m_s, static_cast<long long>(sp.n_defined), counts.size(),
                         sp.spacing_rad.mean * 180.0 / std::numbers::pi, sp.spacing_rad.se * 180.0 / std::numbers::pi,
                         sp.cracks.mean);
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
        const auto report = [](const char* what, const std::string& name, const analysis::ScanSpeed& t) {
          std::fprintf(stderr, "fit: %s %s = %g m/s (%s), bootstrap [%g, %g] from %lld of %lld replicates\n", what,
                       name.c_str(), t.estimate.speed_m_s, std::string(analysis::to_string(t.estimate.status)).c_str(),
                       t.boot.lo, t.boot.hi, static_cast<long long>(t.boot_valid),
                       static_cast<long long>(t.boot_resamples));
        };
        report("study's", "onset", a.definitions.onset);
        report("study's", "second_peak", a.definitions.second_peak);
        report("study's", "m2m1_peak", a.definitions.m2m1_peak);
        report("v_th", "(" + std::string(analysis::to_string(a.threshold.rule)) + ")", a.threshold);
        rec.study = a;
        stagelib::write_fit(args.output, rec,
                            stagelib::make_provenance("fit", r, inputs, {{"bootstrap", c.bootstrap_seed}}));
      });
}
