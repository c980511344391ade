// pack: gas -> centripetal compaction (SPEC §2.1–2.2). Writes the agglomerate artifact.
#include <cstdio>

#include "fragsim/specimen/packing.hpp"
#include "fragsim/stagelib/pack_config.hpp"
#include "fragsim/stagelib/specimen_artifacts.hpp"
#include "fragsim/stagelib/stage_main.hpp"

using namespace fragsim;

int main(int argc, char** argv) {
  std::string shape;
  return stagelib::run_stage(
      "pack", argc, argv,
      [&](CLI::App& app, stagelib::StageArgs&) {
        app.add_option("--specimen", shape, "agglomerate to pack: sphere or bar")
            ->required()->check(CLI::IsMember({"sphere", "bar"}));
      },
      [&](const stagelib::StageArgs& args, stagelib::CostNotes& cost) {
        const io::ParamSet set = stagelib::load_stage_params(args);
        io::ParamReader r(set, stagelib::PackStageConfig::scope(shape));
        const stagelib::PackStageConfig cfg = stagelib::read_pack_config(r, shape);
        const stagelib::Material& m = cfg.material;
        const std::uint64_t seed = cfg.seed;

        const specimen::PackingResult result = [&] {
          try {
            return specimen::pack(cfg.mix, m.sphere_contact().effective_modulus_Pa, cfg.gas, cfg.compaction, seed,
                                  stagelib::progress_printer("pack"));
          } catch (const specimen::PackingError& e) {  // name the parameter behind it
            r.refuse("packing." + e.field(), e.what());
          }
        }();
        std::fprintf(stderr,
                     "pack: %zu spheres; gas %lld steps at dt %.3g s; compaction %lld steps at dt %.3g s; "
                     "final rms speed %.3g m/s, max %.3g m/s (%s)\n",
                     result.particles.size(), static_cast<long long>(result.gas_steps), result.dt_gas_s,
                     static_cast<long long>(result.compaction_steps), result.dt_compaction_s,
                     result.final_rms_speed_m_s, result.final_max_speed_m_s, result.settled ? "settled" : "NOT settled: max_steps reached");
        cost.phase_times = result.phase_times;
        stagelib::write_agglomerate(args.output, result, shape,
                                    stagelib::make_provenance("pack", r, {}, {{"packing", seed}}));
      });
}
