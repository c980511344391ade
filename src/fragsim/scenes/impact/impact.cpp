#include "fragsim/scenes/impact/impact.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace fragsim::scenes {

namespace {
/// Uniform random rotation from three uniforms (Shoemake 1992).
Quat uniform_rotation(Rng& rng) {
  const double u1 = rng.uniform(), u2 = rng.uniform(), u3 = rng.uniform();
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  const double t2 = 2.0 * std::numbers::pi * u2, t3 = 2.0 * std::numbers::pi * u3;
  return Quat(b * std::cos(t3), a * std::sin(t2), a * std::cos(t2), b * std::sin(t3)).normalized();
}
}  // namespace

PlateCollisionBound plate_collision_bound(const ParticleStore& p, const HertzContactLaw& plate, double speed_m_s) {
  double r_min = HUGE_VAL, m_min = HUGE_VAL;
  for (std::size_t i = 0; i < p.size(); ++i) {
    r_min = std::min(r_min, p.radius_m[i]);
    m_min = std::min(m_min, p.mass_kg[i]);
  }
  const double k_plate = plate.hertz_stiffness(r_min);
  return {hertz_max_overlap(k_plate, m_min, speed_m_s), r_min, hertz_speed_for_overlap(k_plate, m_min, r_min)};
}

PreparedImpact prepare_impact(BondedSpecimen s, const ImpactMaterial& material, const ImpactConfig& config) {
  ParticleStore& p = s.particles;
  Vec3 com = Vec3::Zero();
  double mass = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    com += p.mass_kg[i] * p.position_m[i];
    mass += p.mass_kg[i];
  }
  com /= mass;
  if (config.random_orientation) {
    Rng rng(stream_seed(config.realization_seed, 0));
    const Quat R = uniform_rotation(rng);
    for (std::size_t i = 0; i < p.size(); ++i) {
      p.position_m[i] = R * (p.position_m[i] - com);
      p.orientation[i] = (R * p.orientation[i]).normalized();
    }
  } else {
    for (auto& x : p.position_m) x -= com;
  }
  draw_thresholds(s.beams, material.strain_threshold, material.rotation_threshold_rad,
                  stream_seed(config.realization_seed, 1));
  double bottom = HUGE_VAL;
  for (std::size_t i = 0; i < p.size(); ++i) {
    bottom = std::min(bottom, p.position_m[i].z() - p.radius_m[i]);
    p.velocity_m_s[i] = Vec3(0.0, 0.0, -config.speed_m_s);
    p.angular_velocity_rad_s[i].setZero();
    p.mobility[i] = Mobility::free;
  }
  PreparedImpact out;
  out.plate_z_m = bottom - config.initial_gap_m;
  out.model.beams = material.beam;
  out.model.breaking = config.breaking;
  out.model.contacts = material.sphere_contact;
  out.model.contacts_between_bonded = material.contacts_between_bonded;
  out.model.plate = Plate{out.plate_z_m, material.plate_contact};
  out.config.integrator = config.integrator;
  out.config.dt_s = config.dt_s;
  // Hardest contact the step must resolve.
  out.config.contact_overlap_ref_m = plate_collision_bound(p, material.plate_contact, config.speed_m_s).overlap_m;
  out.config.contacts_per_sphere = 1;
  double radius_sum_m = 0.0;
  for (double r : p.radius_m) radius_sum_m += r;
  out.config.neighbor_skin_m = config.neighbor_skin_diameters * 2.0 * radius_sum_m / static_cast<double>(p.size());
  if (config.dt_fraction > 0.0)
    out.config.dt_s =
        config.dt_fraction *
        critical_step_s(config.integrator, estimate_max_frequency(p, s.beams, out.model, out.config.contact_overlap_ref_m,
                                                                  out.config.contacts_per_sphere));
  out.specimen = std::move(s);
  return out;
}

ImpactRun::ImpactRun(BondedSpecimen specimen, const ImpactMaterial& material, const ImpactConfig& config)
    : config_(config),
      sim_([&] {
        PreparedImpact prep = prepare_impact(std::move(specimen), material, config);
        return Simulation(std::move(prep.specimen.particles), std::move(prep.specimen.beams), prep.model,
                          prep.config);
      }()) {
  config_.dt_s = sim_.config().dt_s;  // resolved from dt_fraction, if given
  const ParticleStore& p = sim_.particles();
  plate_z_m_ = sim_.forces().model().plate->top_z_m;
  initial_positions_m_ = p.position_m;
  double z_lo = HUGE_VAL, z_hi = -HUGE_VAL, mass = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    z_lo = std::min(z_lo, p.position_m[i].z() - p.radius_m[i]);
    z_hi = std::max(z_hi, p.position_m[i].z() + p.radius_m[i]);
    mass += p.mass_kg[i];
  }
  mass_kg_ = mass;
  diameter_m_ = config.specimen_diameter_m > 0.0 ? config.specimen_diameter_m : z_hi - z_lo;
  const double density = mass / (std::numbers::pi * std::pow(diameter_m_, 3) / 6.0);
  bar_wave_speed_m_s_ = std::sqrt(material.macro_youngs_modulus_Pa / density);
  wave_threshold_m_s2_ = config.wave_threshold_fraction * config.speed_m_s * bar_wave_speed_m_s_ / diameter_m_;
  state_.arrival_time_s.assign(p.size(), -1.0);
  record();  // t = 0
  finished_ = end_reached();
}

std::int64_t ImpactRun::max_steps() const {
  return static_cast<std::int64_t>(std::ceil(config_.max_time_s / config_.dt_s));
}

void ImpactRun::step() {
  sim_.step();
  PhaseClock clock;
  if (state_.first_contact_time_s < 0.0 && sim_.forces().plate_force_N() > 0.0)
    state_.first_contact_time_s = sim_.time_s();
  const auto& breaks = sim_.break_events();
  for (; state_.breaks_counted < breaks.size(); ++state_.breaks_counted)
  {
    state_.released_J += breaks[state_.breaks_counted].released_energy_J;
    state_.break_contact_J += breaks[state_.breaks_counted].contact_energy_J;
  }
  track_wave_front();
  finished_ = end_reached();
  // The series also holds the last step, so that a run's end (and its t_1%) is in it.
  if (sim_.step_index() % config_.series_interval_steps == 0 || finished_) record();
  if (config_.snapshot_interval_steps > 0 && sim_.step_index() % config_.snapshot_interval_steps == 0) {
    const ParticleStore& p = sim_.particles();
    ImpactSnapshot snap{sim_.time_s(), p.position_m, p.velocity_m_s, std::vector<double>(p.size())};
    for (std::size_t i = 0; i < p.size(); ++i) snap.acceleration_m_s2[i] = p.force_N[i].norm() / p.mass_kg[i];
    state_.snapshots.push_back(std::move(snap));
  }
  recording_s_ += clock.lap();
}

void ImpactRun::track_wave_front() {
  if (state_.first_contact_time_s < 0.0) return;
  // The front crosses the sphere in D/c0; track for three crossings.
  if (sim_.time_s() - state_.first_contact_time_s > 3.0 * diameter_m_ / bar_wave_speed_m_s_) return;
  const ParticleStore& p = sim_.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (state_.arrival_time_s[i] >= 0.0) continue;
    if (p.force_N[i].norm() > wave_threshold_m_s2_ * p.mass_kg[i]) state_.arrival_time_s[i] = sim_.time_s();
  }
}

void ImpactRun::record() {
  const ElasticEnergy el = sim_.elastic_energy();
  ImpactSeries& s = state_.series;
  s.time_s.push_back(sim_.time_s());
  s.kinetic_J.push_back(sim_.kinetic_energy().total());
  s.beam_elastic_J.push_back(el.beams_J);
  s.contact_elastic_J.push_back(el.contacts_J);
  s.dissipated_J.push_back(sim_.dissipated_J());
  s.broken_released_J.push_back(state_.released_J);
  s.break_contact_J.push_back(state_.break_contact_J);
  s.plate_force_N.push_back(sim_.step_index() > 0 ? sim_.forces().plate_force_N() : 0.0);
  recorded_peak_plate_force_N_ = std::max(recorded_peak_plate_force_N_, s.plate_force_N.back());
  s.beam_nonconservative_work_J.push_back(sim_.beam_nonconservative_work_J());
  const ParticleStore& p = sim_.particles();
  double moment_kg_m = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) moment_kg_m += p.mass_kg[i] * p.position_m[i].z();
  s.center_of_mass_z_m.push_back(moment_kg_m / mass_kg_);
  s.broken_count.push_back(static_cast<std::int64_t>(sim_.break_events().size()));
}

bool ImpactRun::end_reached() const {
  if (sim_.time_s() >= config_.max_time_s) return true;
  if (state_.first_contact_time_s < 0.0) return false;
  const auto& breaks = sim_.break_events();
  const double last_activity = breaks.empty() ? state_.first_contact_time_s
                                              : std::max(state_.first_contact_time_s, breaks.back().time_s);
  if (sim_.time_s() - last_activity < config_.quiet_time_s) return false;
  // No run ends while the sphere still presses on the plate: the plate force must be
  // below quiet_force_fraction of its peak, the t_1% rule of the contact time (peak of the series).
  const double peak_N = recorded_peak_plate_force_N_, force_N = sim_.forces().plate_force_N();
  return peak_N > 0.0 ? force_N < config_.quiet_force_fraction * peak_N : force_N == 0.0;
}

ImpactSummary ImpactRun::summarize() const {
  ImpactSummary out{};
  out.end_time_s = sim_.time_s();
  out.end_reason = sim_.time_s() >= config_.max_time_s ? "max_time" : "quiet";
  out.first_contact_time_s = state_.first_contact_time_s;
  out.steps = sim_.step_index();
  out.broken = sim_.break_events().size();
  out.beams = sim_.beams().size();
  const ImpactSeries& s = state_.series;
  // Contact time: first contact until the plate force falls below 1 % of its peak after the peak.
  std::size_t peak = 0;
  for (std::size_t k = 0; k < s.plate_force_N.size(); ++k)
    if (s.plate_force_N[k] > s.plate_force_N[peak]) peak = k;
  out.peak_plate_force_N = s.plate_force_N.empty() ? 0.0 : s.plate_force_N[peak];
  out.contact_time_s = NAN;
  for (std::size_t k = peak; k < s.plate_force_N.size(); ++k) {
    if (s.plate_force_N[k] < 0.01 * out.peak_plate_force_N) {
      out.contact_time_s = s.time_s[k] - state_.first_contact_time_s;
      break;
    }
  }
  out.pulse_fwhm_s = NAN;
  if (out.peak_plate_force_N > 0.0) {
    const double half = 0.5 * out.peak_plate_force_N;
    const auto crossing = [&](std::size_t a, std::size_t b) {  // linear, between samples a and b
      const double fa = s.plate_force_N[a], fb = s.plate_force_N[b];
      return s.time_s[a] + (half - fa) / (fb - fa) * (s.time_s[b] - s.time_s[a]);
    };
    std::size_t up = 0;
    while (up < peak && s.plate_force_N[up + 1] < half) ++up;
    std::size_t down = peak;
    while (down + 1 < s.plate_force_N.size() && s.plate_force_N[down + 1] >= half) ++down;
    if (down + 1 < s.plate_force_N.size() && s.plate_force_N[up] < half)
      out.pulse_fwhm_s = crossing(down, down + 1) - crossing(up, up + 1);
  }
  // Energy balance: kinetic + elastic + dissipated + released by breaking - work of a
  // non-conservative beam law = E(0).
  out.initial_kinetic_J = s.kinetic_J.empty() ? 0.0 : s.kinetic_J[0];
  out.dissipated_J = sim_.dissipated_J();
  out.beam_nonconservative_work_J = sim_.beam_nonconservative_work_J();
  const auto total = [&](std::size_t k) {
    return s.kinetic_J[k] + s.beam_elastic_J[k] + s.contact_elastic_J[k] + s.dissipated_J[k] +
           s.broken_released_J[k] - s.break_contact_J[k] - s.beam_nonconservative_work_J[k];
  };
  double worst = 0.0;
  for (std::size_t k = 0; k < s.time_s.size(); ++k) worst = std::max(worst, std::abs(total(k) - total(0)));
  out.energy_balance_max_rel_error = s.time_s.empty() ? 0.0 : worst / total(0);
  // Wave speed: least-squares slope of height above the plate against arrival time, for spheres
  // near the load axis in the lower 80 % of the sphere (before the reflection from the top).
  const ParticleStore& p = sim_.particles();
  Vec3 centre = Vec3::Zero();
  for (const Vec3& x : initial_positions_m_) centre += x;
  centre /= static_cast<double>(initial_positions_m_.size());
  std::vector<double> t, h;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3& x = initial_positions_m_[i];
    const double radial = std::hypot(x.x() - centre.x(), x.y() - centre.y());
    const double height = x.z() - plate_z_m_;
    if (radial > config_.wave_axis_radius_m || height > 0.8 * diameter_m_) continue;
    if (state_.arrival_time_s[i] < 0.0) continue;
    t.push_back(state_.arrival_time_s[i] - state_.first_contact_time_s);
    h.push_back(height);
  }
  out.wave_points = t.size();
  out.wave_speed_m_s = out.wave_speed_stderr_m_s = NAN;
  if (t.size() >= 3) {
    const double n = static_cast<double>(t.size());
    double mt = 0, mh = 0;
    for (std::size_t k = 0; k < t.size(); ++k) mt += t[k], mh += h[k];
    mt /= n, mh /= n;
    double stt = 0, sth = 0;
    for (std::size_t k = 0; k < t.size(); ++k) stt += (t[k] - mt) * (t[k] - mt), sth += (t[k] - mt) * (h[k] - mh);
    if (stt > 0.0) {
      const double slope = sth / stt, icpt = mh - slope * mt;
      double rss = 0;
      for (std::size_t k = 0; k < t.size(); ++k) rss += std::pow(h[k] - icpt - slope * t[k], 2);
      out.wave_speed_m_s = slope;
      out.wave_speed_stderr_m_s = t.size() > 2 ? std::sqrt(rss / (n - 2.0) / stt) : NAN;
    }
  }
  return out;
}

ImpactRunState ImpactRun::capture() const {
  ImpactRunState s = state_;
  s.simulation = sim_.capture();
  return s;
}

void ImpactRun::restore(const ImpactRunState& s) {
  if (s.arrival_time_s.size() != sim_.particles().size())
    throw std::invalid_argument("impact restore: checkpoint is for another specimen");
  sim_.restore(s.simulation);
  state_ = s;
  state_.simulation = SimulationState{};  // held by the simulation itself
  const auto& force = state_.series.plate_force_N;
  recorded_peak_plate_force_N_ = force.empty() ? 0.0 : *std::max_element(force.begin(), force.end());
  finished_ = end_reached();
}

}  // namespace fragsim::scenes
