#include "fragsim/stagelib/survey_artifact.hpp"

#include <string>


namespace fragsim::stagelib {

namespace {
using io::schema::Column;

// ---- the schema --------------------------------------------------------------------------------

/// The plain columns of /rates, one row per rate.
constexpr Column<SurveyRate> kRateColumns[] = {
    {"strain_rate_1_s", "1/s", &SurveyRate::strain_rate_1_s, "the rates, in the order run"},
    {"youngs_modulus_Pa", "Pa", &SurveyRate::youngs_modulus_Pa, "as `/macroscopic` of the calibration"},
    {"youngs_modulus_se_Pa", "Pa", &SurveyRate::youngs_modulus_se_Pa, ""},
    {"poisson_ratio", "1", &SurveyRate::poisson_ratio, ""},
    {"poisson_ratio_se", "1", &SurveyRate::poisson_ratio_se, ""},
    {"strength_Pa", "Pa", &SurveyRate::strength_Pa, ""},
    {"failure_strain", "1", &SurveyRate::failure_strain, ""},
    {"linearity", "1", &SurveyRate::linearity, "strength / (E × failure strain): 1 when linear up to the peak"},
    {"broken_beams_at_peak", "1", &SurveyRate::broken_beams_at_peak, "beams broken when the stress peaked"},
    {"stress_intercept_Pa", "Pa", &SurveyRate::stress_intercept_Pa, ""},
    {"dt_s", "s", &SurveyRate::dt_s, "the time step (`dt_fraction` of the critical one)"},
    {"steps", "1", &SurveyRate::steps, "steps run"},
};

template <class V, class Rates>
void describe_rates(V& v, Rates& rates) {
  v.group("rates", [&] {
    columns(v, rates, kRateColumns, "R");
    v.template column<std::int64_t>("failed", "1", rates, [](auto& x) -> auto& { return x.failed; }, "R",
                                    "1 when the curve fell below the stop fraction");
  });
}

template <class V, class R>
void describe_survey(V& v, R& s) {
  describe_micro(v, s.micro, "beam_");
  v.attr("hertz_between_bonded", s.hertz_between_bonded, "0/1: Hertz contacts between bonded spheres");
  v.attr("n_particles", s.n_particles, "the bar's");
  v.attr("n_beams", s.n_beams, "the bar's");
  v.group("targets", [&] { describe_targets(v, s.targets); });
  describe_rates(v, s.rates);
  v.group("curves", [&] {
    v.each("r<k>", s.rates, [](std::size_t k, const auto&) { return std::string("r").append(std::to_string(k)); }, [&](auto& r) {
      v.data("strain", "1", r.strain, "P", "the curve at rate k: gauge strain per record");
      v.data("stress_Pa", "Pa", r.stress_Pa, "P", "stress");
      v.data("strain_lateral", "1", r.strain_lateral, "P", "middle-third lateral strain");
      v.data("strain_zz", "1", r.strain_zz, "P", "middle-third axial strain");
      v.data("broken_beams", "1", r.broken_beams, "P", "beams broken so far");
    });
  });
}

constexpr auto kDescribe = [](auto& v, auto& r) { describe_survey(v, r); };

SurveyRate survey_rate(const SurveyRun& run) {
  const scenes::TensileResult& x = run.result;
  const scenes::TensileCurve& c = run.curve;
  return {run.strain_rate_1_s, x.youngs_modulus_Pa, x.youngs_modulus_se_Pa, x.poisson_ratio, x.poisson_ratio_se,
          x.strength_Pa, x.failure_strain, x.linearity(), static_cast<double>(c.broken_beams.at(x.peak)),
          x.stress_intercept_Pa, c.dt_s, c.steps, x.failed, c.strain, c.stress_Pa, c.strain_lateral(), c.strain_zz,
          c.broken_beams};
}
}  // namespace

void write_survey(const std::filesystem::path& target, const scenes::MicroParams& micro, bool contacts_between_bonded,
                  const scenes::CalibrationTargets& targets, std::size_t n_particles, std::size_t n_beams,
                  const std::vector<SurveyRun>& runs, io::Provenance provenance) {
  SurveyRecord s;
  s.micro = micro_record(micro);
  s.hertz_between_bonded = contacts_between_bonded;
  s.n_particles = static_cast<std::int64_t>(n_particles);
  s.n_beams = static_cast<std::int64_t>(n_beams);
  s.targets = targets;
  for (const SurveyRun& run : runs) s.rates.push_back(survey_rate(run));
  io::schema::write_artifact(target, std::move(provenance), kSurveySchema, kSurveyVersion, s, kDescribe);
}

std::vector<SurveyRate> read_survey_rates(const io::ArtifactReader& r) {
  std::vector<SurveyRate> rates;
  io::schema::Reader v(r);
  describe_rates(v, rates);
  return rates;
}

std::vector<io::schema::Field> survey_fields() { return io::schema::fields_of<SurveyRecord>(kDescribe); }

}  // namespace fragsim::stagelib
