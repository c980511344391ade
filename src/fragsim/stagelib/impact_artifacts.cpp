#include "fragsim/stagelib/impact_artifacts.hpp"

#include <cmath>
#include <cstdio>

#include "fragsim/io/xdmf.hpp"
#include "fragsim/stagelib/input_checks.hpp"

namespace fragsim::stagelib {

namespace {
/// Attributes must be finite; a quantity that could not be measured is recorded as -1.
double measured(double v) { return std::isfinite(v) ? v : -1.0; }

std::string snapshot_group(std::size_t k) {
  char group[32];
  std::snprintf(group, sizeof group, "%04zu", k);
  return group;
}

// ---- the schema (SPEC §4, §5.2): one function per group --------------------------------------

/// The spheres, their initial and final state and the beams' topology: what `label` reads back.
template <class V, class Ids, class Values, class Positions, class Ends, class Flags>
void describe_state(V& v, Ids& id, Values& radius_m, Values& mass_kg, Positions& initial_m, Positions& final_m,
                    Positions& final_velocity_m_s, Ends& end_i, Ends& end_j, Flags& intact) {
  v.group("particles", [&] {
    v.data("id", "1", id, "N", "as in the specimen");
    v.data("radius_m", "m", radius_m, "N", "as in the specimen");
    v.data("mass_kg", "kg", mass_kg, "N", "as in the specimen");
  });
  v.group("initial", [&] {
    v.data("position_m", "m", initial_m, "N", "after the realization's rotation and placement on the plate");
  });
  v.group("final", [&] {
    v.data("position_m", "m", final_m, "N", "at the end of the run");
    v.data("velocity_m_s", "m/s", final_velocity_m_s, "N", "at the end of the run");
  });
  v.group("beams", [&] {
    v.data("end_i", "1", end_i, "M", "topology: rows of `/particles`");
    v.data("end_j", "1", end_j, "M", "topology: rows of `/particles`");
    v.data("intact", "1", intact, "M", "final state (1 intact)");
  });
}

template <class V, class B>
void describe_thresholds(V& v, B& beams) {
  v.group("beams", [&] {
    v.data("strain_threshold", "1", beams.strain_threshold, "M", "the realization's thresholds (P6)");
    v.data("rotation_threshold_rad", "rad", beams.rotation_threshold_rad, "M", "the realization's thresholds (P6)");
  });
}

template <class V, class S>
void describe_series(V& v, S& s) {
  v.group("series", [&] {
    v.data("time_s", "s", s.time_s, "S",
           "every `series_interval_steps` from t = 0, and the last step of the run (a quiet end falls between two rows)");
    v.data("kinetic_J", "J", s.kinetic_J, "S", "energy terms; balance: kinetic + elastic + dissipated + released "
           "− break_contact − beam_nonconservative_work = E(0)");
    v.data("beam_elastic_J", "J", s.beam_elastic_J, "S", "beams (for the printed (P3): U of its frame-element moments)");
    v.data("contact_elastic_J", "J", s.contact_elastic_J, "S", "Hertz contacts");
    v.data("dissipated_J", "J", s.dissipated_J, "S", "by contact damping and friction");
    v.data("broken_released_J", "J", s.broken_released_J, "S", "elastic energy of the broken beams");
    v.data("break_contact_J", "J", s.break_contact_J, "S", "Hertz energy breaking switched on");
    v.data("beam_nonconservative_work_J", "J", s.beam_nonconservative_work_J, "S",
           "work of the printed (P3)'s missing shear (0 for the conservative laws)");
    v.data("plate_force_N", "N", s.plate_force_N, "S", "total force of the plate");
    v.data("center_of_mass_z_m", "m", s.center_of_mass_z_m, "S",
           "height of the spheres' centre of mass (the speed-accuracy map's trajectory)");
    v.data("broken_count", "1", s.broken_count, "S", "beams broken so far");
  });
}

template <class V, class Events>
void describe_breaks(V& v, std::string_view group, Events& b) {
  v.group(group, [&] {
    v.template column<double>("time_s", "s", b, [](auto& e) -> auto& { return e.time_s; }, "B",
                              "every break event, in time then beam order");
    v.template column<std::int32_t>("beam", "1", b, [](auto& e) -> auto& { return e.beam; }, "B", "row of `/beams`");
    v.template column<Vec3>("midpoint_m", "m", b, [](auto& e) -> auto& { return e.midpoint_m; }, "B",
                            "beam midpoint when it broke");
    v.template column<double>("strain", "1", b, [](auto& e) -> auto& { return e.strain; }, "B", "(P5) strain");
    v.template column<double>("angle_rad", "rad", b, [](auto& e) -> auto& { return e.angle_rad; }, "B",
                              "max(theta_i, theta_j)");
    v.template column<std::uint8_t>("mode", "1", b, [](auto& e) -> auto& { return e.mode; }, "B",
                                    "0 stretching, 1 bending, 2 compression dominated (P5; 2 only with "
                                    "`strain_term = \"squared\"`)");
    v.template column<double>("released_energy_J", "J", b, [](auto& e) -> auto& { return e.released_energy_J; }, "B",
                              "elastic energy the beam held");
    v.template column<double>("contact_energy_J", "J", b, [](auto& e) -> auto& { return e.contact_energy_J; }, "B",
                              "Hertz energy the unbonded pair holds at once");
  });
}

/// `data`: false reads the snapshot times only.
template <class V, class Snapshots>
void describe_snapshots(V& v, Snapshots& snaps, bool data = true) {
  v.size_attr("n_snapshots", snaps, "", "snapshots recorded");
  v.group("snapshots", [&] {
    v.each("NNNN", snaps, [](std::size_t k, const auto&) { return snapshot_group(k); }, [&](auto& s) {
      v.attr("time_s", s.time_s, "the snapshot's time");
      if (!data) return;
      v.data("position_m", "m", s.position_m, "N",
             "every `snapshot_interval_steps` for the first `snapshot_realizations`");
      v.data("velocity_m_s", "m/s", s.velocity_m_s, "N", "");
      v.data("acceleration_m_s2", "m/s^2", s.acceleration_m_s2, "N", "|F| / m");
    });
  });
}

template <class V, class H>
void describe_hertz(V& v, H& hertz) {
  v.group("hertz", [&] {
    v.data("time_s", "s", hertz.time_s, "S", "CVODE Hertz reference at the series times (relative to first contact)");
    v.data("approach_m", "m", hertz.approach_m, "S", "its approach");
    v.data("elastic_energy_J", "J", hertz.elastic_energy_J, "S", "its elastic energy (2/5) k_H x^(5/2)");
  });
}

template <class V, class A>
void describe_attributes(V& v, A& a) {
  v.attr("speed_m_s", a.speed_m_s, "impact speed");
  v.attr("realization_seed", a.realization_seed, "the realization");
  v.attr("integrator", a.integrator, "`velocity_verlet` or `gear_pc6`");
  v.attr("dt_s", a.dt_s, "time step");
  v.attr("dt_critical_s", a.dt_critical_s, "critical step");
  v.attr("plate_z_m", a.plate_z_m, "height of the plate");
  v.attr("wave_threshold_m_s2", a.wave_threshold_m_s2, "front threshold of `/wave`");
  v.attr("specimen_diameter_m", a.specimen_diameter_m, "D: the carving diameter; the wave fit uses h <= 0.8 D");
  v.attr("end_reason", a.end_reason, "`quiet`: no break for the quiet time and the plate force below "
         "`impact.scene.quiet_force_fraction` of its peak; or `max_time`");
  v.attr("quiet_time_s", a.quiet_time_s, "the stop rule's quiet time as used (`quiet_time_s`, or "
         "`quiet_contact_times` Hertz contact times)");
  v.attr("end_time_s", a.end_time_s, "");
  v.attr("steps", a.steps, "");
  v.attr("first_contact_time_s", a.first_contact_time_s, "");
  v.attr("n_broken", a.n_broken, "");
  v.attr("n_beams", a.n_beams, "");
  v.attr("peak_plate_force_N", a.peak_plate_force_N, "");
  v.attr("contact_time_s", a.contact_time_s, "first contact until the plate force falls below 1 % of its peak");
  v.attr("pulse_fwhm_s", a.pulse_fwhm_s, "the main force pulse: full width at half of the peak force");
  v.attr("dissipated_J", a.dissipated_J, "at the end");
  v.attr("beam_nonconservative_work_J", a.beam_nonconservative_work_J, "at the end");
  v.attr("wave_speed_m_s", a.wave_speed_m_s, "");
  v.attr("wave_speed_stderr_m_s", a.wave_speed_stderr_m_s, "");
  v.attr("wave_points", a.wave_points, "");
  v.attr("energy_balance_max_rel_error", a.energy_balance_max_rel_error, "");
  v.attr("initial_kinetic_J", a.initial_kinetic_J, "");
  v.attr("hertz_contact_time_s", a.hertz_contact_time_s, "");
  v.attr("hertz_contact_time_closed_form_s", a.hertz_contact_time_closed_form_s, "");
  v.attr("hertz_max_approach_m", a.hertz_max_approach_m, "");
}

/// The whole of fragsim.impact, from the run's parts.
template <class V, class P, class Positions, class B, class S, class Events, class Snapshots, class Arrival, class H,
          class A>
void describe_impact(V& v, P& particles, Positions& initial, B& beams, S& series, Events& breaks, Snapshots& snaps,
                     Arrival& arrival, H& hertz, A& attributes) {
  describe_state(v, particles.id, particles.radius_m, particles.mass_kg, initial, particles.position_m,
                 particles.velocity_m_s, beams.end_i, beams.end_j, beams.intact);
  describe_thresholds(v, beams);
  describe_series(v, series);
  describe_breaks(v, "breaks", breaks);
  describe_snapshots(v, snaps);
  v.group("wave", [&] {
    v.data("arrival_time_s", "s", arrival, "N", "first time |a| exceeded the front threshold (−1: never)");
  });
  describe_hertz(v, hertz);
  describe_attributes(v, attributes);
}

/// A checkpoint's /state: the spheres' state (N rows), the beams' (M rows), the run's counters and
/// the list of the integrator's opaque arrays (I rows), which are written beside it.
template <class V, class S>
void describe_checkpoint_state(V& v, S& s) {
  auto& st = s.simulation;
  auto& p = st.particles;
  v.group("state", [&] {
    v.data("position_m", "m", p.position_m, "N", "");
    v.data("velocity_m_s", "m/s", p.velocity_m_s, "N", "");
    v.data("orientation", "1", p.orientation, "N", "");
    v.data("angular_velocity_rad_s", "rad/s", p.angular_velocity_rad_s, "N", "");
    v.data("force_N", "N", p.force_N, "N", "");
    v.data("torque_N_m", "N*m", p.torque_N_m, "N", "");
    v.data("intact", "1", st.intact, "M", "");
    v.data("arrival_time_s", "s", s.arrival_time_s, "N", "");
    v.attr("time_s", st.time_s, "");
    v.attr("step_index", st.step_index, "");
    v.attr("dissipated_J", st.dissipated_J, "");
    v.attr("dissipated_power_W", st.dissipated_power_W, "");
    v.attr("beam_nonconservative_work_J", st.beam_nonconservative_work_J, "");
    v.attr("beam_nonconservative_power_W", st.beam_nonconservative_power_W, "");
    v.attr("forces_current", st.forces_current, "");
    v.attr("first_contact_time_s", s.first_contact_time_s, "");
    v.attr("released_J", s.released_J, "");
    v.attr("break_contact_J", s.break_contact_J, "");
    v.attr("breaks_counted", s.breaks_counted, "");
    // The integrator's history, opaque: one dataset per array under /state/integrator/, named here.
    auto& arrays = st.integrator.arrays;
    v.text_column("integrator_arrays", arrays, [](auto& a) -> auto& { return a.name; }, "I",
                  "the datasets under `integrator/` (none for Verlet)");
    v.text_column("integrator_units", arrays, [](auto& a) -> auto& { return a.units; }, "I", "their units");
    v.template column<std::int64_t>("integrator_widths", "1", arrays, [](auto& a) -> auto& { return a.width; }, "I",
                                    "their doubles per sphere");
  });
}

void check_break_modes(const io::ArtifactReader& r, const std::string& group, const std::vector<BreakEvent>& b) {
  for (std::size_t k = 0; k < b.size(); ++k)
    if (static_cast<std::uint8_t>(b[k].mode) > static_cast<std::uint8_t>(BreakMode::compression))
      throw io::ArtifactError(r.path().string() + ": " + group + "/mode[" + std::to_string(k) + "] = " +
                              std::to_string(static_cast<unsigned>(b[k].mode)) + " is no break mode (0, 1 or 2)");
}
}  // namespace

ImpactAttributes impact_attributes(const scenes::ImpactRun& run, const scenes::ImpactSummary& sum,
                                   const scenes::HertzReference& hertz) {
  const auto& c = run.config();
  ImpactAttributes a;
  a.speed_m_s = c.speed_m_s;
  a.realization_seed = static_cast<std::int64_t>(c.realization_seed);
  a.integrator = std::string(to_string(c.integrator));
  a.dt_s = c.dt_s;
  a.dt_critical_s = run.simulation().time_step().dt_critical_s;
  a.plate_z_m = run.plate_z_m();
  a.wave_threshold_m_s2 = run.wave_threshold_m_s2();
  a.specimen_diameter_m = run.diameter_m();
  a.end_reason = sum.end_reason;
  a.quiet_time_s = c.quiet_time_s;
  a.end_time_s = sum.end_time_s;
  a.steps = sum.steps;
  a.first_contact_time_s = sum.first_contact_time_s;
  a.n_broken = static_cast<std::int64_t>(sum.broken);
  a.n_beams = static_cast<std::int64_t>(sum.beams);
  a.peak_plate_force_N = sum.peak_plate_force_N;
  a.contact_time_s = measured(sum.contact_time_s);
  a.pulse_fwhm_s = measured(sum.pulse_fwhm_s);
  a.dissipated_J = sum.dissipated_J;
  a.beam_nonconservative_work_J = sum.beam_nonconservative_work_J;
  a.wave_speed_m_s = measured(sum.wave_speed_m_s);
  a.wave_speed_stderr_m_s = measured(sum.wave_speed_stderr_m_s);
  a.wave_points = static_cast<std::int64_t>(sum.wave_points);
  a.energy_balance_max_rel_error = sum.energy_balance_max_rel_error;
  a.initial_kinetic_J = sum.initial_kinetic_J;
  a.hertz_contact_time_s = measured(hertz.contact_time_s);
  a.hertz_contact_time_closed_form_s = hertz.contact_time_closed_form_s;
  a.hertz_max_approach_m = hertz.max_approach_m;
  return a;
}

void write_impact(const std::filesystem::path& target, const scenes::ImpactRun& run,
                  const scenes::ImpactSummary& sum, const scenes::HertzReference& hertz,
                  io::Provenance provenance) {
  provenance.schema_name = kImpactSchema;
  provenance.schema_version = kImpactVersion;
  io::ArtifactWriter w(target, provenance);
  io::schema::Writer v(w);
  const Simulation& sim = run.simulation();
  const ImpactAttributes attributes = impact_attributes(run, sum, hertz);
  describe_impact(v, sim.particles(), run.initial_positions_m(), sim.beams(), run.series(), sim.break_events(),
                  run.snapshots(), run.arrival_time_s(), hertz, attributes);
  w.commit();
  std::vector<io::XdmfPointSet> sets{{"final", "final/position_m", {"final/velocity_m_s", "particles/radius_m"}, {}},
                                     {"breaks", "breaks/midpoint_m", {"breaks/time_s", "breaks/mode"}, {}}};
  // the snapshots as a temporal collection; the fragments' sidecar adds fragment ids
  io::XdmfTimeSeries snapshots{"snapshots", {}, {}, {"particles/radius_m"}};
  for (std::size_t k = 0; k < run.snapshots().size(); ++k) {
    const std::string g = "snapshots/" + snapshot_group(k);
    snapshots.steps.push_back({g, g + "/position_m", {g + "/velocity_m_s", g + "/acceleration_m_s2"}, run.snapshots()[k].time_s});
  }
  io::write_xdmf_sidecar(target, sets, {snapshots});
}

std::vector<double> ImpactOutcome::snapshot_time_s() const {
  std::vector<double> t;
  for (const auto& s : snapshots) t.push_back(s.time_s);
  return t;
}

ImpactOutcome read_impact_outcome(const io::ArtifactReader& r) {
  ImpactOutcome o;
  io::schema::Reader v(r);
  describe_state(v, o.id, o.radius_m, o.mass_kg, o.initial_position_m, o.final_position_m, o.final_velocity_m_s,
                 o.end_i, o.end_j, o.intact);
  const std::size_t n = o.id.size(), m = o.end_i.size();
  // Physical ranges: the labelling indexes particles by the beams' ends.
  check_particle_ids(r, "particles/id", o.id);
  check_positive(r, "particles/radius_m", o.radius_m, "m");
  check_positive(r, "particles/mass_kg", o.mass_kg, "kg");
  for (std::size_t k = 0; k < m; ++k)
    for (const auto* end : {&o.end_i, &o.end_j})
      if ((*end)[k] < 0 || static_cast<std::size_t>((*end)[k]) >= n)
        refuse_row(r, end == &o.end_i ? "beams/end_i" : "beams/end_j", k,
                   std::to_string((*end)[k]) + ", expected a particle row in [0, " + std::to_string(n) + ")");
  o.attributes.speed_m_s = checked_attribute(r, "/", "speed_m_s", 0.0, HUGE_VAL, true, "> 0 m/s");
  describe_breaks(v, "breaks", o.breaks);
  check_break_modes(r, "breaks", o.breaks);
  // A broken beam is not intact at the end (the labelling counts on it).
  for (std::size_t e = 0; e < o.breaks.size(); ++e) {
    const std::int32_t k = o.breaks[e].beam;
    if (k < 0 || static_cast<std::size_t>(k) >= m)
      refuse_row(r, "breaks/beam", e, std::to_string(k) + ", expected a beam row in [0, " + std::to_string(m) + ")");
    if (o.intact[static_cast<std::size_t>(k)] != 0)
      refuse_row(r, "beams/intact", static_cast<std::size_t>(k),
                 std::to_string(o.intact[static_cast<std::size_t>(k)]) + ", but /breaks/beam row " + std::to_string(e) +
                     " breaks this beam: expected 0");
    o.break_time_s.push_back(o.breaks[e].time_s);
    o.break_beam.push_back(k);
    o.break_midpoint_m.push_back(o.breaks[e].midpoint_m);
  }
  describe_attributes(v, o.attributes);
  describe_snapshots(v, o.snapshots, false);
  return o;
}

void write_impact_checkpoint(const std::filesystem::path& target, const scenes::ImpactRunState& s,
                             io::Provenance provenance) {
  provenance.schema_name = kImpactCheckpointSchema;
  provenance.schema_version = kImpactCheckpointVersion;
  io::ArtifactWriter w(target, provenance);
  io::schema::Writer v(w);
  describe_checkpoint_state(v, s);
  for (const IntegratorState::Rows& a : s.simulation.integrator.arrays)
    w.write_rows("state/integrator/" + a.name, std::span<const double>(a.values), static_cast<std::size_t>(a.width),
                 a.units);
  describe_breaks(v, "state/breaks", s.simulation.breaks);
  describe_series(v, s.series);
  describe_snapshots(v, s.snapshots);
  w.commit();
}

scenes::ImpactRunState read_impact_checkpoint(const io::ArtifactReader& r, const ParticleStore& spheres,
                                              std::size_t m) {
  scenes::ImpactRunState s;
  SimulationState& st = s.simulation;
  st.particles = spheres;  // ids, radii, masses, inertia, mobility: fixed by the specimen
  const std::size_t n = spheres.size();
  io::schema::Reader v(r);
  v.size("N", n);
  v.size("M", m);
  describe_checkpoint_state(v, s);
  for (IntegratorState::Rows& a : st.integrator.arrays) {
    if (a.width < 1 || a.width > 64)
      throw io::ArtifactError(r.path().string() + ": /state/integrator_widths: " + std::to_string(a.width) + " for '" +
                              a.name + "', expected 1 to 64 doubles per sphere");
    a.values = r.read_rows<double>("state/integrator/" + a.name, static_cast<std::size_t>(a.width), a.units, n);
  }
  describe_breaks(v, "state/breaks", st.breaks);
  check_break_modes(r, "state/breaks", st.breaks);
  describe_series(v, s.series);
  describe_snapshots(v, s.snapshots);
  return s;
}

ImpactAttributes read_impact_attributes(const io::ArtifactReader& r) {
  ImpactAttributes a;
  io::schema::Reader v(r);
  describe_attributes(v, a);
  return a;
}

scenes::ImpactSeries read_impact_series(const io::ArtifactReader& r) {
  scenes::ImpactSeries series;
  io::schema::Reader v(r);
  describe_series(v, series);
  return series;
}

std::vector<io::schema::Field> impact_fields() {
  io::schema::Catalogue v;
  ParticleStore particles;
  std::vector<Vec3> initial;
  BeamStore beams;
  scenes::ImpactSeries series;
  std::vector<BreakEvent> breaks;
  std::vector<scenes::ImpactSnapshot> snaps;
  std::vector<double> arrival;
  scenes::HertzReference hertz{};
  ImpactAttributes attributes;
  describe_impact(v, particles, initial, beams, series, breaks, snaps, arrival, hertz, attributes);
  return v.fields();
}

}  // namespace fragsim::stagelib
