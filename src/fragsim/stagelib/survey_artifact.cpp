#include "fragsim/stagelib/survey_artifact.hpp"

#include <string>

namespace fragsim::stagelib {

void write_survey(const std::filesystem::path& target, const scenes::MicroParams& micro, bool contacts_between_bonded,
                  const scenes::CalibrationTargets& targets, std::size_t n_particles, std::size_t n_beams, const std::vector<SurveyRun>& runs, io::Provenance provenance) {
  provenance.schema_name = kSurveySchema;
  provenance.schema_version = kSurveyVersion;
  io::ArtifactWriter w(target, provenance);
  w.set_attribute("/", "bending_variant", std::string(bending_variant_name(micro.beam.variant)));
  w.set_attribute("/", "strain_term", std::string(micro.beam.compression_breaks ? "squared" : "stretching"));
  w.set_attribute("/", "hertz_between_bonded", static_cast<std::int64_t>(contacts_between_bonded));
  w.set_attribute("/", "beam_youngs_modulus_Pa", micro.beam.youngs_modulus_Pa);
  w.set_attribute("/", "beam_shear_modulus_Pa", micro.beam.shear_modulus_Pa);
  w.set_attribute("/", "beam_diameter_m", micro.beam.section.diameter_m);
  w.set_attribute("/", "strain_threshold_scale", micro.strain_threshold_scale);
  w.set_attribute("/", "rotation_threshold_scale_rad", micro.rotation_threshold_scale_rad);
  w.set_attribute("/", "weibull_shape", micro.weibull_shape);
  w.set_attribute("/", "n_particles", n_particles);
  w.set_attribute("/", "n_beams", n_beams);
  w.set_attribute("targets", "youngs_modulus_Pa", targets.youngs_modulus_Pa);
  w.set_attribute("targets", "youngs_modulus_tol_Pa", targets.youngs_modulus_tol_Pa);
  w.set_attribute("targets", "poisson_ratio", targets.poisson_ratio);
  w.set_attribute("targets", "poisson_ratio_tol", targets.poisson_ratio_tol);
  w.set_attribute("targets", "strength_Pa", targets.strength_Pa);
  w.set_attribute("targets", "strength_tol_Pa", targets.strength_tol_Pa);
  w.set_attribute("targets", "failure_strain", targets.failure_strain);
  w.set_attribute("targets", "failure_strain_tol", targets.failure_strain_tol);
  std::vector<double> rate, E, E_se, nu, nu_se, strength, eps_f, linearity, broken_at_peak, intercept, dt;
  std::vector<std::int64_t> steps, failed;
  for (const SurveyRun& run : runs) {
    const auto& x = run.result;
    rate.push_back(run.strain_rate_1_s);
    E.push_back(x.youngs_modulus_Pa);
    E_se.push_back(x.youngs_modulus_se_Pa);
    nu.push_back(x.poisson_ratio);
    nu_se.push_back(x.poisson_ratio_se);
    strength.push_back(x.strength_Pa);
    eps_f.push_back(x.failure_strain);
    linearity.push_back(x.linearity());
    broken_at_peak.push_back(static_cast<double>(run.curve.broken_beams.at(x.peak)));
    intercept.push_back(x.stress_intercept_Pa);
    dt.push_back(run.curve.dt_s);
    steps.push_back(run.curve.steps);
    failed.push_back(x.failed);
  }
  using D = std::span<const double>;
  w.write("rates/strain_rate_1_s", D(rate), "1/s");
  w.write("rates/youngs_modulus_Pa", D(E), "Pa");
  w.write("rates/youngs_modulus_se_Pa", D(E_se), "Pa");
  w.write("rates/poisson_ratio", D(nu), "1");
  w.write("rates/poisson_ratio_se", D(nu_se), "1");
  w.write("rates/strength_Pa", D(strength), "Pa");
  w.write("rates/failure_strain", D(eps_f), "1");
  w.write("rates/linearity", D(linearity), "1");
  w.write("rates/broken_beams_at_peak", D(broken_at_peak), "1");
  w.write("rates/stress_intercept_Pa", D(intercept), "Pa");
  w.write("rates/dt_s", D(dt), "s");
  w.write("rates/steps", std::span<const std::int64_t>(steps), "1");
  w.write("rates/failed", std::span<const std::int64_t>(failed), "1");
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const std::string g = "curves/r" + std::to_string(k) + "/";
    const auto& c = runs[k].curve;
    w.write(g + "strain", D(c.strain), "1");
    w.write(g + "stress_Pa", D(c.stress_Pa), "Pa");
    const std::vector<double> lateral = c.strain_lateral();
    w.write(g + "strain_lateral", D(lateral), "1");
    w.write(g + "strain_zz", D(c.strain_zz), "1");
    w.write(g + "broken_beams", std::span<const std::int64_t>(c.broken_beams), "1");
  }
  w.commit();
}

}  // namespace fragsim::stagelib
