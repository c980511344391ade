#include "fragsim/engine/forces.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fragsim {

ForceField::ForceField(ForceModel model, const ParticleStore& p, const BeamStore& b, double skin_m)
    : model_(std::move(model)), neighbors_(skin_m, model_.periodic_box) {
  build_incidence(p.size(), b);
  beam_loads_.assign(b.size(), BeamLoad{Vec3::Zero(), Vec3::Zero(), Vec3::Zero()});
  sphere_power_W_.assign(p.size(), 0.0);
  if (model_.plate) sphere_plate_force_N_.assign(p.size(), 0.0);
  if (model_.contacts) beam_pair_power_W_.assign(b.size(), 0.0);
  sort_beams_by_state(b);
}

void ForceField::sort_beams_by_state(const BeamStore& b) {
  live_beams_.clear();
  broken_beams_.clear();
  for (std::size_t k = 0; k < b.size(); ++k)
    (b.intact[k] ? live_beams_ : broken_beams_).push_back(static_cast<std::int32_t>(k));
  breaks_since_sort_ = 0;
}

void ForceField::build_incidence(std::size_t n, const BeamStore& b) {
  incidence_offsets_.assign(n + 1, 0);
  for (std::size_t k = 0; k < b.size(); ++k) {
    ++incidence_offsets_[b.end_i[k] + 1];
    ++incidence_offsets_[b.end_j[k] + 1];
  }
  for (std::size_t i = 0; i < n; ++i) incidence_offsets_[i + 1] += incidence_offsets_[i];
  incidence_.resize(2 * b.size());
  std::vector<std::int64_t> fill(incidence_offsets_.begin(), incidence_offsets_.end() - 1);
  for (std::size_t k = 0; k < b.size(); ++k) {  // ascending beam order within each sphere
    incidence_[fill[b.end_i[k]]++] = static_cast<std::int32_t>(2 * k);
    incidence_[fill[b.end_j[k]]++] = static_cast<std::int32_t>(2 * k + 1);
  }
  // Each sphere's partners (the other ends of its beams), ascending like its neighbour list.
  partners_.resize(incidence_.size());
  for (std::size_t e = 0; e < incidence_.size(); ++e) {
    const std::int32_t beam = incidence_[e] >> 1;
    partners_[e] = (incidence_[e] & 1) ? b.end_i[beam] : b.end_j[beam];
  }
  for (std::size_t i = 0; i < n; ++i)
    std::sort(partners_.begin() + incidence_offsets_[i], partners_.begin() + incidence_offsets_[i + 1]);
}

void ForceField::drop_joined_pairs(NeighborList& list) const {
  if (!model_.beams || partners_.empty()) return;
  std::vector<std::uint8_t> unjoined(list.total_entries());
  const std::int64_t n = static_cast<std::int64_t>(incidence_offsets_.size()) - 1;  // the spheres
#pragma omp parallel for schedule(static) if (n >= kMinParallelLoop)
  for (std::int64_t i = 0; i < n; ++i) {
    // Both ascending: one merge walk of the neighbours against the partners.
    const auto neighbours = list.neighbors(i);
    const std::int32_t* partner = partners_.data() + incidence_offsets_[i];
    const std::int32_t* const partners_end = partners_.data() + incidence_offsets_[i + 1];
    const std::size_t first = list.first_entry(i);
    for (std::size_t k = 0; k < neighbours.size(); ++k) {
      while (partner != partners_end && *partner < neighbours[k]) ++partner;
      unjoined[first + k] = partner == partners_end || *partner != neighbours[k];
    }
  }
  list.retain(unjoined);
}

void ForceField::update_neighbors(const ParticleStore& p) {
  if (!model_.contacts) return;
  PhaseClock clock;
  if (neighbors_.builds() == 0 || neighbors_.needs_rebuild(p)) {
    neighbors_.build(p);
    drop_joined_pairs(neighbors_);
    ++times_.neighbor_builds;
  }
  times_.neighbors_s += clock.lap();
}

template <bool kNonconservative>
void ForceField::gather_beam_loads(std::int64_t i, Vec3& f, Vec3& t, Vec3& f_nc, double& power) const {
  const double* pair_power = beam_pair_power_W_.empty() ? nullptr : beam_pair_power_W_.data();
  for (std::int32_t e : incident_beams(i)) {
    const BeamLoad& load = beam_loads_[e >> 1];
    if (pair_power) power += 0.5 * pair_power[e >> 1];  // each pair's damping, half to each end
    if (e & 1) {
      f += load.force_on_j_N;
      t += load.torque_on_j_N_m;
      if constexpr (kNonconservative) f_nc += beam_nonconservative_force_N_[e >> 1];
    } else {
      f -= load.force_on_j_N;
      t += load.torque_on_i_N_m;
      if constexpr (kNonconservative) f_nc -= beam_nonconservative_force_N_[e >> 1];
    }
  }
}

bool ForceField::add_pair_contact(const ParticleStore& p, const BeamStore& b, std::int64_t k,
                                    BeamLoad& load) {
  const std::int32_t i = b.end_i[k], j = b.end_j[k];
  const Vec3 r = neighbors_.displacement(p.position_m[i], p.position_m[j]);
  const double dist2 = r.squaredNorm();
  const double reach = p.radius_m[i] + p.radius_m[j];
  if (dist2 >= reach * reach) {
    beam_pair_power_W_[k] = 0.0;
    return false;
  }
  const double dist = std::sqrt(dist2);
  const ContactBody body_i{p.position_m[i], p.velocity_m_s[i], p.angular_velocity_rad_s[i], p.radius_m[i],
                           p.mass_kg[i]};
  const ContactBody body_j{p.position_m[j], p.velocity_m_s[j], p.angular_velocity_rad_s[j], p.radius_m[j],
                           p.mass_kg[j]};
  const ContactLoad c = sphere_contact(*model_.contacts, body_i, body_j, r / dist, reach - dist);
  load.force_on_j_N -= c.force_on_i_N;
  load.torque_on_i_N_m += c.torque_on_i_N_m;
  load.torque_on_j_N_m += c.torque_on_j_N_m;
  beam_pair_power_W_[k] = c.dissipated_power_W;
  return true;
}

namespace {
/// Fills `batch` with beams beams[0 .. lanes - 1] (broken ones and the rest idle); returns how
/// many are intact.
int gather_batch(const ParticleStore& p, const BeamStore& b, const std::int32_t* beams, int lanes,
                 BeamBatch& batch) {
  int active = 0;
  for (int l = 0; l < kBeamBatch; ++l) {
    if (l >= lanes || !b.intact[beams[l]]) {
      batch.set_idle(l);
      continue;
    }
    ++active;
    const std::int32_t k = beams[l];
    const std::int32_t i = b.end_i[k], j = b.end_j[k];
    for (int d = 0; d < 3; ++d) {
      batch.xi[d][l] = p.position_m[i][d];
      batch.xj[d][l] = p.position_m[j][d];
    }
    put_quat(p.orientation[i], batch.orientation_i, l);
    put_quat(p.orientation[j], batch.orientation_j, l);
    put_quat(b.rest_frame_i[k], batch.rest_frame_i, l);
    put_quat(b.rest_frame_j[k], batch.rest_frame_j, l);
    batch.rest_length[l] = b.rest_length_m[k];
    batch.strain_threshold[l] = b.strain_threshold[k];
    batch.rotation_threshold_rad[l] = b.rotation_threshold_rad[k];
  }
  return active;
}
}  // namespace

BreakEvent ForceField::break_beam(const ParticleStore& p, BeamStore& b, std::int32_t k,
                                  double time_s) {
  // (P5) met: irreversible, transmits nothing from now on. The full evaluation records the state
  // and the elastic energy lost with the beam.
  const std::int32_t i = b.end_i[k], j = b.end_j[k];
  const auto r = model_.beams->evaluate(p.position_m[i], p.position_m[j],
                                        end_frame(p.orientation[i], b.rest_frame_i[k]),
                                        end_frame(p.orientation[j], b.rest_frame_j[k]), b.rest_length_m[k]);
  b.intact[k] = 0;
  beam_loads_[k] = BeamLoad{Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  if (!beam_nonconservative_force_N_.empty()) beam_nonconservative_force_N_[k] = Vec3::Zero();
  const double contact_energy =
      model_.contacts && !model_.contacts_between_bonded ? pair_contact_energy_J(p, i, j) : 0.0;
  return BreakEvent{time_s, k, 0.5 * (p.position_m[i] + p.position_m[j]), r.deformation.strain,
                    std::max(r.deformation.angle_i_rad, r.deformation.angle_j_rad),
                    dominant_break_mode(r.deformation, b.strain_threshold[k], b.rotation_threshold_rad[k],
                                        model_.beams->compression_breaks),
                    r.energy_J, contact_energy};
}

void ForceField::compute(ParticleStore& p, BeamStore& b, double time_s,
                         std::vector<BreakEvent>* breaks) {
  if (model_.contacts && neighbors_.builds() == 0)
    throw std::logic_error("ForceField::compute: update_neighbors() has not been called");
  PhaseClock clock;
  std::size_t pair_contacts_seen = 0;
  if (model_.beams) pair_contacts_seen = beam_phase(p, b, time_s, breaks);
  times_.beams_s += clock.lap();
  sphere_phase(p, pair_contacts_seen);
  times_.contacts_s += clock.lap();
}

std::size_t ForceField::beam_phase(ParticleStore& p, BeamStore& b, double time_s,
                                   std::vector<BreakEvent>* breaks) {
  const std::int64_t n_beams = static_cast<std::int64_t>(b.size());
  std::size_t pair_contacts_seen = 0;
  // kBeamBatch beams at a time through the vectorised law (beam_lanes.hpp), each beam's loads,
  // and its ends' Hertz where it applies, into its own slot (no shared writes).
  {
    const BeamConstants constants = model_.beams->constants();
    const bool breaking = model_.breaking;
    const bool nonconservative = !model_.beams->conservative();
    if (nonconservative && beam_nonconservative_force_N_.size() != b.size()) {  // the first evaluation
      beam_nonconservative_force_N_.assign(b.size(), Vec3::Zero());
      sphere_nonconservative_power_W_.assign(p.size(), 0.0);
      sphere_nonconservative_power_previous_W_.assign(p.size(), 0.0);
      sphere_nonconservative_force_N_.assign(p.size(), Vec3::Zero());
    }
    const bool pair_contacts = model_.contacts.has_value();  // Hertz of broken beams' ends
    const bool bonded_contacts = pair_contacts && model_.contacts_between_bonded;
    // The batches walk the beams intact at the last sort (see kResortFraction): broken beams
    // stop costing lanes, and each sort is one pass over the intact flags.
    if (breaks_since_sort_ * kResortFraction > static_cast<std::int64_t>(live_beams_.size())) sort_beams_by_state(b);
    const std::int64_t n_live = static_cast<std::int64_t>(live_beams_.size());
    const std::int64_t n_broken = static_cast<std::int64_t>(broken_beams_.size());
    const std::int64_t n_batches = (n_live + kBeamBatch - 1) / kBeamBatch;
    std::vector<BreakEvent> found;
#pragma omp parallel reduction(+ : pair_contacts_seen) if (n_beams >= kMinParallelLoop)
    {
      std::vector<BreakEvent> local;
      BeamBatch batch;
      // Static halves: each core's beams touch about half of the spheres, which stay in its
      // cache (dynamic 1024-beam chunks, tried for the load balance: 7.2 ms a step instead of 5.2).
#pragma omp for schedule(static) nowait
      for (std::int64_t batch_index = 0; batch_index < n_batches; ++batch_index) {
        const std::int64_t first = batch_index * kBeamBatch;
        const std::int32_t* beams = live_beams_.data() + first;
        const int lanes = static_cast<int>(std::min<std::int64_t>(kBeamBatch, n_live - first));
        const int intact = gather_batch(p, b, beams, lanes, batch);
        if (intact == 0 && !pair_contacts) continue;  // all broken, nothing to do
        if (intact > 0) evaluate_batch(constants, batch);
        for (int l = 0; l < lanes; ++l) {
          const std::int64_t k = beams[l];
          BeamLoad& load = beam_loads_[k];
          if (b.intact[k] && breaking && lane_breaks(batch, l, constants))
            local.push_back(break_beam(p, b, static_cast<std::int32_t>(k), time_s));
          if (!b.intact[k]) {  // its ends now touch as two spheres
            if (pair_contacts) {
              load = BeamLoad{Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
              if (add_pair_contact(p, b, k, load)) ++pair_contacts_seen;
            }
            continue;
          }
          load.force_on_j_N = Vec3(batch.force_on_j[0][l], batch.force_on_j[1][l], batch.force_on_j[2][l]);
          load.torque_on_i_N_m = Vec3(batch.torque_i[0][l], batch.torque_i[1][l], batch.torque_i[2][l]);
          load.torque_on_j_N_m = Vec3(batch.torque_j[0][l], batch.torque_j[1][l], batch.torque_j[2][l]);
          if (bonded_contacts && add_pair_contact(p, b, k, load)) ++pair_contacts_seen;
          if (nonconservative)
            beam_nonconservative_force_N_[k] =
                Vec3(batch.nonconservative_force_on_j[0][l], batch.nonconservative_force_on_j[1][l],
                     batch.nonconservative_force_on_j[2][l]);
        }
      }
      if (pair_contacts) {  // the beams broken before the last sort: their ends' Hertz only
#pragma omp for schedule(static)
        for (std::int64_t index = 0; index < n_broken; ++index) {
          const std::int64_t k = broken_beams_[index];
          BeamLoad& load = beam_loads_[k];
          load = BeamLoad{Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
          if (add_pair_contact(p, b, k, load)) ++pair_contacts_seen;
        }
      }
#pragma omp critical(fragsim_breaks)
      found.insert(found.end(), local.begin(), local.end());
    }
    if (breaks && !found.empty()) {
      std::sort(found.begin(), found.end(),
                [](const BreakEvent& a, const BreakEvent& c) { return a.beam < c.beam; });
      breaks->insert(breaks->end(), found.begin(), found.end());
    }
    breaks_since_sort_ += static_cast<std::int64_t>(found.size());
  }

  return pair_contacts_seen;
}

void ForceField::sphere_phase(ParticleStore& p, std::size_t pair_contacts_seen) {
  const std::int64_t n = static_cast<std::int64_t>(p.size());
  // Per sphere: its beams' slots in fixed order, then its contacts, the plate and the fields.
  std::size_t contacts_seen = 0;
  const bool nonconservative = model_.beams && !model_.beams->conservative();
#pragma omp parallel for schedule(static) reduction(+ : contacts_seen) if (n >= kMinParallelLoop)
  for (std::int64_t i = 0; i < n; ++i) {
    Vec3 f = Vec3::Zero(), t = Vec3::Zero();
    double power = 0.0;
    if (model_.beams && !nonconservative) {
      Vec3 unused;
      gather_beam_loads<false>(i, f, t, unused, power);
    } else if (model_.beams) {
      // The printed law's missing shear: its power with this and the previous evaluation's
      // forces (Simulation::step picks the pair its integrator needs).
      Vec3 f_nc = Vec3::Zero();
      gather_beam_loads<true>(i, f, t, f_nc, power);
      sphere_nonconservative_power_W_[i] = f_nc.dot(p.velocity_m_s[i]);
      sphere_nonconservative_power_previous_W_[i] = sphere_nonconservative_force_N_[i].dot(p.velocity_m_s[i]);
      sphere_nonconservative_force_N_[i] = f_nc;
    }
    const ContactBody body_i{p.position_m[i], p.velocity_m_s[i], p.angular_velocity_rad_s[i],
                             p.radius_m[i], p.mass_kg[i]};
    if (model_.contacts) {
      const auto list = neighbors_.neighbors(i);
      for (std::size_t k = 0; k < list.size(); ++k) {  // no pair a beam joins: see update_neighbors
        const std::int32_t j = list[k];
        const Vec3 r = neighbors_.displacement(p.position_m[i], p.position_m[j]);
        const double dist2 = r.squaredNorm();
        const double reach = p.radius_m[i] + p.radius_m[j];
        if (dist2 >= reach * reach) continue;
        const double dist = std::sqrt(dist2);
        const ContactBody body_j{p.position_m[j], p.velocity_m_s[j], p.angular_velocity_rad_s[j],
                                 p.radius_m[j], p.mass_kg[j]};
        const ContactLoad c = sphere_contact(*model_.contacts, body_i, body_j, r / dist, reach - dist);
        f += c.force_on_i_N;
        t += c.torque_on_i_N_m;
        power += 0.5 * c.dissipated_power_W;  // each pair is visited from both sides
        ++contacts_seen;
      }
    }
    if (model_.plate) {
      const ContactLoad c = plate_contact(*model_.plate, body_i, nullptr);
      f += c.force_on_i_N;
      power += c.dissipated_power_W;
      sphere_plate_force_N_[i] = c.force_on_i_N.z();
    }
    if (model_.central_field) f += p.mass_kg[i] * model_.central_field->acceleration_at(p.position_m[i]);
    if (model_.drag_rate_1_s > 0.0) {
      f -= (model_.drag_rate_1_s * p.mass_kg[i]) * p.velocity_m_s[i];
      t -= (model_.drag_rate_1_s * p.inertia_kg_m2[i]) * p.angular_velocity_rad_s[i];
    }
    p.force_N[i] = f;
    p.torque_N_m[i] = t;
    sphere_power_W_[i] = power;
  }
  contact_count_ = contacts_seen / 2 + pair_contacts_seen;
  double total = 0.0, plate = 0.0;
  if (model_.plate) {
    for (std::int64_t i = 0; i < n; ++i) {  // fixed order: the same sums for any thread count
      total += sphere_power_W_[i];
      plate += sphere_plate_force_N_[i];
    }
  } else {
    for (std::int64_t i = 0; i < n; ++i) total += sphere_power_W_[i];
  }
  dissipated_power_W_ = total;
  plate_force_N_ = plate;
  double nc_power = 0.0, nc_power_previous = 0.0;
  if (nonconservative)
    for (std::int64_t i = 0; i < n; ++i) {
      nc_power += sphere_nonconservative_power_W_[i];
      nc_power_previous += sphere_nonconservative_power_previous_W_[i];
    }
  beam_nonconservative_power_W_ = nc_power;
  beam_nonconservative_power_previous_W_ = nc_power_previous;
}

double ForceField::pair_contact_energy_J(const ParticleStore& p, std::int32_t i, std::int32_t j) const {
  const double reach = p.radius_m[i] + p.radius_m[j];
  const double dist = neighbors_.displacement(p.position_m[i], p.position_m[j]).norm();
  if (dist >= reach) return 0.0;
  return model_.contacts->elastic_energy(reduced_radius(p.radius_m[i], p.radius_m[j]), reach - dist);
}

ElasticEnergy ForceField::elastic_energy(const ParticleStore& p, const BeamStore& b) const {
  ElasticEnergy e;
  if (model_.beams) {
    for (std::size_t k = 0; k < b.size(); ++k) {
      const std::int32_t i = b.end_i[k], j = b.end_j[k];
      if (model_.contacts && (!b.intact[k] || model_.contacts_between_bonded))
        e.contacts_J += pair_contact_energy_J(p, i, j);  // the beam phase's pairs
      if (!b.intact[k]) continue;
      e.beams_J += model_.beams
                       ->evaluate(p.position_m[i], p.position_m[j], end_frame(p.orientation[i], b.rest_frame_i[k]),
                                  end_frame(p.orientation[j], b.rest_frame_j[k]), b.rest_length_m[k])
                       .energy_J;
    }
  }
  if (model_.contacts) {
    // The force field's list where it is current; a list of its own where the spheres moved on.
    NeighborList own(neighbors_.skin_m(), neighbors_.box());
    const bool current = neighbors_.builds() > 0 && !neighbors_.needs_rebuild(p);
    if (!current) {
      own.build(p);
      drop_joined_pairs(own);
    }
    const NeighborList& list = current ? neighbors_ : own;
    for (std::size_t i = 0; i < p.size(); ++i)
      for (const std::int32_t j : list.neighbors(i))
        if (static_cast<std::size_t>(j) > i) e.contacts_J += pair_contact_energy_J(p, static_cast<std::int32_t>(i), j);
  }
  if (model_.plate) {
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double overlap = p.radius_m[i] - (p.position_m[i].z() - model_.plate->top_z_m);
      if (overlap > 0.0) e.contacts_J += model_.plate->law.elastic_energy(p.radius_m[i], overlap);
    }
  }
  return e;
}

}  // namespace fragsim
