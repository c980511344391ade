#include "fragsim/engine/simulation.hpp"

#include <sstream>

namespace fragsim {

double default_skin(const ParticleStore& p) {
  if (p.size() == 0) return 0.0;
  double sum = 0.0;
  for (double r : p.radius_m) sum += r;
  return 0.4 * sum / static_cast<double>(p.size());
}

namespace {
double resolve_skin(const SimulationConfig& c, const ParticleStore& p) {
  return c.neighbor_skin_m > 0.0 ? c.neighbor_skin_m : default_skin(p);
}
}  // namespace

Simulation::Simulation(ParticleStore particles, BeamStore beams, ForceModel model,
                       SimulationConfig config)
    : particles_(std::move(particles)),
      beams_(std::move(beams)),
      config_(config),
      forces_(std::move(model), particles_, beams_, resolve_skin(config, particles_)),
      time_step_(check_time_step(
          config.dt_s, config.integrator,
          estimate_max_frequency(particles_, beams_, forces_.model(), config.contact_overlap_ref_m,
                                 config.contacts_per_sphere))) {
  if (config.integrator == IntegratorKind::gear_pc6) integrator_ = GearPC6{};
}

void Simulation::evaluate_forces() {
  compute_forces(time_s_, &breaks_);
  forces_current_ = true;
}

void Simulation::compute_forces(double time_s, std::vector<BreakEvent>* breaks) {
  forces_.update_neighbors(particles_);
  forces_.compute(particles_, beams_, time_s, breaks);
}

namespace {
[[noreturn]] void report_non_finite(const ParticleStore& p, std::int64_t bad, std::int64_t step,
                                    double time_s, double dt, double dt_critical, const char* when) {
  std::ostringstream msg;
  msg << "non-finite state " << when << " step " << step << " (t = " << time_s << " s): sphere id "
      << p.id[bad] << " (slot " << bad << ") has position (" << p.position_m[bad].transpose()
      << "), velocity (" << p.velocity_m_s[bad].transpose() << "); the time step " << dt
      << " s may be unstable (critical " << dt_critical << " s)";
  throw NonFiniteState(msg.str());
}
}  // namespace

void Simulation::step() {
  const double dt = config_.dt_s;
  // A state set from outside between steps is checked before it spreads through the beams.
  if (store_changed_) {
    if (const std::int64_t bad = first_non_finite(particles_); bad >= 0)
      report_non_finite(particles_, bad, step_index_ + 1, time_s_, dt, time_step_.dt_critical_s, "before");
  }
  if (!forces_current_) evaluate_forces();
  const double power_before = forces_.dissipated_power_W();
  const double nc_power_before = forces_.beam_nonconservative_power_W();

  // 1. Integration, first half: Verlet's half kick and drift, or Gear's prediction.
  PhaseClock clock;
  if (auto* gear = std::get_if<GearPC6>(&integrator_)) {
    if (!gear->initialized()) start_gear();
    gear->pre_force(particles_, dt, store_changed_);
  } else {
    std::get<VelocityVerlet>(integrator_).pre_force(particles_, dt);
  }
  integration_s_ += clock.lap();
  // 2. Neighbours; 3. beams and breaking; 4. pair contacts, plate and fields (ForceField).
  compute_forces(time_s_ + dt, &breaks_);
  clock.lap();
  // 5. Integration, second half: Verlet's half kick, or Gear's correction; each checks its result.
  const std::int64_t bad = std::holds_alternative<GearPC6>(integrator_)
                               ? std::get<GearPC6>(integrator_).post_force(particles_, dt)
                               : std::get<VelocityVerlet>(integrator_).post_force(particles_, dt);
  integration_s_ += clock.lap();
  forces_current_ = true;
  store_changed_ = false;

  // 6. Energy accounts. Dissipation: the trapezoidal rule over the step (the power is known at
  // both ends). The non-conservative beam work, (F_k + F_k+1)/2 . (x_k+1 - x_k): Verlet's force
  // field sees the half-step velocity, (x_k+1 - x_k)/dt itself; Gear's predicted v_k+1, so the
  // trapezoid over the step's end velocities (first order with Verlet's:
  // tests/validation/test_printed_beam).
  dissipated_J_ += 0.5 * (power_before + forces_.dissipated_power_W()) * dt;
  if (std::holds_alternative<VelocityVerlet>(integrator_))
    beam_nonconservative_work_J_ +=
        0.5 * (forces_.beam_nonconservative_power_previous_forces_W() + forces_.beam_nonconservative_power_W()) * dt;
  else
    beam_nonconservative_work_J_ += 0.5 * (nc_power_before + forces_.beam_nonconservative_power_W()) * dt;
  time_s_ += dt;
  ++step_index_;
  if (bad >= 0) report_non_finite(particles_, bad, step_index_, time_s_, dt, time_step_.dt_critical_s, "after");
}

void Simulation::run(std::int64_t steps) {
  for (std::int64_t s = 0; s < steps; ++s) step();
}

void Simulation::start_gear() {
  auto& gear = std::get<GearPC6>(integrator_);
  const double dt = config_.dt_s;
  if (!forces_current_) evaluate_forces();
  gear.initialize(particles_, dt);
  const ParticleStore original = particles_;
  const bool breaking = forces_.model().breaking;
  forces_.set_breaking(false);
  constexpr int kPasses = 2, kSteps = 3;
  for (int pass = 0; pass < kPasses; ++pass) {
    for (int direction = 0; direction < 2; ++direction) {
      for (int s = 0; s < kSteps; ++s) {
        gear.pre_force(particles_, dt);
        compute_forces(time_s_, nullptr);
        gear.post_force(particles_, dt);
      }
      gear.reverse_time(particles_, dt);
    }
    particles_ = original;
    gear.reseed_low_orders(particles_, dt);
  }
  forces_.set_breaking(breaking);
  compute_forces(time_s_, nullptr);  // forces of the restored state
}

SimulationState Simulation::capture() const {
  SimulationState s;
  s.particles = particles_;
  s.intact = beams_.intact;
  if (const auto* gear = std::get_if<GearPC6>(&integrator_)) s.integrator = gear->save();
  s.time_s = time_s_;
  s.step_index = step_index_;
  s.dissipated_J = dissipated_J_;
  s.dissipated_power_W = forces_.dissipated_power_W();
  s.beam_nonconservative_work_J = beam_nonconservative_work_J_;
  s.beam_nonconservative_power_W = forces_.beam_nonconservative_power_W();
  s.forces_current = forces_current_;
  s.breaks = breaks_;
  return s;
}

void Simulation::restore(const SimulationState& s) {
  if (s.particles.size() != particles_.size() || s.intact.size() != beams_.size())
    throw std::invalid_argument("restore: the state has " + std::to_string(s.particles.size()) +
                                " spheres and " + std::to_string(s.intact.size()) +
                                " beams; this simulation has " + std::to_string(particles_.size()) +
                                " and " + std::to_string(beams_.size()));
  particles_ = s.particles;
  store_changed_ = true;  // checked (and Gear histories compared) at the next step
  beams_.intact = s.intact;
  forces_.sort_beams_by_state(beams_);  // beams broken since the capture are intact again
  if (auto* gear = std::get_if<GearPC6>(&integrator_))
    gear->load(s.integrator, particles_.size());
  else if (!s.integrator.empty())
    throw std::invalid_argument("restore: the state carries an integrator history; velocity Verlet keeps none");
  time_s_ = s.time_s;
  step_index_ = s.step_index;
  dissipated_J_ = s.dissipated_J;
  forces_.restore_dissipated_power(s.dissipated_power_W);
  beam_nonconservative_work_J_ = s.beam_nonconservative_work_J;
  forces_.restore_beam_nonconservative_power(s.beam_nonconservative_power_W);
  forces_current_ = s.forces_current;
  breaks_ = s.breaks;
  // A non-conservative law's work over the next step needs this state's forces in the field: the
  // same evaluation as when the state was saved (breaking off: its breaks are in `intact`).
  if (forces_current_ && forces_.model().beams && !forces_.model().beams->conservative()) {
    const bool breaking = forces_.model().breaking;
    forces_.set_breaking(false);
    compute_forces(time_s_, nullptr);
    forces_.set_breaking(breaking);
    particles_.force_N = s.particles.force_N;  // equal bits; kept as saved
    particles_.torque_N_m = s.particles.torque_N_m;
    forces_.restore_dissipated_power(s.dissipated_power_W);
    forces_.restore_beam_nonconservative_power(s.beam_nonconservative_power_W);
  }
}

KineticEnergy Simulation::kinetic_energy() const {
  KineticEnergy k;
  const auto& p = particles_;
  for (std::size_t i = 0; i < p.size(); ++i) {
    k.translation_J += 0.5 * p.mass_kg[i] * p.velocity_m_s[i].squaredNorm();
    k.rotation_J += 0.5 * p.inertia_kg_m2[i] * p.angular_velocity_rad_s[i].squaredNorm();
  }
  return k;
}

}  // namespace fragsim
