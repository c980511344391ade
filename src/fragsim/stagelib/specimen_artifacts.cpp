#include "fragsim/stagelib/specimen_artifacts.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "fragsim/io/xdmf.hpp"
#include "fragsim/engine/neighbors.hpp"
#include "fragsim/stagelib/input_checks.hpp"

namespace fragsim::stagelib {

namespace {
// ---- the schemas ------------------------------------------------------------------------------

/// The rows of /particles, as both artifacts hold them.
struct ParticlesRecord {
  std::vector<std::int64_t> id;
  std::vector<Vec3> position_m;
  std::vector<Quat> orientation;
  std::vector<double> radius_m, mass_kg;
};
ParticlesRecord particles_record(const ParticleStore& p) {
  return {p.id, p.position_m, p.orientation, p.radius_m, p.mass_kg};
}

template <class V, class P>
void describe_particles(V& v, P& p) {
  v.group("particles", [&] {
    v.data("id", "1", p.id, "N", "stable particle id (row = storage slot)");
    v.data("position_m", "m", p.position_m, "N", "centre");
    v.data("orientation", "1", p.orientation, "N", "unit quaternion x, y, z, w (body → space)");
    v.data("radius_m", "m", p.radius_m, "N", "radius (`D1/2` or `D2/2`)");
    v.data("mass_kg", "kg", p.mass_kg, "N", "mass");
  });
  v.derived("n_particles", static_cast<std::int64_t>(p.id.size()), "rows of `/particles`");
}

/// What the agglomerate holds: the packed spheres and the packing's figures.
struct AgglomerateFile {
  ParticlesRecord particles;
  std::string shape;
  CentralField field;
  specimen::PackingResult packing{};  ///< its figures (not its particles: `particles`)
};

template <class V, class A>
void describe_agglomerate(V& v, A& a) {
  describe_particles(v, a.particles);
  auto& k = a.packing;
  v.attr("shape", a.shape, "the specimen it was packed for (`sphere` or `bar`; bond refuses the other shape)");
  v.attr("centre_x_m", a.field.centre_m.x(), "the compaction field's centre (the box centre)");
  v.attr("centre_y_m", a.field.centre_m.y(), "");
  v.attr("centre_z_m", a.field.centre_m.z(), "");
  v.attr("box_length_m", k.box_length_m, "the periodic gas box");
  v.attr("compaction_acceleration_m_s2", a.field.acceleration_m_s2,
         "the field `bond` lowers to zero: constant magnitude outside the core radius, linear inside");
  v.attr("compaction_core_radius_m", a.field.core_radius_m, "");
  v.attr("dt_gas_s", k.dt_gas_s, "");
  v.attr("dt_compaction_s", k.dt_compaction_s, "");
  v.attr("gas_steps", k.gas_steps, "");
  v.attr("compaction_steps", k.compaction_steps, "");
  v.attr("final_max_speed_m_s", k.final_max_speed_m_s, "before the velocities were zeroed");
  v.attr("final_rms_speed_m_s", k.final_rms_speed_m_s, "");
  v.attr("settled", k.settled, "1 when the rms speed fell below the stop speed, 0 when the step limit ended the compaction");
}

/// What the specimen holds: the spheres, the beams (with their midpoints, for the sidecar) and
/// the bond stage's record.
struct SpecimenFile {
  ParticlesRecord particles;
  BeamStore beams;
  std::vector<Vec3> midpoint_m;
  SpecimenRecord record{};
};

template <class V, class S>
void describe_specimen(V& v, S& s) {
  describe_particles(v, s.particles);
  auto& b = s.beams;
  v.group("beams", [&] {
    v.data("end_i", "1", b.end_i, "M", "rows of `/particles` joined by the beam");
    v.data("end_j", "1", b.end_j, "M", "");
    v.data("rest_length_m", "m", b.rest_length_m, "M", "`l0` of (P2)");
    v.data("rest_frame_i", "1", b.rest_frame_i, "M",
           "beam rest frame (x axis along `x_j - x_i`) in the body frame of each end, quaternion x, y, z, w; the "
           "current end frame is `orientation[end] * rest_frame`");
    v.data("rest_frame_j", "1", b.rest_frame_j, "M", "");
    v.data("strain_threshold", "1", b.strain_threshold, "M", "`eps_th` of (P5), drawn from (P6)");
    v.data("rotation_threshold_rad", "rad", b.rotation_threshold_rad, "M", "`theta_th` of (P5), drawn from (P6)");
    v.data("intact", "1", b.intact, "M", "1 intact, 0 broken (all 1 in a fresh specimen)");
    v.data("midpoint_m", "m", s.midpoint_m, "M", "beam midpoints, for the XDMF sidecar only");
  });
  auto& r = s.record;
  auto& f = r.figures;
  v.attr("shape", r.shape, "`sphere` or `bar`");
  v.attr("shape_x_m", r.shape_size_m.x(), "its size (sphere: D each)");
  v.attr("shape_y_m", r.shape_size_m.y(), "");
  v.attr("shape_z_m", r.shape_size_m.z(), "");
  v.attr("n_beams", f.beams, "");
  v.attr("beams_per_particle", f.beams_per_particle, "");
  v.attr("solid_fraction", f.solid_fraction, "");
  v.attr("bulk_density_kg_m3", f.bulk_density_kg_m3, "");
  v.attr("fabric_eigenvalue_0", f.fabric_eigenvalues[0], "of `<n n>` over the beams, ascending");
  v.attr("fabric_eigenvalue_1", f.fabric_eigenvalues[1], "");
  v.attr("fabric_eigenvalue_2", f.fabric_eigenvalues[2], "");
  v.attr("residual_max_speed_m_s", f.max_speed_m_s, "after the rest-state reset");
  v.attr("residual_max_force_N", f.max_force_N, "");
  v.attr("residual_max_torque_N_m", f.max_torque_N_m, "");
  v.attr("delaunay_edges", r.delaunay.finite_edges, "edges of the triangulation");
  v.attr("delaunay_dropped_long", r.delaunay.dropped_long, "dropped by the length rule");
  v.attr("stiffening_dt_s", r.stiffening.dt_s, "");
  v.attr("stiffening_final_max_speed_m_s", r.stiffening.max_speed_before_reset_m_s, "");
  v.attr("rest_check_steps", r.rest.steps, "");
  v.attr("rest_check_dt_s", r.rest.dt_s, "");
  v.attr("rest_check_max_speed_end_m_s", r.rest.max_speed_end_m_s, "");
  v.attr("rest_check_max_displacement_m", r.rest.max_displacement_m, "");
}

constexpr auto kDescribeAgglomerate = [](auto& v, auto& r) { describe_agglomerate(v, r); };
constexpr auto kDescribeSpecimen = [](auto& v, auto& r) { describe_specimen(v, r); };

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

/// The store of the spheres read, after the checks of their ranges.
ParticleStore particle_store(const io::ArtifactReader& r, const ParticlesRecord& rec) {
  check_particle_ids(r, "particles/id", rec.id);
  check_positive(r, "particles/radius_m", rec.radius_m, "m");
  check_positive(r, "particles/mass_kg", rec.mass_kg, "kg");
  check_unit_quaternions(r, "particles/orientation", rec.orientation);
  ParticleStore p;
  for (std::size_t i = 0; i < rec.id.size(); ++i) {
    p.add_sphere(rec.position_m[i], rec.radius_m[i], 1.0, rec.id[i]);
    p.mass_kg[i] = rec.mass_kg[i];
    p.inertia_kg_m2[i] = 0.4 * rec.mass_kg[i] * rec.radius_m[i] * rec.radius_m[i];
    p.orientation[i] = rec.orientation[i].normalized();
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
  AgglomerateFile a{particles_record(packing.particles), shape, packing.compaction_field, {}};
  a.packing.box_length_m = packing.box_length_m;
  a.packing.dt_gas_s = packing.dt_gas_s;
  a.packing.dt_compaction_s = packing.dt_compaction_s;
  a.packing.gas_steps = packing.gas_steps;
  a.packing.compaction_steps = packing.compaction_steps;
  a.packing.final_max_speed_m_s = packing.final_max_speed_m_s;
  a.packing.final_rms_speed_m_s = packing.final_rms_speed_m_s;
  a.packing.settled = packing.settled;
  io::schema::write_artifact(target, std::move(provenance), kAgglomerateSchema, kAgglomerateVersion, a,
                             kDescribeAgglomerate);
  io::write_xdmf_sidecar(target, {{"particles", "particles/position_m", {"particles/radius_m", "particles/id"}, {}}});
}

Agglomerate read_agglomerate(const io::ArtifactReader& r) {
  const AgglomerateFile file = io::schema::read_record<AgglomerateFile>(r, kDescribeAgglomerate);
  Agglomerate a;
  a.particles = particle_store(r, file.particles);
  const Vec3 centre = file.field.centre_m;
  a.compaction_field = CentralField{
      centre, checked_attribute(r, "/", "compaction_acceleration_m_s2", 0.0, HUGE_VAL, true, "> 0 m/s^2"),
      checked_attribute(r, "/", "compaction_core_radius_m", 0.0, HUGE_VAL, false, ">= 0 m")};
  a.shape = file.shape;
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
  SpecimenFile file{particles_record(s.particles), s.beams, std::vector<Vec3>(s.beams.size()), rec};
  for (std::size_t k = 0; k < s.beams.size(); ++k)
    file.midpoint_m[k] = 0.5 * (s.particles.position_m[s.beams.end_i[k]] + s.particles.position_m[s.beams.end_j[k]]);
  io::schema::write_artifact(target, std::move(provenance), kSpecimenSchema, kSpecimenVersion, file, kDescribeSpecimen);
  io::write_xdmf_sidecar(target, {{"particles", "particles/position_m", {"particles/radius_m", "particles/id"}, {}},
                                  {"beams", "beams/midpoint_m", {"beams/intact", "beams/strain_threshold"}, {}}});
}

BondedSpecimen read_specimen(const io::ArtifactReader& r) {
  SpecimenFile file = io::schema::read_record<SpecimenFile>(r, kDescribeSpecimen);
  BondedSpecimen s;
  s.particles = particle_store(r, file.particles);
  const std::size_t n = s.particles.size();
  s.beams = std::move(file.beams);
  BeamStore& b = s.beams;
  const std::size_t m = b.end_i.size();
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
  const std::string shape = file.record.shape;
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

std::vector<io::schema::Field> agglomerate_fields() {
  return io::schema::fields_of<AgglomerateFile>(kDescribeAgglomerate);
}
std::vector<io::schema::Field> specimen_fields() { return io::schema::fields_of<SpecimenFile>(kDescribeSpecimen); }

}  // namespace fragsim::stagelib
