#include "fragsim/stagelib/calibration_artifact.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "fragsim/stagelib/input_checks.hpp"
#include "fragsim/stagelib/schema_groups.hpp"

namespace fragsim::stagelib {

namespace {
// ---- the schema (SPEC §4 "Tensile test", §5.1) -------------------------------------------------

/// The calibrated parameters at one rate: its curve, the analysis and the window it used.
struct CurveRecord {
  double strain_rate_1_s = 0.0;
  scenes::TensileCurve curve;
  std::vector<double> strain_lateral;
  scenes::TensileResult result;
  double window_lower_fraction = 0.0, window_upper_fraction = 0.0;
};

struct CalibrationFile {
  std::int64_t n_particles = 0, n_beams = 0;
  double bar_x_m = 0.0, bar_y_m = 0.0, bar_z_m = 0.0;
  MicroRecord beams, beams_initial;
  scenes::TensileResult macroscopic;
  double strain_rate_1_s = 0.0, bulk_density_kg_m3 = 0.0;
  scenes::CalibrationTargets targets;
  std::string poisson_knob;
  std::vector<scenes::CalibrationIteration> iterations;
  double initial_youngs_modulus_rel_deviation = 0.0, initial_strength_rel_deviation = 0.0;
  std::vector<CurveRecord> curves;
  double youngs_modulus_rel_change = 0.0, strength_rel_change = 0.0, tolerance = 0.0, mass_scale = 0.0;
  bool quasi_static = false;
};

template <class V, class Its>
void describe_iterations(V& v, Its& its) {
  const auto col = [&](const char* name, const char* units, auto project, const char* doc) {
    v.template column<double>(name, units, its, project, "K", doc);
  };
  col("beam_youngs_modulus_Pa", "Pa", [](auto& i) -> auto& { return i.micro.beam.youngs_modulus_Pa; },
      "`E_b` run at iteration k");
  col("beam_shear_modulus_Pa", "Pa", [](auto& i) -> auto& { return i.micro.beam.shear_modulus_Pa; }, "`G_b`");
  col("beam_diameter_m", "m", [](auto& i) -> auto& { return i.micro.beam.section.diameter_m; }, "`d`");
  col("strain_threshold_scale", "1", [](auto& i) -> auto& { return i.micro.strain_threshold_scale; }, "`eps0` of (P6)");
  col("rotation_threshold_scale_rad", "rad", [](auto& i) -> auto& { return i.micro.rotation_threshold_scale_rad; },
      "`theta0` of (P6)");
  col("youngs_modulus_Pa", "Pa", [](auto& i) -> auto& { return i.result.youngs_modulus_Pa; }, "measured `E`");
  col("youngs_modulus_se_Pa", "Pa", [](auto& i) -> auto& { return i.result.youngs_modulus_se_Pa; }, "its se");
  col("youngs_modulus_local_Pa", "Pa", [](auto& i) -> auto& { return i.result.youngs_modulus_local_Pa; },
      "the extensometer `E`");
  col("poisson_ratio", "1", [](auto& i) -> auto& { return i.result.poisson_ratio; }, "measured `nu`");
  col("poisson_ratio_se", "1", [](auto& i) -> auto& { return i.result.poisson_ratio_se; }, "");
  col("strength_Pa", "Pa", [](auto& i) -> auto& { return i.result.strength_Pa; }, "peak stress");
  col("strength_se_Pa", "Pa", [](auto& i) -> auto& { return i.result.strength_se_Pa; }, "");
  col("failure_strain", "1", [](auto& i) -> auto& { return i.result.failure_strain; }, "strain at the peak");
  col("dt_s", "s", [](auto& i) -> auto& { return i.dt_s; }, "time step (`dt_fraction` of the critical step)");
  v.template column<std::int64_t>("steps", "1", its, [](auto& i) -> auto& { return i.steps; }, "K", "steps run");
  v.template column<std::uint8_t>("within_targets", "1", its, [](auto& i) -> auto& { return i.within_targets; }, "K",
                                  "1 for the converged (last) row");
}

template <class V, class C>
void describe_curve(V& v, C& r) {
  auto& c = r.curve;
  v.data("time_s", "s", c.time_s, "R", "record times (row 0: unloaded)");
  v.data("strain", "1", c.strain, "R", "gauge strain");
  v.data("stress_Pa", "Pa", c.stress_Pa, "R", "stress from the top layer");
  v.data("stress_bottom_Pa", "Pa", c.stress_bottom_Pa, "R", "stress from the bottom layer");
  v.data("strain_xx", "1", c.strain_xx, "R", "middle-third strains");
  v.data("strain_yy", "1", c.strain_yy, "R", "");
  v.data("strain_zz", "1", c.strain_zz, "R", "");
  v.data("strain_lateral", "1", r.strain_lateral, "R", "`(strain_xx + strain_yy)/2`");
  v.data("broken_beams", "1", c.broken_beams, "R", "beams broken so far");
  v.data("in_window", "1", r.result.in_window, "R", "1 for the records the E and nu fits use");
  v.attr("strain_rate_1_s", r.strain_rate_1_s, "");
  v.attr("gauge_length_m", c.gauge_length_m, "`L0`");
  v.attr("cross_section_m2", c.cross_section_m2, "`A`");
  v.attr("dt_s", c.dt_s, "");
  v.attr("dt_critical_s", c.dt_critical_s, "");
  v.attr("steps", c.steps, "");
  v.attr("record_steps", c.record_steps, "");
  v.attr("n_top", c.n_top, "driven spheres of the top layer");
  v.attr("n_bottom", c.n_bottom, "of the bottom layer");
  v.attr("n_middle", c.n_middle, "free spheres of the middle third (the extensometer)");
  v.attr("window_lower_fraction", r.window_lower_fraction, "the fit window, of the peak stress");
  v.attr("window_upper_fraction", r.window_upper_fraction, "");
  describe_tensile_result(v, r.result);
}

template <class V, class F>
void describe_calibration(V& v, F& c) {
  v.derived("converged", std::int64_t{1}, "always 1: a stage that does not converge writes nothing");
  v.attr("n_particles", c.n_particles, "the bar's");
  v.attr("n_beams", c.n_beams, "");
  v.attr("bar_x_m", c.bar_x_m, "the bar's carving box");
  v.attr("bar_y_m", c.bar_y_m, "");
  v.attr("bar_z_m", c.bar_z_m, "");
  v.group("beams", [&] { describe_micro(v, c.beams, ""); });
  v.group("beams_initial", [&] { describe_micro(v, c.beams_initial, ""); });
  v.group("macroscopic", [&] {
    describe_tensile_result(v, c.macroscopic);
    v.attr("strain_rate_1_s", c.strain_rate_1_s, "the calibration rate");
    v.attr("bulk_density_kg_m3", c.bulk_density_kg_m3, "of the bar");
  });
  v.group("targets", [&] {
    describe_targets(v, c.targets);
    v.attr("poisson_knob", c.poisson_knob, "`beam_diameter` or `none`");
  });
  v.group("iterations", [&] {
    describe_iterations(v, c.iterations);
    v.attr("initial_youngs_modulus_rel_deviation", c.initial_youngs_modulus_rel_deviation,
           "iteration 1 against the target, `X/X_target - 1`");
    v.attr("initial_strength_rel_deviation", c.initial_strength_rel_deviation, "");
  });
  v.derived("n_iterations", static_cast<std::int64_t>(c.iterations.size()), "rows of `/iterations`");
  v.group("curves", [&] {
    v.size_attr("n_rates", c.curves, "N_r", "rates run with the calibrated parameters");
    v.each("rate_<r>", c.curves, [](std::size_t k, const auto&) { return std::string("rate_").append(std::to_string(k)); },
           [&](auto& r) { describe_curve(v, r); });
  });
  v.group("rate_check", [&] {
    auto& u = c.curves;
    v.template column<double>("strain_rate_1_s", "1/s", u, [](auto& r) -> auto& { return r.strain_rate_1_s; }, "N_r",
                              "the rates, `[0]` the calibration rate");
    v.template column<double>("youngs_modulus_Pa", "Pa", u, [](auto& r) -> auto& { return r.result.youngs_modulus_Pa; },
                              "N_r", "`E` per rate");
    v.template column<double>("strength_Pa", "Pa", u, [](auto& r) -> auto& { return r.result.strength_Pa; }, "N_r",
                              "strength per rate");
    v.template column<double>("poisson_ratio", "1", u, [](auto& r) -> auto& { return r.result.poisson_ratio; }, "N_r",
                              "`nu` per rate");
    v.template column<double>("failure_strain", "1", u, [](auto& r) -> auto& { return r.result.failure_strain; },
                              "N_r", "failure strain per rate");
    v.attr("youngs_modulus_rel_change", c.youngs_modulus_rel_change,
           "the largest `|X(r)/X(0) - 1|` over the check rates, with its sign");
    v.attr("strength_rel_change", c.strength_rel_change, "");
    v.attr("tolerance", c.tolerance, "");
    v.attr("quasi_static", c.quasi_static, "0/1: both changes within the tolerance");
    v.attr("mass_scale", c.mass_scale, "");
  });
}

constexpr auto kDescribe = [](auto& v, auto& r) { describe_calibration(v, r); };
}  // namespace

void write_calibration(const std::filesystem::path& target, const scenes::CalibrationResult& res,
                       const scenes::CalibrationConfig& cfg, const CalibrationRecord& rec,
                       io::Provenance provenance) {
  const auto& its = res.iterations;
  CalibrationFile c;
  c.n_particles = static_cast<std::int64_t>(rec.n_particles);
  c.n_beams = static_cast<std::int64_t>(rec.n_beams);
  c.bar_x_m = rec.bar_size_x_m;
  c.bar_y_m = rec.bar_size_y_m;
  c.bar_z_m = rec.bar_size_z_m;
  c.beams = micro_record(res.calibrated);
  c.beams_initial = micro_record(its.front().micro);
  c.macroscopic = its.back().result;
  c.strain_rate_1_s = res.rates.front().strain_rate_1_s;
  c.bulk_density_kg_m3 = rec.bulk_density_kg_m3;
  c.targets = cfg.targets;
  c.poisson_knob = cfg.targets.fit_poisson_ratio ? "beam_diameter" : "none";
  c.iterations = its;
  const auto& first = its.front().result;
  c.initial_youngs_modulus_rel_deviation = first.youngs_modulus_Pa / cfg.targets.youngs_modulus_Pa - 1.0;
  c.initial_strength_rel_deviation = first.strength_Pa / cfg.targets.strength_Pa - 1.0;
  for (const scenes::RateRun& run : res.rates)
    c.curves.push_back({run.strain_rate_1_s, run.curve, run.curve.strain_lateral(), run.result,
                        cfg.window.lower_fraction, cfg.window.upper_fraction});
  c.youngs_modulus_rel_change = res.rate_rel_change_youngs_modulus;
  c.strength_rel_change = res.rate_rel_change_strength;
  c.tolerance = cfg.quasi_static_tolerance;
  c.quasi_static = res.quasi_static;
  c.mass_scale = cfg.test.mass_scale;
  io::schema::write_artifact(target, std::move(provenance), kCalibrationSchema, kCalibrationVersion, c, kDescribe);
}

CalibratedMaterial read_calibrated_material(const io::ArtifactReader& r) {
  const CalibrationFile file = io::schema::read_record<CalibrationFile>(r, kDescribe);
  const MicroRecord& b = file.beams;
  CalibratedMaterial c{};
  c.beam.youngs_modulus_Pa = b.youngs_modulus_Pa;
  c.beam.shear_modulus_Pa = b.shear_modulus_Pa;
  c.beam.section.diameter_m = b.diameter_m;
  bool known = false;
  for (BendingVariant v : {BendingVariant::euler_bernoulli, BendingVariant::study_literal, BendingVariant::printed})
    if (b.bending_variant == bending_variant_name(v)) {
      c.beam.variant = v;
      known = true;
    }
  if (!known)
    throw io::ArtifactError(r.path().string() + ": beams@bending_variant '" + b.bending_variant + "' is not known");
  if (b.strain_term != "squared" && b.strain_term != "stretching")
    throw io::ArtifactError(r.path().string() + ": beams@strain_term '" + b.strain_term + "' is not known");
  c.beam.compression_breaks = b.strain_term == "squared";
  c.strain_threshold = {b.strain_threshold_scale, b.weibull_shape};
  c.rotation_threshold_rad = {b.rotation_threshold_scale_rad, b.weibull_shape};
  for (const char* name : {"youngs_modulus_Pa", "shear_modulus_Pa", "diameter_m", "weibull_shape"})
    checked_attribute(r, "beams", name, 0.0, HUGE_VAL, true, "> 0");
  // Plausible thresholds: a strain scale below 1 (100 % strain), a rotation scale below pi.
  checked_attribute(r, "beams", "strain_threshold_scale", 0.0, 1.0, true, "in (0, 1)");
  checked_attribute(r, "beams", "rotation_threshold_scale_rad", 0.0, std::numbers::pi, true, "in (0, pi) rad");
  checked_attribute(r, "macroscopic", "youngs_modulus_Pa", 0.0, HUGE_VAL, true, "> 0 Pa");
  checked_attribute(r, "macroscopic", "poisson_ratio", -1.0, 0.5, true, "in (-1, 0.5)");
  c.macroscopic = file.macroscopic;
  c.quasi_static = file.quasi_static;
  return c;
}

std::vector<io::schema::Field> calibration_fields() { return io::schema::fields_of<CalibrationFile>(kDescribe); }

}  // namespace fragsim::stagelib
