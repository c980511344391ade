#include "fragsim/engine/timestep.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

namespace fragsim {

namespace {
struct BeamModes {
  double axial, torsion, bending;
};

/// Largest mass-normalised eigenvalues (omega^2) of one beam's modes.
BeamModes beam_modes(const BeamLaw& law, double L, double m_i, double m_j, double I_i, double I_j) {
  const BeamConstants c = law.constants();
  const double EA = c.EA_N, GJ = c.GJ_N_m2, EI = c.EI_N_m2;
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
  double contact_damping = 0.0;  // per contact, 1/s
  if (p.size() > 0 && (model.contacts || model.plate)) {
    const double r_max = *std::max_element(p.radius_m.begin(), p.radius_m.end());
    const double m_min = *std::min_element(p.mass_kg.begin(), p.mass_kg.end());
    const double tangent = 1.5 * std::sqrt(contact_overlap_ref_m);
    double lambda = 0.0;
    // Dashpot rates on the relative velocity, gamma c / m_eff (contact.hpp): gamma for the
    // viscous law, gamma sqrt(k_H sqrt(xi) / m_eff) for Tsuji's (zero without an overlap).
    const auto rate = [&](const HertzContactLaw& law, double gamma, double k_hertz, double mass_eff) {
      if (law.damping_law == DampingLaw::viscous) return gamma;
      return gamma * std::sqrt(k_hertz * std::sqrt(contact_overlap_ref_m) / mass_eff);
    };
    double normal = 0.0, tangential = 0.0;
    if (model.contacts) {
      const HertzContactLaw& law = *model.contacts;
      const double k = law.hertz_stiffness(0.5 * r_max);
      lambda = std::max(lambda, tangent * k * 2.0 / m_min);
      normal = rate(law, law.damping_normal, k, 0.5 * m_min);
      if (law.friction_coefficient > 0.0) tangential = 3.5 * rate(law, law.damping_tangential, k, 0.5 * m_min);
    }
    if (model.plate) {
      const HertzContactLaw& law = model.plate->law;
      const double k = law.hertz_stiffness(r_max);
      lambda = std::max(lambda, tangent * k / m_min);
      normal = std::max(normal, rate(law, law.damping_normal, k, m_min));
    }
    contact_damping = std::max(normal, tangential);
    if (contact_damping > 0.0)
      out.damping_source = tangential > normal ? DampingSource::tangential_contact : DampingSource::normal_contact;
    if (contact_overlap_ref_m > 0.0) {
      out.omega_contact_rad_s = std::sqrt(lambda);
      for (double& s : per_sphere) s += contacts_per_sphere * lambda;
    }
  }
  out.damping_rate_1_s = contacts_per_sphere * contact_damping + model.drag_rate_1_s;
  if (model.drag_rate_1_s > contacts_per_sphere * contact_damping) out.damping_source = DampingSource::drag;
  double worst_sum = 0.0;
  for (double s : per_sphere) worst_sum = std::max(worst_sum, s);
  out.omega_max_rad_s = std::sqrt(worst_sum);
  return out;
}

const char* to_string(DampingSource s) {
  switch (s) {
    case DampingSource::normal_contact: return "normal contact damping";
    case DampingSource::tangential_contact: return "tangential contact damping";
    case DampingSource::drag: return "drag";
    case DampingSource::none: break;
  }
  return "no damping";
}

double critical_step_s(IntegratorKind integrator, const FrequencyBound& bound) {
  const double S = stability_limit_omega_dt(integrator);
  const double c = bound.damping_rate_1_s, w = bound.omega_max_rad_s;
  if (w <= 0.0) return c > 0.0 ? S / c : std::numeric_limits<double>::infinity();
  const double zeta = c / (2.0 * w);
  // sqrt(1 + z^2) - z = 1 / (sqrt(1 + z^2) + z): no cancellation at large zeta.
  return S / w / (std::sqrt(1.0 + zeta * zeta) + zeta);
}

double fraction_of_critical_step(double fraction, IntegratorKind integrator, const FrequencyBound& bound) {
  return fraction * stability_limit_omega_dt(integrator) / bound.omega_max_rad_s;
}

TimeStepCheck check_time_step(double dt_s, IntegratorKind integrator, const FrequencyBound& bound) {
  TimeStepCheck c{dt_s, 0.0, bound};
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) {
    std::ostringstream msg;
    msg << "time step dt = " << dt_s << " s must be a positive finite number";
    throw UnstableTimeStep(msg.str(), bound);
  }
  c.dt_critical_s = critical_step_s(integrator, bound);
  if (dt_s > c.dt_critical_s) {
    std::ostringstream msg;
    msg << "unstable time step: dt = " << dt_s << " s exceeds the critical step "
        << c.dt_critical_s << " s of " << to_string(integrator) << " (omega_max = "
        << bound.omega_max_rad_s << " rad/s, stability limit omega*dt = "
        << stability_limit_omega_dt(integrator) << "; stiffest mode: "
        << (bound.omega_contact_rad_s > bound.omega_beam_rad_s ? "contact"
            : bound.beam_mode.empty()                          ? "none"
                                                               : "beam " + bound.beam_mode);
    if (bound.damping_rate_1_s > 0.0)
      msg << "; damping rate " << bound.damping_rate_1_s << " 1/s from the " << to_string(bound.damping_source)
          << ", damping ratio " << bound.damping_ratio();
    msg << ")";
    throw UnstableTimeStep(msg.str(), bound);
  }
  return c;
}

}  // namespace fragsim
