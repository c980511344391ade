// Schema pieces that more than one artifact declares (io/schema.hpp): the tensile test's micro
// parameters, its results and targets (calibration, survey), a mean with its standard error
// (tradeoff). Uses the tensile scene's types from its header only.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "fragsim/scenes/tensile/tensile.hpp"

namespace fragsim::stagelib {

/// The micro parameters of a tensile test as the artifacts record them (the law's names as text).
struct MicroRecord {
  double youngs_modulus_Pa = 0.0, shear_modulus_Pa = 0.0, diameter_m = 0.0;
  double strain_threshold_scale = 0.0, rotation_threshold_scale_rad = 0.0, weibull_shape = 0.0;
  std::string bending_variant, strain_term;
};
inline MicroRecord micro_record(const scenes::MicroParams& m) {
  return {m.beam.youngs_modulus_Pa, m.beam.shear_modulus_Pa, m.beam.section.diameter_m, m.strain_threshold_scale,
          m.rotation_threshold_scale_rad, m.weibull_shape, bending_variant_name(m.beam.variant),
          m.beam.compression_breaks ? "squared" : "stretching"};
}

/// The micro parameters as attributes of the current group; the beam's own (modulus, shear
/// modulus, diameter) named `<beam><name>` (`beam_` at an artifact's root, "" in a /beams group).
template <class V, class M>
void describe_micro(V& v, M& m, const std::string& beam) {
  v.attr(beam + "youngs_modulus_Pa", m.youngs_modulus_Pa, "`E_b`");
  v.attr(beam + "shear_modulus_Pa", m.shear_modulus_Pa, "`G_b`");
  v.attr(beam + "diameter_m", m.diameter_m, "`d`");
  v.attr("strain_threshold_scale", m.strain_threshold_scale, "`eps0` of (P6)");
  v.attr("rotation_threshold_scale_rad", m.rotation_threshold_scale_rad, "`theta0` of (P6)");
  v.attr("weibull_shape", m.weibull_shape, "`k` of (P6)");
  v.attr("bending_variant", m.bending_variant, "the beam law: `euler_bernoulli`, `printed` or `study_literal`");
  v.attr("strain_term", m.strain_term, "`squared` or `stretching`: the (P5) reading");
}

/// The analysis of one tensile curve (scenes::TensileResult) as attributes of the current group.
template <class V, class R>
void describe_tensile_result(V& v, R& r) {
  v.attr("youngs_modulus_Pa", r.youngs_modulus_Pa, "`E`: slope of stress against gauge strain over the window");
  v.attr("youngs_modulus_se_Pa", r.youngs_modulus_se_Pa, "its least-squares standard error");
  v.attr("stress_intercept_Pa", r.stress_intercept_Pa, "of that fit");
  v.attr("youngs_modulus_local_Pa", r.youngs_modulus_local_Pa, "slope of stress against `strain_zz`");
  v.attr("poisson_ratio", r.poisson_ratio, "`nu`: -slope of `strain_lateral` against `strain_zz`");
  v.attr("poisson_ratio_se", r.poisson_ratio_se, "");
  v.attr("lateral_intercept", r.lateral_intercept, "of that fit");
  v.attr("strength_Pa", r.strength_Pa, "peak stress");
  v.attr("strength_se_Pa", r.strength_se_Pa, "rms stress residual of the E fit");
  v.attr("failure_strain", r.failure_strain, "gauge strain at the peak");
  v.attr("failure_strain_se", r.failure_strain_se, "half the strain between records");
  v.attr("peak_index", r.peak, "record of the peak");
  v.attr("window_points", r.window_points, "records in the fit window");
  v.attr("failed", r.failed, "1 when the curve fell below the stop fraction after its peak");
}

/// The [calibrate.targets] a tensile test is scored against, as attributes of the current group.
template <class V, class T>
void describe_targets(V& v, T& t) {
  v.attr("youngs_modulus_Pa", t.youngs_modulus_Pa, "`E` target");
  v.attr("youngs_modulus_tol_Pa", t.youngs_modulus_tol_Pa, "its tolerance");
  v.attr("strength_Pa", t.strength_Pa, "strength target");
  v.attr("strength_tol_Pa", t.strength_tol_Pa, "its tolerance");
  v.attr("poisson_ratio", t.poisson_ratio, "`nu` target");
  v.attr("poisson_ratio_tol", t.poisson_ratio_tol, "its tolerance");
  v.attr("failure_strain", t.failure_strain, "failure strain target (reported against, not fitted)");
  v.attr("failure_strain_tol", t.failure_strain_tol, "its tolerance");
}

/// Two columns `<name>_mean` and `<name>_se` of the current group, from `project(item)` (a
/// {mean, se} pair), one row per item.
template <class S, class V, class Items, class Project>
void describe_mean_se(V& v, const std::string& name, std::string_view units, Items& items, Project project,
                      std::string_view dim, std::string_view doc) {
  v.template column<S>(name + "_mean", units, items, [&](auto& x) -> auto& { return project(x).mean; }, dim, doc);
  v.template column<S>(name + "_se", units, items, [&](auto& x) -> auto& { return project(x).se; }, dim,
                       "its standard error");
}

}  // namespace fragsim::stagelib
