#include "fragsim/specimen/bonding.hpp"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <numbers>

#include "fragsim/engine/simulation.hpp"

namespace fragsim::specimen {

namespace {
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_3<std::int32_t, Kernel>;
using Tds = CGAL::Triangulation_data_structure_3<VertexBase>;
using Delaunay = CGAL::Delaunay_triangulation_3<Kernel, Tds>;

double verlet_dt(const ParticleStore& p, const BeamStore& b, const ForceModel& model, double fraction) {
  return fraction_of_critical_step(fraction, IntegratorKind::velocity_verlet,
                                   estimate_max_frequency(p, b, model, 0.0, 1));
}
}  // namespace

BeamStore delaunay_beams(const ParticleStore& p, double max_length_factor, DelaunayStats* stats) {
  std::vector<std::pair<Kernel::Point_3, std::int32_t>> points;
  points.reserve(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3& x = p.position_m[i];
    points.emplace_back(Kernel::Point_3(x.x(), x.y(), x.z()), static_cast<std::int32_t>(i));
  }
  const Delaunay dt(points.begin(), points.end());
  std::vector<std::pair<std::int32_t, std::int32_t>> edges;
  DelaunayStats st;
  for (auto e = dt.finite_edges_begin(); e != dt.finite_edges_end(); ++e) {
    std::int32_t i = e->first->vertex(e->second)->info();
    std::int32_t j = e->first->vertex(e->third)->info();
    if (i > j) std::swap(i, j);
    ++st.finite_edges;
    const double length = (p.position_m[j] - p.position_m[i]).norm();
    if (length > max_length_factor * (p.radius_m[i] + p.radius_m[j])) {
      ++st.dropped_long;
      continue;
    }
    edges.emplace_back(i, j);
  }
  std::sort(edges.begin(), edges.end());  // CGAL's traversal order is not part of its contract
  BeamStore beams;
  for (const auto& [i, j] : edges) beams.add_beam_at_rest(p, i, j, HUGE_VAL, HUGE_VAL);
  if (stats) *stats = st;
  return beams;
}

StiffeningResult stiffen_and_relax(ParticleStore& p, BeamStore& b, const HertzContactLaw& contact,
                                   const StiffeningPhase& phase,
                                   const ProgressFn& progress) {
  ForceModel model;
  model.beams = phase.final_law;
  model.breaking = false;
  model.contacts = contact;
  model.drag_rate_1_s = phase.drag_rate_1_s;
  if (phase.initial_field.acceleration_m_s2 > 0.0) model.central_field = phase.initial_field;
  SimulationConfig cfg;
  cfg.dt_s = verlet_dt(p, b, model, phase.dt_fraction);  // valid for the stiffest (final) law
  Simulation sim(std::move(p), std::move(b), model, cfg);
  const std::int64_t total = phase.ramp_steps + phase.relax_steps;
  for (std::int64_t s = 0; s < total; ++s) {
    if (s <= phase.ramp_steps) {
      const double t = phase.ramp_steps > 0 ? static_cast<double>(s) / phase.ramp_steps : 1.0;
      BeamLaw law = phase.final_law;
      const double f = phase.initial_modulus_fraction + (1.0 - phase.initial_modulus_fraction) * t;
      law.youngs_modulus_Pa *= f;
      law.shear_modulus_Pa *= f;
      sim.forces().set_beam_law(law);
      if (phase.initial_field.acceleration_m_s2 > 0.0) {
        CentralField field = phase.initial_field;
        field.acceleration_m_s2 *= 1.0 - t;
        sim.forces().set_central_field(field);
      }
    }
    sim.step();
    if (progress && s % 100 == 0) progress("stiffen+relax", s, total);
  }
  StiffeningResult out{cfg.dt_s, max_speed(sim.particles())};
  p = sim.release_particles();
  b = sim.release_beams();
  b.reset_rest_state(p);
  for (auto& v : p.velocity_m_s) v.setZero();
  for (auto& w : p.angular_velocity_rad_s) w.setZero();
  return out;
}

BondedSpecimen carve(const ParticleStore& p, const BeamStore& b,
                     const std::function<bool(const Vec3&)>& inside) {
  BondedSpecimen out{p, b};
  std::vector<std::size_t> kept_spheres;
  std::vector<std::int32_t> new_slot(p.size(), -1);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!inside(p.position_m[i])) continue;
    new_slot[i] = static_cast<std::int32_t>(kept_spheres.size());
    kept_spheres.push_back(i);
  }
  std::vector<std::size_t> kept_beams;
  for (std::size_t k = 0; k < b.size(); ++k)
    if (new_slot[b.end_i[k]] >= 0 && new_slot[b.end_j[k]] >= 0) kept_beams.push_back(k);
  out.particles.reorder(kept_spheres);
  out.beams.select(kept_beams);
  for (std::size_t k = 0; k < out.beams.size(); ++k) {
    out.beams.end_i[k] = new_slot[out.beams.end_i[k]];
    out.beams.end_j[k] = new_slot[out.beams.end_j[k]];
  }
  for (auto& f : out.particles.force_N) f.setZero();
  for (auto& t : out.particles.torque_N_m) t.setZero();
  return out;
}

Vec3 centre_of_mass(const ParticleStore& p) {
  Vec3 sum = Vec3::Zero();
  double mass = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    sum += p.mass_kg[i] * p.position_m[i];
    mass += p.mass_kg[i];
  }
  return sum / mass;
}

SpecimenFigures measure(const ParticleStore& p_in, const BeamStore& b_in, const BeamLaw& law,
                        const HertzContactLaw& contact, double shape_volume_m3) {
  SpecimenFigures f;
  f.particles = p_in.size();
  f.beams = b_in.count_intact();
  f.beams_per_particle = f.particles ? static_cast<double>(f.beams) / f.particles : 0.0;
  double volume = 0.0, mass = 0.0;
  for (std::size_t i = 0; i < p_in.size(); ++i) {
    volume += (4.0 / 3.0) * std::numbers::pi * std::pow(p_in.radius_m[i], 3);
    mass += p_in.mass_kg[i];
  }
  f.solid_fraction = volume / shape_volume_m3;
  f.bulk_density_kg_m3 = mass / shape_volume_m3;
  Eigen::Matrix3d fabric = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < b_in.size(); ++k) {
    if (!b_in.intact[k]) continue;
    const Vec3 n = (p_in.position_m[b_in.end_j[k]] - p_in.position_m[b_in.end_i[k]]).normalized();
    fabric += n * n.transpose();
  }
  if (f.beams) fabric /= static_cast<double>(f.beams);
  f.fabric_eigenvalues = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(fabric).eigenvalues();
  f.max_speed_m_s = max_speed(p_in);

  ParticleStore p = p_in;
  BeamStore b = b_in;
  ForceModel model;
  model.beams = law;
  model.breaking = false;
  model.contacts = contact;
  ForceField field(model, p, b, default_skin(p));
  field.update_neighbors(p);
  field.compute(p, b, 0.0, nullptr);
  for (std::size_t i = 0; i < p.size(); ++i) {
    f.max_force_N = std::max(f.max_force_N, p.force_N[i].norm());
    f.max_torque_N_m = std::max(f.max_torque_N_m, p.torque_N_m[i].norm());
  }
  return f;
}

RestCheck rest_check(const ParticleStore& p, const BeamStore& b, const BeamLaw& law,
                     const HertzContactLaw& contact, std::int64_t steps, double dt_fraction,
                     const ProgressFn& progress) {
  ForceModel model;
  model.beams = law;
  model.breaking = false;
  model.contacts = contact;
  SimulationConfig cfg;
  cfg.dt_s = verlet_dt(p, b, model, dt_fraction);
  Simulation sim(p, b, model, cfg);
  RestCheck r{steps, cfg.dt_s, max_speed(p), 0.0, 0.0};
  for (std::int64_t s = 0; s < steps; ++s) {
    sim.step();
    if (progress && s % 100 == 0) progress("rest check", s, steps);
  }
  r.max_speed_end_m_s = max_speed(sim.particles());
  for (std::size_t i = 0; i < p.size(); ++i)
    r.max_displacement_m = std::max(r.max_displacement_m, (sim.particles().position_m[i] - p.position_m[i]).norm());
  return r;
}

}  // namespace fragsim::specimen
