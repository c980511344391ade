// The tensile test's run (SPEC §4 "Tensile test"): driven end layers, beams with breaking and
// Hertz contacts, stress, gauge strain and the extensometer's local strains per record.
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "fragsim/scenes/tensile/tensile.hpp"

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

}  // namespace fragsim::scenes
