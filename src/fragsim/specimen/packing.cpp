#include "fragsim/specimen/packing.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

#include "fragsim/engine/simulation.hpp"
#include "fragsim/engine/weibull.hpp"

namespace fragsim::specimen {

namespace {
/// Hertz overlap of the hardest expected collision (smallest spheres are lightest, largest are
/// stiffest: a bound) at relative speed `speed`.
double collision_overlap(const ParticleStore& p, double modulus, double speed) {
  double r_max = 0.0, m_min = HUGE_VAL;
  for (std::size_t i = 0; i < p.size(); ++i) {
    r_max = std::max(r_max, p.radius_m[i]);
    m_min = std::min(m_min, p.mass_kg[i]);
  }
  const HertzContactLaw law{modulus};
  return hertz_max_overlap(law.hertz_stiffness(0.5 * r_max), 0.5 * m_min, speed);
}

double chosen_dt(const ParticleStore& p, const ForceModel& model, double overlap, double fraction) {
  return fraction_of_critical_step(fraction, IntegratorKind::velocity_verlet,
                                   estimate_max_frequency(p, BeamStore{}, model, overlap, 1));
}

/// Hertz (P1) holds for overlaps small against the radius; a phase whose hardest collision would
/// overlap a sphere by its whole radius cannot be resolved by any step.
void check_overlap(const ParticleStore& p, double overlap, double speed, const std::string& field,
                   const char* phase) {
  double r_min = HUGE_VAL;
  for (double r : p.radius_m) r_min = std::min(r_min, r);
  if (overlap >= r_min) {
    std::ostringstream msg;
    msg << "the " << phase << "'s hardest collision (" << speed << " m/s) would overlap two spheres by "
        << overlap << " m, more than a sphere's radius " << r_min << " m: Hertz contact cannot hold";
    throw PackingError(field, msg.str());
  }
}

/// The Simulation of phase `phase` ("gas" or "compaction"), with its damped time-step check
/// (timestep.hpp) named by the setting that dominates: the drag, the contact damping (the
/// compaction's keys), or, undamped, the phase's dt_fraction.
Simulation phase_simulation(ParticleStore&& p, const ForceModel& model, const SimulationConfig& cfg,
                            const std::string& phase) {
  try {
    return Simulation(std::move(p), BeamStore{}, model, cfg);
  } catch (const UnstableTimeStep& e) {
    switch (e.bound().damping_source) {
      case DampingSource::drag:
        throw PackingError(phase + ".drag_rate_1_s", std::string("the drag is too strong for the phase's time step: ") + e.what());
      case DampingSource::normal_contact:
      case DampingSource::tangential_contact:
        throw PackingError(phase + ".damping_normal",
                           std::string("the contact damping is too strong for the phase's time step: ") + e.what());
      case DampingSource::none:
        break;
    }
    throw PackingError(phase + ".dt_fraction", std::string("the phase's time step is unstable: ") + e.what());
  }
}

/// After the compaction: throws PackingError unless the spheres gathered (every sphere within
/// twice the radius of a ball of their volume `volume` at solid fraction 0.5, plus two diameters
/// of rough surface) into a dense packing (see below).
void check_packed(const ParticleStore& p, const Vec3& centre, double volume, double diameter_large_m) {
  const double gathered_m = 2.0 * std::cbrt(3.0 * volume / (4.0 * std::numbers::pi * 0.5)) + 2.0 * diameter_large_m;
  double farthest = 0.0;
  for (const Vec3& x : p.position_m) farthest = std::max(farthest, (x - centre).norm());
  // Dense? The solid fraction inside the rms radius (a uniform ball's r_rms = sqrt(3/5) R holds
  // the packing's own fraction): above 0.45 for a packing (measured 0.67-0.70 at the tiny
  // scale), 1/box_volume_factor for a gas that never gathered.
  double r2 = 0.0;
  for (const Vec3& x : p.position_m) r2 += (x - centre).squaredNorm();
  const double r_rms = std::sqrt(r2 / static_cast<double>(p.size()));
  double inside = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if ((p.position_m[i] - centre).norm() <= r_rms)
      inside += 4.0 / 3.0 * std::numbers::pi * std::pow(p.radius_m[i], 3);
  const double core_fraction = inside / (4.0 / 3.0 * std::numbers::pi * r_rms * r_rms * r_rms);
  if (!(core_fraction >= 0.45)) {
    std::ostringstream msg;
    msg << "the compaction did not pack the spheres: the solid fraction inside their rms radius is " << core_fraction
        << ", below 0.45 (a packing holds 0.55-0.70); check compaction.dt_fraction, acceleration_m_s2, "
        << "min_steps and max_steps";
    throw PackingError("compaction.dt_fraction", msg.str());
  }
  if (!(farthest <= gathered_m)) {
    std::ostringstream msg;
    msg << "the compaction did not gather the spheres: one lies " << farthest << " m from the centre, more than "
        << gathered_m << " m (twice the radius of a packing of solid fraction 0.5); check "
        << "compaction.acceleration_m_s2, drag_rate_1_s and max_steps";
    throw PackingError("compaction.acceleration_m_s2", msg.str());
  }
}

/// Runs up to `max_steps` steps of `model` on `p` (velocity Verlet), sorting the store in space
/// (spatial_order, cells of `cell_m`) first and every `sort_interval` steps (0: only first), and
/// calls `every_100(sim, step)` every 100 steps: true stops the run. Returns the steps done; adds
/// the wall time per phase to `times`.
std::int64_t run_sorted(ParticleStore& p, const ForceModel& model, const SimulationConfig& cfg,
                        const std::string& phase, std::int64_t max_steps, std::int64_t sort_interval, double cell_m,
                        const std::function<bool(const Simulation&, std::int64_t)>& every_100,
                        PhaseTimes& times) {
  std::int64_t s = 0;
  while (true) {
    // In the periodic gas, sort the images in the box (contacts see the nearest image anyway).
    if (model.periodic_box)
      for (auto& x : p.position_m) x = model.periodic_box->wrap(x);
    p.reorder(spatial_order(p, cell_m));
    Simulation sim = phase_simulation(std::move(p), model, cfg, phase);
    const std::int64_t segment_end = sort_interval > 0 ? std::min(max_steps, s + sort_interval) : max_steps;
    bool stop = false;
    for (; s < segment_end && !stop; ++s) {
      sim.step();
      if (s % 100 == 0 && every_100) stop = every_100(sim, s);
    }
    const PhaseTimes t = sim.phase_times();
    times.neighbors_s += t.neighbors_s;
    times.contacts_s += t.contacts_s;
    times.integration_s += t.integration_s;
    times.neighbor_builds += t.neighbor_builds;
    p = sim.release_particles();
    if (stop) return s - 1;  // the step that stopped it counts as the last done, as before
    if (s >= max_steps) return s;
  }
}
}  // namespace

PackingResult pack(const SphereMix& mix, double contact_modulus_Pa, const GasPhase& gas,
                   const CompactionPhase& compaction, std::uint64_t seed, const ProgressFn& progress) {
  Rng rng(seed);
  ParticleStore p;
  // Sizes first (so the box follows from the drawn volume), then a cubic lattice.
  std::vector<double> radius(mix.count);
  double volume = 0.0;
  for (int k = 0; k < mix.count; ++k) {
    const double d = rng.uniform() < 0.5 ? mix.diameter_large_m : mix.diameter_ratio * mix.diameter_large_m;
    radius[k] = 0.5 * d;
    volume += std::numbers::pi * d * d * d / 6.0;
  }
  const double box = std::cbrt(gas.box_volume_factor * volume);
  const int side = static_cast<int>(std::ceil(std::cbrt(static_cast<double>(mix.count))));
  const double spacing = box / side;
  if (spacing <= mix.diameter_large_m) {
    std::ostringstream msg;
    msg << "a box of " << gas.box_volume_factor << " times the spheres' volume puts the initial lattice's " << side
        << "^3 sites " << spacing << " m apart, no more than a large sphere's diameter " << mix.diameter_large_m
        << " m: neighbours start overlapping; a gas needs a larger box";
    throw PackingError("gas.box_volume_factor", msg.str());
  }
  for (int k = 0; k < mix.count; ++k) {
    const int x = k % side, y = (k / side) % side, z = k / (side * side);
    p.add_sphere(spacing * Vec3(x + 0.5, y + 0.5, z + 0.5), radius[k], mix.density_kg_m3);
    // Uniform direction: z = 2u - 1, azimuth 2 pi v.
    const double cz = 2.0 * rng.uniform() - 1.0, az = 2.0 * std::numbers::pi * rng.uniform();
    const double s = std::sqrt(std::max(0.0, 1.0 - cz * cz));
    p.velocity_m_s.back() = gas.speed_m_s * Vec3(s * std::cos(az), s * std::sin(az), cz);
  }
  // No net momentum.
  Vec3 momentum = Vec3::Zero();
  double mass = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    momentum += p.mass_kg[i] * p.velocity_m_s[i];
    mass += p.mass_kg[i];
  }
  for (auto& v : p.velocity_m_s) v -= momentum / mass;

  PackingResult out;
  out.box_length_m = box;
  out.compaction_field = CentralField{Vec3::Constant(0.5 * box), compaction.acceleration_m_s2,
                                      compaction.core_radius_diameters * mix.diameter_large_m};

  // Gas: elastic, frictionless contacts in a periodic box.
  {
    ForceModel model;
    model.contacts = HertzContactLaw{contact_modulus_Pa};
    model.periodic_box = PeriodicBox{Vec3::Zero(), Vec3::Constant(box)};
    const double overlap = collision_overlap(p, contact_modulus_Pa, 4.0 * gas.speed_m_s);
    check_overlap(p, overlap, 4.0 * gas.speed_m_s, "gas.speed_m_s", "gas");
    SimulationConfig cfg;
    cfg.dt_s = chosen_dt(p, model, overlap, gas.dt_fraction);
    cfg.contact_overlap_ref_m = overlap;
    cfg.neighbor_skin_m = gas.skin_diameters * mix.diameter_large_m;
    if (gas.steps > 0)
      run_sorted(p, model, cfg, "gas", gas.steps, gas.sort_interval_steps, mix.diameter_large_m,
                 [&](const Simulation&, std::int64_t s) {
                   if (progress) progress("gas", s, gas.steps);
                   return false;
                 },
                 out.phase_times);
    out.dt_gas_s = cfg.dt_s;
    out.gas_steps = gas.steps;
    for (auto& x : p.position_m) x = model.periodic_box->wrap(x);
  }

  // Compaction: constant centripetal field, damped contacts and drag, open space.
  {
    ForceModel model;
    model.contacts = HertzContactLaw{contact_modulus_Pa, compaction.damping_normal, 0.0,
                                     compaction.friction_coefficient};
    if (compaction.friction_coefficient > 0.0) model.contacts->damping_tangential = compaction.damping_normal;
    model.central_field = out.compaction_field;
    model.drag_rate_1_s = compaction.drag_rate_1_s;
    // Fastest infall: free fall over half the box, or the drag's terminal speed a / rate if
    // slower (from rest, the speed stays below it).
    double infall = std::sqrt(compaction.acceleration_m_s2 * box);
    if (compaction.drag_rate_1_s > 0.0) infall = std::min(infall, compaction.acceleration_m_s2 / compaction.drag_rate_1_s);
    const double overlap = collision_overlap(p, contact_modulus_Pa, 2.0 * infall);
    check_overlap(p, overlap, 2.0 * infall, "compaction.acceleration_m_s2", "compaction");
    SimulationConfig cfg;
    cfg.dt_s = chosen_dt(p, model, overlap, compaction.dt_fraction);
    cfg.contact_overlap_ref_m = overlap;
    cfg.contacts_per_sphere = 1;
    cfg.neighbor_skin_m = compaction.skin_diameters * mix.diameter_large_m;
    for (auto& v : p.velocity_m_s) v.setZero();
    const std::int64_t s = run_sorted(
        p, model, cfg, "compaction", compaction.max_steps, compaction.sort_interval_steps, mix.diameter_large_m,
        [&](const Simulation& sim, std::int64_t step) {
          if (progress) progress("compaction", step, compaction.max_steps);
          return step >= compaction.min_steps && rms_speed(sim.particles()) < compaction.stop_speed_m_s;
        },
        out.phase_times);
    out.dt_compaction_s = cfg.dt_s;
    out.compaction_steps = s;
    out.final_max_speed_m_s = max_speed(p);
    out.final_rms_speed_m_s = rms_speed(p);
    out.settled = out.final_rms_speed_m_s < compaction.stop_speed_m_s;
    p.reorder(spatial_order(p, mix.diameter_large_m));  // the specimens and impacts walk it in order
    // A run that stopped at max_steps says so (settled = 0, and bond refuses a loose carving); one
    // that claims to have settled must have packed (a tiny dt_fraction "settles" a frozen gas).
    if (out.settled) check_packed(p, out.compaction_field.centre_m, volume, mix.diameter_large_m);
  }
  for (auto& v : p.velocity_m_s) v.setZero();
  for (auto& w : p.angular_velocity_rad_s) w.setZero();
  out.particles = std::move(p);
  return out;
}

}  // namespace fragsim::specimen
