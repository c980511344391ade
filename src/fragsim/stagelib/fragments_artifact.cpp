#include "fragsim/stagelib/fragments_artifact.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "fragsim/io/xdmf.hpp"
#include "fragsim/stagelib/input_checks.hpp"

namespace fragsim::stagelib {

namespace {
using io::Range;

// ---- the schema (SPEC §5, §5.3, §5.4, §5.8) ---------------------------------------------------

/// The load axis and the plate, as the analysis groups record them (members of the same names).
template <class V, class G>
void describe_load_axis(V& v, G& g) {
  v.attr("axis_x_m", g.axis_x_m, "the load axis: the vertical through the specimen's centre of mass");
  v.attr("axis_y_m", g.axis_y_m, "the load axis");
  v.attr("plate_z_m", g.plate_z_m, "height of the plate");
}

/// The impact's first contact and contact times (-1: not measured), as the groups record them.
template <class V, class G>
void describe_contact_times(V& v, G& g) {
  v.attr("first_contact_time_s", g.first_contact_time_s, "the impact's (-1 not measured)");
  v.attr("contact_time_s", g.contact_time_s, "the impact's (-1 not measured)");
}

template <class V, class C>
void describe_cracks(V& v, C& c) {
  v.group("cracks", [&] {
    v.data("time_s", "s", c.time_s, "T", "the times, ascending; the last row is the end of the run");
    v.data("n_breaks", "1", c.n_breaks, "T", "broken beams up to the time (all)");
    v.data("n_azimuths", "1", c.n_azimuths, "T", "`N`: those kept");
    v.data("g_null_se", "1", c.g_null_se, "T", "standard error of `g` for uniform azimuths");
    v.data("azimuth_null_se", "1", c.azimuth_null_se, "T", "standard error of the profile for uniform azimuths");
    v.data("n_cracks", "1", c.n_cracks, "T", "the rule at each time: `n` (0 with too few breaks)");
    v.data("spacing_rad", "rad", c.spacing_rad, "T", "`2 pi/n`, or 0");
    v.data("defined", "1", c.defined, "T", "1 when the rule is ok");
    v.data("theta_bin_centre_rad", "rad", c.theta_bin_centre_rad, "G", "`(k + 1/2) pi/G`");
    v.data("theta_bin_edges_rad", "rad", c.theta_bin_edges_rad, "G+1", "`k pi/G`");
    v.data("g", "1", c.g, "T, G", "`g(theta)` per time");
    v.data("pairs", "1", c.pairs, "T, G", "pairs per separation bin (sum `C(N,2)`)");
    v.data("azimuth_bin_centre_rad", "rad", c.azimuth_bin_centre_rad, "A",
           "`(k + 1/2)` degrees, from +x towards +y (`A` = 360)");
    v.data("azimuth_density", "1", c.azimuth_density, "T, A", "the smoothed profile per time");
    v.data("crack_azimuth_rad", "rad", c.crack_azimuth_rad, "n",
           "the end's cracks: centres of their peak bins, ascending (empty with too few breaks)");
    v.data("crack_prominence", "1", c.crack_prominence, "n", "their prominences, in null standard errors");
    v.attr("status", c.status, "the estimate: `ok`, `too_few_breaks`, `single_crack`, `no_crack`");
    v.attr("n_cracks", c.estimate_cracks, "the estimate's crack count");
    v.attr("spacing_rad", c.estimate_spacing_rad, "its spacing (0 unless ok)");
    describe_load_axis(v, c);
    v.attr("horizontal_radius_m", c.horizontal_radius_m, "`R_h`");
    v.attr("exclusion_radius_m", c.exclusion_radius_m, "");
    v.attr("height_m", c.height_m, "`H`");
    v.attr("exclusion_height_m", c.exclusion_height_m, "");
    describe_contact_times(v, c);
    describe_cracks_settings(v, c.params);
    v.attr("onset_min_cracks", c.params.onset_min_cracks, "cracks that make the onset");
    v.attr("onset_status", c.onset_status, "`ok`, `no_onset`");
    v.attr("onset_row", c.onset_row, "row of the tables; -1");
    v.attr("onset_time_s", c.onset_time_s, "the impact's clock");
    v.attr("onset_time_after_contact_s", c.onset_time_after_contact_s, "");
    v.attr("onset_contact_times", c.onset_contact_times, "`(t - t_fc)/t_c`; -1 when not measured");
    v.attr("onset_n_cracks", c.onset_cracks, "");
    v.attr("onset_spacing_rad", c.onset_spacing_rad, "0 unless `onset_n_cracks >= 2`");
  });
}

template <class V, class D>
void describe_first_damage(V& v, D& d) {
  v.group("first_damage", [&] {
    v.data("break", "1", d.first_break, "k", "rows of the impact's `/breaks`, by time (empty when not located)");
    v.attr("status", d.status, "`ok`, `too_few_breaks`");
    v.attr("break_fraction", d.params.break_fraction, "the setting");
    v.attr("min_breaks", d.params.min_breaks, "the setting");
    v.attr("n_breaks", d.n_breaks, "`B`");
    v.derived("n_first", static_cast<std::int64_t>(d.first_break.size()), "`k`");
    describe_load_axis(v, d);
    v.attr("diameter_m", d.diameter_m, "`D`");
    v.attr("first_contact_time_s", d.first_contact_time_s, "the impact's");
    v.attr("centroid_x_m", d.centroid_m.x(), "");
    v.attr("centroid_y_m", d.centroid_m.y(), "");
    v.attr("centroid_z_m", d.centroid_m.z(), "");
    v.attr("height_m", d.height_m, "");
    v.attr("height_diameters", d.height_diameters, "`h/D`");
    v.attr("radial_offset_m", d.radial_offset_m, "");
    v.attr("radial_offset_diameters", d.radial_offset_diameters, "");
    v.attr("radial_spread_m", d.radial_spread_m, "");
    v.attr("radial_spread_diameters", d.radial_spread_diameters, "");
    v.attr("time_s", d.time_s, "the `k`-th break's, the impact's clock");
    v.attr("time_after_contact_s", d.time_after_contact_s, "minus `t_fc`; -1 when the impact never touched");
    v.attr("mean_time_after_contact_s", d.mean_time_after_contact_s, "of the `k` breaks");
  });
}

template <class V, class R>
void describe_run_length(V& v, R& r) {
  v.group("run_length", [&] {
    v.data("cutoff_contact_times", "1", r.cutoff_contact_times, "K+1",
           "`f`; the end row `(t_end - t_fc)/t_c`; -1 undefined");
    v.data("time_s", "s", r.time_s, "K+1",
           "the cut-off `t_fc + f t_c` (the impact's clock, as `/breaks/time_s`); the end row `t_end`; -1 undefined");
    v.data("time_after_contact_s", "s", r.time_after_contact_s, "K+1", "`t - t_fc`; -1 undefined");
    v.data("defined", "1", r.defined, "K+1", "1 when `t_fc` and `t_c` were measured (the end row always)");
    v.data("after_end", "1", r.after_end, "K+1", "1 when `t >= t_end` (the end row always): the end's values");
    v.data("n_breaks", "1", r.n_breaks, "K+1", "break events with `time_s <= t`");
    v.data("n_fragments", "1", r.n_fragments, "K+1", "fragments");
    v.data("n_singletons", "1", r.n_singletons, "K+1", "fragments of one sphere");
    v.data("largest", "1", r.largest, "K+1", "`m_1`: largest mass fraction (`M_f / M_tot`)");
    v.data("second", "1", r.second, "K+1", "`m_2`: second-largest (0 with one fragment)");
    v.data("m2_over_m1", "1", r.m2_over_m1, "K+1", "`M_2/M_1` as in the root attributes");
    describe_contact_times(v, r);
    v.attr("end_time_s", r.end_time_s, "`t_end`");
    v.derived("n_cutoffs", static_cast<std::int64_t>(r.time_s.size()) - 1, "`K`");
  });
}

template <class V, class F>
void describe_fragments(V& v, F& f) {
  v.group("particles", [&] {
    v.data("id", "1", f.particle_id, "N", "particle id (rows as in the impact's `/particles`)");
    v.data("radius_m", "m", f.radius_m, "N", "radius");
    v.data("mass_kg", "kg", f.particle_mass_kg, "N", "mass");
    v.data("fragment", "1", f.fragment, "N", "row of the sphere's fragment in `/fragments`");
    v.data("position_m", "m", f.position_m, "N", "final position (the impact's `/final/position_m`)");
    v.data("initial_position_m", "m", f.initial_position_m, "N", "initial position (the impact's `/initial/position_m`)");
  });
  v.group("fragments", [&] {
    v.data("particles", "1", f.particles, "F", "spheres in the fragment");
    v.data("mass_kg", "kg", f.mass_kg, "F", "`M_f`");
    v.data("mass_fraction", "1", f.mass_fraction, "F", "`m = M_f / M_tot`");
    v.data("size", "1", f.size, "F", "`s = m^(1/3)`");
    v.data("centre_of_mass_m", "m", f.centre_of_mass_m, "F", "final centre of mass");
    v.data("velocity_m_s", "m/s", f.velocity_m_s, "F", "velocity of the centre of mass");
    v.data("initial_centroid_m", "m", f.initial_centroid_m, "F", "centre of mass of the same spheres at t = 0");
  });
  v.attr("speed_m_s", f.speed_m_s, "the impact's");
  v.attr("realization_seed", f.realization_seed, "the impact's");
  v.attr("end_reason", f.end_reason, "the impact's");
  v.size_attr("n_particles", f.particle_id, "N", "spheres");
  v.attr("n_beams", f.n_beams, "");
  v.attr("n_intact_beams", f.n_intact_beams, "at the end");
  v.attr("total_mass_kg", f.total_mass_kg, "`M_tot`");
  v.attr("n_fragments", f.n_fragments, "");
  v.attr("n_singletons", f.n_singletons, "fragments of one sphere");
  v.derived("fragmented", f.n_fragments >= 2, "1 with two or more fragments");
  v.attr("largest_mass_fraction", f.largest, "`m_1`");
  v.attr("second_mass_fraction", f.second, "`m_2` (0 with one fragment)");
  v.attr("moment_1", f.moment_1, "`M_1` (SPEC §5.8)");
  v.attr("moment_2", f.moment_2, "`M_2`");
  v.attr("m2_over_m1", f.m2_over_m1, "`M_2/M_1`");
  describe_cracks(v, f.cracks);
  describe_run_length(v, f.run_length);
  describe_first_damage(v, f.first_damage);
}

constexpr auto kDescribe = [](auto& v, auto& r) { describe_fragments(v, r); };

void check_cracks(const io::ArtifactReader& r, const CracksRecord& c) {
  const std::size_t t = c.time_s.size();
  const bool onset = c.onset_status == "ok";
  if ((!onset && c.onset_status != "no_onset") || onset != (c.onset_row >= 0) ||
      c.onset_row >= static_cast<std::int64_t>(t) ||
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
}

void check_first_damage(const io::ArtifactReader& r, const FirstDamageRecord& d) {
  const bool ok = d.status == "ok";
  const auto n_first = static_cast<std::int64_t>(d.first_break.size());
  if ((!ok && d.status != "too_few_breaks") || ok != (n_first > 0) || n_first > d.n_breaks)
    throw io::ArtifactError(r.path().string() + ": /first_damage: @status '" + d.status + "' with " +
                            std::to_string(n_first) + " first breaks (@n_breaks " + std::to_string(d.n_breaks) + ")");
}

void check_run_length(const io::ArtifactReader& r, const RunLengthRecord& o) {
  if (o.time_s.empty() || !o.defined.back())
    throw io::ArtifactError(r.path().string() + ": /run_length: " + std::to_string(o.time_s.size()) +
                            " rows (expected the cut-offs and a defined end row)");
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
  p.theta_bins = static_cast<int>(r.require<std::int64_t>(k + "theta_bins", Range::closed(1, 3600)));
  p.min_breaks = r.require<std::int64_t>(k + "min_breaks", Range::at_least(2));
  p.peak_smoothing_deg = r.require<double>(k + "peak_smoothing_deg", Range{0.0, 90.0, false, true});
  p.peak_prominence = r.require<double>(k + "peak_prominence", Range::greater_than(0.0));
  p.onset_min_cracks = static_cast<int>(r.require<std::int64_t>(k + "onset_min_cracks", Range::closed(1, 360)));
  const std::string d = "analysis.first_damage.";
  p.first_damage.break_fraction = r.require<double>(d + "break_fraction", Range{0.0, 1.0, false, true});
  p.first_damage.min_breaks = r.require<std::int64_t>(d + "min_breaks", Range::at_least(1));
  return p;
}

void write_fragments(const std::filesystem::path& target, const FragmentsRecord& f, io::Provenance provenance,
                     const FragmentsSidecar& sidecar) {
  if (f.run_length.time_s.empty()) throw std::invalid_argument("write_fragments: /run_length has no rows");
  io::schema::write_artifact(target, std::move(provenance), kFragmentsSchema, kFragmentsVersion, f, kDescribe);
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
  FragmentsRecord f = io::schema::read_record<FragmentsRecord>(r, kDescribe);
  check_positive(r, "particles/mass_kg", f.particle_mass_kg, "kg");
  check_cracks(r, f.cracks);
  check_run_length(r, f.run_length);
  check_first_damage(r, f.first_damage);
  const std::size_t n = f.particle_id.size(), k = f.particles.size();
  if (f.n_fragments != static_cast<std::int64_t>(k))
    throw io::ArtifactError(r.path().string() + ": @n_fragments = " + std::to_string(f.n_fragments) + " but " +
                            std::to_string(k) + " rows in /fragments");
  for (std::size_t i = 0; i < n; ++i)
    if (f.fragment[i] < 0 || static_cast<std::size_t>(f.fragment[i]) >= k)
      throw io::ArtifactError(r.path().string() + ": /particles/fragment row " + std::to_string(i) + " = " +
                              std::to_string(f.fragment[i]) + " is not a fragment row");
  return f;
}

std::vector<io::schema::Field> fragments_fields() { return io::schema::fields_of<FragmentsRecord>(kDescribe); }

}  // namespace fragsim::stagelib
