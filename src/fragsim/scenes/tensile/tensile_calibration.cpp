// The calibration loop of the beam parameters against the study's macroscopic targets (SPEC §3):
// the threshold rescaling, the update rule, the iterations and the quasi-static rate check.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "fragsim/scenes/tensile/tensile.hpp"

namespace fragsim::scenes {

BondedSpecimen with_thresholds(const BondedSpecimen& bar, const MicroParams& drawn, const MicroParams& micro) {
  if (drawn.weibull_shape != micro.weibull_shape)
    throw std::invalid_argument("with_thresholds: the Weibull shape k differs from the one the bar was drawn with");
  BondedSpecimen out = bar;
  const double fe = micro.strain_threshold_scale / drawn.strain_threshold_scale;
  const double ft = micro.rotation_threshold_scale_rad / drawn.rotation_threshold_scale_rad;
  for (double& x : out.beams.strain_threshold) x *= fe;
  for (double& x : out.beams.rotation_threshold_rad) x *= ft;
  return out;
}

double lattice_stiffness_ratio(double poisson_ratio) { return (1.0 - 4.0 * poisson_ratio) / (1.0 + poisson_ratio); }

MicroParams update_micro(const MicroParams& micro, const TensileResult& m, const CalibrationTargets& t) {
  if (!(m.youngs_modulus_Pa > 0.0) || !(m.strength_Pa > 0.0))
    throw std::runtime_error("calibration: measured E or strength is not positive");
  MicroParams next = micro;
  double predicted_E = m.youngs_modulus_Pa;
  if (t.fit_poisson_ratio) {
    const double alpha_target = lattice_stiffness_ratio(t.poisson_ratio);
    if (!(alpha_target > 0.0))
      throw std::runtime_error("calibration: nu = " + std::to_string(t.poisson_ratio) +
                               " needs a lattice without shear stiffness (nu >= 1/4): no beam diameter reaches it");
    const double alpha = std::max(lattice_stiffness_ratio(m.poisson_ratio), 1e-3);
    const double step = std::clamp(std::sqrt(alpha_target / alpha), 0.5, 2.0);
    const double alpha_next = alpha * step * step;
    next.beam.section.diameter_m *= step;
    const auto shape = [](double a) { return (2.0 + 3.0 * a) / (4.0 + a); };
    predicted_E *= step * step * shape(alpha_next) / shape(alpha);  // k_axial ~ d^2
  }
  const double f_e = t.youngs_modulus_Pa / predicted_E;
  next.beam.youngs_modulus_Pa *= f_e;
  next.beam.shear_modulus_Pa *= f_e;
  const double predicted = m.strength_Pa * t.youngs_modulus_Pa / m.youngs_modulus_Pa;  // strength ~ E
  const double f_s = t.strength_Pa / predicted;
  next.strain_threshold_scale *= f_s;
  next.rotation_threshold_scale_rad *= f_s;
  return next;
}

namespace {
std::string iteration_table(const std::vector<CalibrationIteration>& its) {
  std::ostringstream o;
  o << "  it  E_b[GPa]  d[mm]    eps0      theta0[deg]  E[GPa]   nu      strength[MPa]  eps_f    failed\n";
  char line[200];
  for (std::size_t k = 0; k < its.size(); ++k) {
    const auto& i = its[k];
    std::snprintf(line, sizeof line, "  %2zu  %8.4f  %7.5f  %.6f  %11.5f  %7.4f  %6.3f  %13.3f  %.5f  %d\n", k,
                  i.micro.beam.youngs_modulus_Pa * 1e-9, i.micro.beam.section.diameter_m * 1e3,
                  i.micro.strain_threshold_scale,
                  i.micro.rotation_threshold_scale_rad * 180.0 / std::numbers::pi, i.result.youngs_modulus_Pa * 1e-9,
                  i.result.poisson_ratio, i.result.strength_Pa * 1e-6, i.result.failure_strain,
                  static_cast<int>(i.result.failed));
    o << line;
  }
  return o.str();
}

TensileProgress labelled(const TensileProgress& progress, const std::string& label) {
  if (!progress) return {};
  return [=](std::string_view phase, std::int64_t done, std::int64_t total) {
    progress(std::string(phase) + " " + label, done, total);
  };
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

CalibrationResult calibrate(const BondedSpecimen& bar, const MicroParams& start, const HertzContactLaw& contacts,
                            const CalibrationConfig& cfg, const TensileProgress& progress,
                            const std::function<void(const CalibrationIteration&)>& on_iteration) {
  if (cfg.strain_rates_1_s.size() < 2)
    throw std::invalid_argument("calibration: need at least two strain rates (the quasi-static check)");
  if (cfg.max_iterations < 1) throw std::invalid_argument("calibration: max_iterations must be >= 1");
  const CalibrationTargets& t = cfg.targets;
  CalibrationResult out;
  MicroParams micro = start;
  bool converged = false;
  TensileCurve last_curve;
  for (int it = 0; it < cfg.max_iterations; ++it) {
    TensileConfig test = cfg.test;
    test.strain_rate_1_s = cfg.strain_rates_1_s[0];
    const auto t0 = std::chrono::steady_clock::now();
    TensileCurve curve = run_tensile(with_thresholds(bar, start, micro), micro.beam, contacts, test,
                                     labelled(progress, "iteration " + std::to_string(it + 1)));
    CalibrationIteration rec;
    rec.wall_s = seconds_since(t0);
    rec.micro = micro;
    rec.result = analyse_tensile(curve, cfg.window);
    rec.dt_s = curve.dt_s;
    rec.steps = curve.steps;
    rec.within_targets = rec.result.failed &&
                         std::abs(rec.result.youngs_modulus_Pa - t.youngs_modulus_Pa) <= t.youngs_modulus_tol_Pa &&
                         std::abs(rec.result.strength_Pa - t.strength_Pa) <= t.strength_tol_Pa &&
                         (!t.fit_poisson_ratio || std::abs(rec.result.poisson_ratio - t.poisson_ratio) <= t.poisson_ratio_tol);
    out.iterations.push_back(rec);
    if (on_iteration) on_iteration(rec);
    if (!rec.result.failed) {
      std::ostringstream msg;
      msg << "calibration: the bar did not fail by max_strain = " << test.max_strain
          << " (stress never fell below the stop fraction after its peak); raise max_strain\n"
          << iteration_table(out.iterations);
      throw CalibrationNotConverged(msg.str());
    }
    if (rec.within_targets) {
      converged = true;
      last_curve = std::move(curve);
      break;
    }
    micro = update_micro(micro, rec.result, t);
  }
  if (!converged) {
    std::ostringstream msg;
    // Name each missed target with the closest value any iteration reached.
    const auto closest = [&](auto value, double target) {
      double best = value(out.iterations.front().result);
      for (const auto& it : out.iterations)
        if (std::abs(value(it.result) - target) < std::abs(best - target)) best = value(it.result);
      return best;
    };
    const auto& last = out.iterations.back().result;
    msg << "calibration did not converge in " << cfg.max_iterations << " iterations; missed:";
    if (std::abs(last.youngs_modulus_Pa - t.youngs_modulus_Pa) > t.youngs_modulus_tol_Pa)
      msg << " E = " << t.youngs_modulus_Pa * 1e-9 << " +- " << t.youngs_modulus_tol_Pa * 1e-9 << " GPa (closest "
          << closest([](const TensileResult& r) { return r.youngs_modulus_Pa; }, t.youngs_modulus_Pa) * 1e-9 << ");";
    if (std::abs(last.strength_Pa - t.strength_Pa) > t.strength_tol_Pa)
      msg << " strength = " << t.strength_Pa * 1e-6 << " +- " << t.strength_tol_Pa * 1e-6 << " MPa (closest "
          << closest([](const TensileResult& r) { return r.strength_Pa; }, t.strength_Pa) * 1e-6 << ");";
    if (t.fit_poisson_ratio && std::abs(last.poisson_ratio - t.poisson_ratio) > t.poisson_ratio_tol)
      msg << " nu = " << t.poisson_ratio << " +- " << t.poisson_ratio_tol << " (closest "
          << closest([](const TensileResult& r) { return r.poisson_ratio; }, t.poisson_ratio) << ");";
    msg << "\n" << iteration_table(out.iterations);
    throw CalibrationNotConverged(msg.str());
  }
  out.calibrated = micro;
  const CalibrationIteration& final_it = out.iterations.back();
  out.rates.push_back({cfg.strain_rates_1_s[0], std::move(last_curve), final_it.result, final_it.wall_s});
  const BondedSpecimen calibrated_bar = with_thresholds(bar, start, micro);
  for (std::size_t k = 1; k < cfg.strain_rates_1_s.size(); ++k) {
    TensileConfig test = cfg.test;
    test.strain_rate_1_s = cfg.strain_rates_1_s[k];
    const auto t0 = std::chrono::steady_clock::now();
    TensileCurve curve = run_tensile(calibrated_bar, micro.beam, contacts, test,
                                     labelled(progress, "rate check " + std::to_string(k)));
    const double wall = seconds_since(t0);
    const TensileResult r = analyse_tensile(curve, cfg.window);
    const double de = r.youngs_modulus_Pa / final_it.result.youngs_modulus_Pa - 1.0;
    const double ds = r.strength_Pa / final_it.result.strength_Pa - 1.0;
    if (std::abs(de) > std::abs(out.rate_rel_change_youngs_modulus)) out.rate_rel_change_youngs_modulus = de;
    if (std::abs(ds) > std::abs(out.rate_rel_change_strength)) out.rate_rel_change_strength = ds;
    out.rates.push_back({test.strain_rate_1_s, std::move(curve), r, wall});
  }
  out.quasi_static = std::abs(out.rate_rel_change_youngs_modulus) <= cfg.quasi_static_tolerance &&
                     std::abs(out.rate_rel_change_strength) <= cfg.quasi_static_tolerance;
  return out;
}

}  // namespace fragsim::scenes
