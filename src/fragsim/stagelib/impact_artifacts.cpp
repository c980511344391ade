#include "fragsim/stagelib/impact_artifacts.hpp"

#include <cmath>
#include <cstdio>

#include "fragsim/io/xdmf.hpp"

namespace fragsim::stagelib {

namespace {
using Vec3s = std::span<const Vec3>;
/// Attributes must be finite; a quantity that could not be measured is recorded as -1.
double measured(double v) { return std::isfinite(v) ? v : -1.0; }
using Doubles = std::span<const double>;

void write_series(io::ArtifactWriter& w, const scenes::ImpactSeries& s) {
  w.write("series/time_s", Doubles(s.time_s), "s");
  w.write("series/kinetic_J", Doubles(s.kinetic_J), "J");
  w.write("series/beam_elastic_J", Doubles(s.beam_elastic_J), "J");
  w.write("series/contact_elastic_J", Doubles(s.contact_elastic_J), "J");
  w.write("series/dissipated_J", Doubles(s.dissipated_J), "J");
  w.write("series/broken_released_J", Doubles(s.broken_released_J), "J");
  w.write("series/break_contact_J", Doubles(s.break_contact_J), "J");
  w.write("series/plate_force_N", Doubles(s.plate_force_N), "N");
  w.write("series/broken_count", std::span<const std::int64_t>(s.broken_count), "1");
  w.write("series/beam_nonconservative_work_J", Doubles(s.beam_nonconservative_work_J), "J");
  w.write("series/center_of_mass_z_m", Doubles(s.center_of_mass_z_m), "m");
}

scenes::ImpactSeries read_series(const io::ArtifactReader& r) {
  scenes::ImpactSeries s;
  s.time_s = r.read<double>("series/time_s", "s");
  const std::size_t n = s.time_s.size();
  s.kinetic_J = r.read<double>("series/kinetic_J", "J", n);
  s.beam_elastic_J = r.read<double>("series/beam_elastic_J", "J", n);
  s.contact_elastic_J = r.read<double>("series/contact_elastic_J", "J", n);
  s.dissipated_J = r.read<double>("series/dissipated_J", "J", n);
  s.broken_released_J = r.read<double>("series/broken_released_J", "J", n);
  s.break_contact_J = r.read<double>("series/break_contact_J", "J", n);
  s.plate_force_N = r.read<double>("series/plate_force_N", "N", n);
  s.broken_count = r.read<std::int64_t>("series/broken_count", "1", n);
  s.beam_nonconservative_work_J = r.read<double>("series/beam_nonconservative_work_J", "J", n);
  s.center_of_mass_z_m = r.read<double>("series/center_of_mass_z_m", "m", n);
  return s;
}

void write_breaks(io::ArtifactWriter& w, const std::string& group, const std::vector<BreakEvent>& b) {
  std::vector<double> t, strain, angle, energy, contact;
  std::vector<std::int32_t> beam;
  std::vector<std::uint8_t> mode;
  std::vector<Vec3> mid;
  for (const BreakEvent& e : b) {
    t.push_back(e.time_s);
    beam.push_back(e.beam);
    mid.push_back(e.midpoint_m);
    strain.push_back(e.strain);
    angle.push_back(e.angle_rad);
    mode.push_back(static_cast<std::uint8_t>(e.mode));
    energy.push_back(e.released_energy_J);
    contact.push_back(e.contact_energy_J);
  }
  w.write(group + "/time_s", Doubles(t), "s");
  w.write(group + "/beam", std::span<const std::int32_t>(beam), "1");
  w.write(group + "/midpoint_m", Vec3s(mid), "m");
  w.write(group + "/strain", Doubles(strain), "1");
  w.write(group + "/angle_rad", Doubles(angle), "rad");
  w.write(group + "/mode", std::span<const std::uint8_t>(mode), "1");  // 0 stretching, 1 bending, 2 compression
  w.write(group + "/released_energy_J", Doubles(energy), "J");
  w.write(group + "/contact_energy_J", Doubles(contact), "J");
}

std::vector<BreakEvent> read_breaks(const io::ArtifactReader& r, const std::string& group) {
  const auto t = r.read<double>(group + "/time_s", "s");
  const std::size_t n = t.size();
  const auto beam = r.read<std::int32_t>(group + "/beam", "1", n);
  const auto mid = r.read_vec3(group + "/midpoint_m", "m", n);
  const auto strain = r.read<double>(group + "/strain", "1", n);
  const auto angle = r.read<double>(group + "/angle_rad", "rad", n);
  const auto mode = r.read<std::uint8_t>(group + "/mode", "1", n);
  for (std::size_t k = 0; k < n; ++k)
    if (mode[k] > static_cast<std::uint8_t>(BreakMode::compression))
      throw io::ArtifactError(r.path().string() + ": " + group + "/mode[" + std::to_string(k) + "] = " +
                              std::to_string(mode[k]) + " is no break mode (0, 1 or 2)");
  const auto energy = r.read<double>(group + "/released_energy_J", "J", n);
  const auto contact = r.read<double>(group + "/contact_energy_J", "J", n);
  std::vector<BreakEvent> out(n);
  for (std::size_t k = 0; k < n; ++k)
    out[k] = BreakEvent{t[k], beam[k], mid[k], strain[k], angle[k], static_cast<BreakMode>(mode[k]), energy[k], contact[k]};
  return out;
}

void write_snapshots(io::ArtifactWriter& w, const std::vector<scenes::ImpactSnapshot>& snaps) {
  for (std::size_t k = 0; k < snaps.size(); ++k) {
    char group[32];
    std::snprintf(group, sizeof group, "snapshots/%04zu", k);
    const std::string g(group);
    w.write(g + "/position_m", Vec3s(snaps[k].position_m), "m");
    w.write(g + "/velocity_m_s", Vec3s(snaps[k].velocity_m_s), "m/s");
    w.write(g + "/acceleration_m_s2", Doubles(snaps[k].acceleration_m_s2), "m/s^2");
    w.set_attribute(g, "time_s", snaps[k].time_s);
  }
  w.set_attribute("/", "n_snapshots", snaps.size());
}

std::vector<scenes::ImpactSnapshot> read_snapshots(const io::ArtifactReader& r, std::size_t n) {
  std::vector<scenes::ImpactSnapshot> out;
  const auto count = r.int_attribute("/", "n_snapshots");
  for (std::int64_t k = 0; k < count; ++k) {
    char group[32];
    std::snprintf(group, sizeof group, "snapshots/%04lld", static_cast<long long>(k));
    const std::string g(group);
    out.push_back({r.double_attribute(g, "time_s"), r.read_vec3(g + "/position_m", "m", n),
                   r.read_vec3(g + "/velocity_m_s", "m/s", n), r.read<double>(g + "/acceleration_m_s2", "m/s^2", n)});
  }
  return out;
}
}  // namespace

void write_impact(const std::filesystem::path& target, const scenes::ImpactRun& run,
                  const scenes::ImpactSummary& sum, const scenes::HertzReference& hertz,
                  io::Provenance provenance) {
  provenance.schema_name = kImpactSchema;
  provenance.schema_version = kImpactVersion;
  io::ArtifactWriter w(target, provenance);
  const Simulation& sim = run.simulation();
  const ParticleStore& p = sim.particles();
  const BeamStore& b = sim.beams();
  w.write("particles/id", std::span<const std::int64_t>(p.id), "1");
  w.write("particles/radius_m", Doubles(p.radius_m), "m");
  w.write("particles/mass_kg", Doubles(p.mass_kg), "kg");
  w.write("initial/position_m", Vec3s(run.initial_positions_m()), "m");
  w.write("final/position_m", Vec3s(p.position_m), "m");
  w.write("final/velocity_m_s", Vec3s(p.velocity_m_s), "m/s");
  w.write("beams/end_i", std::span<const std::int32_t>(b.end_i), "1");
  w.write("beams/end_j", std::span<const std::int32_t>(b.end_j), "1");
  w.write("beams/intact", std::span<const std::uint8_t>(b.intact), "1");
  w.write("beams/strain_threshold", Doubles(b.strain_threshold), "1");
  w.write("beams/rotation_threshold_rad", Doubles(b.rotation_threshold_rad), "rad");
  write_series(w, run.series());
  write_breaks(w, "breaks", sim.break_events());
  write_snapshots(w, run.snapshots());
  w.write("wave/arrival_time_s", Doubles(run.arrival_time_s()), "s");
  w.write("hertz/time_s", Doubles(hertz.time_s), "s");
  w.write("hertz/approach_m", Doubles(hertz.approach_m), "m");
  w.write("hertz/elastic_energy_J", Doubles(hertz.elastic_energy_J), "J");
  const auto& c = run.config();
  w.set_attribute("/", "speed_m_s", c.speed_m_s);
  w.set_attribute("/", "realization_seed", static_cast<std::int64_t>(c.realization_seed));
  w.set_attribute("/", "integrator", std::string(to_string(c.integrator)));
  w.set_attribute("/", "dt_s", c.dt_s);
  w.set_attribute("/", "dt_critical_s", sim.time_step().dt_critical_s);
  w.set_attribute("/", "plate_z_m", run.plate_z_m());
  w.set_attribute("/", "wave_threshold_m_s2", run.wave_threshold_m_s2());
  w.set_attribute("/", "specimen_diameter_m", run.diameter_m());  // D: wave-fit height limit, bar speed
  w.set_attribute("/", "end_reason", sum.end_reason);
  w.set_attribute("/", "quiet_time_s", c.quiet_time_s);  // as resolved (quiet_contact_times)
  w.set_attribute("/", "end_time_s", sum.end_time_s);
  w.set_attribute("/", "steps", sum.steps);
  w.set_attribute("/", "first_contact_time_s", sum.first_contact_time_s);
  w.set_attribute("/", "n_broken", sum.broken);
  w.set_attribute("/", "n_beams", sum.beams);
  w.set_attribute("/", "peak_plate_force_N", sum.peak_plate_force_N);
  w.set_attribute("/", "contact_time_s", measured(sum.contact_time_s));
  w.set_attribute("/", "pulse_fwhm_s", measured(sum.pulse_fwhm_s));
  w.set_attribute("/", "dissipated_J", sum.dissipated_J);
  w.set_attribute("/", "beam_nonconservative_work_J", sum.beam_nonconservative_work_J);
  w.set_attribute("/", "wave_speed_m_s", measured(sum.wave_speed_m_s));
  w.set_attribute("/", "wave_speed_stderr_m_s", measured(sum.wave_speed_stderr_m_s));
  w.set_attribute("/", "wave_points", sum.wave_points);
  w.set_attribute("/", "energy_balance_max_rel_error", sum.energy_balance_max_rel_error);
  w.set_attribute("/", "initial_kinetic_J", sum.initial_kinetic_J);
  w.set_attribute("/", "hertz_contact_time_s", measured(hertz.contact_time_s));
  w.set_attribute("/", "hertz_contact_time_closed_form_s", hertz.contact_time_closed_form_s);
  w.set_attribute("/", "hertz_max_approach_m", hertz.max_approach_m);
  w.commit();
  std::vector<io::XdmfPointSet> sets{{"final", "final/position_m", {"final/velocity_m_s", "particles/radius_m"}, {}},
                                     {"breaks", "breaks/midpoint_m", {"breaks/time_s", "breaks/mode"}, {}}};
  // the snapshots as a temporal collection; the fragments' sidecar adds fragment ids
  io::XdmfTimeSeries snapshots{"snapshots", {}, {}, {"particles/radius_m"}};
  for (std::size_t k = 0; k < run.snapshots().size(); ++k) {
    char group[32];
    std::snprintf(group, sizeof group, "snapshots/%04zu", k);
    const std::string g(group);
    snapshots.steps.push_back({g, g + "/position_m", {g + "/velocity_m_s", g + "/acceleration_m_s2"}, run.snapshots()[k].time_s});
  }
  io::write_xdmf_sidecar(target, sets, {snapshots});
}

void write_impact_checkpoint(const std::filesystem::path& target, const scenes::ImpactRunState& s,
                             io::Provenance provenance) {
  provenance.schema_name = kImpactCheckpointSchema;
  provenance.schema_version = kImpactCheckpointVersion;
  io::ArtifactWriter w(target, provenance);
  const SimulationState& st = s.simulation;
  const ParticleStore& p = st.particles;
  w.write("state/position_m", Vec3s(p.position_m), "m");
  w.write("state/velocity_m_s", Vec3s(p.velocity_m_s), "m/s");
  w.write("state/orientation", std::span<const Quat>(p.orientation), "1");
  w.write("state/angular_velocity_rad_s", Vec3s(p.angular_velocity_rad_s), "rad/s");
  w.write("state/force_N", Vec3s(p.force_N), "N");
  w.write("state/torque_N_m", Vec3s(p.torque_N_m), "N*m");
  w.write("state/intact", std::span<const std::uint8_t>(st.intact), "1");
  w.write("state/arrival_time_s", Doubles(s.arrival_time_s), "s");
  // The integrator's history, opaque: each array under state/integrator/, listed with its width
  // and units in one attribute so that the reader needs no knowledge of the integrator.
  std::string listing;
  for (const IntegratorState::Rows& a : st.integrator.arrays) {
    w.write_rows("state/integrator/" + a.name, Doubles(a.values), static_cast<std::size_t>(a.width), a.units);
    listing += (listing.empty() ? "" : ";") + a.name + ":" + std::to_string(a.width) + ":" + a.units;
  }
  w.set_attribute("state", "integrator_arrays", listing);
  w.set_attribute("state", "time_s", st.time_s);
  w.set_attribute("state", "step_index", st.step_index);
  w.set_attribute("state", "dissipated_J", st.dissipated_J);
  w.set_attribute("state", "dissipated_power_W", st.dissipated_power_W);
  w.set_attribute("state", "beam_nonconservative_work_J", st.beam_nonconservative_work_J);
  w.set_attribute("state", "beam_nonconservative_power_W", st.beam_nonconservative_power_W);
  w.set_attribute("state", "forces_current", static_cast<std::int64_t>(st.forces_current));
  w.set_attribute("state", "first_contact_time_s", s.first_contact_time_s);
  w.set_attribute("state", "released_J", s.released_J);
  w.set_attribute("state", "break_contact_J", s.break_contact_J);
  w.set_attribute("state", "breaks_counted", s.breaks_counted);
  write_breaks(w, "state/breaks", st.breaks);
  write_series(w, s.series);
  write_snapshots(w, s.snapshots);
  w.commit();
}

scenes::ImpactRunState read_impact_checkpoint(const io::ArtifactReader& r, const ParticleStore& spheres,
                                              std::size_t m) {
  scenes::ImpactRunState s;
  SimulationState& st = s.simulation;
  st.particles = spheres;  // ids, radii, masses, inertia, mobility: fixed by the specimen
  ParticleStore& p = st.particles;
  const std::size_t n = spheres.size();
  p.position_m = r.read_vec3("state/position_m", "m", n);
  p.velocity_m_s = r.read_vec3("state/velocity_m_s", "m/s", n);
  p.orientation = r.read_quat("state/orientation", "1", n);
  p.angular_velocity_rad_s = r.read_vec3("state/angular_velocity_rad_s", "rad/s", n);
  p.force_N = r.read_vec3("state/force_N", "N", n);
  p.torque_N_m = r.read_vec3("state/torque_N_m", "N*m", n);
  st.intact = r.read<std::uint8_t>("state/intact", "1", m);
  s.arrival_time_s = r.read<double>("state/arrival_time_s", "s", n);
  const std::string listing = r.string_attribute("state", "integrator_arrays");
  for (std::size_t start = 0; start < listing.size();) {  // "name:width:units;..."
    const std::size_t end = std::min(listing.find(';', start), listing.size());
    const std::string entry = listing.substr(start, end - start);
    const std::size_t c1 = entry.find(':'), c2 = entry.rfind(':');
    if (c1 == std::string::npos || c2 == c1)
      throw io::ArtifactError(r.path(), "state/integrator_arrays", "malformed entry '" + entry + "' (name:width:units)");
    IntegratorState::Rows a{entry.substr(0, c1), entry.substr(c2 + 1), std::stoi(entry.substr(c1 + 1, c2 - c1 - 1)), {}};
    a.values = r.read_rows<double>("state/integrator/" + a.name, static_cast<std::size_t>(a.width), a.units, n);
    st.integrator.arrays.push_back(std::move(a));
    start = end + 1;
  }
  st.time_s = r.double_attribute("state", "time_s");
  st.step_index = r.int_attribute("state", "step_index");
  st.dissipated_J = r.double_attribute("state", "dissipated_J");
  st.dissipated_power_W = r.double_attribute("state", "dissipated_power_W");
  st.beam_nonconservative_work_J = r.double_attribute("state", "beam_nonconservative_work_J");
  st.beam_nonconservative_power_W = r.double_attribute("state", "beam_nonconservative_power_W");
  st.forces_current = r.int_attribute("state", "forces_current") != 0;
  s.first_contact_time_s = r.double_attribute("state", "first_contact_time_s");
  s.released_J = r.double_attribute("state", "released_J");
  s.break_contact_J = r.double_attribute("state", "break_contact_J");
  s.breaks_counted = static_cast<std::size_t>(r.int_attribute("state", "breaks_counted"));
  st.breaks = read_breaks(r, "state/breaks");
  s.series = read_series(r);
  s.snapshots = read_snapshots(r, n);
  return s;
}

}  // namespace fragsim::stagelib
