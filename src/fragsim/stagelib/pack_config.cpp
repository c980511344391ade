#include "fragsim/stagelib/pack_config.hpp"

#include "fragsim/engine/timestep.hpp"

namespace fragsim::stagelib {

using io::Range;

PackStageConfig read_pack_config(io::ParamReader& r, const std::string& shape) {
  PackStageConfig out;
  Material& m = out.material;
  read_particles(r, m);
  const std::string key = "packing." + shape;
  out.mix = specimen::SphereMix{static_cast<int>(r.require<std::int64_t>(key + ".count", Range::closed(8, 2e7))),
                                m.particle_diameter_large_m, m.particle_diameter_ratio, m.particle_density_kg_m3};
  out.seed = static_cast<std::uint64_t>(r.require<std::int64_t>(key + ".seed", Range::at_least(0)));
  specimen::GasPhase& gas = out.gas;
  gas.box_volume_factor = r.require<double>("packing.gas.box_volume_factor", Range::greater_than(2));
  gas.speed_m_s = r.require<double>("packing.gas.speed_m_s", Range::greater_than(0));
  gas.steps = r.require<std::int64_t>("packing.gas.steps", Range::closed(0, kMaxRunSteps));
  gas.dt_fraction = r.require<double>("packing.gas.dt_fraction", Range::open(0, 1));
  gas.skin_diameters = r.require<double>("packing.gas.skin_diameters", Range::greater_than(0));
  gas.sort_interval_steps = r.require<std::int64_t>("packing.gas.sort_interval_steps", Range::at_least(0));
  specimen::CompactionPhase& c = out.compaction;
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
  return out;
}

}  // namespace fragsim::stagelib
