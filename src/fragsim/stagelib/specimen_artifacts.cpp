#include "fragsim/stagelib/specimen_artifacts.hpp"

#include "fragsim/io/xdmf.hpp"

namespace fragsim::stagelib {

namespace {
void write_particles(io::ArtifactWriter& w, const ParticleStore& p) {
  w.write("particles/id", std::span<const std::int64_t>(p.id), "1");
  w.write("particles/position_m", std::span<const Vec3>(p.position_m), "m");
  w.write("particles/orientation", std::span<const Quat>(p.orientation), "1");
  w.write("particles/radius_m", std::span<const double>(p.radius_m), "m");
  w.write("particles/mass_kg", std::span<const double>(p.mass_kg), "kg");
}

ParticleStore read_particles(const io::ArtifactReader& r) {
  ParticleStore p;
  const auto id = r.read<std::int64_t>("particles/id", "1");
  const std::size_t n = id.size();
  const auto x = r.read_vec3("particles/position_m", "m", n);
  const auto q = r.read_quat("particles/orientation", "1", n);
  const auto radius = r.read<double>("particles/radius_m", "m", n);
  const auto mass = r.read<double>("particles/mass_kg", "kg", n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!(radius[i] > 0.0) || !(mass[i] > 0.0))
      throw io::ArtifactError(r.path().string() + ": particles/radius_m and mass_kg must be > 0 (row " +
                              std::to_string(i) + ")");
    p.add_sphere(x[i], radius[i], 1.0, id[i]);
    p.mass_kg[i] = mass[i];
    p.inertia_kg_m2[i] = 0.4 * mass[i] * radius[i] * radius[i];
    p.orientation[i] = q[i].normalized();
  }
  return p;
}
}  // namespace

void write_agglomerate(const std::filesystem::path& target, const specimen::PackingResult& packing,
                       io::Provenance provenance) {
  provenance.schema_name = kAgglomerateSchema;
  provenance.schema_version = kAgglomerateVersion;
  io::ArtifactWriter w(target, provenance);
  write_particles(w, packing.particles);
  w.set_attribute("/", "n_particles", packing.particles.size());
  w.set_attribute("/", "centre_x_m", packing.centre_m.x());
  w.set_attribute("/", "centre_y_m", packing.centre_m.y());
  w.set_attribute("/", "centre_z_m", packing.centre_m.z());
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
  a.centre_m = Vec3(r.double_attribute("/", "centre_x_m"), r.double_attribute("/", "centre_y_m"),
                    r.double_attribute("/", "centre_z_m"));
  a.compaction_field = CentralField{a.centre_m, r.double_attribute("/", "compaction_acceleration_m_s2"),
                                    r.double_attribute("/", "compaction_core_radius_m")};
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
  for (std::size_t k = 0; k < m; ++k) {
    if (b.end_i[k] < 0 || b.end_j[k] < 0 || static_cast<std::size_t>(b.end_i[k]) >= n ||
        static_cast<std::size_t>(b.end_j[k]) >= n || b.end_i[k] == b.end_j[k] || !(b.rest_length_m[k] > 0.0))
      throw io::ArtifactError(r.path().string() + ": beams row " + std::to_string(k) +
                              " has invalid ends or rest length");
  }
  return s;
}

}  // namespace fragsim::stagelib
