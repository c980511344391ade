#include "fragsim/stagelib/calibration_artifact.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "fragsim/stagelib/input_checks.hpp"

namespace fragsim::stagelib {

namespace {
void write_micro(io::ArtifactWriter& w, const std::string& group, const scenes::MicroParams& m) {
  w.set_attribute(group, "youngs_modulus_Pa", m.beam.youngs_modulus_Pa);
  w.set_attribute(group, "shear_modulus_Pa", m.beam.shear_modulus_Pa);
  w.set_attribute(group, "strain_threshold_scale", m.strain_threshold_scale);
  w.set_attribute(group, "rotation_threshold_scale_rad", m.rotation_threshold_scale_rad);
  w.set_attribute(group, "weibull_shape", m.weibull_shape);
  w.set_attribute(group, "diameter_m", m.beam.section.diameter_m);
  w.set_attribute(group, "bending_variant", std::string(bending_variant_name(m.beam.variant)));
  w.set_attribute(group, "strain_term", std::string(m.beam.compression_breaks ? "squared" : "stretching"));
}

void write_result(io::ArtifactWriter& w, const std::string& g, const scenes::TensileResult& r) {
  w.set_attribute(g, "youngs_modulus_Pa", r.youngs_modulus_Pa);
  w.set_attribute(g, "youngs_modulus_se_Pa", r.youngs_modulus_se_Pa);
  w.set_attribute(g, "stress_intercept_Pa", r.stress_intercept_Pa);
  w.set_attribute(g, "youngs_modulus_local_Pa", r.youngs_modulus_local_Pa);
  w.set_attribute(g, "poisson_ratio", r.poisson_ratio);
  w.set_attribute(g, "poisson_ratio_se", r.poisson_ratio_se);
  w.set_attribute(g, "lateral_intercept", r.lateral_intercept);
  w.set_attribute(g, "strength_Pa", r.strength_Pa);
  w.set_attribute(g, "strength_se_Pa", r.strength_se_Pa);
  w.set_attribute(g, "failure_strain", r.failure_strain);
  w.set_attribute(g, "failure_strain_se", r.failure_strain_se);
  w.set_attribute(g, "peak_index", r.peak);
  w.set_attribute(g, "window_points", r.window_points);
  w.set_attribute(g, "failed", static_cast<std::int64_t>(r.failed));
}

template <class F>
std::vector<double> column(const std::vector<scenes::CalibrationIteration>& its, F f) {
  std::vector<double> out;
  for (const auto& it : its) out.push_back(f(it));
  return out;
}
}  // namespace

void write_calibration(const std::filesystem::path& target, const scenes::CalibrationResult& res,
                       const scenes::CalibrationConfig& cfg, const CalibrationRecord& rec,
                       io::Provenance provenance) {
  provenance.schema_name = kCalibrationSchema;
  provenance.schema_version = kCalibrationVersion;
  io::ArtifactWriter w(target, provenance);
  const auto& its = res.iterations;
  const scenes::CalibrationIteration& last = its.back();
  const scenes::TensileResult& m = last.result;

  w.set_attribute("/", "n_iterations", its.size());
  w.set_attribute("/", "converged", std::int64_t{1});  // a stage that does not converge writes nothing
  w.set_attribute("/", "n_particles", rec.n_particles);
  w.set_attribute("/", "n_beams", rec.n_beams);
  w.set_attribute("/", "bar_x_m", rec.bar_size_x_m);
  w.set_attribute("/", "bar_y_m", rec.bar_size_y_m);
  w.set_attribute("/", "bar_z_m", rec.bar_size_z_m);

  write_micro(w, "beams", res.calibrated);
  write_micro(w, "beams_initial", its.front().micro);

  const std::string mac = "macroscopic";
  write_result(w, mac, m);
  w.set_attribute(mac, "strain_rate_1_s", res.rates.front().strain_rate_1_s);
  w.set_attribute(mac, "bulk_density_kg_m3", rec.bulk_density_kg_m3);

  const auto& t = cfg.targets;
  w.set_attribute("targets", "youngs_modulus_Pa", t.youngs_modulus_Pa);
  w.set_attribute("targets", "youngs_modulus_tol_Pa", t.youngs_modulus_tol_Pa);
  w.set_attribute("targets", "strength_Pa", t.strength_Pa);
  w.set_attribute("targets", "strength_tol_Pa", t.strength_tol_Pa);
  w.set_attribute("targets", "poisson_ratio", t.poisson_ratio);
  w.set_attribute("targets", "poisson_ratio_tol", t.poisson_ratio_tol);
  w.set_attribute("targets", "failure_strain", t.failure_strain);
  w.set_attribute("targets", "failure_strain_tol", t.failure_strain_tol);
  w.set_attribute("targets", "poisson_knob", std::string(t.fit_poisson_ratio ? "beam_diameter" : "none"));

  // Iterations table, one row per tensile run of the loop.
  using It = scenes::CalibrationIteration;
  auto put = [&](const char* name, auto f, const char* units) {
    const std::vector<double> v = column(its, f);
    w.write(std::string("iterations/") + name, std::span<const double>(v), units);
  };
  put("beam_youngs_modulus_Pa", [](const It& i) { return i.micro.beam.youngs_modulus_Pa; }, "Pa");
  put("beam_shear_modulus_Pa", [](const It& i) { return i.micro.beam.shear_modulus_Pa; }, "Pa");
  put("beam_diameter_m", [](const It& i) { return i.micro.beam.section.diameter_m; }, "m");
  put("strain_threshold_scale", [](const It& i) { return i.micro.strain_threshold_scale; }, "1");
  put("rotation_threshold_scale_rad", [](const It& i) { return i.micro.rotation_threshold_scale_rad; }, "rad");
  put("youngs_modulus_Pa", [](const It& i) { return i.result.youngs_modulus_Pa; }, "Pa");
  put("youngs_modulus_se_Pa", [](const It& i) { return i.result.youngs_modulus_se_Pa; }, "Pa");
  put("youngs_modulus_local_Pa", [](const It& i) { return i.result.youngs_modulus_local_Pa; }, "Pa");
  put("poisson_ratio", [](const It& i) { return i.result.poisson_ratio; }, "1");
  put("poisson_ratio_se", [](const It& i) { return i.result.poisson_ratio_se; }, "1");
  put("strength_Pa", [](const It& i) { return i.result.strength_Pa; }, "Pa");
  put("strength_se_Pa", [](const It& i) { return i.result.strength_se_Pa; }, "Pa");
  put("failure_strain", [](const It& i) { return i.result.failure_strain; }, "1");
  put("dt_s", [](const It& i) { return i.dt_s; }, "s");
  std::vector<std::int64_t> steps;
  std::vector<std::uint8_t> within;
  for (const auto& i : its) {
    steps.push_back(i.steps);
    within.push_back(i.within_targets);
  }
  w.write("iterations/steps", std::span<const std::int64_t>(steps), "1");
  w.write("iterations/within_targets", std::span<const std::uint8_t>(within), "1");
  const auto& first = its.front().result;
  w.set_attribute("iterations", "initial_youngs_modulus_rel_deviation",
                  first.youngs_modulus_Pa / t.youngs_modulus_Pa - 1.0);
  w.set_attribute("iterations", "initial_strength_rel_deviation", first.strength_Pa / t.strength_Pa - 1.0);

  // The calibrated parameters' curves, one group per rate (rate_0: the calibration rate).
  std::vector<double> rates, e, s, nu, ef;
  for (std::size_t k = 0; k < res.rates.size(); ++k) {
    const scenes::RateRun& run = res.rates[k];
    const scenes::TensileCurve& c = run.curve;
    const std::string g = "curves/rate_" + std::to_string(k);
    w.write(g + "/time_s", std::span<const double>(c.time_s), "s");
    w.write(g + "/strain", std::span<const double>(c.strain), "1");
    w.write(g + "/stress_Pa", std::span<const double>(c.stress_Pa), "Pa");
    w.write(g + "/stress_bottom_Pa", std::span<const double>(c.stress_bottom_Pa), "Pa");
    w.write(g + "/strain_xx", std::span<const double>(c.strain_xx), "1");
    w.write(g + "/strain_yy", std::span<const double>(c.strain_yy), "1");
    w.write(g + "/strain_zz", std::span<const double>(c.strain_zz), "1");
    const std::vector<double> lateral = c.strain_lateral();
    w.write(g + "/strain_lateral", std::span<const double>(lateral), "1");
    w.write(g + "/broken_beams", std::span<const std::int64_t>(c.broken_beams), "1");
    w.write(g + "/in_window", std::span<const std::uint8_t>(run.result.in_window), "1");
    w.set_attribute(g, "strain_rate_1_s", run.strain_rate_1_s);
    w.set_attribute(g, "gauge_length_m", c.gauge_length_m);
    w.set_attribute(g, "cross_section_m2", c.cross_section_m2);
    w.set_attribute(g, "dt_s", c.dt_s);
    w.set_attribute(g, "dt_critical_s", c.dt_critical_s);
    w.set_attribute(g, "steps", c.steps);
    w.set_attribute(g, "record_steps", c.record_steps);
    w.set_attribute(g, "n_top", c.n_top);
    w.set_attribute(g, "n_bottom", c.n_bottom);
    w.set_attribute(g, "n_middle", c.n_middle);
    w.set_attribute(g, "window_lower_fraction", cfg.window.lower_fraction);
    w.set_attribute(g, "window_upper_fraction", cfg.window.upper_fraction);
    write_result(w, g, run.result);
    rates.push_back(run.strain_rate_1_s);
    e.push_back(run.result.youngs_modulus_Pa);
    s.push_back(run.result.strength_Pa);
    nu.push_back(run.result.poisson_ratio);
    ef.push_back(run.result.failure_strain);
  }
  w.set_attribute("curves", "n_rates", res.rates.size());

  // Quasi-static check (SPEC §4): the same parameters at every rate.
  w.write("rate_check/strain_rate_1_s", std::span<const double>(rates), "1/s");
  w.write("rate_check/youngs_modulus_Pa", std::span<const double>(e), "Pa");
  w.write("rate_check/strength_Pa", std::span<const double>(s), "Pa");
  w.write("rate_check/poisson_ratio", std::span<const double>(nu), "1");
  w.write("rate_check/failure_strain", std::span<const double>(ef), "1");
  w.set_attribute("rate_check", "youngs_modulus_rel_change", res.rate_rel_change_youngs_modulus);
  w.set_attribute("rate_check", "strength_rel_change", res.rate_rel_change_strength);
  w.set_attribute("rate_check", "tolerance", cfg.quasi_static_tolerance);
  w.set_attribute("rate_check", "quasi_static", static_cast<std::int64_t>(res.quasi_static));
  w.set_attribute("rate_check", "mass_scale", cfg.test.mass_scale);
  w.commit();
}

CalibratedMaterial read_calibrated_material(const io::ArtifactReader& r) {
  CalibratedMaterial c{};
  const std::string b = "beams";
  c.beam.youngs_modulus_Pa = r.double_attribute(b, "youngs_modulus_Pa");
  c.beam.shear_modulus_Pa = r.double_attribute(b, "shear_modulus_Pa");
  c.beam.section.diameter_m = r.double_attribute(b, "diameter_m");
  const std::string variant = r.string_attribute(b, "bending_variant");
  bool known = false;
  for (BendingVariant v : {BendingVariant::euler_bernoulli, BendingVariant::study_literal, BendingVariant::printed})
    if (variant == bending_variant_name(v)) {
      c.beam.variant = v;
      known = true;
    }
  if (!known) throw io::ArtifactError(r.path().string() + ": beams@bending_variant '" + variant + "' is not known");
  const std::string term = r.string_attribute(b, "strain_term");
  if (term != "squared" && term != "stretching")
    throw io::ArtifactError(r.path().string() + ": beams@strain_term '" + term + "' is not known");
  c.beam.compression_breaks = term == "squared";
  const double k = r.double_attribute(b, "weibull_shape");
  c.strain_threshold = {r.double_attribute(b, "strain_threshold_scale"), k};
  c.rotation_threshold_rad = {r.double_attribute(b, "rotation_threshold_scale_rad"), k};
  for (const char* name : {"youngs_modulus_Pa", "shear_modulus_Pa", "diameter_m", "weibull_shape"})
    checked_attribute(r, b, name, 0.0, HUGE_VAL, true, "> 0");
  // Plausible thresholds: a strain scale below 1 (100 % strain), a rotation scale below pi.
  checked_attribute(r, b, "strain_threshold_scale", 0.0, 1.0, true, "in (0, 1)");
  checked_attribute(r, b, "rotation_threshold_scale_rad", 0.0, std::numbers::pi, true, "in (0, pi) rad");
  const std::string m = "macroscopic";
  c.macro_youngs_modulus_Pa = checked_attribute(r, m, "youngs_modulus_Pa", 0.0, HUGE_VAL, true, "> 0 Pa");
  checked_attribute(r, m, "poisson_ratio", -1.0, 0.5, true, "in (-1, 0.5)");
  c.macro_youngs_modulus_se_Pa = r.double_attribute(m, "youngs_modulus_se_Pa");
  c.macro_poisson_ratio = r.double_attribute(m, "poisson_ratio");
  c.macro_poisson_ratio_se = r.double_attribute(m, "poisson_ratio_se");
  c.macro_strength_Pa = r.double_attribute(m, "strength_Pa");
  c.macro_strength_se_Pa = r.double_attribute(m, "strength_se_Pa");
  c.macro_failure_strain = r.double_attribute(m, "failure_strain");
  c.macro_failure_strain_se = r.double_attribute(m, "failure_strain_se");
  c.quasi_static = r.int_attribute("rate_check", "quasi_static") != 0;
  return c;
}

}  // namespace fragsim::stagelib
