#include "fragsim/stagelib/tensile_settings.hpp"

#include "fragsim/stagelib/specimen_artifacts.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

namespace fragsim::stagelib {

using io::Range;

TensileSettings read_tensile_settings(io::ParamReader& r) {
  TensileSettings s;
  scenes::TensileConfig& t = s.test;
  t.layer_thickness_m = r.require<double>("calibrate.test.layer_thickness_m", Range::greater_than(0));
  t.integrator = r.choice<IntegratorKind>(
      "calibrate.test.integrator", {{"verlet", IntegratorKind::velocity_verlet}, {"gear_pc6", IntegratorKind::gear_pc6}});
  t.dt_fraction = r.require<double>("calibrate.test.dt_fraction", Range::open(0, 1));
  t.mass_scale = r.require<double>("calibrate.test.mass_scale", Range::greater_than(0));
  t.affine_start = r.require<bool>("calibrate.test.affine_start");
  t.stop_fraction = r.require<double>("calibrate.test.stop_fraction", Range::open(0, 1));
  t.max_strain = r.require<double>("calibrate.test.max_strain", Range::greater_than(0));
  t.record_strain = r.require<double>("calibrate.test.record_strain", Range::greater_than(0));
  s.window.lower_fraction = r.require<double>("calibrate.analysis.window_lower_fraction", Range::open(0, 1));
  s.window.upper_fraction = r.require<double>("calibrate.analysis.window_upper_fraction", Range::open(0, 1));
  if (!(s.window.upper_fraction > s.window.lower_fraction))
    throw io::ParamError("calibrate.analysis: window_upper_fraction must exceed window_lower_fraction");
  s.window.min_points = static_cast<std::size_t>(
      r.require<std::int64_t>("calibrate.analysis.min_window_points", Range::at_least(3)));
  // The fit needs its points before the peak: the test must record several times as many.
  if (const double records = t.max_strain / t.record_strain; records < 4.0 * static_cast<double>(s.window.min_points)) {
    std::ostringstream msg;
    msg << "a test to gauge strain " << t.max_strain << " records " << records << " points (calibrate.test.record_strain "
        << t.record_strain << "), too few for a fit over calibrate.analysis.min_window_points = " << s.window.min_points
        << " before the peak (4 times as many needed)";
    r.refuse("calibrate.test.max_strain", msg.str());
  }
  return s;
}

void read_calibration_targets(io::ParamReader& r, scenes::CalibrationTargets& g) {
  g.youngs_modulus_Pa = r.require<double>("calibrate.targets.youngs_modulus_Pa", Range::closed(1e6, 1e13));  // a solid's
  g.youngs_modulus_tol_Pa = r.require<double>("calibrate.targets.youngs_modulus_tol_Pa", Range::greater_than(0));
  g.strength_Pa = r.require<double>("calibrate.targets.strength_Pa", Range::greater_than(0));
  g.strength_tol_Pa = r.require<double>("calibrate.targets.strength_tol_Pa", Range::greater_than(0));
  g.poisson_ratio = r.require<double>("calibrate.targets.poisson_ratio", Range::open(-1, 0.5));
  g.poisson_ratio_tol = r.require<double>("calibrate.targets.poisson_ratio_tol", Range::greater_than(0));
  g.failure_strain = r.require<double>("calibrate.targets.failure_strain", Range::greater_than(0));
  g.failure_strain_tol = r.require<double>("calibrate.targets.failure_strain_tol", Range::greater_than(0));
}

namespace {
/// A number recorded in an artifact's canonical params_toml ("key = value" lines).
double recorded_number(const io::ArtifactReader& in, const std::string& key) {
  std::istringstream text(in.provenance().params_toml);
  std::string line;
  const std::string prefix = key + " = ";
  while (std::getline(text, line))
    if (line.rfind(prefix, 0) == 0) return std::stod(line.substr(prefix.size()));
  throw io::ArtifactError(in.path().string() + ": provenance records no '" + key + "'");
}

void check_drawn_with(const io::ArtifactReader& in, const io::ParamReader& r, const std::string& key, double expected) {
  const double recorded = recorded_number(in, key);
  if (std::abs(recorded - expected) > 1e-12 * std::abs(expected)) {
    std::ostringstream msg;
    msg << "the bar " << in.path().string() << " has its thresholds drawn with " << key << " = " << recorded
        << "; rebuild the specimen or restore the value";
    r.refuse(key, msg.str());
  }
}
}  // namespace

io::ArtifactReader open_tensile_bar(const std::filesystem::path& path, const Material& m, const io::ParamReader& r) {
  io::ArtifactReader in(path, kSpecimenSchema, kSpecimenVersion);
  if (in.string_attribute("/", "shape") != "bar")
    throw io::ArtifactError(in.path().string() + ": the tensile test needs the bar specimen, not '" +
                            in.string_attribute("/", "shape") + "'");
  check_drawn_with(in, r, "beams.thresholds.strain_scale", m.strain_threshold.scale);
  check_drawn_with(in, r, "beams.thresholds.rotation_scale_deg", m.rotation_threshold_rad.scale * 180.0 / std::numbers::pi);
  check_drawn_with(in, r, "beams.thresholds.weibull_shape", m.strain_threshold.shape);
  return in;
}

void check_tensile_bar(const BondedSpecimen& bar, const Material& m, const scenes::TensileConfig& test,
                       const io::ParamReader& r, const std::string& bar_path) {
  check_specimen_matches(bar.particles, m, r, bar_path);
  double z_lo = HUGE_VAL, z_hi = -HUGE_VAL;
  for (const Vec3& x : bar.particles.position_m) z_lo = std::min(z_lo, x.z()), z_hi = std::max(z_hi, x.z());
  if (!(3.0 * test.layer_thickness_m < z_hi - z_lo)) {
    std::ostringstream msg;
    msg << "clamp layers of " << test.layer_thickness_m << " m leave no gauge between them on the bar " << bar_path
        << " (its centres span " << z_hi - z_lo << " m along z; each layer must be below a third of it)";
    r.refuse("calibrate.test.layer_thickness_m", msg.str());
  }
  double length = 0.0;
  for (double L : bar.beams.rest_length_m) length += L;
  if (bar.beams.size() == 0) return;
  length /= static_cast<double>(bar.beams.size());
  if (m.beam.section.diameter_m > kMaxBeamAspect * length) {
    std::ostringstream msg;
    msg << "a beam diameter of " << m.beam.section.diameter_m << " m is more than " << kMaxBeamAspect
        << " times the mean beam length of " << bar_path << " (" << length << " m): no beam";
    r.refuse("beams.elastic.diameter_m", msg.str());
  }
}

void refuse_too_long(const scenes::TensileTooLong& e, const io::ParamReader& r, const scenes::TensileConfig& test) {
  const char* key = test.mass_scale < 1e-2   ? "calibrate.test.mass_scale"
                    : test.dt_fraction < 1e-2 ? "calibrate.test.dt_fraction"
                                              : "calibrate.test.max_strain";
  r.refuse(key, e.what());
}

CalibrateStageConfig read_calibrate_config(io::ParamReader& r) {
  CalibrateStageConfig out;
  out.material = read_material(r);
  scenes::CalibrationConfig& cfg = out.calibration;
  cfg.strain_rates_1_s = r.require<std::vector<double>>("calibrate.loop.strain_rates_1_s", Range::greater_than(0));
  if (cfg.strain_rates_1_s.size() < 2)
    throw io::ParamError("calibrate.loop.strain_rates_1_s: expected at least two rates (the quasi-static check)");
  const TensileSettings settings = read_tensile_settings(r);
  cfg.test = settings.test;
  cfg.window = settings.window;
  cfg.test.contacts_between_bonded = out.material.contacts_between_bonded;
  scenes::CalibrationTargets& g = cfg.targets;
  read_calibration_targets(r, g);
  g.fit_poisson_ratio = r.choice<bool>("calibrate.loop.poisson_knob", {{"beam_diameter", true}, {"none", false}});
  if (g.fit_poisson_ratio && !(scenes::lattice_stiffness_ratio(g.poisson_ratio) > 0.0))
    throw io::ParamError("calibrate.targets.poisson_ratio: " + std::to_string(g.poisson_ratio) +
                         " >= 1/4 needs a lattice without shear stiffness: the beam diameter "
                         "(calibrate.loop.poisson_knob) cannot reach it");
  cfg.max_iterations = static_cast<int>(r.require<std::int64_t>("calibrate.loop.max_iterations", Range::at_least(1)));
  cfg.quasi_static_tolerance = r.require<double>("calibrate.loop.quasi_static_tolerance", Range::greater_than(0));
  r.finish();
  return out;
}

SurveyStageConfig read_survey_config(io::ParamReader& r) {
  SurveyStageConfig out;
  out.material = read_material(r);
  out.settings = read_tensile_settings(r);
  read_calibration_targets(r, out.targets);
  out.strain_rates_1_s = r.require<std::vector<double>>("calibrate.survey.strain_rates_1_s", Range::greater_than(0));
  if (out.strain_rates_1_s.empty()) throw io::ParamError("calibrate.survey.strain_rates_1_s: expected at least one rate");
  r.finish();
  return out;
}

}  // namespace fragsim::stagelib
