#include "fragsim/stagelib/bond_config.hpp"

#include "fragsim/engine/timestep.hpp"

namespace fragsim::stagelib {

using io::Range;

BondStageConfig read_bond_config(io::ParamReader& r, const std::string& shape) {
  BondStageConfig out;
  out.material = read_material(r);
  out.max_length_factor = r.require<double>("bonding.delaunay.max_length_factor", Range::at_least(1.0));
  specimen::StiffeningPhase& stiff = out.stiffening;
  stiff.final_law = out.material.beam;
  stiff.initial_modulus_fraction = r.require<double>("bonding.stiffening.initial_modulus_fraction", Range::open(0, 1));
  stiff.ramp_steps = r.require<std::int64_t>("bonding.stiffening.ramp_steps", Range::closed(0, kMaxRunSteps));
  stiff.relax_steps = r.require<std::int64_t>("bonding.stiffening.relax_steps", Range::closed(0, kMaxRunSteps));
  stiff.drag_rate_1_s = r.require<double>("bonding.stiffening.drag_rate_1_s", Range::at_least(0));
  stiff.dt_fraction = r.require<double>("bonding.stiffening.dt_fraction", Range::open(0, 1));
  out.rest_steps = r.require<std::int64_t>("bonding.rest_check.steps", Range::closed(0, kMaxRunSteps));
  out.rest_dt_fraction = r.require<double>("bonding.rest_check.dt_fraction", Range::open(0, 1));
  const std::string key = "bonding." + shape;
  if (shape == "sphere") {
    out.size_key = key + ".diameter_m";
    out.size_m = Vec3::Constant(r.require<double>(out.size_key, Range::greater_than(0)));
  } else {
    out.size_key = key + ".size_m";
    const auto edges = r.require<std::vector<double>>(out.size_key, Range::greater_than(0));
    if (edges.size() != 3) r.reject(out.size_key, "3 edge lengths [x, y, z] in m", std::to_string(edges.size()) + " values");
    out.size_m = Vec3(edges[0], edges[1], edges[2]);
  }
  out.threshold_seed = static_cast<std::uint64_t>(r.require<std::int64_t>(key + ".threshold_seed", Range::at_least(0)));
  r.finish();
  return out;
}

}  // namespace fragsim::stagelib
