#include "fragsim/stagelib/impact_config.hpp"

namespace fragsim::stagelib {

using io::Range;

ImpactStageConfig read_impact_config(io::ParamReader& r) {
  ImpactStageConfig out;
  read_particles(r, out.material);
  scenes::ImpactConfig& c = out.scene;
  out.base_seed = static_cast<std::uint64_t>(r.require<std::int64_t>("impact.scene.seed", Range::at_least(0)));
  c.random_orientation = r.require<bool>("impact.scene.random_orientation");
  c.integrator = r.choice<IntegratorKind>("impact.scene.integrator",
                                          {{"verlet", IntegratorKind::velocity_verlet}, {"gear_pc6", IntegratorKind::gear_pc6}});
  c.dt_s = r.require<double>("impact.scene.dt_s", Range::greater_than(0));
  c.dt_fraction = r.require<double>("impact.scene.dt_fraction", Range{0.0, 1.0, true, false});
  c.breaking = r.require<bool>("impact.scene.breaking");
  c.neighbor_skin_diameters = r.require<double>("impact.scene.neighbor_skin_diameters", Range::greater_than(0));
  c.quiet_time_s = r.require<double>("impact.scene.quiet_time_s", Range::greater_than(0));
  out.quiet_contact_times = r.require<double>("impact.scene.quiet_contact_times", Range::at_least(0));
  c.quiet_force_fraction = r.require<double>("impact.scene.quiet_force_fraction", Range::open(0, 1));
  c.max_time_s = r.require<double>("impact.scene.max_time_s", Range{0.0, 1.0, false, true});  // (0, 1] s
  out.max_wall_time_s = r.require<double>("impact.scene.max_wall_time_s", Range::greater_than(0));
  c.initial_gap_m = r.require<double>("impact.scene.initial_gap_m", Range::at_least(0));
  c.series_interval_steps = r.require<std::int64_t>("impact.recording.series_interval_steps", Range::at_least(1));
  out.max_energy_balance_error = r.require<double>("impact.scene.max_energy_balance_error", Range::greater_than(0));
  c.snapshot_interval_steps = r.require<std::int64_t>("impact.recording.snapshot_interval_steps", Range::at_least(0));
  out.snapshot_realizations = r.require<std::int64_t>("impact.recording.snapshot_realizations", Range::at_least(0));
  out.checkpoint_interval_steps =
      r.require<std::int64_t>("impact.recording.checkpoint_interval_steps", Range::at_least(1));
  c.wave_axis_radius_m = r.require<double>("impact.wave.axis_radius_m", Range::greater_than(0));
  c.wave_threshold_fraction = r.require<double>("impact.wave.threshold_fraction", Range::open(0, 1));
  r.finish();
  return out;
}

}  // namespace fragsim::stagelib
