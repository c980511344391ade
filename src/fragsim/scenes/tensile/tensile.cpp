#include "fragsim/scenes/tensile/tensile.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

namespace fragsim::scenes {

namespace {

/// Least-squares affine fit u = G x0 + b over a fixed set of spheres: the 4x4 normal matrix of
/// [1, x0 - c] is factorised once; each record solves it for the three displacement components.
class AffineFit {
 public:
  AffineFit(const ParticleStore& p, std::vector<std::size_t> set) : set_(std::move(set)) {
    centre_.setZero();
    for (std::size_t i : set_) centre_ += p.position_m[i];
    centre_ /= static_cast<double>(set_.size());
    Eigen::Matrix4d normal = Eigen::Matrix4d::Zero();
    x0_.reserve(set_.size());
    for (std::size_t i : set_) {
      Eigen::Vector4d row(1.0, 0.0, 0.0, 0.0);
      row.tail<3>() = p.position_m[i] - centre_;
      normal += row * row.transpose();
      x0_.push_back(p.position_m[i]);
    }
    solver_.compute(normal);
    if (solver_.info() != Eigen::Success || set_.size() < 4)
      throw std::invalid_argument("tensile: the middle third holds too few spheres for the strain fit");
  }

  /// Diagonal of the displacement gradient G (eps_xx, eps_yy, eps_zz).
  [[nodiscard]] Vec3 diagonal(const ParticleStore& p) const {
    Eigen::Matrix<double, 4, 3> rhs = Eigen::Matrix<double, 4, 3>::Zero();
    for (std::size_t k = 0; k < set_.size(); ++k) {
      Eigen::Vector4d row(1.0, 0.0, 0.0, 0.0);
      row.tail<3>() = x0_[k] - centre_;
      const Vec3 u = p.position_m[set_[k]] - x0_[k];
      rhs += row * u.transpose();
    }
    const Eigen::Matrix<double, 4, 3> coef = solver_.solve(rhs);  // row 1+a, column c: du_c/dx_a
    return {coef(1, 0), coef(2, 1), coef(3, 2)};
  }

 private:
  std::vector<std::size_t> set_;
  std::vector<Vec3> x0_;
  Vec3 centre_;
  Eigen::LDLT<Eigen::Matrix4d> solver_;
};

double critical_step(const ParticleStore& p, const BeamStore& b, const ForceModel& model, IntegratorKind k) {
  return fraction_of_critical_step(1.0, k, estimate_max_frequency(p, b, model, 0.0, 1));
}

}  // namespace

TensileCurve run_tensile(const BondedSpecimen& bar, const BeamLaw& beams, const HertzContactLaw& contacts,
                         const TensileConfig& cfg, const TensileProgress& progress) {
  if (!(cfg.cross_section_m2 > 0.0)) throw std::invalid_argument("tensile: cross_section_m2 must be > 0");
  if (!(cfg.strain_rate_1_s > 0.0)) throw std::invalid_argument("tensile: strain_rate_1_s must be > 0");
  if (!(cfg.mass_scale > 0.0)) throw std::invalid_argument("tensile: mass_scale must be > 0");
  ParticleStore p = bar.particles;
  const std::size_t n = p.size();
  if (n == 0) throw std::invalid_argument("tensile: empty bar");
  for (std::size_t i = 0; i < n; ++i) {
    p.mass_kg[i] *= cfg.mass_scale;
    p.inertia_kg_m2[i] *= cfg.mass_scale;
    p.velocity_m_s[i].setZero();
    p.angular_velocity_rad_s[i].setZero();
  }
  double z_min = HUGE_VAL, z_max = -HUGE_VAL;
  for (const Vec3& x : p.position_m) {
    z_min = std::min(z_min, x.z());
    z_max = std::max(z_max, x.z());
  }
  std::vector<std::size_t> top, bottom;
  double top_inner = HUGE_VAL, bottom_inner = -HUGE_VAL;
  for (std::size_t i = 0; i < n; ++i) {
    const double z = p.position_m[i].z();
    if (z >= z_max - cfg.layer_thickness_m) {
      top.push_back(i);
      top_inner = std::min(top_inner, z);
    } else if (z <= z_min + cfg.layer_thickness_m) {
      bottom.push_back(i);
      bottom_inner = std::max(bottom_inner, z);
    }
  }
  if (top.empty() || bottom.empty() || !(top_inner > bottom_inner))
    throw std::invalid_argument("tensile: layer_thickness leaves no top/bottom layer or no gauge between them");
  const double L0 = top_inner - bottom_inner;
  const double z_mid = 0.5 * (top_inner + bottom_inner);
  const double v_end = 0.5 * cfg.strain_rate_1_s * L0;

  std::vector<std::size_t> middle;
  for (std::size_t i = 0; i < n; ++i) {
    p.mobility[i] = Mobility::free;
    if (cfg.affine_start) p.velocity_m_s[i].z() = cfg.strain_rate_1_s * (p.position_m[i].z() - z_mid);
    if (std::abs(p.position_m[i].z() - z_mid) <= L0 / 6.0) middle.push_back(i);
  }
  for (std::size_t i : top) {
    p.mobility[i] = Mobility::driven;
    p.velocity_m_s[i] = Vec3(0.0, 0.0, v_end);
  }
  for (std::size_t i : bottom) {
    p.mobility[i] = Mobility::driven;
    p.velocity_m_s[i] = Vec3(0.0, 0.0, -v_end);
  }
  const AffineFit extensometer(p, middle);

  ForceModel model;
  model.beams = beams;
  model.breaking = true;  // (P5)
  model.contacts = contacts;  // (P1) between unbonded spheres (after cracking)
  model.contacts_between_bonded = cfg.contacts_between_bonded;

  TensileCurve c;
  c.gauge_length_m = L0;
  c.cross_section_m2 = cfg.cross_section_m2;
  c.n_top = top.size();
  c.n_bottom = bottom.size();
  c.n_middle = middle.size();
  c.dt_critical_s = critical_step(p, bar.beams, model, cfg.integrator);
  c.dt_s = cfg.dt_fraction * c.dt_critical_s;
  const double steps_needed = std::ceil(cfg.max_strain / (cfg.strain_rate_1_s * c.dt_s));
  if (!(steps_needed <= kMaxRunSteps)) {
    std::ostringstream msg;
    msg << "the test to gauge strain " << cfg.max_strain << " at " << cfg.strain_rate_1_s << " 1/s would take "
        << steps_needed << " steps of dt = " << c.dt_s << " s (" << cfg.dt_fraction << " of the critical step, mass scale "
        << cfg.mass_scale << "), more than the " << kMaxRunSteps << " any scene of the study needs";
    throw TensileTooLong(msg.str());
  }
  c.record_steps = std::max<std::int64_t>(1, std::llround(cfg.record_strain / (cfg.strain_rate_1_s * c.dt_s)));
  const auto max_steps = static_cast<std::int64_t>(steps_needed);

  SimulationConfig sc;
  sc.integrator = cfg.integrator;
  sc.dt_s = c.dt_s;
  Simulation sim(std::move(p), bar.beams, model, sc);
  sim.evaluate_forces();

  double peak = -HUGE_VAL, peak_strain = 0.0;
  auto record = [&]() {
    const ParticleStore& q = sim.particles();
    double f_top = 0.0, f_bottom = 0.0, top_z = HUGE_VAL, bottom_z = -HUGE_VAL;
    for (std::size_t i : top) {
      f_top += q.force_N[i].z();
      top_z = std::min(top_z, q.position_m[i].z());
    }
    for (std::size_t i : bottom) {
      f_bottom += q.force_N[i].z();
      bottom_z = std::max(bottom_z, q.position_m[i].z());
    }
    const double strain = (top_z - bottom_z - L0) / L0;
    const double stress = -f_top / cfg.cross_section_m2;
    const Vec3 local = extensometer.diagonal(q);
    c.time_s.push_back(sim.time_s());
    c.strain.push_back(strain);
    c.stress_Pa.push_back(stress);
    c.stress_bottom_Pa.push_back(f_bottom / cfg.cross_section_m2);
    c.strain_xx.push_back(local.x());
    c.strain_yy.push_back(local.y());
    c.strain_zz.push_back(local.z());
    c.broken_beams.push_back(static_cast<std::int64_t>(sim.break_events().size()));
    if (stress > peak) {
      peak = stress;
      peak_strain = strain;
    }
    // Stop after the peak once the curve has fallen below the stop fraction with beams broken
    // (the fall of the start transient breaks nothing).
    return !sim.break_events().empty() && strain > peak_strain && stress < cfg.stop_fraction * peak;
  };
  record();
  while (sim.step_index() < max_steps) {
    sim.step();
    if (sim.step_index() % c.record_steps != 0 && sim.step_index() != max_steps) continue;
    if (record()) {
      c.failed = true;
      break;
    }
    if (progress) progress("tensile", sim.step_index(), max_steps);
  }
  c.steps = sim.step_index();
  return c;
}

LinearFit fit_line(std::span<const double> x, std::span<const double> y, std::span<const std::uint8_t> use) {
  if (x.size() != y.size() || (!use.empty() && use.size() != x.size()))
    throw std::invalid_argument("fit_line: x, y and use differ in length");
  auto used = [&](std::size_t i) { return use.empty() || use[i] != 0; };
  LinearFit f;
  double sx = 0.0, sy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (used(i)) {
      sx += x[i];
      sy += y[i];
      ++f.n;
    }
  if (f.n < 3) throw std::runtime_error("fit_line: fewer than 3 points");
  const double mx = sx / f.n, my = sy / f.n;
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (used(i)) {
      sxx += (x[i] - mx) * (x[i] - mx);
      sxy += (x[i] - mx) * (y[i] - my);
    }
  if (!(sxx > 0.0)) throw std::runtime_error("fit_line: x is constant over the fitted points");
  f.slope = sxy / sxx;
  f.intercept = my - f.slope * mx;
  double ssr = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (used(i)) {
      const double r = y[i] - f.intercept - f.slope * x[i];
      ssr += r * r;
    }
  f.residual_rms = std::sqrt(ssr / static_cast<double>(f.n - 2));
  f.slope_se = f.residual_rms / std::sqrt(sxx);
  return f;
}

std::size_t peak_index(std::span<const double> y) {
  if (y.empty()) throw std::invalid_argument("peak_index: empty series");
  return static_cast<std::size_t>(std::max_element(y.begin(), y.end()) - y.begin());
}

TensileResult analyse_tensile(const TensileCurve& c, const TensileWindow& w) {
  TensileResult r;
  r.peak = peak_index(c.stress_Pa);
  r.strength_Pa = c.stress_Pa[r.peak];
  r.failure_strain = c.strain[r.peak];
  r.failed = c.failed;
  if (!(r.strength_Pa > 0.0)) throw std::runtime_error("tensile analysis: the stress never became positive");
  std::vector<std::uint8_t> use(c.size(), 0);
  for (std::size_t i = 0; i <= r.peak; ++i) {
    const double s = c.stress_Pa[i];
    use[i] = s >= w.lower_fraction * r.strength_Pa && s <= w.upper_fraction * r.strength_Pa;
    r.window_points += use[i];
  }
  if (r.window_points < w.min_points) {
    std::ostringstream msg;
    msg << "tensile analysis: only " << r.window_points << " records with stress in [" << w.lower_fraction << ", "
        << w.upper_fraction << "] x peak before the peak (need " << w.min_points << "); lower record_strain";
    throw std::runtime_error(msg.str());
  }
  const LinearFit e = fit_line(c.strain, c.stress_Pa, use);
  r.youngs_modulus_Pa = e.slope;
  r.youngs_modulus_se_Pa = e.slope_se;
  r.stress_intercept_Pa = e.intercept;
  r.strength_se_Pa = e.residual_rms;
  r.youngs_modulus_local_Pa = fit_line(c.strain_zz, c.stress_Pa, use).slope;
  const std::vector<double> lateral = c.strain_lateral();
  const LinearFit nu = fit_line(c.strain_zz, lateral, use);
  r.poisson_ratio = -nu.slope;
  r.poisson_ratio_se = nu.slope_se;
  r.lateral_intercept = nu.intercept;
  r.failure_strain_se = c.size() > 1 ? 0.5 * (c.strain[1] - c.strain[0]) : 0.0;
  r.in_window = std::move(use);
  return r;
}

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
