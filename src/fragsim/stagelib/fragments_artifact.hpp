// Schema "fragsim.fragments" v4: the fragments of one impact (SPEC §5, last paragraph; §5.8), its
// meridional cracks (§5.4, group /cracks, with the crack onset), its first diffuse damage (§5.3,
// group /first_damage) and the fragment summary against the cut-off time (group /run_length),
// written by `label`, read by `fit`. Layout in docs/artifacts.md, whose tables fragsim-schema
// generates from the schema function in fragments_artifact.cpp.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "fragsim/analysis/cracks.hpp"
#include "fragsim/io/artifact.hpp"
#include "fragsim/io/params.hpp"
#include "fragsim/io/schema.hpp"

namespace fragsim::stagelib {

inline constexpr const char* kFragmentsSchema = "fragsim.fragments";
inline constexpr std::int64_t kFragmentsVersion = 4;  // 2: /cracks; 3: /run_length; 4: crack onset, /first_damage

/// The [first_damage] section of params/analysis.toml (keys "analysis.first_damage.*";
/// docs/artifacts.md, fragsim.fragments, /first_damage): which breaks are the first.
struct FirstDamageParams {
  double break_fraction = 0.0;
  std::int64_t min_breaks = 0;
};

/// The [cracks] section of params/analysis.toml (keys "analysis.cracks.*"; docs/artifacts.md,
/// fragsim.fragments, /cracks), and the [first_damage] section with it (the other rule `label`
/// applies to the same break events). Read by `label`, which uses them, and by `fit`, which reads
/// the whole file (so that every key is checked) and requires its inputs to have been labelled
/// with the same [cracks] values.
struct CracksParams : analysis::CrackConfig {
  FirstDamageParams first_damage;  ///< [first_damage]
};
CracksParams read_cracks_params(io::ParamReader& reader);
/// The scalar settings of CracksParams as attributes of the current group (the fragments' /cracks
/// and the fit's /cracks record the same ones; times_contact_times, onset_min_cracks and
/// first_damage are left out: the fragments' /cracks and /first_damage record them).
template <class V, class P>
void describe_cracks_settings(V& v, P& p) {
  v.attr("axis_exclusion_fraction", p.axis_exclusion_fraction, "of `R_h`: breaks nearer the load axis are left out");
  v.attr("plate_exclusion_fraction", p.plate_exclusion_fraction, "of `H`: breaks nearer the plate are left out");
  v.attr("theta_bins", p.theta_bins, "`G`: bins of `g(theta)` over [0, pi]");
  v.attr("min_breaks", p.min_breaks, "breaks kept that an estimate needs");
  v.attr("peak_smoothing_deg", p.peak_smoothing_deg, "smoothing of the azimuthal profile");
  v.attr("peak_prominence", p.peak_prominence, "a crack's prominence, in null standard errors");
}

/// The /cracks group: g(theta) of the broken beams and their azimuthal profile at several times,
/// the cracks and their mean spacing.
struct CracksRecord {
  // the load axis and the settings used (attributes)
  double axis_x_m = 0.0, axis_y_m = 0.0, horizontal_radius_m = 0.0, exclusion_radius_m = 0.0;
  double height_m = 0.0, exclusion_height_m = 0.0, plate_z_m = 0.0;
  double first_contact_time_s = -1.0, contact_time_s = -1.0;
  CracksParams params;
  // per time T (ascending, the last row the end of the run)
  std::vector<double> time_s;
  std::vector<std::int64_t> n_breaks, n_azimuths;
  std::vector<double> g_null_se, azimuth_null_se;
  std::vector<std::int64_t> n_cracks;
  std::vector<double> spacing_rad;    ///< 0: undefined
  std::vector<std::uint8_t> defined;
  // separation bins G
  std::vector<double> theta_bin_edges_rad, theta_bin_centre_rad;
  std::vector<double> g;              ///< (T, G) row-major
  std::vector<std::int64_t> pairs;    ///< (T, G)
  // azimuth bins A (kAzimuthBins)
  std::vector<double> azimuth_bin_centre_rad;
  std::vector<double> azimuth_density;  ///< (T, A)
  // the impact's estimate (the end row) and its cracks
  std::string status;  ///< ok, too_few_breaks, single_crack, no_crack
  std::int64_t estimate_cracks = 0;
  double estimate_spacing_rad = 0.0;
  std::vector<double> crack_azimuth_rad, crack_prominence;
  // the crack onset: the first time row with at least onset_min_cracks cracks
  std::string onset_status;                 ///< ok, no_onset
  std::int64_t onset_row = -1;              ///< row of the per-time tables; -1: no onset
  double onset_time_s = -1.0;               ///< -1: no onset
  double onset_time_after_contact_s = -1.0; ///< -1: no onset or never touched
  double onset_contact_times = -1.0;        ///< (onset - t_fc) / t_c; -1: not measured
  std::int64_t onset_cracks = 0;
  double onset_spacing_rad = 0.0;           ///< 0: undefined (n < 2 or no onset)
};

/// The /first_damage group (SPEC §5.3): the centroid of the first breaks
/// (analysis/first_damage.hpp).
struct FirstDamageRecord {
  FirstDamageParams params;
  std::string status;  ///< ok, too_few_breaks
  double axis_x_m = 0.0, axis_y_m = 0.0, plate_z_m = 0.0, diameter_m = 0.0, first_contact_time_s = -1.0;
  std::int64_t n_breaks = 0;
  std::vector<std::int64_t> first_break;  ///< (k) rows of the impact's /breaks
  Vec3 centroid_m{0.0, 0.0, 0.0};
  double height_m = 0.0, height_diameters = 0.0, radial_offset_m = 0.0, radial_offset_diameters = 0.0;
  double radial_spread_m = 0.0, radial_spread_diameters = 0.0;
  double time_s = -1.0, time_after_contact_s = -1.0, mean_time_after_contact_s = -1.0;
};

/// The [run_length] section of params/analysis.toml (keys "analysis.run_length.*"; docs/artifacts.md,
/// fragsim.fragments, /run_length): the cut-off times as ascending multiples of the impact's contact
/// time after first contact (may be empty: the end of the run only). Read by `label`, which uses it,
/// and by `fit`, which checks every key of the file.
struct RunLengthParams {
  std::vector<double> times_contact_times;
};
RunLengthParams read_run_length_params(io::ParamReader& reader);

/// The /run_length group: the fragment summary with only the beams broken by each cut-off time,
/// one row per cut-off of RunLengthParams (in order) and a last row for the end of the run.
struct RunLengthRecord {
  // attributes: the impact's times (-1: not measured) and the end used (max of end, last break)
  double first_contact_time_s = -1.0, contact_time_s = -1.0, end_time_s = 0.0;
  // per row (K cut-offs, then the end)
  std::vector<double> cutoff_contact_times;  ///< the multiple f (end row: (end - t_fc)/t_c); -1 undefined
  std::vector<double> time_s;                ///< t_fc + f t_c (end row: the end); -1 undefined
  std::vector<double> time_after_contact_s;  ///< time_s - t_fc; -1 undefined
  std::vector<std::uint8_t> defined;         ///< 0: t_fc or t_c not measured (statistics -1)
  std::vector<std::uint8_t> after_end;       ///< 1: the cut-off is at or after the end (end's values)
  std::vector<std::int64_t> n_breaks, n_fragments, n_singletons;
  std::vector<double> largest, second, m2_over_m1;
};

struct FragmentsRecord {
  double speed_m_s = 0.0;
  std::int64_t realization_seed = 0;
  std::string end_reason;  ///< of the impact run
  std::int64_t n_beams = 0, n_intact_beams = 0;
  double total_mass_kg = 0.0;
  // per sphere (rows of the impact's /particles)
  std::vector<std::int64_t> particle_id;
  std::vector<double> radius_m, particle_mass_kg;
  std::vector<std::int32_t> fragment;  ///< row of the fragment tables
  std::vector<Vec3> position_m, initial_position_m;
  // per fragment, largest first
  std::vector<std::int64_t> particles;
  std::vector<double> mass_kg, mass_fraction, size;
  std::vector<Vec3> centre_of_mass_m, velocity_m_s, initial_centroid_m;
  // summary (SPEC §5.8)
  std::int64_t n_fragments = 0, n_singletons = 0;
  double largest = 0.0, second = 0.0, moment_1 = 0.0, moment_2 = 0.0, m2_over_m1 = 0.0;
  CracksRecord cracks;  ///< SPEC §5.4
  FirstDamageRecord first_damage;  ///< SPEC §5.3
  RunLengthRecord run_length;  ///< run length
};

/// What the fragments' XDMF sidecar takes from the impact artifact they were labelled from: its
/// snapshots, referenced in that file (by a path relative to the sidecar's folder).
struct FragmentsSidecar {
  std::filesystem::path impact;          ///< empty: no snapshots in the sidecar
  std::vector<double> snapshot_time_s;   ///< of the impact's /snapshots/NNNN
};

/// Writes the artifact and its XDMF sidecar: final and initial positions with the fragment id
/// and, when `sidecar` names the impact, its snapshots as a temporal collection "snapshots"
/// (positions, velocities, |a| from the impact; each sphere's final fragment id and radius from
/// this artifact), so that ParaView animates the impact coloured by final fragment.
void write_fragments(const std::filesystem::path& target, const FragmentsRecord& record, io::Provenance provenance,
                     const FragmentsSidecar& sidecar = {});
FragmentsRecord read_fragments(const io::ArtifactReader& reader);
/// The fields of fragsim.fragments, for fragsim-schema.
std::vector<io::schema::Field> fragments_fields();

}  // namespace fragsim::stagelib
