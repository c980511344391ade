#include "fragsim/engine/timestep.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

namespace fragsim {

namespace {
struct BeamModes {
  double axial, torsion, bending;
};

/// Largest mass-normalised eigenvalues (omega^2) of one beam's modes.
BeamModes beam_modes(const BeamLaw& law, double L, double m_i, double m_j, double I_i, double I_j) {
  const double EA = law.youngs_modulus_Pa * law.section.area_m2();
  const double GJ = law.shear_modulus_Pa * law.section.polar_moment_m4();
  const double EI = law.youngs_modulus_Pa * law.section.second_moment_m4();
  BeamModes m{};
  m.axial = EA / L * (1.0 / m_i + 1.0 / m_j);
  m.torsion = GJ / L * (1.0 / I_i + 1.0 / I_j);
  // Bending in one plane on (v_i, th_i, v_j, th_j): U = (EI/L) Θ^T C Θ, Θ = T u.
  Eigen::Matrix2d C;
  C << law.bending_c_self(), 0.5 * law.bending_c_cross(), 0.5 * law.bending_c_cross(),
      law.bending_c_self();
  Eigen::Matrix<double, 2, 4> T;
  T << 1.0 / L, 1.0, -1.0 / L, 0.0, 1.0 / L, 0.0, -1.0 / L, 1.0;
  Eigen::Matrix4d K = (2.0 * EI / L) * T.transpose() * C * T;
  const Eigen::Vector4d inv_sqrt_mass(1.0 / std::sqrt(m_i), 1.0 / std::sqrt(I_i),
                                      1.0 / std::sqrt(m_j), 1.0 / std::sqrt(I_j));
  K = inv_sqrt_mass.asDiagonal() * K * inv_sqrt_mass.asDiagonal();
  m.bending = Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(K, Eigen::EigenvaluesOnly)
                  .eigenvalues()
                  .maxCoeff();
  return m;
}
}  // namespace

FrequencyBound estimate_max_frequency(const ParticleStore& p, const BeamStore& b,
                                      const ForceModel& model, double contact_overlap_ref_m,
                                      int contacts_per_sphere) {
  FrequencyBound out;
  std::vector<double> per_sphere(p.size(), 0.0);
  if (model.beams) {
    double worst = 0.0;
    for (std::size_t k = 0; k < b.size(); ++k) {
      if (!b.intact[k]) continue;
      const auto i = b.end_i[k], j = b.end_j[k];
      const BeamModes m = beam_modes(*model.beams, b.rest_length_m[k], p.mass_kg[i], p.mass_kg[j],
                                     p.inertia_kg_m2[i], p.inertia_kg_m2[j]);
      const double lambda = std::max({m.axial, m.torsion, m.bending});
      per_sphere[i] += lambda;
      per_sphere[j] += lambda;
      if (lambda > worst) {
        worst = lambda;
        out.beam_mode = lambda == m.bending ? "bending/shear" : lambda == m.torsion ? "torsion" : "axial";
      }
    }
    out.omega_beam_rad_s = std::sqrt(worst);
  }
  if (contact_overlap_ref_m > 0.0 && p.size() > 0) {
    const double r_max = *std::max_element(p.radius_m.begin(), p.radius_m.end());
    const double m_min = *std::min_element(p.mass_kg.begin(), p.mass_kg.end());
    const double tangent = 1.5 * std::sqrt(contact_overlap_ref_m);
    double lambda = 0.0;
    if (model.contacts)
      lambda = std::max(lambda, tangent * model.contacts->hertz_stiffness(0.5 * r_max) * 2.0 / m_min);
    if (model.plate)
      lambda = std::max(lambda, tangent * model.plate->law.hertz_stiffness(r_max) / m_min);
    out.omega_contact_rad_s = std::sqrt(lambda);
    for (double& s : per_sphere) s += contacts_per_sphere * lambda;
  }
  double worst_sum = 0.0;
  for (double s : per_sphere) worst_sum = std::max(worst_sum, s);
  out.omega_max_rad_s = std::sqrt(worst_sum);
  return out;
}

double fraction_of_critical_step(double fraction, IntegratorKind integrator, const FrequencyBound& bound) {
  return fraction * stability_limit_omega_dt(integrator) / bound.omega_max_rad_s;
}

TimeStepCheck check_time_step(double dt_s, IntegratorKind integrator, const FrequencyBound& bound) {
  TimeStepCheck c{dt_s, 0.0, bound};
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) {
    std::ostringstream msg;
    msg << "time step dt = " << dt_s << " s must be a positive finite number";
    throw UnstableTimeStep(msg.str());
  }
  c.dt_critical_s = bound.omega_max_rad_s > 0.0
                        ? stability_limit_omega_dt(integrator) / bound.omega_max_rad_s
                        : std::numeric_limits<double>::infinity();
  if (dt_s > c.dt_critical_s) {
    std::ostringstream msg;
    msg << "unstable time step: dt = " << dt_s << " s exceeds the critical step "
        << c.dt_critical_s << " s of " << to_string(integrator) << " (omega_max = "
        << bound.omega_max_rad_s << " rad/s, stability limit omega*dt = "
        << stability_limit_omega_dt(integrator) << "; stiffest beam mode: "
        << (bound.beam_mode.empty() ? "none" : bound.beam_mode) << ")";
    throw UnstableTimeStep(msg.str());
  }
  return c;
}

}  // namespace fragsim
