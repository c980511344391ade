// label: the fragments of one impact (SPEC §5, last paragraph; §5.8): connected components of the
// spheres joined by intact beams, their masses, sizes, centres, velocities, initial centroids, and
// the impact's summary; and its meridional cracks (SPEC §5.4): g(theta) of the broken beams about
// the load axis at several times, the crack count per time, the crack onset and the spacing at the
// onset and at the end; the first diffuse damage (SPEC §5.3): the centroid of the first
// breaks; and the fragment summary against the cut-off time (the run length): only the
// beams broken by each cut-off, from the impact's break events. Reads an impact artifact, writes a
// fragments artifact (+ XDMF sidecar, animating the impact's snapshots by fragment id). Parameters:
// the [cracks], [first_damage] and [run_length] sections of params/analysis.toml (scopes
// "analysis.cracks", "analysis.first_damage", "analysis.run_length"); the fragments have none.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "fragsim/analysis/cracks.hpp"
#include "fragsim/analysis/first_damage.hpp"
#include "fragsim/analysis/fragments.hpp"
#include "fragsim/stagelib/analysis_params.hpp"
#include "fragsim/stagelib/fragments_artifact.hpp"
#include "fragsim/stagelib/impact_artifacts.hpp"
#include "fragsim/stagelib/stage_main.hpp"

using namespace fragsim;

namespace {

stagelib::CracksRecord cracks_record(const analysis::CrackAnalysis& a, const stagelib::CracksParams& p,
                                     const stagelib::ImpactOutcome& o) {
  stagelib::CracksRecord c;
  c.axis_x_m = a.axis_x_m;
  c.axis_y_m = a.axis_y_m;
  c.horizontal_radius_m = a.horizontal_radius_m;
  c.exclusion_radius_m = a.exclusion_radius_m;
  c.height_m = a.height_m;
  c.exclusion_height_m = a.exclusion_height_m;
  c.plate_z_m = o.attributes.plate_z_m;
  c.first_contact_time_s = o.attributes.first_contact_time_s;
  c.contact_time_s = o.attributes.contact_time_s;
  c.params = p;
  c.time_s = a.time_s;
  c.n_breaks = a.n_breaks;
  for (std::size_t k = 0; k < a.time_s.size(); ++k) {
    const analysis::AngularPairs& g = a.pairs[k];
    const analysis::AzimuthProfile& p = a.profile[k];
    const analysis::SpacingEstimate& e = a.spacing[k];
    c.n_azimuths.push_back(g.n);
    c.g_null_se.push_back(g.null_se);
    c.g.insert(c.g.end(), g.g.begin(), g.g.end());
    c.pairs.insert(c.pairs.end(), g.pairs.begin(), g.pairs.end());
    c.azimuth_null_se.push_back(p.null_se);
    c.azimuth_density.insert(c.azimuth_density.end(), p.density.begin(), p.density.end());
    c.n_cracks.push_back(e.cracks);
    c.spacing_rad.push_back(e.spacing_rad);
    c.defined.push_back(e.status == analysis::SpacingStatus::ok ? 1 : 0);
  }
  c.theta_bin_edges_rad = a.theta_edges_rad;
  c.theta_bin_centre_rad = a.theta_centre_rad;
  c.azimuth_bin_centre_rad = a.azimuth_centre_rad;
  const analysis::SpacingEstimate& e = a.estimate();
  c.status = std::string(analysis::to_string(e.status));
  c.estimate_cracks = e.cracks;
  c.estimate_spacing_rad = e.spacing_rad;
  if (e.status != analysis::SpacingStatus::too_few_breaks) {
    c.crack_azimuth_rad = a.profile.back().crack_azimuth_rad;
    c.crack_prominence = a.profile.back().crack_prominence;
  }
  c.onset_status = a.onset_row >= 0 ? "ok" : "no_onset";
  c.onset_row = a.onset_row;
  if (a.onset_row >= 0) {
    const auto k = static_cast<std::size_t>(a.onset_row);
    c.onset_time_s = a.time_s[k];
    if (o.attributes.first_contact_time_s >= 0.0) c.onset_time_after_contact_s = a.time_s[k] - o.attributes.first_contact_time_s;
    if (o.attributes.first_contact_time_s >= 0.0 && o.attributes.contact_time_s > 0.0)
      c.onset_contact_times = c.onset_time_after_contact_s / o.attributes.contact_time_s;
    c.onset_cracks = a.spacing[k].cracks;
    c.onset_spacing_rad = a.spacing[k].spacing_rad;
  }
  return c;
}

/// The impact's spheres and breaks, as the break analyses read them.
analysis::ImpactBreaks impact_breaks(const stagelib::ImpactOutcome& o) {
  return {o.mass_kg, o.initial_position_m, o.break_time_s, o.break_midpoint_m, o.attributes.first_contact_time_s,
          o.attributes.plate_z_m};
}

stagelib::FirstDamageRecord first_damage_record(const stagelib::ImpactOutcome& o, const stagelib::FirstDamageParams& p) {
  const analysis::FirstDamage d = analysis::locate_first_damage(
      {impact_breaks(o), o.attributes.specimen_diameter_m},
      {p.break_fraction, p.min_breaks});
  stagelib::FirstDamageRecord r;
  r.params = p;
  r.status = std::string(analysis::to_string(d.status));
  r.axis_x_m = d.axis_x_m;
  r.axis_y_m = d.axis_y_m;
  r.plate_z_m = o.attributes.plate_z_m;
  r.diameter_m = o.attributes.specimen_diameter_m;
  r.first_contact_time_s = o.attributes.first_contact_time_s;
  r.n_breaks = d.n_breaks;
  r.first_break = d.first_break;
  r.centroid_m = d.centroid_m;
  r.height_m = d.height_m;
  r.height_diameters = d.height_diameters;
  r.radial_offset_m = d.radial_offset_m;
  r.radial_offset_diameters = d.radial_offset_diameters;
  r.radial_spread_m = d.radial_spread_m;
  r.radial_spread_diameters = d.radial_spread_diameters;
  r.time_s = d.time_s;
  r.time_after_contact_s = d.time_after_contact_s;
  r.mean_time_after_contact_s = d.mean_time_after_contact_s;
  return r;
}

/// /run_length: the cut-offs t_fc + f t_c (f of [run_length] times_contact_times) and the end of the
/// run (its end time or the last break, whichever is later, as for /cracks). A cut-off needs t_fc and
/// t_c measured (else its row is undefined, -1); one at or after the end gets the end's values.
stagelib::RunLengthRecord run_length(const stagelib::ImpactOutcome& o, const stagelib::RunLengthParams& p) {
  stagelib::RunLengthRecord r;
  const double t_fc = o.attributes.first_contact_time_s, t_c = o.attributes.contact_time_s;
  double end = o.attributes.end_time_s;
  for (double t : o.break_time_s) end = std::max(end, t);
  const bool measured = t_fc >= 0.0 && t_c > 0.0;
  r.first_contact_time_s = t_fc;
  r.contact_time_s = t_c;
  r.end_time_s = end;
  std::vector<double> times;  // the defined rows' times, the end last
  for (double f : p.times_contact_times) {
    const double t = measured ? t_fc + f * t_c : -1.0;
    r.cutoff_contact_times.push_back(measured ? f : -1.0);
    r.time_s.push_back(t);
    r.time_after_contact_s.push_back(measured ? f * t_c : -1.0);
    r.defined.push_back(measured ? 1 : 0);
    r.after_end.push_back(measured && t >= end ? 1 : 0);
    if (measured) times.push_back(std::min(t, end));
  }
  r.cutoff_contact_times.push_back(measured ? (end - t_fc) / t_c : -1.0);
  r.time_s.push_back(end);
  r.time_after_contact_s.push_back(t_fc >= 0.0 ? end - t_fc : -1.0);
  r.defined.push_back(1);
  r.after_end.push_back(1);
  times.push_back(end);
  const std::vector<analysis::FragmentsAtTime> at = analysis::fragments_at_times(
      {o.mass_kg, o.initial_position_m, o.final_position_m, o.final_velocity_m_s, o.end_i, o.end_j, o.intact},
      o.break_time_s, o.break_beam, times);
  std::size_t next = 0;
  for (std::size_t k = 0; k < r.time_s.size(); ++k) {
    if (!r.defined[k]) {
      r.n_breaks.push_back(-1);
      r.n_fragments.push_back(-1);
      r.n_singletons.push_back(-1);
      r.largest.push_back(-1.0);
      r.second.push_back(-1.0);
      r.m2_over_m1.push_back(-1.0);
      continue;
    }
    const analysis::FragmentsAtTime& a = at[next++];
    r.n_breaks.push_back(a.n_breaks);
    r.n_fragments.push_back(a.summary.n_fragments);
    r.n_singletons.push_back(a.summary.n_singletons);
    r.largest.push_back(a.summary.largest);
    r.second.push_back(a.summary.second);
    r.m2_over_m1.push_back(a.summary.m2_over_m1);
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  return stagelib::run_stage(
      "label", argc, argv,
      [&](CLI::App& app, stagelib::StageArgs& args) {
        app.add_option("--in", args.inputs, "impact artifact")->required()->expected(1);
      },
      [&](const stagelib::StageArgs& args, stagelib::CostNotes& /*cost*/) {
        const io::ParamSet set = stagelib::load_stage_params(args);
        io::ParamReader r(set, stagelib::LabelStageConfig::scope());
        const stagelib::LabelStageConfig config = stagelib::read_label_config(r);
        const stagelib::CracksParams& cp = config.cracks;
        const stagelib::RunLengthParams& rp = config.run_length;
        const io::ArtifactReader in(args.inputs.at(0), stagelib::kImpactSchema, stagelib::kImpactVersion);
        const stagelib::ImpactOutcome o = stagelib::read_impact_outcome(in);
        in.verify_content_hash();  // before using it; hashed once, recorded below
        const analysis::Labelling l = analysis::label_fragments(
            {o.mass_kg, o.initial_position_m, o.final_position_m, o.final_velocity_m_s, o.end_i, o.end_j, o.intact});
        const analysis::CrackAnalysis cracks = analysis::analyze_cracks(
            {impact_breaks(o), o.radius_m, o.attributes.contact_time_s, o.attributes.end_time_s},
            cp);

        stagelib::FragmentsRecord f;
        f.speed_m_s = o.attributes.speed_m_s;
        f.realization_seed = o.attributes.realization_seed;
        f.end_reason = o.attributes.end_reason;
        f.n_beams = static_cast<std::int64_t>(o.intact.size());
        for (std::uint8_t b : o.intact) f.n_intact_beams += b != 0;
        f.total_mass_kg = l.total_mass_kg;
        f.particle_id = o.id;
        f.radius_m = o.radius_m;
        f.particle_mass_kg = o.mass_kg;
        f.fragment = l.fragment;
        f.position_m = o.final_position_m;
        f.initial_position_m = o.initial_position_m;
        for (const analysis::Fragment& g : l.fragments) {
          f.particles.push_back(g.particles);
          f.mass_kg.push_back(g.mass_kg);
          f.mass_fraction.push_back(g.mass_fraction);
          f.size.push_back(g.size);
          f.centre_of_mass_m.push_back(g.centre_of_mass_m);
          f.velocity_m_s.push_back(g.velocity_m_s);
          f.initial_centroid_m.push_back(g.initial_centroid_m);
        }
        const analysis::FragmentSummary& s = l.summary;
        f.n_fragments = s.n_fragments;
        f.n_singletons = s.n_singletons;
        f.largest = s.largest;
        f.second = s.second;
        f.moment_1 = s.moment_1;
        f.moment_2 = s.moment_2;
        f.m2_over_m1 = s.m2_over_m1;
        f.cracks = cracks_record(cracks, cp, o);
        f.run_length = run_length(o, rp);
        f.first_damage = first_damage_record(o, cp.first_damage);
        std::fprintf(stderr,
                     "label: v = %g m/s: %zu spheres, %lld of %lld beams intact, %lld fragments (%lld singletons), "
                     "largest %.4f, second %.4f, M2/M1 %.4g\n",
                     o.attributes.speed_m_s, o.id.size(), static_cast<long long>(f.n_intact_beams),
                     static_cast<long long>(f.n_beams), static_cast<long long>(s.n_fragments),
                     static_cast<long long>(s.n_singletons), s.largest, s.second, s.m2_over_m1);
        const analysis::SpacingEstimate& e = cracks.estimate();
        std::fprintf(stderr,
                     "label: cracks: %lld of %zu breaks kept (outside %.3g mm of the axis, %.3g mm above the plate); "
                     "cracks found: %d, spacing %s: %.4g deg\n",
                     static_cast<long long>(cracks.pairs.back().n), o.break_time_s.size(), 1e3 * cracks.exclusion_radius_m,
                     1e3 * cracks.exclusion_height_m, e.cracks, f.cracks.status.c_str(),
                     e.spacing_rad * 180.0 / std::numbers::pi);
        if (f.cracks.onset_status == "ok")
          std::fprintf(stderr, "label: crack onset: %.3g us after first contact (%.3g t_c), %lld cracks, spacing %.4g deg\n",
                       1e6 * f.cracks.onset_time_after_contact_s, f.cracks.onset_contact_times,
                       static_cast<long long>(f.cracks.onset_cracks), f.cracks.onset_spacing_rad * 180.0 / std::numbers::pi);
        else
          std::fprintf(stderr, "label: crack onset: none (never %lld cracks)\n", static_cast<long long>(cp.onset_min_cracks));
        if (f.first_damage.status == "ok")
          std::fprintf(stderr,
                       "label: first damage (first %zu of %lld breaks): %.3g D above the plate, %.3g D off the axis "
                       "(spread %.3g D), by %.3g us after first contact\n",
                       f.first_damage.first_break.size(), static_cast<long long>(f.first_damage.n_breaks),
                       f.first_damage.height_diameters, f.first_damage.radial_offset_diameters,
                       f.first_damage.radial_spread_diameters, 1e6 * f.first_damage.time_after_contact_s);
        {
          const stagelib::RunLengthRecord& rl = f.run_length;
          std::string line;
          char buf[96];
          for (std::size_t k = 0; k < rl.time_s.size(); ++k) {
            if (!rl.defined[k]) continue;
            const bool last = k + 1 == rl.time_s.size();
            std::snprintf(buf, sizeof buf, "%s%.3g us%s: %.4f/%lld", line.empty() ? "" : ", ",
                          1e6 * rl.time_after_contact_s[k], last ? " (end)" : rl.after_end[k] ? " (after the end)" : "",
                          rl.largest[k], static_cast<long long>(rl.n_fragments[k]));
            line += buf;
          }
          std::fprintf(stderr, "label: run length (after first contact: largest/fragments): %s\n", line.c_str());
        }
        stagelib::write_fragments(args.output, f, stagelib::make_provenance("label", r, {in.as_input()}, {}),
                                  {args.inputs.at(0), o.snapshot_time_s()});
      });
}
