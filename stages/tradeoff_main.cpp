// tradeoff: the speed-accuracy map (issue 11). Reads the elastic scene's impacts (one per
// integrator and dt, plus two reference runs at the finest dt) and the breaking impact's ensembles
// (fragments artifacts, each with the impact it labels: the reference settings and one knob changed
// per setting), and writes each setting's cost and error (data/$(SCALE)/tradeoff.h5).
//   fragsim-tradeoff --params params/tradeoff.toml --elastic-reference COARSE FINE --elastic RUN...
//       --reference FRAGMENTS... --ensemble KNOB=VALUE@FRAGMENTS... -o tradeoff.h5
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "fragsim/analysis/tradeoff.hpp"
#include "fragsim/stagelib/fragments_artifact.hpp"
#include "fragsim/stagelib/impact_artifacts.hpp"
#include "fragsim/stagelib/stage_main.hpp"
#include "fragsim/stagelib/tradeoff_artifact.hpp"
#include "fragsim/util/number_text.hpp"

using namespace fragsim;
using io::Range;

namespace {

analysis::ElasticRun elastic_run(const stagelib::ElasticRunRecord& r) {
  analysis::ElasticRun e;
  e.time_s = r.time_s;
  e.plate_force_N = r.plate_force_N;
  e.center_of_mass_z_m = r.center_of_mass_z_m;
  e.elastic_J = r.elastic_J;
  e.peak_elastic_J = r.elastic_J.empty() ? 0.0 : *std::max_element(r.elastic_J.begin(), r.elastic_J.end());
  e.contact_time_s = analysis::release_time_s(r.time_s, r.plate_force_N, 0.01);
  e.diameter_m = r.diameter_m;
  e.energy_balance_error = r.energy_balance_error;
  return e;
}

analysis::EnsembleMember member(const stagelib::EnsembleRunRecord& r) {
  return {r.largest, r.broken_fraction, r.fragments, r.dissipated_fraction, r.mass_fractions};
}

stagelib::MeanSeRecord record(const analysis::MeanSe& s) { return {s.mean, s.se}; }

/// A fragments artifact and the impact it labels (its recorded input, content hash checked).
struct LoadedRun {
  stagelib::EnsembleRunRecord run;
  std::vector<io::InputArtifact> inputs;
};
LoadedRun load_ensemble_run(const std::filesystem::path& fragments_path) {
  const io::ArtifactReader f(fragments_path, stagelib::kFragmentsSchema, stagelib::kFragmentsVersion);
  f.verify_content_hash();
  const auto& in = f.provenance().inputs;
  if (in.size() != 1)
    throw io::ArtifactError(fragments_path.string() + ": expected one input (the impact it labels), found " +
                            std::to_string(in.size()));
  const io::ArtifactReader impact(in[0].path, stagelib::kImpactSchema, stagelib::kImpactVersion);
  if (impact.content_hash() != in[0].content_hash)
    throw io::ArtifactError(impact.path().string() + ": content hash differs from the one " + fragments_path.string() +
                            " was labelled from: relabel it");
  return {stagelib::read_ensemble_run(f, impact), {f.as_input(), impact.as_input()}};
}

struct Setting {
  std::string knob;
  double value = 0.0;
  std::vector<std::filesystem::path> fragments;
};

/// "knob=value@path" entries grouped by (knob, value), in the order first given.
std::vector<Setting> parse_settings(const std::vector<std::string>& entries) {
  std::vector<Setting> out;
  for (const std::string& e : entries) {
    const auto eq = e.find('='), at = e.find('@');
    if (eq == std::string::npos || at == std::string::npos || !(eq > 0 && at > eq + 1 && at + 1 < e.size()))
      throw io::ParamError("--ensemble '" + e + "': expected knob=value@fragments.h5");
    const std::string knob = e.substr(0, eq), value_text = e.substr(eq + 1, at - eq - 1);
    std::size_t used = 0;
    double value = NAN;
    try {
      value = std::stod(value_text, &used);
    } catch (const std::exception&) {
    }
    if (used != value_text.size() || !std::isfinite(value))
      throw io::ParamError("--ensemble '" + e + "': value '" + value_text + "' is no finite number");
    auto it = std::find_if(out.begin(), out.end(), [&](const Setting& s) { return s.knob == knob && s.value == value; });
    if (it == out.end()) it = out.insert(out.end(), Setting{knob, value, {}});
    it->fragments.emplace_back(e.substr(at + 1));
  }
  return out;
}

double mean_of(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::filesystem::path> elastic, elastic_reference, reference;
  std::vector<std::string> ensemble;
  return stagelib::run_stage(
      "tradeoff", argc, argv,
      [&](CLI::App& app, stagelib::StageArgs&) {
        app.add_option("--elastic", elastic, "impacts of the elastic scene (breaking off), one per integrator and dt")
            ->required()->check(CLI::ExistingFile);
        app.add_option("--elastic-reference", elastic_reference,
                       "the elastic scene's Verlet runs at the reference dt and at half of it")
            ->required()->expected(2)->check(CLI::ExistingFile);
        app.add_option("--reference", reference, "fragments of the reference ensemble (the settings of params/)")
            ->required()->check(CLI::ExistingFile);
        app.add_option("--ensemble", ensemble, "knob=value@fragments.h5: one realization of a setting (repeatable)");
      },
      [&](const stagelib::StageArgs& args) {
        const io::ParamSet set = stagelib::load_stage_params(args);
        io::ParamReader r(set, stagelib::stage_param_scope("tradeoff"));
        const int bins_per_decade =
            static_cast<int>(r.require<std::int64_t>("tradeoff.analysis.mass_bins_per_decade", Range::closed(1, 100)));
        const double significance = r.require<double>("tradeoff.analysis.significance", Range::greater_than(0));
        r.finish();
        const std::vector<Setting> settings = parse_settings(ensemble);
        std::vector<io::InputArtifact> inputs;
        stagelib::TradeoffRecord t;
        t.significance = significance;
        t.bins_per_decade = bins_per_decade;

        // The elastic scene: each run against the Richardson reference (Verlet is of order 2).
        const auto open_elastic = [&](const std::filesystem::path& p) {
          const io::ArtifactReader a(p, stagelib::kImpactSchema, stagelib::kImpactVersion);
          a.verify_content_hash();
          inputs.push_back(a.as_input());
          t.elastic_speed_m_s = a.double_attribute("/", "speed_m_s");
          return stagelib::read_elastic_run(a);
        };
        const stagelib::ElasticRunRecord coarse = open_elastic(elastic_reference[0]), fine = open_elastic(elastic_reference[1]);
        if (coarse.integrator != "verlet" || fine.integrator != "verlet" ||
            std::abs(coarse.dt_s - 2.0 * fine.dt_s) > 1e-9 * coarse.dt_s)
          throw io::ArtifactError(elastic_reference[1].string() +
                                  ": the reference runs must be Verlet at dt and dt/2 (got " + coarse.integrator + " " +
                                  number_text(coarse.dt_s) + " s and " + fine.integrator + " " + number_text(fine.dt_s) + " s)");
        const analysis::ElasticReference ref = analysis::richardson_reference(elastic_run(coarse), elastic_run(fine), 2);
        t.reference_dt_s = fine.dt_s;
        t.reference_cpu_s = fine.cost.cpu_s * fine.cost.physics_fraction;
        t.floor_force_rms = ref.floor_force_rms;
        t.floor_com_max_D = ref.floor_com_max_D;
        t.floor_contact_time = ref.floor_contact_time;
        t.floor_peak_elastic = ref.floor_peak_elastic;
        for (const std::filesystem::path& p : elastic) {
          const stagelib::ElasticRunRecord run = open_elastic(p);
          const analysis::ElasticErrors e = analysis::elastic_errors(elastic_run(run), ref.run);
          // The cost without the recording (every step is recorded here, for the comparison only).
          t.elastic.push_back({run.integrator == "gear_pc6" ? 1 : 0, run.dt_s / run.dt_critical_s, run.dt_s, run.end_time_s,
                               run.cost.cpu_s * run.cost.physics_fraction, run.cost.wall_s * run.cost.physics_fraction,
                               e.force_rms, e.com_max_D, e.contact_time, e.peak_elastic, e.energy_balance});
        }
        {  // the Pareto front among the runs the reference resolves (an error below its floor is unknown)
          std::vector<std::size_t> resolved;
          std::vector<double> cost, error;
          for (std::size_t k = 0; k < t.elastic.size(); ++k)
            if (t.elastic[k].force_rms > t.floor_force_rms) {
              resolved.push_back(k);
              cost.push_back(t.elastic[k].cpu_s / (t.elastic[k].simulated_s * 1e6));
              error.push_back(t.elastic[k].force_rms);
            }
          for (std::size_t j : analysis::pareto_front(cost, error)) t.elastic[resolved[j]].pareto = true;
        }

        // The breaking impact: each setting's ensemble against the reference's.
        const auto load = [&](const std::vector<std::filesystem::path>& paths) {
          std::vector<stagelib::EnsembleRunRecord> runs;
          for (const auto& p : paths) {
            LoadedRun l = load_ensemble_run(p);
            inputs.insert(inputs.end(), l.inputs.begin(), l.inputs.end());
            runs.push_back(std::move(l.run));
          }
          return runs;
        };
        const std::vector<stagelib::EnsembleRunRecord> ref_runs = load(reference);
        if (ref_runs.size() < 2) throw io::ParamError("--reference: the reference ensemble needs at least two realizations");
        t.ensemble_speed_m_s = ref_runs.front().speed_m_s;
        t.histogram_m_min = 1.0 / static_cast<double>(ref_runs.front().particles);  // the lightest fragment: one sphere
        std::vector<analysis::EnsembleMember> ref_members;
        for (const auto& run : ref_runs) ref_members.push_back(member(run));
        const auto row = [&](std::int64_t knob, double value, const std::vector<stagelib::EnsembleRunRecord>& runs) {
          std::vector<analysis::EnsembleMember> members;
          std::vector<double> cpu, wall, per_us;
          for (const auto& run : runs) {
            if (run.speed_m_s != t.ensemble_speed_m_s)
              throw io::ArtifactError("--ensemble: a run at " + number_text(run.speed_m_s) + " m/s beside the reference's " +
                                      number_text(t.ensemble_speed_m_s) + " m/s");
            members.push_back(member(run));
            cpu.push_back(run.cost.cpu_s);
            wall.push_back(run.cost.wall_s);
            per_us.push_back(run.cost.cpu_s / (run.end_time_s * 1e6));
          }
          if (members.size() < 2)
            throw io::ParamError("--ensemble: setting " + t.knob_names[static_cast<std::size_t>(knob)] + " = " +
                                 number_text(value) + " has " + std::to_string(members.size()) +
                                 " realization; a standard error needs at least two");
          const analysis::EnsembleComparison c =
              analysis::compare_ensembles(members, ref_members, t.histogram_m_min, bins_per_decade);
          stagelib::EnsembleRowRecord out;
          out.knob = knob;
          out.value = value;
          out.realizations = static_cast<std::int64_t>(members.size());
          out.cpu_s_per_impact = mean_of(cpu);
          out.wall_s_per_impact = mean_of(wall);
          out.cpu_s_per_simulated_us = mean_of(per_us);
          out.largest = record(c.largest);
          out.broken_fraction = record(c.broken_fraction);
          out.fragments = record(c.fragments);
          out.dissipated_fraction = record(c.dissipated_fraction);
          out.z_largest = c.z_largest;
          out.z_broken_fraction = c.z_broken_fraction;
          out.z_fragments = c.z_fragments;
          out.z_dissipated_fraction = c.z_dissipated_fraction;
          out.histogram_distance = c.histogram_distance;
          out.max_abs_z = c.max_abs_z;
          return out;
        };
        t.knob_names.push_back("reference");
        t.ensemble.push_back(row(0, 0.0, ref_runs));  // the reference: knob 0, value 0
        for (const Setting& s : settings) {
          auto it = std::find(t.knob_names.begin(), t.knob_names.end(), s.knob);
          if (it == t.knob_names.end()) it = t.knob_names.insert(t.knob_names.end(), s.knob);
          t.ensemble.push_back(row(it - t.knob_names.begin(), s.value, load(s.fragments)));
        }
        // The statistical error against the number of realizations (the reference's first n).
        const std::vector<analysis::RealizationRow> curve = analysis::realization_curve(ref_members);
        for (const analysis::RealizationRow& c : curve) {
          double cpu = 0.0;
          for (std::size_t k = 0; k < c.realizations; ++k) cpu += ref_runs[k].cost.cpu_s;
          t.realizations.push_back({static_cast<std::int64_t>(c.realizations), cpu, record(c.largest),
                                    record(c.broken_fraction), record(c.fragments), record(c.dissipated_fraction)});
        }
        const analysis::MeanSe all = curve.back().largest;
        const double sd = all.se * std::sqrt(static_cast<double>(all.n));
        t.largest_realizations_se_001 = analysis::realizations_for(sd, 0.01);
        t.largest_realizations_se_002 = analysis::realizations_for(sd, 0.02);

        std::fprintf(stderr, "tradeoff: %zu elastic runs (reference floor %.2g), %zu ensembles of the breaking impact\n",
                     t.elastic.size(), t.floor_force_rms, t.ensemble.size());
        for (const auto& e : t.ensemble)
          std::fprintf(stderr, "tradeoff:   %-24s %-8g R = %lld  %.1f CPU-s/impact  max |z| = %.2f  F(m) %.2f\n",
                       t.knob_names[static_cast<std::size_t>(e.knob)].c_str(), e.value, static_cast<long long>(e.realizations),
                       e.cpu_s_per_impact, e.max_abs_z, e.histogram_distance);
        stagelib::write_tradeoff(args.output, t, stagelib::make_provenance("tradeoff", r, inputs, {}));
      });
}
