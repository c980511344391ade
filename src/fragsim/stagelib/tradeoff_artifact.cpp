#include "fragsim/stagelib/tradeoff_artifact.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "fragsim/stagelib/fragments_artifact.hpp"
#include "fragsim/stagelib/schema_groups.hpp"

namespace fragsim::stagelib {

RunCost read_run_cost(const std::filesystem::path& artifact, std::int64_t total_steps) {
  const std::filesystem::path file = artifact.string() + ".cost";
  std::ifstream in(file);
  if (!in) throw io::ArtifactError(file.string() + ": no cost record beside the artifact (written by every stage run)");
  RunCost c;
  bool wall = false, cpu = false;
  std::int64_t resumed = -1;
  double phases_s = 0.0, physics_s = 0.0;
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::string key, eq;
    double value = 0.0;
    if (!(words >> key >> eq >> value) || eq != "=") continue;  // strings ("stage", "cpu_model")
    if (key == "wall_s") c.wall_s = value, wall = true;
    if (key == "cpu_s") c.cpu_s = value, cpu = true;
    if (key == "resumed_from_step") resumed = static_cast<std::int64_t>(value);
    if (key.rfind("phase_", 0) == 0) {
      phases_s += value;
      if (key == "phase_neighbors_s" || key == "phase_beams_s" || key == "phase_contacts_s" ||
          key == "phase_integration_s")
        physics_s += value;
    }
  }
  if (!wall || !cpu || !(c.wall_s >= 0.0) || !(c.cpu_s >= 0.0))
    throw io::ArtifactError(file.string() + ": expected wall_s and cpu_s >= 0");
  if (phases_s > 0.0) c.physics_fraction = physics_s / phases_s;
  if (resumed > 0 && total_steps > resumed) {  // the last segment only: scaled to the whole run
    const double whole = static_cast<double>(total_steps) / static_cast<double>(total_steps - resumed);
    c.wall_s *= whole;
    c.cpu_s *= whole;
  }
  return c;
}

ElasticRunRecord read_elastic_run(const io::ArtifactReader& r) {
  ElasticRunRecord e;
  const ImpactAttributes& a = e.attributes = read_impact_attributes(r);
  if (a.n_broken != 0)
    throw io::ArtifactError(r.path().string() + ": " + std::to_string(a.n_broken) +
                            " beams broke: not the elastic scene (impact.scene.breaking = false)");
  if (!(a.contact_time_s > 0.0))
    throw io::ArtifactError(r.path().string() + ": attribute 'contact_time_s' of '/' is " + std::to_string(a.contact_time_s) +
                            ": the run ended before the contact did");
  const scenes::ImpactSeries series = read_impact_series(r);
  e.time_s = series.time_s;
  e.plate_force_N = series.plate_force_N;
  e.center_of_mass_z_m = series.center_of_mass_z_m;
  e.elastic_J.resize(e.time_s.size());
  for (std::size_t k = 0; k < e.time_s.size(); ++k)
    e.elastic_J[k] = series.beam_elastic_J[k] + series.contact_elastic_J[k];
  e.cost = read_run_cost(r.path(), a.steps);
  return e;
}

EnsembleRunRecord ensemble_run(const FragmentsRecord& f, const io::ArtifactReader& impact) {
  EnsembleRunRecord e;
  e.speed_m_s = f.speed_m_s;
  e.largest = f.largest;
  e.broken_fraction = f.n_beams > 0 ? static_cast<double>(f.n_beams - f.n_intact_beams) / static_cast<double>(f.n_beams) : 0.0;
  e.fragments = static_cast<double>(f.n_fragments);
  e.mass_fractions = f.mass_fraction;
  e.particles = static_cast<std::int64_t>(f.particle_id.size());
  const ImpactAttributes a = read_impact_attributes(impact);
  e.dt_s = a.dt_s;
  e.end_time_s = a.end_time_s;
  e.dissipated_fraction = a.dissipated_J / a.initial_kinetic_J;
  e.cost = read_run_cost(impact.path(), a.steps);
  return e;
}

TensileRunRecord read_tensile_run(const io::ArtifactReader& r) {
  const std::vector<SurveyRate> rates = read_survey_rates(r);
  if (rates.size() != 1)
    throw io::ArtifactError(r.path().string() + ": " + std::to_string(rates.size()) +
                            " strain rates; the map reads survey runs of one rate each");
  TensileRunRecord t{rates[0], {}};
  t.cost = read_run_cost(r.path(), t.steps);
  return t;
}

namespace {
using io::schema::Column;

// ---- the schema --------------------------------------------------------------------------------

constexpr Column<ElasticRowRecord> kElasticColumns[] = {
    {"dt_fraction", "1", &ElasticRowRecord::dt_fraction, "the step as a fraction of the integrator's critical step"},
    {"dt_s", "s", &ElasticRowRecord::dt_s, "the step"},
    {"cpu_s", "s", &ElasticRowRecord::cpu_s,
     "the run's cost less its recording (`phase_recording_s`: these runs record every step, for the comparison only)"},
    {"wall_s", "s", &ElasticRowRecord::wall_s, "the same in wall-clock seconds"},
    {"simulated_s", "s", &ElasticRowRecord::simulated_s, "simulated time (to the end of the contact)"},
    {"force_rms_error", "1", &ElasticRowRecord::force_rms,
     "rms(F − F_ref) / rms(F_ref) over the run's samples, the reference interpolated"},
    {"com_max_error_D", "1", &ElasticRowRecord::com_max_D, "max |z_com − z_com,ref| / D"},
    {"contact_time_error", "1", &ElasticRowRecord::contact_time, "relative error of t_1%"},
    {"peak_elastic_error", "1", &ElasticRowRecord::peak_elastic,
     "relative error of the peak elastic energy (beams + contacts)"},
    {"energy_balance_error", "1", &ElasticRowRecord::energy_balance, "the run's own `energy_balance_max_rel_error`"},
};

/// The four ensemble statistics, each a mean and its standard error, one row per item.
template <class V, class Items>
void describe_ensemble_means(V& v, Items& rows, std::string_view dim) {
  describe_mean_se<double>(v, "largest", "1", rows, [](auto& r) -> auto& { return r.largest; }, dim, "`m_1`");
  describe_mean_se<double>(v, "broken_fraction", "1", rows, [](auto& r) -> auto& { return r.broken_fraction; }, dim,
                           "broken beams");
  describe_mean_se<double>(v, "fragments", "1", rows, [](auto& r) -> auto& { return r.fragments; }, dim,
                           "fragment count");
  describe_mean_se<double>(v, "dissipated_fraction", "1", rows, [](auto& r) -> auto& { return r.dissipated_fraction; },
                           dim, "dissipated energy, of E(0)");
}

/// The results of a tensile test the map compares (the survey stage's), as columns and as the
/// reference's attributes.
struct TensileResultColumn {
  const char* name;
  const char* units;
  double SurveyRate::*member;
};
constexpr TensileResultColumn kTensileResults[] = {
    {"youngs_modulus_Pa", "Pa", &SurveyRate::youngs_modulus_Pa},
    {"poisson_ratio", "1", &SurveyRate::poisson_ratio},
    {"strength_Pa", "Pa", &SurveyRate::strength_Pa},
    {"failure_strain", "1", &SurveyRate::failure_strain},
};

/// kTensileResults of `run(item)` (a TensileRunRecord) as columns `<prefix><name>`, one row per item;
/// the first column carries `doc`.
template <class V, class Items, class Project>
void describe_tensile_results(V& v, const std::string& prefix, Items& rows, Project run, std::string_view dim,
                              std::string_view doc) {
  for (const auto& c : kTensileResults)
    v.template column<double>(prefix + c.name, c.units, rows, [&](auto& r) -> auto& { return run(r).*c.member; }, dim,
                              &c == kTensileResults ? doc : "");
}

template <class V, class R>
void describe_elastic(V& v, R& t) {
  auto& e = t.elastic;
  v.template column<std::int64_t>("integrator", "1", e, [](auto& r) -> auto& { return r.integrator; }, "E",
                                  "one row per (integrator, dt fraction): 0 Verlet, 1 Gear PC6");
  v.template column<std::uint8_t>("pareto", "1", e, [](auto& r) -> auto& { return r.pareto; }, "E",
                                  "1 on the Pareto front of (CPU s per simulated µs, force error) among the runs "
                                  "above the floor");
  columns(v, e, kElasticColumns, "E");
  v.derived("integrators", std::string("0 verlet, 1 gear_pc6"), "the legend of `integrator`");
  v.attr("speed_m_s", t.elastic_speed_m_s, "");
  v.attr("reference_dt_s", t.reference_dt_s, "the finer reference run's");
  v.attr("reference_cpu_s", t.reference_cpu_s, "");
  v.attr("floor_force_rms_error", t.floor_force_rms,
         "the finer reference run against the extrapolation: the resolution of every error above");
  v.attr("floor_com_max_error_D", t.floor_com_max_D, "");
  v.attr("floor_contact_time_error", t.floor_contact_time, "");
  v.attr("floor_peak_elastic_error", t.floor_peak_elastic, "");
}

constexpr Column<EnsembleRowRecord> kEnsembleColumns[] = {
    {"knob", "1", &EnsembleRowRecord::knob,
     "one row per (knob, value), row 0 the reference; `@knob_names` names the knobs"},
    {"realizations", "1", &EnsembleRowRecord::realizations, ""},
    {"value", "1", &EnsembleRowRecord::value, "the knob's value (the reference: 0)"},
    {"cpu_s_per_impact", "s", &EnsembleRowRecord::cpu_s_per_impact, "means over the setting's impacts"},
    {"wall_s_per_impact", "s", &EnsembleRowRecord::wall_s_per_impact, ""},
    {"cpu_s_per_simulated_us", "s", &EnsembleRowRecord::cpu_s_per_simulated_us, ""},
    {"z_largest", "1", &EnsembleRowRecord::z_largest, "(mean − reference mean) / sqrt(se² + se_ref²)"},
    {"z_broken_fraction", "1", &EnsembleRowRecord::z_broken_fraction, ""},
    {"z_fragments", "1", &EnsembleRowRecord::z_fragments, ""},
    {"z_dissipated_fraction", "1", &EnsembleRowRecord::z_dissipated_fraction, ""},
    {"histogram_distance", "1", &EnsembleRowRecord::histogram_distance,
     "rms over mass bins (`@bins_per_decade` from `@histogram_m_min` = one sphere) of the per-bin z of the fragment "
     "counts"},
    {"max_abs_z", "1", &EnsembleRowRecord::max_abs_z, "the largest |z|"},
};

template <class V, class R>
void describe_ensemble(V& v, R& t) {
  auto& e = t.ensemble;
  columns(v, e, kEnsembleColumns, "K");
  describe_ensemble_means(v, e, "K");
  v.text_column("knob_names", t.knob_names, [](auto& n) -> auto& { return n; }, "", "comma-separated");
  v.attr("speed_m_s", t.ensemble_speed_m_s, "");
  v.attr("significance", t.significance, "");
  v.attr("bins_per_decade", t.bins_per_decade, "");
  v.attr("histogram_m_min", t.histogram_m_min, "");
}

constexpr Column<TensileRowRecord> kTensileErrorColumns[] = {
    {"youngs_modulus_error", "1", &TensileRowRecord::youngs_modulus_error, "|x − x_ref| / x_ref"},
    {"poisson_ratio_error", "1", &TensileRowRecord::poisson_ratio_error, "|ν − ν_ref|"},
    {"strength_error", "1", &TensileRowRecord::strength_error, "|x − x_ref| / x_ref"},
    {"failure_strain_error", "1", &TensileRowRecord::failure_strain_error, "|x − x_ref| / x_ref"},
};

template <class V, class R>
void describe_tensile(V& v, R& t) {
  auto& e = t.tensile;
  v.template column<std::int64_t>("knob", "1", e, [](auto& r) -> auto& { return r.knob; }, "T",
                                  "0 the strain rate (1/s, mass scale 1), 1 the mass scale (at the calibration's rate)");
  v.template column<double>("value", "1", e, [](auto& r) -> auto& { return r.value; }, "T", "the knob's value");
  v.template column<std::int64_t>("steps", "1", e, [](auto& r) -> auto& { return r.run.steps; }, "T", "the test as run");
  v.template column<std::int64_t>("failed", "1", e, [](auto& r) -> auto& { return r.run.failed; }, "T",
                                  "1: the bar broke");
  v.template column<double>("strain_rate_1_s", "1/s", e, [](auto& r) -> auto& { return r.run.strain_rate_1_s; }, "T",
                            "");
  v.template column<double>("dt_s", "s", e, [](auto& r) -> auto& { return r.run.dt_s; }, "T", "");
  v.template column<double>("cpu_s", "s", e, [](auto& r) -> auto& { return r.run.cost.cpu_s; }, "T",
                            "the survey run's cost record");
  v.template column<double>("wall_s", "s", e, [](auto& r) -> auto& { return r.run.cost.wall_s; }, "T", "");
  describe_tensile_results(v, "", e, [](auto& r) -> auto& { return r.run; }, "T",
                           "the test's results (the survey stage's)");
  columns(v, e, kTensileErrorColumns, "T");
  auto& ref = t.tensile_reference;
  v.derived("knobs", std::string("0 strain_rate_1_s, 1 mass_scale"), "the legend of `knob`");
  v.attr("reference_strain_rate_1_s", ref.strain_rate_1_s, "the reference test (the slowest rate, mass scale 1)");
  v.attr("reference_mass_scale", t.tensile_reference_mass_scale, "");
  v.attr("reference_cpu_s", ref.cost.cpu_s, "");
  for (const auto& c : kTensileResults) v.attr("reference_" + std::string(c.name), ref.*c.member, "its results");
}

constexpr Column<ScanRowRecord> kScanColumns[] = {
    {"realizations", "1", &ScanRowRecord::realizations, "each subset: the first n realizations of every speed"},
    {"cpu_s", "s", &ScanRowRecord::cpu_s, "of those impacts"},
    {"vth_m_s", "m/s", &ScanRowRecord::vth_m_s, "v_th (the fit stage's rule)"},
    {"vth_boot_lo_m_s", "m/s", &ScanRowRecord::vth_boot_lo_m_s, "its bootstrap interval"},
    {"vth_boot_hi_m_s", "m/s", &ScanRowRecord::vth_boot_hi_m_s, ""},
    {"vth_boot_se_m_s", "m/s", &ScanRowRecord::vth_boot_se_m_s, "its bootstrap standard error (0: not bootstrapped)"},
};

template <class V, class R>
void describe_scan(V& v, R& t) {
  auto& e = t.scan;
  columns(v, e, kScanColumns, "S");
  v.text_column("vth_status", e, [](auto& r) -> auto& { return r.vth_status; }, "S", "per row, comma-separated");
  v.attr("tau_speed_m_s", t.scan_tau_speed_m_s,
         "where tau's standard error is quoted: the ensemble speed if tau is bootstrapped there with the largest "
         "subset, else the lowest such speed; 0: nowhere");
  v.group("speeds", [&] {
    auto& sp = t.scan_speeds;
    v.template column<std::int64_t>("realizations", "1", sp, [](auto& r) -> auto& { return r.realizations; }, "S·V",
                                    "one row per (subset, speed)");
    v.template column<double>("speed_m_s", "m/s", sp, [](auto& r) -> auto& { return r.speed_m_s; }, "S·V", "");
    describe_mean_se<double>(v, "largest", "1", sp, [](auto& r) -> auto& { return r.largest; }, "S·V", "mean `m_1`");
    v.template column<double>("tau", "1", sp, [](auto& r) -> auto& { return r.tau; }, "S·V",
                              "the binned power law's tau");
    v.template column<double>("tau_boot_se", "1", sp, [](auto& r) -> auto& { return r.tau_boot_se; }, "S·V",
                              "its bootstrap standard error (0: none)");
    v.text_column("tau_status", sp, [](auto& r) -> auto& { return r.tau_status; }, "S·V", "per row, comma-separated");
  });
  v.group("needed", [&] {
    auto& need = t.realizations_needed;
    v.template column<std::int64_t>("realizations", "1", need, [](auto& r) -> auto& { return r.realizations; }, "Q",
                                    "realizations per speed a target standard error needs, ceil(n (se_n / target)²) "
                                    "from the largest subset");
    v.template column<double>("target_se", "1", need, [](auto& r) -> auto& { return r.target; }, "Q", "the target");
    v.text_column("quantity", need, [](auto& r) -> auto& { return r.quantity; }, "Q",
                  "per row, comma-separated: `v_th_m_s` or `tau@<speed>`");
  });
}

constexpr Column<ResolutionRowRecord> kResolutionColumns[] = {
    {"particles", "1", &ResolutionRowRecord::particles, "the sphere's spheres"},
    {"realizations", "1", &ResolutionRowRecord::realizations, "the ensemble's impacts"},
    {"elements_across", "1", &ResolutionRowRecord::elements_across,
     "one row per resolution (spheres across D), the scale's own first"},
    {"cpu_s_per_impact", "s", &ResolutionRowRecord::cpu_s_per_impact, ""},
    {"calibration_cpu_s", "s", &ResolutionRowRecord::calibration_cpu_s, "its own calibration's"},
    {"beam_youngs_modulus_Pa", "Pa", &ResolutionRowRecord::beam_youngs_modulus_Pa, "recalibrated micro parameters"},
    {"beam_diameter_m", "m", &ResolutionRowRecord::beam_diameter_m, ""},
    {"strain_threshold_scale", "1", &ResolutionRowRecord::strain_threshold_scale, ""},
    {"rotation_threshold_scale_rad", "rad", &ResolutionRowRecord::rotation_threshold_scale_rad, ""},
    {"calibrated_youngs_modulus_Pa", "Pa", &ResolutionRowRecord::calibrated_youngs_modulus_Pa,
     "the calibration's macroscopic results"},
    {"calibrated_poisson_ratio", "1", &ResolutionRowRecord::calibrated_poisson_ratio, ""},
    {"calibrated_strength_Pa", "Pa", &ResolutionRowRecord::calibrated_strength_Pa, ""},
    {"calibrated_failure_strain", "1", &ResolutionRowRecord::calibrated_failure_strain, ""},
    {"z_largest", "1", &ResolutionRowRecord::z_largest, "against row 0"},
    {"z_broken_fraction", "1", &ResolutionRowRecord::z_broken_fraction, ""},
    {"z_dissipated_fraction", "1", &ResolutionRowRecord::z_dissipated_fraction, ""},
};

template <class V, class R>
void describe_tradeoff(V& v, R& t) {
  v.group("elastic", [&] { describe_elastic(v, t); });
  v.group("ensemble", [&] { describe_ensemble(v, t); });
  v.group("realizations", [&] {
    auto& e = t.realizations;
    v.template column<std::int64_t>("count", "1", e, [](auto& r) -> auto& { return r.realizations; }, "n",
                                    "the reference ensemble's first n realizations (2, 4, 8, …, all)");
    v.template column<double>("cpu_s", "s", e, [](auto& r) -> auto& { return r.cpu_s; }, "n", "their CPU seconds");
    describe_ensemble_means(v, e, "n");
    v.attr("largest_realizations_for_se_0.01", t.largest_realizations_se_001,
           "realizations the mean m_1 needs for that standard error at the reference's spread");
    v.attr("largest_realizations_for_se_0.02", t.largest_realizations_se_002, "");
  });
  v.group("tensile", [&] { describe_tensile(v, t); });
  v.group("scan", [&] { describe_scan(v, t); });
  v.group("resolution", [&] {
    auto& e = t.resolution;
    columns(v, e, kResolutionColumns, "L");
    describe_tensile_results(v, "fixed_micro_", e, [](auto& r) -> auto& { return r.fixed_micro; }, "L",
                             "the tensile test with the study's micro parameters (held fixed)");
    describe_ensemble_means(v, e, "L");
    v.of_first(e, [&](auto& r) {
      v.attr("fixed_micro_strain_rate_1_s", r.fixed_micro.strain_rate_1_s, "the rate of those tests");
    });
  });
}

constexpr auto kDescribe = [](auto& v, auto& r) { describe_tradeoff(v, r); };
}  // namespace

void write_tradeoff(const std::filesystem::path& target, const TradeoffRecord& t, io::Provenance provenance) {
  io::schema::write_artifact(target, std::move(provenance), kTradeoffSchema, kTradeoffVersion, t, kDescribe);
}

std::vector<io::schema::Field> tradeoff_fields() { return io::schema::fields_of<TradeoffRecord>(kDescribe); }

}  // namespace fragsim::stagelib
