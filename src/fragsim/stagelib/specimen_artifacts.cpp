#include "fragsim/stagelib/specimen_artifacts.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "fragsim/io/xdmf.hpp"
#include "fragsim/engine/neighbors.hpp"
#include "fragsim/stagelib/input_checks.hpp"

namespace fragsim::stagelib {

namespace {
void write_particles(io::ArtifactWriter& w, const ParticleStore& p) {
  w.write("particles/id", std::span<const std::int64_t>(p.id), "1");
  w.write("particles/position_m", std::span<const Vec3>(p.position_m), "m");
  w.write("particles/orientation", std::span<const Quat>(p.orientation), "1");
  w.write("particles/radius_m", std::span<const double>(p.radius_m), "m");
  w.write("particles/mass_kg", std::span<const double>(p.mass_kg), "kg");
}

/// No two spheres closer than half their radii' sum: a packing's overlaps are below 1 % of a
/// radius, so such a pair is a damaged or duplicated row (and a coincident pair has no contact
/// normal: "non-finite state after step 1").
void check_no_coincident(const io::ArtifactReader& r, const ParticleStore& p) {
  NeighborList near(0.0);
  near.build(p);
  for (std::size_t i = 0; i < p.size(); ++i)
    for (const std::int32_t j : near.neighbors(i)) {
      if (static_cast<std::size_t>(j) <= i) continue;
      const double d = (p.position_m[j] - p.position_m[i]).norm();
      if (d < 0.5 * (p.radius_m[i] + p.radius_m[j]))
        refuse_row(r, "particles/position_m", static_cast<std::size_t>(j),
                   "sphere id " + std::to_string(p.id[j]) + " lies " + number_text(d, kRoundTripDigits) + " m from sphere id " +
                       std::to_string(p.id[i]) + " (row " + std::to_string(i) +
                       "), closer than half their radii's sum: no packing holds them (a damaged or duplicated row)");
    }
}

ParticleStore read_particles(const io::ArtifactReader& r) {
  ParticleStore p;
  const auto id = r.read<std::int64_t>("particles/id", "1");
  const std::size_t n = id.size();
  const auto x = r.read_vec3("particles/position_m", "m", n);
  const auto q = r.read_quat("particles/orientation", "1", n);
  const auto radius = r.read<double>("particles/radius_m", "m", n);
  const auto mass = r.read<double>("particles/mass_kg", "kg", n);
  check_particle_ids(r, "particles/id", id);
  check_positive(r, "particles/radius_m", radius, "m");
  check_positive(r, "particles/mass_kg", mass, "kg");
  check_unit_quaternions(r, "particles/orientation", q);
  for (std::size_t i = 0; i < n; ++i) {
    p.add_sphere(x[i], radius[i], 1.0, id[i]);
    p.mass_kg[i] = mass[i];
    p.inertia_kg_m2[i] = 0.4 * mass[i] * radius[i] * radius[i];
    p.orientation[i] = q[i].normalized();
  }
  check_no_coincident(r, p);
  return p;
}

/// Every centre within `half_extent` of `centre` along each axis (sphere: within `half_extent.x()`
/// of it); `what` says where the extent comes from.
void check_extent(const io::ArtifactReader& r, const std::vector<Vec3>& x, const Vec3& centre,
                  const Vec3& half_extent, bool round, const std::string& what) {
  for (std::size_t i = 0; i < x.size(); ++i) {
    const Vec3 d = x[i] - centre;
    const bool inside = round ? d.norm() <= half_extent.x()
                              : (d.array().abs() <= half_extent.array()).all();
    if (!inside)
      refuse_row(r, "particles/position_m", i,
                 "centre (" + number_text(x[i].x(), kRoundTripDigits) + ", " + number_text(x[i].y(), kRoundTripDigits) + ", " + number_text(x[i].z(), kRoundTripDigits) +
                     ") m lies outside " + what);
  }
}

double max_radius(const ParticleStore& p) {
  double m = 0.0;
  for (double v : p.radius_m) m = std::max(m, v);
  return m;
}
}  // namespace

void write_agglomerate(const std::filesystem::path& target, const specimen::PackingResult& packing,
                       const std::string& shape, io::Provenance provenance) {
  provenance.schema_name = kAgglomerateSchema;
  provenance.schema_version = kAgglomerateVersion;
  io::ArtifactWriter w(target, provenance);
  write_particles(w, packing.particles);
  w.set_attribute("/", "shape", shape);  // the specimen it was packed for (version 3)
  w.set_attribute("/", "n_particles", packing.particles.size());
  w.set_attribute("/", "centre_x_m", packing.compaction_field.centre_m.x());
  w.set_attribute("/", "centre_y_m", packing.compaction_field.centre_m.y());
  w.set_attribute("/", "centre_z_m", packing.compaction_field.centre_m.z());
  w.set_attribute("/", "box_length_m", packing.box_length_m);
  w.set_attribute("/", "compaction_acceleration_m_s2", packing.compaction_field.acceleration_m_s2);
  w.set_attribute("/", "compaction_core_radius_m", packing.compaction_field.core_radius_m);
  w.set_attribute("/", "dt_gas_s", packing.dt_gas_s);
  w.set_attribute("/", "dt_compaction_s", packing.dt_compaction_s);
  w.set_attribute("/", "gas_steps", packing.gas_steps);
  w.set_attribute("/", "compaction_steps", packing.compaction_steps);
  w.set_attribute("/", "final_max_speed_m_s", packing.final_max_speed_m_s);
  w.set_attribute("/", "final_rms_speed_m_s", packing.final_rms_speed_m_s);
  w.set_attribute("/", "settled", static_cast<std::int64_t>(packing.settled));
  w.commit();
  io::write_xdmf_sidecar(target, {{"particles", "particles/position_m", {"particles/radius_m", "particles/id"}, {}}});
}

Agglomerate read_agglomerate(const io::ArtifactReader& r) {
  Agglomerate a;
  a.particles = read_particles(r);
  const Vec3 centre(r.double_attribute("/", "centre_x_m"), r.double_attribute("/", "centre_y_m"),
                    r.double_attribute("/", "centre_z_m"));
  a.compaction_field = CentralField{
      centre, checked_attribute(r, "/", "compaction_acceleration_m_s2", 0.0, HUGE_VAL, true, "> 0 m/s^2"),
      checked_attribute(r, "/", "compaction_core_radius_m", 0.0, HUGE_VAL, false, ">= 0 m")};
  a.shape = r.string_attribute("/", "shape");
  if (a.shape != "sphere" && a.shape != "bar")
    refuse_attribute(r, "/", "shape", "'" + a.shape + "', expected 'sphere' or 'bar'");
  // The spheres settle inside the periodic gas box they started in (measured: within 0.35 box
  // lengths of the centre); a box length either side of the centre is far from any real packing.
  const double box = checked_attribute(r, "/", "box_length_m", 0.0, HUGE_VAL, true, "> 0 m");
  check_extent(r, a.particles.position_m, centre, Vec3::Constant(box), false,
               "the packing's box (box_length_m = " + number_text(box, kRoundTripDigits) + " m either side of the centre)");
  return a;
}

void write_specimen(const std::filesystem::path& target, const BondedSpecimen& s,
                    const SpecimenRecord& rec, io::Provenance provenance) {
  provenance.schema_name = kSpecimenSchema;
  provenance.schema_version = kSpecimenVersion;
  io::ArtifactWriter w(target, provenance);
  write_particles(w, s.particles);
  const BeamStore& b = s.beams;
  w.write("beams/end_i", std::span<const std::int32_t>(b.end_i), "1");
  w.write("beams/end_j", std::span<const std::int32_t>(b.end_j), "1");
  w.write("beams/rest_length_m", std::span<const double>(b.rest_length_m), "m");
  w.write("beams/rest_frame_i", std::span<const Quat>(b.rest_frame_i), "1");
  w.write("beams/rest_frame_j", std::span<const Quat>(b.rest_frame_j), "1");
  w.write("beams/strain_threshold", std::span<const double>(b.strain_threshold), "1");
  w.write("beams/rotation_threshold_rad", std::span<const double>(b.rotation_threshold_rad), "rad");
  w.write("beams/intact", std::span<const std::uint8_t>(b.intact), "1");
  std::vector<Vec3> midpoints(b.size());
  for (std::size_t k = 0; k < b.size(); ++k)
    midpoints[k] = 0.5 * (s.particles.position_m[b.end_i[k]] + s.particles.position_m[b.end_j[k]]);
  w.write("beams/midpoint_m", std::span<const Vec3>(midpoints), "m");

  const auto& f = rec.figures;
  w.set_attribute("/", "shape", rec.shape);
  w.set_attribute("/", "shape_x_m", rec.shape_size_m.x());
  w.set_attribute("/", "shape_y_m", rec.shape_size_m.y());
  w.set_attribute("/", "shape_z_m", rec.shape_size_m.z());
  w.set_attribute("/", "n_particles", f.particles);
  w.set_attribute("/", "n_beams", f.beams);
  w.set_attribute("/", "beams_per_particle", f.beams_per_particle);
  w.set_attribute("/", "solid_fraction", f.solid_fraction);
  w.set_attribute("/", "bulk_density_kg_m3", f.bulk_density_kg_m3);
  w.set_attribute("/", "fabric_eigenvalue_0", f.fabric_eigenvalues[0]);
  w.set_attribute("/", "fabric_eigenvalue_1", f.fabric_eigenvalues[1]);
  w.set_attribute("/", "fabric_eigenvalue_2", f.fabric_eigenvalues[2]);
  w.set_attribute("/", "residual_max_speed_m_s", f.max_speed_m_s);
  w.set_attribute("/", "residual_max_force_N", f.max_force_N);
  w.set_attribute("/", "residual_max_torque_N_m", f.max_torque_N_m);
  w.set_attribute("/", "delaunay_edges", rec.delaunay.finite_edges);
  w.set_attribute("/", "delaunay_dropped_long", rec.delaunay.dropped_long);
  w.set_attribute("/", "stiffening_dt_s", rec.stiffening.dt_s);
  w.set_attribute("/", "stiffening_final_max_speed_m_s", rec.stiffening.max_speed_before_reset_m_s);
  w.set_attribute("/", "rest_check_steps", rec.rest.steps);
  w.set_attribute("/", "rest_check_dt_s", rec.rest.dt_s);
  w.set_attribute("/", "rest_check_max_speed_end_m_s", rec.rest.max_speed_end_m_s);
  w.set_attribute("/", "rest_check_max_displacement_m", rec.rest.max_displacement_m);
  w.commit();
  io::write_xdmf_sidecar(target, {{"particles", "particles/position_m", {"particles/radius_m", "particles/id"}, {}},
                                  {"beams", "beams/midpoint_m", {"beams/intact", "beams/strain_threshold"}, {}}});
}

BondedSpecimen read_specimen(const io::ArtifactReader& r) {
  BondedSpecimen s;
  s.particles = read_particles(r);
  const std::size_t n = s.particles.size();
  BeamStore& b = s.beams;
  b.end_i = r.read<std::int32_t>("beams/end_i", "1");
  const std::size_t m = b.end_i.size();
  b.end_j = r.read<std::int32_t>("beams/end_j", "1", m);
  b.rest_length_m = r.read<double>("beams/rest_length_m", "m", m);
  b.rest_frame_i = r.read_quat("beams/rest_frame_i", "1", m);
  b.rest_frame_j = r.read_quat("beams/rest_frame_j", "1", m);
  b.strain_threshold = r.read<double>("beams/strain_threshold", "1", m);
  b.rotation_threshold_rad = r.read<double>("beams/rotation_threshold_rad", "rad", m);
  b.intact = r.read<std::uint8_t>("beams/intact", "1", m);
  const auto valid_end = [n](std::int32_t e) { return e >= 0 && static_cast<std::size_t>(e) < n; };
  for (std::size_t k = 0; k < m; ++k) {
    for (const auto* end : {&b.end_i, &b.end_j})
      if (!valid_end((*end)[k]))
        refuse_row(r, end == &b.end_i ? "beams/end_i" : "beams/end_j", k,
                   std::to_string((*end)[k]) + ", expected a particle row in [0, " + std::to_string(n) + ")");
    if (b.end_i[k] == b.end_j[k])
      refuse_row(r, "beams/end_j", k, "the same particle as beams/end_i (" + std::to_string(b.end_i[k]) + ")");
  }
  check_positive(r, "beams/rest_length_m", b.rest_length_m, "m");
  check_unit_quaternions(r, "beams/rest_frame_i", b.rest_frame_i);
  check_unit_quaternions(r, "beams/rest_frame_j", b.rest_frame_j);
  check_positive(r, "beams/strain_threshold", b.strain_threshold, "");
  check_positive(r, "beams/rotation_threshold_rad", b.rotation_threshold_rad, "rad");
  for (std::size_t k = 0; k < m; ++k) {
    if (!(b.rotation_threshold_rad[k] < std::numbers::pi))
      refuse_row(r, "beams/rotation_threshold_rad", k,
                 number_text(b.rotation_threshold_rad[k], kRoundTripDigits) + " rad, expected < pi (a bending or twist angle)");
    if (b.intact[k] > 1) refuse_row(r, "beams/intact", k, std::to_string(b.intact[k]) + ", expected 0 or 1");
  }
  // The carved shape, centred on the centre of mass: the carving keeps centres inside it, and the
  // shift to the centre of mass moves them by less than a sphere radius (measured: within 1.2 %
  // of the half extent). A margin of two of the largest radii.
  const std::string shape = r.string_attribute("/", "shape");
  if (shape != "sphere" && shape != "bar")
    refuse_attribute(r, "/", "shape", "'" + shape + "', expected 'sphere' or 'bar'");
  Vec3 size;
  const char* axes[3] = {"shape_x_m", "shape_y_m", "shape_z_m"};
  for (int a = 0; a < 3; ++a) size[a] = checked_attribute(r, "/", axes[a], 0.0, HUGE_VAL, true, "> 0 m");
  const Vec3 half = 0.5 * size + Vec3::Constant(2.0 * max_radius(s.particles));
  check_extent(r, s.particles.position_m, Vec3::Zero(), half, shape == "sphere",
               "the specimen's recorded extent (" + shape + " " + number_text(size.x(), kRoundTripDigits) + " x " +
                   number_text(size.y(), kRoundTripDigits) + " x " + number_text(size.z(), kRoundTripDigits) + " m about its centre of mass, plus " +
                   "two sphere radii)");
  return s;
}

}  // namespace fragsim::stagelib
