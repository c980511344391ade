// label: the fragments of one impact (SPEC §5, last paragraph; §5.8): connected components of the
// spheres joined by intact beams, their masses, sizes, centres, velocities, initial centroids, and
// the impact's summary. Reads an impact artifact, writes a fragments artifact (+ XDMF sidecar).
// No parameters: --params is read for the scope "analysis.label", which has no keys.
#include <cstdio>

#include "fragsim/analysis/fragments.hpp"
#include "fragsim/stagelib/fragments_artifact.hpp"
#include "fragsim/stagelib/impact_artifacts.hpp"
#include "fragsim/stagelib/stage_main.hpp"

using namespace fragsim;

int main(int argc, char** argv) {
  return stagelib::run_stage(
      "label", argc, argv,
      [&](CLI::App& app, stagelib::StageArgs& args) {
        app.add_option("--in", args.inputs, "impact artifact")->required()->expected(1);
      },
      [&](const stagelib::StageArgs& args) {
        const io::ParamSet set = stagelib::load_stage_params(args);
        io::ParamReader r(set, {"analysis.label"});
        r.finish();
        const io::ArtifactReader in(args.inputs.at(0), stagelib::kImpactSchema, stagelib::kImpactVersion);
        const stagelib::ImpactOutcome o = stagelib::read_impact_outcome(in);
        const analysis::Labelling l = analysis::label_fragments(
            {o.mass_kg, o.initial_position_m, o.final_position_m, o.final_velocity_m_s, o.end_i, o.end_j, o.intact});

        stagelib::FragmentsRecord f;
        f.speed_m_s = o.speed_m_s;
        f.realization_seed = o.realization_seed;
        f.end_reason = o.end_reason;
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
        std::fprintf(stderr,
                     "label: v = %g m/s: %zu spheres, %lld of %lld beams intact, %lld fragments (%lld singletons), "
                     "largest %.4f, second %.4f, M2/M1 %.4g\n",
                     o.speed_m_s, o.id.size(), static_cast<long long>(f.n_intact_beams),
                     static_cast<long long>(f.n_beams), static_cast<long long>(s.n_fragments),
                     static_cast<long long>(s.n_singletons), s.largest, s.second, s.m2_over_m1);
        stagelib::write_fragments(args.output, f, stagelib::make_provenance("label", r, {in.as_input()}, {}));
      });
}
