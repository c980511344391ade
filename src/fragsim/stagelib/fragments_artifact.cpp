#include "fragsim/stagelib/fragments_artifact.hpp"

#include "fragsim/io/xdmf.hpp"

namespace fragsim::stagelib {

namespace {
using Doubles = std::span<const double>;
using Vec3s = std::span<const Vec3>;
}  // namespace

ImpactOutcome read_impact_outcome(const io::ArtifactReader& r) {
  ImpactOutcome o;
  o.id = r.read<std::int64_t>("particles/id", "1");
  const std::size_t n = o.id.size();
  o.radius_m = r.read<double>("particles/radius_m", "m", n);
  o.mass_kg = r.read<double>("particles/mass_kg", "kg", n);
  o.initial_position_m = r.read_vec3("initial/position_m", "m", n);
  o.final_position_m = r.read_vec3("final/position_m", "m", n);
  o.final_velocity_m_s = r.read_vec3("final/velocity_m_s", "m/s", n);
  o.end_i = r.read<std::int32_t>("beams/end_i", "1");
  const std::size_t m = o.end_i.size();
  o.end_j = r.read<std::int32_t>("beams/end_j", "1", m);
  o.intact = r.read<std::uint8_t>("beams/intact", "1", m);
  o.speed_m_s = r.double_attribute("/", "speed_m_s");
  o.realization_seed = r.int_attribute("/", "realization_seed");
  o.end_reason = r.string_attribute("/", "end_reason");
  return o;
}

void write_fragments(const std::filesystem::path& target, const FragmentsRecord& f, io::Provenance provenance) {
  provenance.schema_name = kFragmentsSchema;
  provenance.schema_version = kFragmentsVersion;
  io::ArtifactWriter w(target, provenance);
  w.write("particles/id", std::span<const std::int64_t>(f.particle_id), "1");
  w.write("particles/radius_m", Doubles(f.radius_m), "m");
  w.write("particles/mass_kg", Doubles(f.particle_mass_kg), "kg");
  w.write("particles/fragment", std::span<const std::int32_t>(f.fragment), "1");
  w.write("particles/position_m", Vec3s(f.position_m), "m");
  w.write("particles/initial_position_m", Vec3s(f.initial_position_m), "m");
  w.write("fragments/particles", std::span<const std::int64_t>(f.particles), "1");
  w.write("fragments/mass_kg", Doubles(f.mass_kg), "kg");
  w.write("fragments/mass_fraction", Doubles(f.mass_fraction), "1");
  w.write("fragments/size", Doubles(f.size), "1");
  w.write("fragments/centre_of_mass_m", Vec3s(f.centre_of_mass_m), "m");
  w.write("fragments/velocity_m_s", Vec3s(f.velocity_m_s), "m/s");
  w.write("fragments/initial_centroid_m", Vec3s(f.initial_centroid_m), "m");
  w.set_attribute("/", "speed_m_s", f.speed_m_s);
  w.set_attribute("/", "realization_seed", f.realization_seed);
  w.set_attribute("/", "end_reason", f.end_reason);
  w.set_attribute("/", "n_particles", f.particle_id.size());
  w.set_attribute("/", "n_beams", f.n_beams);
  w.set_attribute("/", "n_intact_beams", f.n_intact_beams);
  w.set_attribute("/", "total_mass_kg", f.total_mass_kg);
  w.set_attribute("/", "n_fragments", f.n_fragments);
  w.set_attribute("/", "n_singletons", f.n_singletons);
  w.set_attribute("/", "fragmented", static_cast<std::int64_t>(f.n_fragments >= 2));
  w.set_attribute("/", "largest_mass_fraction", f.largest);
  w.set_attribute("/", "second_mass_fraction", f.second);
  w.set_attribute("/", "moment_1", f.moment_1);
  w.set_attribute("/", "moment_2", f.moment_2);
  w.set_attribute("/", "m2_over_m1", f.m2_over_m1);
  w.commit();
  io::write_xdmf_sidecar(target, {{"final", "particles/position_m", {"particles/fragment", "particles/radius_m", "particles/id"}, {}},
                                  {"initial", "particles/initial_position_m", {"particles/fragment", "particles/radius_m"}, {}}});
}

FragmentsRecord read_fragments(const io::ArtifactReader& r) {
  FragmentsRecord f;
  f.particle_id = r.read<std::int64_t>("particles/id", "1");
  const std::size_t n = f.particle_id.size();
  f.radius_m = r.read<double>("particles/radius_m", "m", n);
  f.particle_mass_kg = r.read<double>("particles/mass_kg", "kg", n);
  f.fragment = r.read<std::int32_t>("particles/fragment", "1", n);
  f.position_m = r.read_vec3("particles/position_m", "m", n);
  f.initial_position_m = r.read_vec3("particles/initial_position_m", "m", n);
  f.particles = r.read<std::int64_t>("fragments/particles", "1");
  const std::size_t k = f.particles.size();
  f.mass_kg = r.read<double>("fragments/mass_kg", "kg", k);
  f.mass_fraction = r.read<double>("fragments/mass_fraction", "1", k);
  f.size = r.read<double>("fragments/size", "1", k);
  f.centre_of_mass_m = r.read_vec3("fragments/centre_of_mass_m", "m", k);
  f.velocity_m_s = r.read_vec3("fragments/velocity_m_s", "m/s", k);
  f.initial_centroid_m = r.read_vec3("fragments/initial_centroid_m", "m", k);
  f.speed_m_s = r.double_attribute("/", "speed_m_s");
  f.realization_seed = r.int_attribute("/", "realization_seed");
  f.end_reason = r.string_attribute("/", "end_reason");
  f.n_beams = r.int_attribute("/", "n_beams");
  f.n_intact_beams = r.int_attribute("/", "n_intact_beams");
  f.total_mass_kg = r.double_attribute("/", "total_mass_kg");
  f.n_fragments = r.int_attribute("/", "n_fragments");
  f.n_singletons = r.int_attribute("/", "n_singletons");
  f.largest = r.double_attribute("/", "largest_mass_fraction");
  f.second = r.double_attribute("/", "second_mass_fraction");
  f.moment_1 = r.double_attribute("/", "moment_1");
  f.moment_2 = r.double_attribute("/", "moment_2");
  f.m2_over_m1 = r.double_attribute("/", "m2_over_m1");
  if (f.n_fragments != static_cast<std::int64_t>(k))
    throw io::ArtifactError(r.path().string() + ": @n_fragments = " + std::to_string(f.n_fragments) + " but " +
                            std::to_string(k) + " rows in /fragments");
  for (std::size_t i = 0; i < n; ++i)
    if (f.fragment[i] < 0 || static_cast<std::size_t>(f.fragment[i]) >= k)
      throw io::ArtifactError(r.path().string() + ": /particles/fragment row " + std::to_string(i) + " = " +
                              std::to_string(f.fragment[i]) + " is not a fragment row");
  return f;
}

}  // namespace fragsim::stagelib
