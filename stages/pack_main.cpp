// pack: gas -> centripetal compaction (SPEC §2.1–2.2). Writes the agglomerate artifact.
#include <cstdio>

#include "fragsim/engine/timestep.hpp"
#include "fragsim/specimen/packing.hpp"
#include "fragsim/stagelib/material.hpp"
#include "fragsim/stagelib/specimen_artifacts.hpp"
#include "fragsim/stagelib/stage_main.hpp"

using namespace fragsim;
using io::Range;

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
        io::ParamReader r(set, stagelib::stage_param_scope("pack", shape));
        stagelib::Material m{};
        stagelib::read_particles(r, m);
        const std::string key = "packing." + shape;
        specimen::SphereMix mix{static_cast<int>(r.require<std::int64_t>(key + ".count", Range::closed(8, 2e7))),
                                m.particle_diameter_large_m, m.particle_diameter_ratio, m.particle_density_kg_m3};
        const auto seed = static_cast<std::uint64_t>(r.require<std::int64_t>(key + ".seed", Range::at_least(0)));
        specimen::GasPhase gas;
        gas.box_volume_factor = r.require<double>("packing.gas.box_volume_factor", Range::greater_than(2));
        gas.speed_m_s = r.require<double>("packing.gas.speed_m_s", Range::greater_than(0));
        gas.steps = r.require<std::int64_t>("packing.gas.steps", Range::closed(0, kMaxRunSteps));
        gas.dt_fraction = r.require<double>("packing.gas.dt_fraction", Range::open(0, 1));
        gas.skin_diameters = r.require<double>("packing.gas.skin_diameters", Range::greater_than(0));
        gas.sort_interval_steps = r.require<std::int64_t>("packing.gas.sort_interval_steps", Range::at_least(0));
        specimen::CompactionPhase c;
        c.acceleration_m_s2 = r.require<double>("packing.compaction.acceleration_m_s2", Range::greater_than(0));
        c.core_radius_diameters = r.require<double>("packing.compaction.core_radius_diameters", Range::at_least(0));
        c.damping_normal = r.require<double>("packing.compaction.damping_normal", Range::at_least(0));
        c.friction_coefficient = r.require<double>("packing.compaction.friction_coefficient", Range::at_least(0));
        c.drag_rate_1_s = r.require<double>("packing.compaction.drag_rate_1_s", Range::at_least(0));
        c.stop_speed_m_s = r.require<double>("packing.compaction.stop_speed_m_s", Range::greater_than(0));
        c.min_steps = r.require<std::int64_t>("packing.compaction.min_steps", Range::closed(0, kMaxRunSteps));
        c.max_steps = r.require<std::int64_t>("packing.compaction.max_steps", Range::closed(1, kMaxRunSteps));
        c.dt_fraction = r.require<double>("packing.compaction.dt_fraction", Range::open(0, 1));
        c.skin_diameters = r.require<double>("packing.compaction.skin_diameters", Range::greater_than(0));
        c.sort_interval_steps = r.require<std::int64_t>("packing.compaction.sort_interval_steps", Range::at_least(0));
        if (c.min_steps > c.max_steps)
          r.reject("packing.compaction.min_steps", "at most packing.compaction.max_steps = " + std::to_string(c.max_steps),
                   std::to_string(c.min_steps));
        r.finish();

        const specimen::PackingResult result = [&] {
          try {
            return specimen::pack(mix, m.sphere_contact().effective_modulus_Pa, gas, c, seed,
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
