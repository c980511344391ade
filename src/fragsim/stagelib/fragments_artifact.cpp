#include "fragsim/stagelib/fragments_artifact.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "fragsim/io/xdmf.hpp"
#include "fragsim/stagelib/input_checks.hpp"

namespace fragsim::stagelib {

namespace {
using Doubles = std::span<const double>;
using Ints = std::span<const std::int64_t>;
using Vec3s = std::span<const Vec3>;
using io::Range;

void write_cracks(io::ArtifactWriter& w, const CracksRecord& c) {
  const std::size_t t = c.time_s.size(), g = c.theta_bin_centre_rad.size(), a = c.azimuth_bin_centre_rad.size();
  if (c.g.size() != t * g || c.pairs.size() != t * g || c.azimuth_density.size() != t * a ||
      c.crack_prominence.size() != c.crack_azimuth_rad.size())
    throw std::invalid_argument("write_fragments: /cracks tables do not match their times and bins");
  w.write("cracks/time_s", Doubles(c.time_s), "s");
  w.write("cracks/n_breaks", Ints(c.n_breaks), "1");
  w.write("cracks/n_azimuths", Ints(c.n_azimuths), "1");
  w.write("cracks/g_null_se", Doubles(c.g_null_se), "1");
  w.write("cracks/azimuth_null_se", Doubles(c.azimuth_null_se), "1");
  w.write("cracks/n_cracks", Ints(c.n_cracks), "1");
  w.write("cracks/spacing_rad", Doubles(c.spacing_rad), "rad");
  w.write("cracks/defined", std::span<const std::uint8_t>(c.defined), "1");
  w.write("cracks/theta_bin_edges_rad", Doubles(c.theta_bin_edges_rad), "rad");
  w.write("cracks/theta_bin_centre_rad", Doubles(c.theta_bin_centre_rad), "rad");
  w.write_rows("cracks/g", Doubles(c.g), g, "1");
  w.write_rows("cracks/pairs", Ints(c.pairs), g, "1");
  w.write("cracks/azimuth_bin_centre_rad", Doubles(c.azimuth_bin_centre_rad), "rad");
  w.write_rows("cracks/azimuth_density", Doubles(c.azimuth_density), a, "1");
  w.write("cracks/crack_azimuth_rad", Doubles(c.crack_azimuth_rad), "rad");
  w.write("cracks/crack_prominence", Doubles(c.crack_prominence), "1");
  const std::string k = "cracks";
  w.set_attribute(k, "status", c.status);
  w.set_attribute(k, "n_cracks", c.estimate_cracks);
  w.set_attribute(k, "spacing_rad", c.estimate_spacing_rad);
  w.set_attribute(k, "axis_x_m", c.axis_x_m);
  w.set_attribute(k, "axis_y_m", c.axis_y_m);
  w.set_attribute(k, "horizontal_radius_m", c.horizontal_radius_m);
  w.set_attribute(k, "exclusion_radius_m", c.exclusion_radius_m);
  w.set_attribute(k, "height_m", c.height_m);
  w.set_attribute(k, "exclusion_height_m", c.exclusion_height_m);
  w.set_attribute(k, "plate_z_m", c.plate_z_m);
  w.set_attribute(k, "first_contact_time_s", c.first_contact_time_s);
  w.set_attribute(k, "contact_time_s", c.contact_time_s);
  write_cracks_settings(w, k, c.params);
  w.set_attribute(k, "onset_min_cracks", c.params.onset_min_cracks);
  w.set_attribute(k, "onset_status", c.onset_status);
  w.set_attribute(k, "onset_row", c.onset_row);
  w.set_attribute(k, "onset_time_s", c.onset_time_s);
  w.set_attribute(k, "onset_time_after_contact_s", c.onset_time_after_contact_s);
  w.set_attribute(k, "onset_contact_times", c.onset_contact_times);
  w.set_attribute(k, "onset_n_cracks", c.onset_cracks);
  w.set_attribute(k, "onset_spacing_rad", c.onset_spacing_rad);
}

CracksRecord read_cracks(const io::ArtifactReader& r) {
  CracksRecord c;
  c.time_s = r.read<double>("cracks/time_s", "s");
  const std::size_t t = c.time_s.size();
  c.n_breaks = r.read<std::int64_t>("cracks/n_breaks", "1", t);
  c.n_azimuths = r.read<std::int64_t>("cracks/n_azimuths", "1", t);
  c.g_null_se = r.read<double>("cracks/g_null_se", "1", t);
  c.azimuth_null_se = r.read<double>("cracks/azimuth_null_se", "1", t);
  c.n_cracks = r.read<std::int64_t>("cracks/n_cracks", "1", t);
  c.spacing_rad = r.read<double>("cracks/spacing_rad", "rad", t);
  c.defined = r.read<std::uint8_t>("cracks/defined", "1", t);
  c.theta_bin_centre_rad = r.read<double>("cracks/theta_bin_centre_rad", "rad");
  const std::size_t g = c.theta_bin_centre_rad.size();
  c.theta_bin_edges_rad = r.read<double>("cracks/theta_bin_edges_rad", "rad", g + 1);
  c.g = r.read_rows<double>("cracks/g", g, "1", t);
  c.pairs = r.read_rows<std::int64_t>("cracks/pairs", g, "1", t);
  c.azimuth_bin_centre_rad = r.read<double>("cracks/azimuth_bin_centre_rad", "rad");
  c.azimuth_density = r.read_rows<double>("cracks/azimuth_density", c.azimuth_bin_centre_rad.size(), "1", t);
  c.crack_azimuth_rad = r.read<double>("cracks/crack_azimuth_rad", "rad");
  c.crack_prominence = r.read<double>("cracks/crack_prominence", "1", c.crack_azimuth_rad.size());
  const std::string k = "cracks";
  c.status = r.string_attribute(k, "status");
  c.estimate_cracks = r.int_attribute(k, "n_cracks");
  c.estimate_spacing_rad = r.double_attribute(k, "spacing_rad");
  c.axis_x_m = r.double_attribute(k, "axis_x_m");
  c.axis_y_m = r.double_attribute(k, "axis_y_m");
  c.horizontal_radius_m = r.double_attribute(k, "horizontal_radius_m");
  c.exclusion_radius_m = r.double_attribute(k, "exclusion_radius_m");
  c.height_m = r.double_attribute(k, "height_m");
  c.exclusion_height_m = r.double_attribute(k, "exclusion_height_m");
  c.plate_z_m = r.double_attribute(k, "plate_z_m");
  c.first_contact_time_s = r.double_attribute(k, "first_contact_time_s");
  c.contact_time_s = r.double_attribute(k, "contact_time_s");
  c.params = read_cracks_settings(r, k);
  c.params.onset_min_cracks = r.int_attribute(k, "onset_min_cracks");
  c.onset_status = r.string_attribute(k, "onset_status");
  c.onset_row = r.int_attribute(k, "onset_row");
  c.onset_time_s = r.double_attribute(k, "onset_time_s");
  c.onset_time_after_contact_s = r.double_attribute(k, "onset_time_after_contact_s");
  c.onset_contact_times = r.double_attribute(k, "onset_contact_times");
  c.onset_cracks = r.int_attribute(k, "onset_n_cracks");
  c.onset_spacing_rad = r.double_attribute(k, "onset_spacing_rad");
  const bool onset = c.onset_status == "ok";
  if ((!onset && c.onset_status != "no_onset") || onset != (c.onset_row >= 0) ||
      c.onset_row >= static_cast<std::int64_t>(c.time_s.size()) ||
      (onset && (c.onset_time_s != c.time_s[static_cast<std::size_t>(c.onset_row)] ||
                 c.onset_cracks != c.n_cracks[static_cast<std::size_t>(c.onset_row)] ||
                 c.onset_spacing_rad != c.spacing_rad[static_cast<std::size_t>(c.onset_row)])))
    throw io::ArtifactError(r.path().string() + ": /cracks: onset (@onset_status '" + c.onset_status + "', @onset_row " +
                            std::to_string(c.onset_row) + ") does not match its time rows");
  const bool ok = c.status == "ok";
  if (t == 0 || (!ok && c.status != "too_few_breaks" && c.status != "single_crack" && c.status != "no_crack") ||
      ok != (c.estimate_spacing_rad > 0.0) || c.estimate_cracks != c.n_cracks.back() ||
      c.estimate_spacing_rad != c.spacing_rad.back())
    throw io::ArtifactError(r.path().string() + ": /cracks: estimate (@status '" + c.status + "', @n_cracks " +
                            std::to_string(c.estimate_cracks) + ") does not match its last time row");
  return c;
}
void write_first_damage(io::ArtifactWriter& w, const FirstDamageRecord& d) {
  w.write("first_damage/break", Ints(d.first_break), "1");
  const std::string k = "first_damage";
  w.set_attribute(k, "status", d.status);
  w.set_attribute(k, "break_fraction", d.params.break_fraction);
  w.set_attribute(k, "min_breaks", d.params.min_breaks);
  w.set_attribute(k, "n_breaks", d.n_breaks);
  w.set_attribute(k, "n_first", static_cast<std::int64_t>(d.first_break.size()));
  w.set_attribute(k, "axis_x_m", d.axis_x_m);
  w.set_attribute(k, "axis_y_m", d.axis_y_m);
  w.set_attribute(k, "plate_z_m", d.plate_z_m);
  w.set_attribute(k, "diameter_m", d.diameter_m);
  w.set_attribute(k, "first_contact_time_s", d.first_contact_time_s);
  w.set_attribute(k, "centroid_x_m", d.centroid_m.x());
  w.set_attribute(k, "centroid_y_m", d.centroid_m.y());
  w.set_attribute(k, "centroid_z_m", d.centroid_m.z());
  w.set_attribute(k, "height_m", d.height_m);
  w.set_attribute(k, "height_diameters", d.height_diameters);
  w.set_attribute(k, "radial_offset_m", d.radial_offset_m);
  w.set_attribute(k, "radial_offset_diameters", d.radial_offset_diameters);
  w.set_attribute(k, "radial_spread_m", d.radial_spread_m);
  w.set_attribute(k, "radial_spread_diameters", d.radial_spread_diameters);
  w.set_attribute(k, "time_s", d.time_s);
  w.set_attribute(k, "time_after_contact_s", d.time_after_contact_s);
  w.set_attribute(k, "mean_time_after_contact_s", d.mean_time_after_contact_s);
}

FirstDamageRecord read_first_damage(const io::ArtifactReader& r) {
  FirstDamageRecord d;
  d.first_break = r.read<std::int64_t>("first_damage/break", "1");
  const std::string k = "first_damage";
  d.status = r.string_attribute(k, "status");
  d.params.break_fraction = r.double_attribute(k, "break_fraction");
  d.params.min_breaks = r.int_attribute(k, "min_breaks");
  d.n_breaks = r.int_attribute(k, "n_breaks");
  const std::int64_t n_first = r.int_attribute(k, "n_first");
  d.axis_x_m = r.double_attribute(k, "axis_x_m");
  d.axis_y_m = r.double_attribute(k, "axis_y_m");
  d.plate_z_m = r.double_attribute(k, "plate_z_m");
  d.diameter_m = r.double_attribute(k, "diameter_m");
  d.first_contact_time_s = r.double_attribute(k, "first_contact_time_s");
  d.centroid_m = Vec3(r.double_attribute(k, "centroid_x_m"), r.double_attribute(k, "centroid_y_m"),
                      r.double_attribute(k, "centroid_z_m"));
  d.height_m = r.double_attribute(k, "height_m");
  d.height_diameters = r.double_attribute(k, "height_diameters");
  d.radial_offset_m = r.double_attribute(k, "radial_offset_m");
  d.radial_offset_diameters = r.double_attribute(k, "radial_offset_diameters");
  d.radial_spread_m = r.double_attribute(k, "radial_spread_m");
  d.radial_spread_diameters = r.double_attribute(k, "radial_spread_diameters");
  d.time_s = r.double_attribute(k, "time_s");
  d.time_after_contact_s = r.double_attribute(k, "time_after_contact_s");
  d.mean_time_after_contact_s = r.double_attribute(k, "mean_time_after_contact_s");
  const bool ok = d.status == "ok";
  if ((!ok && d.status != "too_few_breaks") || n_first != static_cast<std::int64_t>(d.first_break.size()) ||
      ok != (n_first > 0) || n_first > d.n_breaks)
    throw io::ArtifactError(r.path().string() + ": /first_damage: @status '" + d.status + "' with " +
                            std::to_string(d.first_break.size()) + " first breaks (@n_first " + std::to_string(n_first) +
                            ", @n_breaks " + std::to_string(d.n_breaks) + ")");
  return d;
}

void write_run_length(io::ArtifactWriter& w, const RunLengthRecord& r) {
  const std::size_t n = r.time_s.size();
  if (n == 0 || r.cutoff_contact_times.size() != n || r.time_after_contact_s.size() != n || r.defined.size() != n ||
      r.after_end.size() != n || r.n_breaks.size() != n || r.n_fragments.size() != n || r.n_singletons.size() != n ||
      r.largest.size() != n || r.second.size() != n || r.m2_over_m1.size() != n)
    throw std::invalid_argument("write_fragments: /run_length tables of different lengths (or none)");
  w.write("run_length/cutoff_contact_times", Doubles(r.cutoff_contact_times), "1");
  w.write("run_length/time_s", Doubles(r.time_s), "s");
  w.write("run_length/time_after_contact_s", Doubles(r.time_after_contact_s), "s");
  w.write("run_length/defined", std::span<const std::uint8_t>(r.defined), "1");
  w.write("run_length/after_end", std::span<const std::uint8_t>(r.after_end), "1");
  w.write("run_length/n_breaks", Ints(r.n_breaks), "1");
  w.write("run_length/n_fragments", Ints(r.n_fragments), "1");
  w.write("run_length/n_singletons", Ints(r.n_singletons), "1");
  w.write("run_length/largest", Doubles(r.largest), "1");
  w.write("run_length/second", Doubles(r.second), "1");
  w.write("run_length/m2_over_m1", Doubles(r.m2_over_m1), "1");
  const std::string k = "run_length";
  w.set_attribute(k, "first_contact_time_s", r.first_contact_time_s);
  w.set_attribute(k, "contact_time_s", r.contact_time_s);
  w.set_attribute(k, "end_time_s", r.end_time_s);
  w.set_attribute(k, "n_cutoffs", static_cast<std::int64_t>(n - 1));
}

RunLengthRecord read_run_length(const io::ArtifactReader& r) {
  RunLengthRecord o;
  o.time_s = r.read<double>("run_length/time_s", "s");
  const std::size_t n = o.time_s.size();
  o.cutoff_contact_times = r.read<double>("run_length/cutoff_contact_times", "1", n);
  o.time_after_contact_s = r.read<double>("run_length/time_after_contact_s", "s", n);
  o.defined = r.read<std::uint8_t>("run_length/defined", "1", n);
  o.after_end = r.read<std::uint8_t>("run_length/after_end", "1", n);
  o.n_breaks = r.read<std::int64_t>("run_length/n_breaks", "1", n);
  o.n_fragments = r.read<std::int64_t>("run_length/n_fragments", "1", n);
  o.n_singletons = r.read<std::int64_t>("run_length/n_singletons", "1", n);
  o.largest = r.read<double>("run_length/largest", "1", n);
  o.second = r.read<double>("run_length/second", "1", n);
  o.m2_over_m1 = r.read<double>("run_length/m2_over_m1", "1", n);
  const std::string k = "run_length";
  o.first_contact_time_s = r.double_attribute(k, "first_contact_time_s");
  o.contact_time_s = r.double_attribute(k, "contact_time_s");
  o.end_time_s = r.double_attribute(k, "end_time_s");
  const std::int64_t cutoffs = r.int_attribute(k, "n_cutoffs");
  if (n == 0 || cutoffs != static_cast<std::int64_t>(n) - 1 || !o.defined.back())
    throw io::ArtifactError(r.path().string() + ": /run_length: " + std::to_string(n) + " rows, @n_cutoffs " +
                            std::to_string(cutoffs) + " (expected the cut-offs and a defined end row)");
  return o;
}

/// Ascending positive multiples of the contact time, read from `key`.
std::vector<double> read_contact_time_multiples(io::ParamReader& r, const std::string& key) {
  auto times = r.require<std::vector<double>>(key, Range::greater_than(0.0));
  for (std::size_t i = 1; i < times.size(); ++i)
    if (!(times[i] > times[i - 1]))
      r.reject(key, "ascending multiples of the contact time", number_text(times[i - 1]) + " then " + number_text(times[i]));
  return times;
}
}  // namespace

RunLengthParams read_run_length_params(io::ParamReader& r) {
  RunLengthParams p;
  p.times_contact_times = read_contact_time_multiples(r, "analysis.run_length.times_contact_times");
  return p;
}

CracksParams read_cracks_params(io::ParamReader& r) {
  CracksParams p;
  const std::string k = "analysis.cracks.";
  p.times_contact_times = read_contact_time_multiples(r, k + "times_contact_times");
  p.axis_exclusion_fraction = r.require<double>(k + "axis_exclusion_fraction", Range::half_open(0.0, 1.0));
  p.plate_exclusion_fraction = r.require<double>(k + "plate_exclusion_fraction", Range::half_open(0.0, 1.0));
  p.theta_bins = r.require<std::int64_t>(k + "theta_bins", Range::closed(1, 3600));
  p.min_breaks = r.require<std::int64_t>(k + "min_breaks", Range::at_least(2));
  p.peak_smoothing_deg = r.require<double>(k + "peak_smoothing_deg", Range{0.0, 90.0, false, true});
  p.peak_prominence = r.require<double>(k + "peak_prominence", Range::greater_than(0.0));
  p.onset_min_cracks = r.require<std::int64_t>(k + "onset_min_cracks", Range::closed(1, 360));
  const std::string d = "analysis.first_damage.";
  p.first_damage.break_fraction = r.require<double>(d + "break_fraction", Range{0.0, 1.0, false, true});
  p.first_damage.min_breaks = r.require<std::int64_t>(d + "min_breaks", Range::at_least(1));
  return p;
}

void write_cracks_settings(io::ArtifactWriter& w, const std::string& group, const CracksParams& p) {
  w.set_attribute(group, "axis_exclusion_fraction", p.axis_exclusion_fraction);
  w.set_attribute(group, "plate_exclusion_fraction", p.plate_exclusion_fraction);
  w.set_attribute(group, "theta_bins", p.theta_bins);
  w.set_attribute(group, "min_breaks", p.min_breaks);
  w.set_attribute(group, "peak_smoothing_deg", p.peak_smoothing_deg);
  w.set_attribute(group, "peak_prominence", p.peak_prominence);
}

CracksParams read_cracks_settings(const io::ArtifactReader& r, const std::string& group) {
  CracksParams p;
  p.axis_exclusion_fraction = r.double_attribute(group, "axis_exclusion_fraction");
  p.plate_exclusion_fraction = r.double_attribute(group, "plate_exclusion_fraction");
  p.theta_bins = r.int_attribute(group, "theta_bins");
  p.min_breaks = r.int_attribute(group, "min_breaks");
  p.peak_smoothing_deg = r.double_attribute(group, "peak_smoothing_deg");
  p.peak_prominence = r.double_attribute(group, "peak_prominence");
  return p;
}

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
  // Physical ranges: the labelling indexes particles by the beams' ends.
  check_particle_ids(r, "particles/id", o.id);
  check_positive(r, "particles/radius_m", o.radius_m, "m");
  check_positive(r, "particles/mass_kg", o.mass_kg, "kg");
  for (std::size_t k = 0; k < m; ++k)
    for (const auto* end : {&o.end_i, &o.end_j})
      if ((*end)[k] < 0 || static_cast<std::size_t>((*end)[k]) >= n)
        refuse_row(r, end == &o.end_i ? "beams/end_i" : "beams/end_j", k,
                   std::to_string((*end)[k]) + ", expected a particle row in [0, " + std::to_string(n) + ")");
  o.speed_m_s = checked_attribute(r, "/", "speed_m_s", 0.0, HUGE_VAL, true, "> 0 m/s");
  o.realization_seed = r.int_attribute("/", "realization_seed");
  o.end_reason = r.string_attribute("/", "end_reason");
  o.break_time_s = r.read<double>("breaks/time_s", "s");
  o.break_beam = r.read<std::int32_t>("breaks/beam", "1", o.break_time_s.size());
  o.break_midpoint_m = r.read_vec3("breaks/midpoint_m", "m", o.break_time_s.size());
  // A broken beam is not intact at the end (the labelling counts on it).
  for (std::size_t e = 0; e < o.break_beam.size(); ++e) {
    const std::int32_t k = o.break_beam[e];
    if (k < 0 || static_cast<std::size_t>(k) >= m)
      refuse_row(r, "breaks/beam", e, std::to_string(k) + ", expected a beam row in [0, " + std::to_string(m) + ")");
    if (o.intact[static_cast<std::size_t>(k)] != 0)
      refuse_row(r, "beams/intact", static_cast<std::size_t>(k),
                 std::to_string(o.intact[static_cast<std::size_t>(k)]) + ", but /breaks/beam row " + std::to_string(e) +
                     " breaks this beam: expected 0");
  }
  o.first_contact_time_s = r.double_attribute("/", "first_contact_time_s");
  o.contact_time_s = r.double_attribute("/", "contact_time_s");
  o.end_time_s = r.double_attribute("/", "end_time_s");
  o.plate_z_m = r.double_attribute("/", "plate_z_m");
  o.diameter_m = r.double_attribute("/", "specimen_diameter_m");
  const std::int64_t snapshots = r.int_attribute("/", "n_snapshots");
  for (std::int64_t k = 0; k < snapshots; ++k) {
    char group[32];
    std::snprintf(group, sizeof group, "snapshots/%04lld", static_cast<long long>(k));
    o.snapshot_time_s.push_back(r.double_attribute(group, "time_s"));
  }
  return o;
}

void write_fragments(const std::filesystem::path& target, const FragmentsRecord& f, io::Provenance provenance,
                     const FragmentsSidecar& sidecar) {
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
  write_cracks(w, f.cracks);
  write_run_length(w, f.run_length);
  write_first_damage(w, f.first_damage);
  w.commit();
  // The impact's snapshots with this artifact's fragment ids (the rows of both /particles agree).
  io::XdmfTimeSeries snapshots{"snapshots", {}, sidecar.impact, {"particles/fragment", "particles/radius_m"}};
  if (!sidecar.impact.empty())
    for (std::size_t k = 0; k < sidecar.snapshot_time_s.size(); ++k) {
      char group[32];
      std::snprintf(group, sizeof group, "snapshots/%04zu", k);
      const std::string g(group);
      snapshots.steps.push_back({g, g + "/position_m", {g + "/velocity_m_s", g + "/acceleration_m_s2"}, sidecar.snapshot_time_s[k]});
    }
  io::write_xdmf_sidecar(target,
                         {{"final", "particles/position_m", {"particles/fragment", "particles/radius_m", "particles/id"}, {}},
                          {"initial", "particles/initial_position_m", {"particles/fragment", "particles/radius_m"}, {}}},
                         {snapshots});
}

FragmentsRecord read_fragments(const io::ArtifactReader& r) {
  FragmentsRecord f;
  f.particle_id = r.read<std::int64_t>("particles/id", "1");
  const std::size_t n = f.particle_id.size();
  f.radius_m = r.read<double>("particles/radius_m", "m", n);
  f.particle_mass_kg = r.read<double>("particles/mass_kg", "kg", n);
  check_positive(r, "particles/mass_kg", f.particle_mass_kg, "kg");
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
  f.cracks = read_cracks(r);
  f.run_length = read_run_length(r);
  f.first_damage = read_first_damage(r);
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
