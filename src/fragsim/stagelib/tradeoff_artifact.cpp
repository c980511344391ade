#include "fragsim/stagelib/tradeoff_artifact.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "fragsim/stagelib/fragments_artifact.hpp"

namespace fragsim::stagelib {

namespace {
using Doubles = std::span<const double>;
}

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
  if (const std::int64_t broken = r.int_attribute("/", "n_broken"); broken != 0)
    throw io::ArtifactError(r.path().string() + ": " + std::to_string(broken) +
                            " beams broke: not the elastic scene (impact.scene.breaking = false)");
  e.integrator = r.string_attribute("/", "integrator");
  e.dt_s = r.double_attribute("/", "dt_s");
  e.dt_critical_s = r.double_attribute("/", "dt_critical_s");
  e.end_time_s = r.double_attribute("/", "end_time_s");
  e.steps = r.int_attribute("/", "steps");
  e.diameter_m = r.double_attribute("/", "specimen_diameter_m");
  e.contact_time_s = r.double_attribute("/", "contact_time_s");
  if (!(e.contact_time_s > 0.0))
    throw io::ArtifactError(r.path().string() + ": attribute 'contact_time_s' of '/' is " + std::to_string(e.contact_time_s) +
                            ": the run ended before the contact did");
  e.energy_balance_error = r.double_attribute("/", "energy_balance_max_rel_error");
  e.time_s = r.read<double>("series/time_s", "s");
  const std::size_t n = e.time_s.size();
  e.plate_force_N = r.read<double>("series/plate_force_N", "N", n);
  e.center_of_mass_z_m = r.read<double>("series/center_of_mass_z_m", "m", n);
  const std::vector<double> beams = r.read<double>("series/beam_elastic_J", "J", n);
  const std::vector<double> contacts = r.read<double>("series/contact_elastic_J", "J", n);
  e.elastic_J.resize(n);
  for (std::size_t k = 0; k < n; ++k) e.elastic_J[k] = beams[k] + contacts[k];
  e.cost = read_run_cost(r.path(), e.steps);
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
  e.dt_s = impact.double_attribute("/", "dt_s");
  e.end_time_s = impact.double_attribute("/", "end_time_s");
  e.dissipated_fraction = impact.double_attribute("/", "dissipated_J") / impact.double_attribute("/", "initial_kinetic_J");
  e.cost = read_run_cost(impact.path(), impact.int_attribute("/", "steps"));
  return e;
}

TensileRunRecord read_tensile_run(const io::ArtifactReader& r) {
  const std::vector<double> rate = r.read<double>("rates/strain_rate_1_s", "1/s");
  if (rate.size() != 1)
    throw io::ArtifactError(r.path().string() + ": " + std::to_string(rate.size()) +
                            " strain rates; the map reads survey runs of one rate each");
  TensileRunRecord t;
  t.strain_rate_1_s = rate[0];
  t.youngs_modulus_Pa = r.read<double>("rates/youngs_modulus_Pa", "Pa", 1)[0];
  t.poisson_ratio = r.read<double>("rates/poisson_ratio", "1", 1)[0];
  t.strength_Pa = r.read<double>("rates/strength_Pa", "Pa", 1)[0];
  t.failure_strain = r.read<double>("rates/failure_strain", "1", 1)[0];
  t.dt_s = r.read<double>("rates/dt_s", "s", 1)[0];
  t.steps = r.read<std::int64_t>("rates/steps", "1", 1)[0];
  t.failed = r.read<std::int64_t>("rates/failed", "1", 1)[0] != 0;
  t.cost = read_run_cost(r.path(), t.steps);
  return t;
}

void write_tradeoff(const std::filesystem::path& target, const TradeoffRecord& t, io::Provenance provenance) {
  provenance.schema_name = kTradeoffSchema;
  provenance.schema_version = kTradeoffVersion;
  io::ArtifactWriter w(target, provenance);
  const auto column = [&](const std::string& name, const auto& rows, auto field, std::string_view units) {
    std::vector<double> v;
    for (const auto& row : rows) v.push_back(static_cast<double>(field(row)));
    w.write(name, Doubles(v), units);
  };
  // /elastic: one row per (integrator, dt fraction)
  {
    std::vector<std::int64_t> integrator;
    std::vector<std::uint8_t> pareto;
    for (const ElasticRowRecord& r : t.elastic) integrator.push_back(r.integrator), pareto.push_back(r.pareto);
    w.write("elastic/integrator", std::span<const std::int64_t>(integrator), "1");
    w.write("elastic/pareto", std::span<const std::uint8_t>(pareto), "1");
    const auto& e = t.elastic;
    using R = ElasticRowRecord;
    column("elastic/dt_fraction", e, [](const R& r) { return r.dt_fraction; }, "1");
    column("elastic/dt_s", e, [](const R& r) { return r.dt_s; }, "s");
    column("elastic/cpu_s", e, [](const R& r) { return r.cpu_s; }, "s");  // recording left out
    column("elastic/wall_s", e, [](const R& r) { return r.wall_s; }, "s");
    column("elastic/simulated_s", e, [](const R& r) { return r.simulated_s; }, "s");
    column("elastic/force_rms_error", e, [](const R& r) { return r.force_rms; }, "1");
    column("elastic/com_max_error_D", e, [](const R& r) { return r.com_max_D; }, "1");
    column("elastic/contact_time_error", e, [](const R& r) { return r.contact_time; }, "1");
    column("elastic/peak_elastic_error", e, [](const R& r) { return r.peak_elastic; }, "1");
    column("elastic/energy_balance_error", e, [](const R& r) { return r.energy_balance; }, "1");
    w.set_attribute("elastic", "integrators", "0 verlet, 1 gear_pc6");
    w.set_attribute("elastic", "speed_m_s", t.elastic_speed_m_s);
    w.set_attribute("elastic", "reference_dt_s", t.reference_dt_s);
    w.set_attribute("elastic", "reference_cpu_s", t.reference_cpu_s);
    w.set_attribute("elastic", "floor_force_rms_error", t.floor_force_rms);
    w.set_attribute("elastic", "floor_com_max_error_D", t.floor_com_max_D);
    w.set_attribute("elastic", "floor_contact_time_error", t.floor_contact_time);
    w.set_attribute("elastic", "floor_peak_elastic_error", t.floor_peak_elastic);
  }
  const auto mean_se = [&](const std::string& group, const std::string& name, const auto& rows, auto field,
                           std::string_view units) {
    column(group + "/" + name + "_mean", rows, [&](const auto& r) { return field(r).mean; }, units);
    column(group + "/" + name + "_se", rows, [&](const auto& r) { return field(r).se; }, units);
  };
  // /ensemble: one row per (knob, value), the reference first
  {
    const auto& e = t.ensemble;
    using R = EnsembleRowRecord;
    std::vector<std::int64_t> knob, realizations;
    for (const R& r : e) knob.push_back(r.knob), realizations.push_back(r.realizations);
    w.write("ensemble/knob", std::span<const std::int64_t>(knob), "1");
    w.write("ensemble/realizations", std::span<const std::int64_t>(realizations), "1");
    column("ensemble/value", e, [](const R& r) { return r.value; }, "1");
    column("ensemble/cpu_s_per_impact", e, [](const R& r) { return r.cpu_s_per_impact; }, "s");
    column("ensemble/wall_s_per_impact", e, [](const R& r) { return r.wall_s_per_impact; }, "s");
    column("ensemble/cpu_s_per_simulated_us", e, [](const R& r) { return r.cpu_s_per_simulated_us; }, "s");
    mean_se("ensemble", "largest", e, [](const R& r) { return r.largest; }, "1");
    mean_se("ensemble", "broken_fraction", e, [](const R& r) { return r.broken_fraction; }, "1");
    mean_se("ensemble", "fragments", e, [](const R& r) { return r.fragments; }, "1");
    mean_se("ensemble", "dissipated_fraction", e, [](const R& r) { return r.dissipated_fraction; }, "1");
    column("ensemble/z_largest", e, [](const R& r) { return r.z_largest; }, "1");
    column("ensemble/z_broken_fraction", e, [](const R& r) { return r.z_broken_fraction; }, "1");
    column("ensemble/z_fragments", e, [](const R& r) { return r.z_fragments; }, "1");
    column("ensemble/z_dissipated_fraction", e, [](const R& r) { return r.z_dissipated_fraction; }, "1");
    column("ensemble/histogram_distance", e, [](const R& r) { return r.histogram_distance; }, "1");
    column("ensemble/max_abs_z", e, [](const R& r) { return r.max_abs_z; }, "1");
    std::string names;
    for (const std::string& n : t.knob_names) names += (names.empty() ? "" : ",") + n;
    w.set_attribute("ensemble", "knob_names", names);
    w.set_attribute("ensemble", "speed_m_s", t.ensemble_speed_m_s);
    w.set_attribute("ensemble", "significance", t.significance);
    w.set_attribute("ensemble", "bins_per_decade", static_cast<std::int64_t>(t.bins_per_decade));
    w.set_attribute("ensemble", "histogram_m_min", t.histogram_m_min);
  }
  // /realizations: the reference ensemble's first n realizations
  {
    const auto& e = t.realizations;
    using R = RealizationRowRecord;
    std::vector<std::int64_t> n;
    for (const R& r : e) n.push_back(r.realizations);
    w.write("realizations/count", std::span<const std::int64_t>(n), "1");
    column("realizations/cpu_s", e, [](const R& r) { return r.cpu_s; }, "s");
    mean_se("realizations", "largest", e, [](const R& r) { return r.largest; }, "1");
    mean_se("realizations", "broken_fraction", e, [](const R& r) { return r.broken_fraction; }, "1");
    mean_se("realizations", "fragments", e, [](const R& r) { return r.fragments; }, "1");
    mean_se("realizations", "dissipated_fraction", e, [](const R& r) { return r.dissipated_fraction; }, "1");
    w.set_attribute("realizations", "largest_realizations_for_se_0.01", t.largest_realizations_se_001);
    w.set_attribute("realizations", "largest_realizations_for_se_0.02", t.largest_realizations_se_002);
  }
  // /tensile: the calibration's tensile test, one row per (knob, value), against /tensile's reference
  {
    const auto& e = t.tensile;
    using R = TensileRowRecord;
    std::vector<std::int64_t> knob, steps, failed;
    for (const R& r : e) knob.push_back(r.knob), steps.push_back(r.run.steps), failed.push_back(r.run.failed);
    w.write("tensile/knob", std::span<const std::int64_t>(knob), "1");
    w.write("tensile/steps", std::span<const std::int64_t>(steps), "1");
    w.write("tensile/failed", std::span<const std::int64_t>(failed), "1");
    column("tensile/value", e, [](const R& r) { return r.value; }, "1");
    column("tensile/strain_rate_1_s", e, [](const R& r) { return r.run.strain_rate_1_s; }, "1/s");
    column("tensile/dt_s", e, [](const R& r) { return r.run.dt_s; }, "s");
    column("tensile/cpu_s", e, [](const R& r) { return r.run.cost.cpu_s; }, "s");
    column("tensile/wall_s", e, [](const R& r) { return r.run.cost.wall_s; }, "s");
    column("tensile/youngs_modulus_Pa", e, [](const R& r) { return r.run.youngs_modulus_Pa; }, "Pa");
    column("tensile/poisson_ratio", e, [](const R& r) { return r.run.poisson_ratio; }, "1");
    column("tensile/strength_Pa", e, [](const R& r) { return r.run.strength_Pa; }, "Pa");
    column("tensile/failure_strain", e, [](const R& r) { return r.run.failure_strain; }, "1");
    column("tensile/youngs_modulus_error", e, [](const R& r) { return r.youngs_modulus_error; }, "1");
    column("tensile/poisson_ratio_error", e, [](const R& r) { return r.poisson_ratio_error; }, "1");
    column("tensile/strength_error", e, [](const R& r) { return r.strength_error; }, "1");
    column("tensile/failure_strain_error", e, [](const R& r) { return r.failure_strain_error; }, "1");
    const TensileRunRecord& ref = t.tensile_reference;
    w.set_attribute("tensile", "knobs", "0 strain_rate_1_s, 1 mass_scale");
    w.set_attribute("tensile", "reference_strain_rate_1_s", ref.strain_rate_1_s);
    w.set_attribute("tensile", "reference_mass_scale", t.tensile_reference_mass_scale);
    w.set_attribute("tensile", "reference_cpu_s", ref.cost.cpu_s);
    w.set_attribute("tensile", "reference_youngs_modulus_Pa", ref.youngs_modulus_Pa);
    w.set_attribute("tensile", "reference_poisson_ratio", ref.poisson_ratio);
    w.set_attribute("tensile", "reference_strength_Pa", ref.strength_Pa);
    w.set_attribute("tensile", "reference_failure_strain", ref.failure_strain);
  }
  // /scan: v_th per subset of realizations; /scan/speeds: m_1 and tau per (subset, speed);
  // /scan/needed: realizations per speed for a target standard error
  {
    using R = ScanRowRecord;
    const auto& e = t.scan;
    std::vector<std::int64_t> n;
    std::string status;
    for (const R& r : e) n.push_back(r.realizations), status += (status.empty() ? "" : ",") + r.vth_status;
    w.write("scan/realizations", std::span<const std::int64_t>(n), "1");
    column("scan/cpu_s", e, [](const R& r) { return r.cpu_s; }, "s");
    column("scan/vth_m_s", e, [](const R& r) { return r.vth_m_s; }, "m/s");
    column("scan/vth_boot_lo_m_s", e, [](const R& r) { return r.vth_boot_lo_m_s; }, "m/s");
    column("scan/vth_boot_hi_m_s", e, [](const R& r) { return r.vth_boot_hi_m_s; }, "m/s");
    column("scan/vth_boot_se_m_s", e, [](const R& r) { return r.vth_boot_se_m_s; }, "m/s");
    w.set_attribute("scan", "vth_status", status);
    w.set_attribute("scan", "tau_speed_m_s", t.scan_tau_speed_m_s);
    using S = ScanSpeedRecord;
    const auto& sp = t.scan_speeds;
    std::vector<std::int64_t> sn;
    std::string tau_status;
    for (const S& r : sp) sn.push_back(r.realizations), tau_status += (tau_status.empty() ? "" : ",") + r.tau_status;
    w.write("scan/speeds/realizations", std::span<const std::int64_t>(sn), "1");
    column("scan/speeds/speed_m_s", sp, [](const S& r) { return r.speed_m_s; }, "m/s");
    mean_se("scan/speeds", "largest", sp, [](const S& r) { return r.largest; }, "1");
    column("scan/speeds/tau", sp, [](const S& r) { return r.tau; }, "1");
    column("scan/speeds/tau_boot_se", sp, [](const S& r) { return r.tau_boot_se; }, "1");
    w.set_attribute("scan/speeds", "tau_status", tau_status);
    using N = RealizationsNeededRecord;
    const auto& need = t.realizations_needed;
    std::string quantity;
    std::vector<std::int64_t> count;
    for (const N& r : need) quantity += (quantity.empty() ? "" : ",") + r.quantity, count.push_back(r.realizations);
    w.write("scan/needed/realizations", std::span<const std::int64_t>(count), "1");
    column("scan/needed/target_se", need, [](const N& r) { return r.target; }, "1");
    w.set_attribute("scan/needed", "quantity", quantity);
  }
  // /resolution: one row per resolution, the scale's own first
  {
    using R = ResolutionRowRecord;
    const auto& e = t.resolution;
    std::vector<std::int64_t> particles, realizations;
    for (const R& r : e) particles.push_back(r.particles), realizations.push_back(r.realizations);
    w.write("resolution/particles", std::span<const std::int64_t>(particles), "1");
    w.write("resolution/realizations", std::span<const std::int64_t>(realizations), "1");
    column("resolution/elements_across", e, [](const R& r) { return r.elements_across; }, "1");
    column("resolution/cpu_s_per_impact", e, [](const R& r) { return r.cpu_s_per_impact; }, "s");
    column("resolution/calibration_cpu_s", e, [](const R& r) { return r.calibration_cpu_s; }, "s");
    column("resolution/beam_youngs_modulus_Pa", e, [](const R& r) { return r.beam_youngs_modulus_Pa; }, "Pa");
    column("resolution/beam_diameter_m", e, [](const R& r) { return r.beam_diameter_m; }, "m");
    column("resolution/strain_threshold_scale", e, [](const R& r) { return r.strain_threshold_scale; }, "1");
    column("resolution/rotation_threshold_scale_rad", e, [](const R& r) { return r.rotation_threshold_scale_rad; }, "rad");
    column("resolution/calibrated_youngs_modulus_Pa", e, [](const R& r) { return r.calibrated_youngs_modulus_Pa; }, "Pa");
    column("resolution/calibrated_poisson_ratio", e, [](const R& r) { return r.calibrated_poisson_ratio; }, "1");
    column("resolution/calibrated_strength_Pa", e, [](const R& r) { return r.calibrated_strength_Pa; }, "Pa");
    column("resolution/calibrated_failure_strain", e, [](const R& r) { return r.calibrated_failure_strain; }, "1");
    column("resolution/fixed_micro_youngs_modulus_Pa", e, [](const R& r) { return r.fixed_micro.youngs_modulus_Pa; }, "Pa");
    column("resolution/fixed_micro_poisson_ratio", e, [](const R& r) { return r.fixed_micro.poisson_ratio; }, "1");
    column("resolution/fixed_micro_strength_Pa", e, [](const R& r) { return r.fixed_micro.strength_Pa; }, "Pa");
    column("resolution/fixed_micro_failure_strain", e, [](const R& r) { return r.fixed_micro.failure_strain; }, "1");
    mean_se("resolution", "largest", e, [](const R& r) { return r.largest; }, "1");
    mean_se("resolution", "broken_fraction", e, [](const R& r) { return r.broken_fraction; }, "1");
    mean_se("resolution", "fragments", e, [](const R& r) { return r.fragments; }, "1");
    mean_se("resolution", "dissipated_fraction", e, [](const R& r) { return r.dissipated_fraction; }, "1");
    column("resolution/z_largest", e, [](const R& r) { return r.z_largest; }, "1");
    column("resolution/z_broken_fraction", e, [](const R& r) { return r.z_broken_fraction; }, "1");
    column("resolution/z_dissipated_fraction", e, [](const R& r) { return r.z_dissipated_fraction; }, "1");
    if (!e.empty())
      w.set_attribute("resolution", "fixed_micro_strain_rate_1_s", e.front().fixed_micro.strain_rate_1_s);
  }
  w.commit();
}

}  // namespace fragsim::stagelib
