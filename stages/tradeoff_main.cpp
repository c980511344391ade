// tradeoff: the speed-accuracy map. Reads the elastic scene's impacts (one per
// integrator and dt, plus two reference runs at the finest dt), the breaking impact's ensembles
// (fragments artifacts, each with the impact it labels: the reference settings and one knob changed
// per setting), the calibration's tensile tests (survey artifacts of one rate, one knob changed
// each) and the main design's scan with more realizations (v_th, tau and m_1 against the number of
// realizations, analysed as the fit stage does), and writes each setting's cost and error
// (data/$(SCALE)/tradeoff.h5).
//   fragsim-tradeoff --params params/tradeoff.toml --params params/analysis.toml
//       --elastic-reference COARSE FINE --elastic RUN... --reference FRAGMENTS...
//       --ensemble KNOB=VALUE@FRAGMENTS... --tensile-reference SURVEY --tensile KNOB=VALUE@SURVEY...
//       --scan FRAGMENTS... (in realization order within each speed)
//       --resolution calibration=N@CAL --resolution tensile=N@SURVEY --resolution fragments=N@FRAGMENTS...
//       (N: elements across the sphere; the scale's own resolution first) -o tradeoff.h5
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "fragsim/analysis/fits.hpp"
#include "fragsim/analysis/tradeoff.hpp"
#include "fragsim/stagelib/analysis_params.hpp"
#include "fragsim/stagelib/calibration_artifact.hpp"
#include "fragsim/stagelib/fragments_artifact.hpp"
#include "fragsim/stagelib/impact_artifacts.hpp"
#include "fragsim/stagelib/stage_main.hpp"
#include "fragsim/stagelib/survey_artifact.hpp"
#include "fragsim/stagelib/tradeoff_artifact.hpp"
#include "fragsim/util/number_text.hpp"

using namespace fragsim;

namespace {

analysis::ElasticRun elastic_run(const stagelib::ElasticRunRecord& r) {
  analysis::ElasticRun e;
  e.time_s = r.time_s;
  e.plate_force_N = r.plate_force_N;
  e.center_of_mass_z_m = r.center_of_mass_z_m;
  e.elastic_J = r.elastic_J;
  e.peak_elastic_J = r.elastic_J.empty() ? 0.0 : *std::max_element(r.elastic_J.begin(), r.elastic_J.end());
  e.contact_time_s = analysis::release_time_s(r.time_s, r.plate_force_N, 0.01);
  e.diameter_m = r.attributes.specimen_diameter_m;
  e.energy_balance_error = r.attributes.energy_balance_max_rel_error;
  return e;
}

analysis::EnsembleMember member(const stagelib::EnsembleRunRecord& r) {
  return {r.largest, r.broken_fraction, r.fragments, r.dissipated_fraction, r.mass_fractions};
}

stagelib::MeanSeRecord record(const analysis::MeanSe& s) { return {s.mean, s.se}; }

/// The means and z of an ensemble comparison that every row of the map carries.
template <class Row>
void set_comparison(Row& row, const analysis::EnsembleComparison& c) {
  row.largest = record(c.largest);
  row.broken_fraction = record(c.broken_fraction);
  row.fragments = record(c.fragments);
  row.dissipated_fraction = record(c.dissipated_fraction);
  row.z_largest = c.z_largest;
  row.z_broken_fraction = c.z_broken_fraction;
  row.z_dissipated_fraction = c.z_dissipated_fraction;
}

/// A fragments artifact and the impact it labels (its recorded input, content hash checked).
struct LoadedRun {
  stagelib::EnsembleRunRecord run;
  analysis::ImpactFragments fragments;  ///< as the fit stage reads them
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
  const stagelib::FragmentsRecord record = stagelib::read_fragments(f);
  return {stagelib::ensemble_run(record, impact), stagelib::impact_fragments(record), {f.as_input(), impact.as_input()}};
}

struct Setting {
  std::string knob;
  double value = 0.0;
  std::vector<std::filesystem::path> fragments;  ///< the artifacts given for it
};

/// "knob=value@path" entries grouped by (knob, value), in the order first given.
std::vector<Setting> parse_settings(const std::vector<std::string>& entries, const std::string& option) {
  std::vector<Setting> out;
  for (const std::string& e : entries) {
    const auto eq = e.find('='), at = e.find('@');
    if (eq == std::string::npos || at == std::string::npos || !(eq > 0 && at > eq + 1 && at + 1 < e.size()))
      throw io::ParamError(option + " '" + e + "': expected knob=value@artifact.h5");
    const std::string knob = e.substr(0, eq), value_text = e.substr(eq + 1, at - eq - 1);
    std::size_t used = 0;
    double value = NAN;
    try {
      value = std::stod(value_text, &used);
    } catch (const std::exception&) {
    }
    if (used != value_text.size() || !std::isfinite(value))
      throw io::ParamError(option + " '" + e + "': value '" + value_text + "' is no finite number");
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
  std::vector<std::filesystem::path> elastic, elastic_reference, reference, scan;
  std::filesystem::path tensile_reference;
  std::vector<std::string> ensemble, tensile, resolution;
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
        app.add_option("--tensile-reference", tensile_reference,
                       "the reference tensile test (a survey artifact of one rate)")->check(CLI::ExistingFile);
        app.add_option("--tensile", tensile,
                       "knob=value@survey.h5: the tensile test with strain_rate_1_s or mass_scale changed (repeatable)");
        app.add_option("--resolution", resolution,
                       "calibration=N@calibration.h5, tensile=N@survey.h5, fragments=N@fragments.h5: a resolution of N "
                       "elements across the sphere (repeatable; the scale's own first)");
        app.add_option("--scan", scan,
                       "fragments of the main design's scan, each speed's realizations in order (repeatable)")
            ->check(CLI::ExistingFile);
      },
      [&](const stagelib::StageArgs& args, stagelib::CostNotes& /*cost*/) {
        const io::ParamSet set = stagelib::load_stage_params(args);
        io::ParamReader r(set, stagelib::TradeoffStageConfig::scope());
        const stagelib::TradeoffStageConfig config = stagelib::read_tradeoff_config(r);
        const int bins_per_decade = config.bins_per_decade;
        const double significance = config.significance;
        const std::vector<double>& vth_targets = config.vth_se_targets_m_s;
        const std::vector<double>& tau_targets = config.tau_se_targets;
        const std::int64_t scan_realizations = config.scan_realizations;
        const std::vector<std::int64_t>& scan_subsets = config.scan_subsets;
        const analysis::AnalysisConfig& fit_config = config.fit;
        const std::vector<Setting> settings = parse_settings(ensemble, "--ensemble");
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
        const stagelib::ImpactAttributes &ca = coarse.attributes, &fa = fine.attributes;
        if (ca.integrator != "verlet" || fa.integrator != "verlet" || std::abs(ca.dt_s - 2.0 * fa.dt_s) > 1e-9 * ca.dt_s)
          throw io::ArtifactError(elastic_reference[1].string() +
                                  ": the reference runs must be Verlet at dt and dt/2 (got " + ca.integrator + " " +
                                  number_text(ca.dt_s) + " s and " + fa.integrator + " " + number_text(fa.dt_s) + " s)");
        const analysis::ElasticReference ref = analysis::richardson_reference(elastic_run(coarse), elastic_run(fine), 2);
        t.reference_dt_s = fa.dt_s;
        t.reference_cpu_s = fine.cost.cpu_s * fine.cost.physics_fraction;
        t.floor_force_rms = ref.floor_force_rms;
        t.floor_com_max_D = ref.floor_com_max_D;
        t.floor_contact_time = ref.floor_contact_time;
        t.floor_peak_elastic = ref.floor_peak_elastic;
        for (const std::filesystem::path& p : elastic) {
          const stagelib::ElasticRunRecord run = open_elastic(p);
          const analysis::ElasticErrors e = analysis::elastic_errors(elastic_run(run), ref.run);
          const stagelib::ImpactAttributes& a = run.attributes;
          // The cost without the recording (every step is recorded here, for the comparison only).
          t.elastic.push_back({a.integrator == "gear_pc6" ? 1 : 0, a.dt_s / a.dt_critical_s, a.dt_s, a.end_time_s,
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
          set_comparison(out, c);
          out.z_fragments = c.z_fragments;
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

        // The calibration's tensile test: each knob value against the reference test.
        if (!tensile.empty() && tensile_reference.empty())
          throw io::ParamError("--tensile: needs --tensile-reference (the test its errors are measured against)");
        const auto open_tensile = [&](const std::filesystem::path& p) {
          const io::ArtifactReader a(p, stagelib::kSurveySchema, stagelib::kSurveyVersion);
          a.verify_content_hash();
          inputs.push_back(a.as_input());
          return stagelib::read_tensile_run(a);
        };
        if (!tensile_reference.empty()) {
          t.tensile_reference = open_tensile(tensile_reference);
          const stagelib::TensileRunRecord& ref = t.tensile_reference;
          for (const Setting& s : parse_settings(tensile, "--tensile")) {
            std::int64_t knob = -1;
            if (s.knob == "strain_rate_1_s") knob = 0;
            if (s.knob == "mass_scale") knob = 1;
            if (knob < 0 || s.fragments.size() != 1)
              throw io::ParamError("--tensile " + s.knob + "=" + number_text(s.value) +
                                   ": expected strain_rate_1_s or mass_scale, one survey artifact each");
            stagelib::TensileRowRecord row;
            row.knob = knob;
            row.value = s.value;
            row.run = open_tensile(s.fragments.front());
            const auto rel = [](double x, double x_ref) { return std::abs(x - x_ref) / std::abs(x_ref); };
            row.youngs_modulus_error = rel(row.run.youngs_modulus_Pa, ref.youngs_modulus_Pa);
            row.poisson_ratio_error = std::abs(row.run.poisson_ratio - ref.poisson_ratio);
            row.strength_error = rel(row.run.strength_Pa, ref.strength_Pa);
            row.failure_strain_error = rel(row.run.failure_strain, ref.failure_strain);
            t.tensile.push_back(row);
          }
        }

        // The scan with more realizations: v_th, tau and m_1 from the first n of each speed.
        if (!scan.empty() && scan_subsets.empty())
          r.refuse("tradeoff.scan.subsets", "--scan gives the scan's runs, but no subset of realizations to analyse them with");
        if (!scan.empty()) {
          std::vector<double> speeds;
          std::vector<std::vector<LoadedRun>> by_speed;  // in the order given: realization order
          for (const auto& p : scan) {
            LoadedRun l = load_ensemble_run(p);
            inputs.insert(inputs.end(), l.inputs.begin(), l.inputs.end());
            auto it = std::find(speeds.begin(), speeds.end(), l.run.speed_m_s);
            if (it == speeds.end()) {
              speeds.push_back(l.run.speed_m_s);
              by_speed.emplace_back();
              it = speeds.end() - 1;
            }
            by_speed[static_cast<std::size_t>(it - speeds.begin())].push_back(std::move(l));
          }
          for (std::size_t k = 0; k < speeds.size(); ++k)
            if (static_cast<std::int64_t>(by_speed[k].size()) != scan_realizations)
              r.refuse("tradeoff.scan.realizations", "--scan gives " + std::to_string(by_speed[k].size()) +
                       " realizations at " + number_text(speeds[k]) + " m/s, not " + std::to_string(scan_realizations));
          std::vector<std::int64_t> subsets = scan_subsets;
          std::sort(subsets.begin(), subsets.end());
          subsets.erase(std::unique(subsets.begin(), subsets.end()), subsets.end());
          const analysis::StudyAnalysis* largest_subset = nullptr;
          std::vector<analysis::StudyAnalysis> analyses;
          analyses.reserve(subsets.size());
          for (std::int64_t n : subsets) {
            std::vector<analysis::ImpactFragments> impacts;
            double cpu = 0.0;
            for (const auto& runs : by_speed)
              for (std::int64_t j = 0; j < n; ++j) {
                impacts.push_back(runs[static_cast<std::size_t>(j)].fragments);
                cpu += runs[static_cast<std::size_t>(j)].run.cost.cpu_s;
              }
            analyses.push_back(analysis::analyze_study(std::move(impacts), fit_config));
            const analysis::StudyAnalysis& a = analyses.back();
            largest_subset = &a;
            const analysis::ThresholdResult& v = a.threshold;
            t.scan.push_back({n, cpu, std::string(analysis::to_string(v.estimate.status)), v.estimate.speed_m_s,
                              v.bootstrapped ? v.boot.lo : 0.0, v.bootstrapped ? v.boot.hi : 0.0,
                              v.bootstrapped ? v.boot.se : 0.0});
            for (const analysis::VelocityAnalysis& va : a.velocities) {
              stagelib::ScanSpeedRecord row{n, va.speed_m_s, record(va.regimes.largest),
                                            std::string(analysis::to_string(va.power_law.status)), 0.0, 0.0};
              if (va.power_law.has_values()) {
                const analysis::Estimate& tau = va.power_law.param("tau");
                row.tau = tau.value;
                row.tau_boot_se = tau.bootstrapped ? tau.boot_se : 0.0;
              }
              t.scan_speeds.push_back(row);
            }
          }
          // What a target standard error needs, from the largest subset's bootstrap (se ~ 1/sqrt(n)).
          const std::size_t n_max = static_cast<std::size_t>(subsets.back());
          if (largest_subset->threshold.bootstrapped && largest_subset->threshold.boot.se > 0.0)
            for (double target : vth_targets)
              t.realizations_needed.push_back(
                  {"v_th_m_s", target, analysis::realizations_for(largest_subset->threshold.boot.se * std::sqrt(static_cast<double>(n_max)), target)});
          // tau at the ensemble speed if bootstrapped there, else at the lowest speed where it is (a
          // small sphere has too few intermediate fragments at moderate speeds)
          const auto tau_of = [](const analysis::VelocityAnalysis& va) -> const analysis::Estimate* {
            if (!va.power_law.has_values()) return nullptr;
            const analysis::Estimate& tau = va.power_law.param("tau");
            return tau.bootstrapped && tau.boot_se > 0.0 ? &tau : nullptr;
          };
          const analysis::VelocityAnalysis* tau_at = nullptr;
          for (const analysis::VelocityAnalysis& va : largest_subset->velocities)
            if (tau_of(va) && (tau_at == nullptr || va.speed_m_s == t.ensemble_speed_m_s)) tau_at = &va;
          if (tau_at != nullptr) {
            t.scan_tau_speed_m_s = tau_at->speed_m_s;
            for (double target : tau_targets)
              t.realizations_needed.push_back({"tau@" + number_text(tau_at->speed_m_s), target,
                                               analysis::realizations_for(tau_of(*tau_at)->boot_se * std::sqrt(static_cast<double>(n_max)), target)});
          }
        }

        // Resolution: each its own calibration, the tensile test with fixed micro parameters, and the
        // reference ensemble on its specimens; the first given is the scale's own, the others against it.
        {
          std::vector<double> order;  // elements across, in the order first given
          std::map<double, Setting> calibration, fixed, fragments;
          for (const Setting& s : parse_settings(resolution, "--resolution")) {
            std::map<double, Setting>* into = s.knob == "calibration" ? &calibration
                                              : s.knob == "tensile"   ? &fixed
                                              : s.knob == "fragments" ? &fragments
                                                                      : nullptr;
            if (into == nullptr)
              throw io::ParamError("--resolution " + s.knob + "=...: expected calibration, tensile or fragments");
            (*into)[s.value] = s;
            if (std::find(order.begin(), order.end(), s.value) == order.end()) order.push_back(s.value);
          }
          std::vector<analysis::EnsembleMember> base;
          for (double n : order) {
            if (!calibration.contains(n) || !fixed.contains(n) || fragments[n].fragments.size() < 2 ||
                calibration[n].fragments.size() != 1 || fixed[n].fragments.size() != 1)
              throw io::ParamError("--resolution " + number_text(n) +
                                   ": expected one calibration, one tensile test and at least two fragments artifacts");
            stagelib::ResolutionRowRecord row;
            row.elements_across = n;
            const io::ArtifactReader cal(calibration[n].fragments.front(), stagelib::kCalibrationSchema,
                                         stagelib::kCalibrationVersion);
            cal.verify_content_hash();
            inputs.push_back(cal.as_input());
            const stagelib::CalibratedMaterial m = stagelib::read_calibrated_material(cal);
            row.calibration_cpu_s = stagelib::read_run_cost(cal.path(), 0).cpu_s;
            row.beam_youngs_modulus_Pa = m.beam.youngs_modulus_Pa;
            row.beam_diameter_m = m.beam.section.diameter_m;
            row.strain_threshold_scale = m.strain_threshold.scale;
            row.rotation_threshold_scale_rad = m.rotation_threshold_rad.scale;
            row.calibrated_youngs_modulus_Pa = m.macroscopic.youngs_modulus_Pa;
            row.calibrated_poisson_ratio = m.macroscopic.poisson_ratio;
            row.calibrated_strength_Pa = m.macroscopic.strength_Pa;
            row.calibrated_failure_strain = m.macroscopic.failure_strain;
            row.fixed_micro = open_tensile(fixed[n].fragments.front());
            std::vector<analysis::EnsembleMember> members;
            std::vector<double> cpu;
            for (const auto& p : fragments[n].fragments) {
              LoadedRun l = load_ensemble_run(p);
              inputs.insert(inputs.end(), l.inputs.begin(), l.inputs.end());
              members.push_back(member(l.run));
              cpu.push_back(l.run.cost.cpu_s);
              row.particles = l.run.particles;
            }
            row.realizations = static_cast<std::int64_t>(members.size());
            row.cpu_s_per_impact = mean_of(cpu);
            if (base.empty()) base = members;
            // z against the scale's own resolution (m_1, broken fraction and dissipated energy are
            // fractions, comparable across resolutions; the fragment count is not)
            const analysis::EnsembleComparison c =
                analysis::compare_ensembles(members, base, t.histogram_m_min, bins_per_decade);
            set_comparison(row, c);
            t.resolution.push_back(row);
          }
        }

        std::fprintf(stderr, "tradeoff: %zu elastic runs (reference floor %.2g), %zu ensembles of the breaking impact\n",
                     t.elastic.size(), t.floor_force_rms, t.ensemble.size());
        for (const auto& e : t.ensemble)
          std::fprintf(stderr, "tradeoff:   %-24s %-8g R = %lld  %.1f CPU-s/impact  max |z| = %.2f  F(m) %.2f\n",
                       t.knob_names[static_cast<std::size_t>(e.knob)].c_str(), e.value, static_cast<long long>(e.realizations),
                       e.cpu_s_per_impact, e.max_abs_z, e.histogram_distance);
        for (const auto& e : t.tensile)
          std::fprintf(stderr, "tradeoff:   tensile %-16s %-8g %.2f CPU-s  E %+.2e  nu %+.2e  strength %+.2e\n",
                       e.knob == 0 ? "strain_rate_1_s" : "mass_scale", e.value, e.run.cost.cpu_s, e.youngs_modulus_error,
                       e.poisson_ratio_error, e.strength_error);
        for (const auto& e : t.resolution)
          std::fprintf(stderr, "tradeoff:   resolution %-5g %lld spheres, %.1f CPU-s/impact, E_b %.3g GPa, m_1 %.3f +- %.3f "
                       "(z %+.2f), fixed micro: E %.3g GPa, nu %.3f, strength %.4g MPa\n",
                       e.elements_across, static_cast<long long>(e.particles), e.cpu_s_per_impact,
                       e.beam_youngs_modulus_Pa * 1e-9, e.largest.mean, e.largest.se, e.z_largest,
                       e.fixed_micro.youngs_modulus_Pa * 1e-9, e.fixed_micro.poisson_ratio, e.fixed_micro.strength_Pa * 1e-6);
        for (const auto& e : t.scan)
          std::fprintf(stderr, "tradeoff:   scan R = %-3lld %.0f CPU-s  v_th %s %.1f m/s, bootstrap se %.2f m/s\n",
                       static_cast<long long>(e.realizations), e.cpu_s, e.vth_status.c_str(), e.vth_m_s, e.vth_boot_se_m_s);
        stagelib::write_tradeoff(args.output, t, stagelib::make_provenance("tradeoff", r, inputs, {}));
      });
}
