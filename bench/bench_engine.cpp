// Engine benchmarks (`make bench`): ns per beam evaluation, per contact, and per whole step for a
// dense bonded FCC block of ~22 000 spheres with 6 beams per sphere (the study's specimen:
// 22 000 spheres, 136 000 beams), both integrators, 1 and 2 OpenMP threads.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <random>

#include "fragsim/engine/lattice.hpp"
#include "fragsim/engine/simulation.hpp"
#include "fragsim/engine/weibull.hpp"

using namespace fragsim;

namespace {
constexpr double kDiameter = 0.5e-3, kDensity = 3000.0;

/// 18 x 18 x 17 FCC cells = 22 032 spheres, ~129 000 beams; positions and orientations jittered
/// so that every beam carries load. `spacing_factor` < 1 makes unbonded neighbours overlap.
BondedSpecimen study_sized_block(double jitter = 0.01) {
  BondedSpecimen s = fcc_block(18, 18, 17, kDiameter, 0.5 * kDiameter, kDensity);
  Rng rng(7);
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    s.particles.position_m[i] += jitter * kDiameter * Vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
    s.particles.orientation[i] =
        quat_from_rotation_vector(jitter * Vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5));
  }
  return s;
}

BeamLaw study_beam(BendingVariant law = BendingVariant::euler_bernoulli) {
  return BeamLaw{6e9, 6e9, BeamSection{kDiameter}, law};
}
HertzContactLaw study_contact() { return HertzContactLaw{3e9 / (1 - 0.04), 0.25, 0.05, 1.0}; }

void BM_BeamEvaluation(benchmark::State& state) {
  const BondedSpecimen s = study_sized_block();
  const BeamLaw law = study_beam();
  const auto& p = s.particles;
  const auto& b = s.beams;
  for (auto _ : state) {
    double sink = 0.0;
    for (std::size_t k = 0; k < b.size(); ++k) {
      const auto r = law.evaluate(p.position_m[b.end_i[k]], p.position_m[b.end_j[k]],
                                  p.orientation[b.end_i[k]] * b.rest_frame_i[k],
                                  p.orientation[b.end_j[k]] * b.rest_frame_j[k], b.rest_length_m[k]);
      sink += r.load.force_on_j_N.x();
    }
    benchmark::DoNotOptimize(sink);
  }
  state.counters["beams"] = static_cast<double>(b.size());
  state.counters["ns_per_beam"] = benchmark::Counter(
      static_cast<double>(b.size()), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_BeamEvaluation)->Unit(benchmark::kMillisecond)->UseRealTime();

/// The vectorised law alone (beam_lanes.hpp) on batches gathered beforehand: the arithmetic of
/// the force phase without its gather, breaking check and write-back. 128 batches (400 kB, in
/// cache), so that memory traffic does not enter.
void BM_BeamBatchKernel(benchmark::State& state) {
  const BondedSpecimen s = study_sized_block();
  const BeamConstants c = study_beam().constants();
  const auto& p = s.particles;
  const auto& b = s.beams;
  std::vector<BeamBatch> batches(128);
  for (std::size_t n = 0; n < batches.size(); ++n) {
    for (int l = 0; l < kBeamBatch; ++l) {
      const std::size_t k = n * kBeamBatch + l;
      const std::int32_t i = b.end_i[k], j = b.end_j[k];
      for (int d = 0; d < 3; ++d) {
        batches[n].xi[d][l] = p.position_m[i][d];
        batches[n].xj[d][l] = p.position_m[j][d];
      }
      put_quat(p.orientation[i], batches[n].orientation_i, l);
      put_quat(p.orientation[j], batches[n].orientation_j, l);
      put_quat(b.rest_frame_i[k], batches[n].rest_frame_i, l);
      put_quat(b.rest_frame_j[k], batches[n].rest_frame_j, l);
      batches[n].rest_length[l] = b.rest_length_m[k];
    }
  }
  for (auto _ : state) {
    for (auto& batch : batches) evaluate_batch(c, batch);
    benchmark::DoNotOptimize(batches.data());
    benchmark::ClobberMemory();
  }
  const double beams = static_cast<double>(batches.size() * kBeamBatch);
  state.counters["ns_per_beam"] = benchmark::Counter(
      beams, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_BeamBatchKernel)->Unit(benchmark::kMicrosecond)->UseRealTime();

/// Beam phase of the force field alone (evaluate + breaking check + per-sphere gather), per beam
/// law (second argument: BendingVariant; the printed law adds its non-conservative work).
void BM_BeamForces(benchmark::State& state) {
  omp_set_num_threads(static_cast<int>(state.range(0)));
  BondedSpecimen s = study_sized_block();
  ForceModel model;
  const auto law = static_cast<BendingVariant>(state.range(1));
  model.beams = study_beam(law);
  ForceField field(model, s.particles, s.beams, 0.05e-3);
  for (auto _ : state) {
    field.update_neighbors(s.particles);
    field.compute(s.particles, s.beams, 0.0, nullptr);
  }
  state.SetLabel(bending_variant_name(law));
  state.counters["threads"] = static_cast<double>(state.range(0));
  state.counters["ns_per_beam"] = benchmark::Counter(
      static_cast<double>(s.beams.size()), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_BeamForces)
    ->ArgsProduct({{1, 2},
                   {static_cast<int>(BendingVariant::euler_bernoulli), static_cast<int>(BendingVariant::printed),
                    static_cast<int>(BendingVariant::study_literal)}})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

/// Hertz contacts alone on the same block compressed by 2 %: every nearest-neighbour pair of an
/// unbonded packing overlaps (12 contacts per sphere).
void BM_ContactForces(benchmark::State& state) {
  omp_set_num_threads(static_cast<int>(state.range(0)));
  BondedSpecimen s = study_sized_block(0.0);
  for (auto& x : s.particles.position_m) x *= 0.98;
  ForceModel model;
  model.contacts = study_contact();
  ForceField field(model, s.particles, BeamStore{}, 0.05e-3);
  field.update_neighbors(s.particles);
  field.compute(s.particles, s.beams, 0.0, nullptr);
  const double contacts = static_cast<double>(field.contact_count());
  for (auto _ : state) {
    field.update_neighbors(s.particles);
    field.compute(s.particles, s.beams, 0.0, nullptr);
  }
  state.counters["threads"] = static_cast<double>(state.range(0));
  state.counters["contacts"] = contacts;
  state.counters["ns_per_contact"] = benchmark::Counter(
      contacts, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_ContactForces)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

/// The late stage of an impact, whose bounding box is mostly empty: the block's spheres spread
/// over a thin slab 12 times wider than the block and 2 times higher, clumped as fragments are
/// (each 3 x 3 x 3-cell chunk of the block displaced as one). Returns each sphere's chunk.
std::vector<int> spread_as_fragments(ParticleStore& p) {
  Rng rng(11);
  const double chunk = 3.0 * std::sqrt(2.0) * kDiameter;
  const double block = 18.0 * std::sqrt(2.0) * kDiameter;
  std::map<std::array<long, 3>, std::pair<int, Vec3>> offset;
  std::vector<int> chunk_of(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    Vec3& x = p.position_m[i];
    const std::array<long, 3> key{std::lround(x.x() / chunk), std::lround(x.y() / chunk), std::lround(x.z() / chunk)};
    auto [it, fresh] = offset.try_emplace(key, static_cast<int>(offset.size()), Vec3::Zero());
    if (fresh) it->second.second = block * Vec3(12.0 * rng.uniform(), 12.0 * rng.uniform(), 2.0 * rng.uniform());
    x += it->second.second;
    chunk_of[i] = it->second.first;
  }
  return chunk_of;
}

/// Neighbour-list build on the block as it is (dense) and spread as fragments (late impact).
void BM_NeighborBuild(benchmark::State& state) {
  BondedSpecimen s = study_sized_block();
  if (state.range(0) == 1) spread_as_fragments(s.particles);
  NeighborList list(0.1 * kDiameter);
  for (auto _ : state) list.build(s.particles);
  state.SetLabel(state.range(0) == 1 ? "spread" : "dense");
  state.counters["entries_per_sphere"] =
      static_cast<double>(list.total_entries()) / static_cast<double>(s.particles.size());
}
BENCHMARK(BM_NeighborBuild)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

/// ms per step in each phase (PhaseTimes), over every step the simulation ran.
void add_phase_counters(benchmark::State& state, const Simulation& sim) {
  const PhaseTimes t = sim.phase_times();
  const double steps = static_cast<double>(sim.step_index());
  state.counters["neighbors_ms"] = 1e3 * t.neighbors_s / steps;
  state.counters["beams_ms"] = 1e3 * t.beams_s / steps;
  state.counters["contacts_ms"] = 1e3 * t.contacts_s / steps;
  state.counters["integration_ms"] = 1e3 * t.integration_s / steps;
}

/// The impact benchmarks' scene: thresholds from (P6) (k = 3), the spheres at -speed_m_s along z
/// (0: as they are), the study's beam and contact laws, the plate just below, dt = 1e-8 s.
Simulation falling_on_plate(BondedSpecimen s, IntegratorKind integrator, double speed_m_s = 100.0) {
  draw_thresholds(s.beams, {0.02, 3.0}, {3.0 * 3.14159265358979 / 180.0, 3.0}, 1);
  double z_min = 1e9;
  for (const auto& x : s.particles.position_m) z_min = std::min(z_min, x.z());
  if (speed_m_s != 0.0)
    for (auto& v : s.particles.velocity_m_s) v = Vec3(0, 0, -speed_m_s);
  ForceModel model;
  model.beams = study_beam();
  model.contacts = study_contact();
  model.plate = Plate{z_min - 0.5 * kDiameter, HertzContactLaw{effective_modulus(3e9, 0.2, 70e9, 0.2), 0.25, 0, 0}};
  SimulationConfig cfg;
  cfg.integrator = integrator;
  cfg.dt_s = 1e-8;
  return Simulation(std::move(s.particles), std::move(s.beams), model, cfg);
}

/// A whole impact step: beams with breaking, contacts (bonded pairs excluded), plate. Every run
/// times the same steps (the block's first kImpactSteps steps against the plate at 100 m/s: 5 µs, 0.5 mm
/// of travel), so that a faster build does not time a later, contact-richer part of the impact.
constexpr int kImpactSteps = 500;
void BM_ImpactStep(benchmark::State& state) {
  const auto integrator = static_cast<IntegratorKind>(state.range(0));
  omp_set_num_threads(static_cast<int>(state.range(1)));
  Simulation sim = falling_on_plate(study_sized_block(), integrator);
  sim.step();
  for (auto _ : state) sim.step();
  state.SetLabel(std::string(to_string(integrator)));
  state.counters["threads"] = static_cast<double>(state.range(1));
  state.counters["spheres"] = static_cast<double>(sim.particles().size());
  state.counters["beams"] = static_cast<double>(sim.beams().size());
  state.counters["Mbeam_steps_per_s"] = benchmark::Counter(
      static_cast<double>(sim.beams().size()) * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
  add_phase_counters(state, sim);
}
BENCHMARK(BM_ImpactStep)
    ->ArgsProduct({{static_cast<int>(IntegratorKind::velocity_verlet), static_cast<int>(IntegratorKind::gear_pc6)}, {1, 2}})
    ->Unit(benchmark::kMillisecond)->UseRealTime()
    ->Iterations(kImpactSteps);

/// What each scene's skips save (docs/speed-accuracy.md "What each scene computes"): one force evaluation
/// (ForceField::compute, no integration) of the same state, the block 300 steps into the early
/// impact (beams loaded, contacts and plate active), with the impact's model (0) and with one
/// interaction left out or added: 1 breaking off (the tradeoff's elastic scene), 2 no plate (the
/// tensile test), 3 Hertz between bonded pairs too (particles.contacts.hertz_between_bonded),
/// 4 no contacts (beams only), 5 no beams (the packing: contacts and plate only).
void BM_ForcePhaseSkips(benchmark::State& state) {
  omp_set_num_threads(static_cast<int>(state.range(1)));
  Simulation sim = falling_on_plate(study_sized_block(), IntegratorKind::velocity_verlet);
  for (int k = 0; k < 300; ++k) sim.step();
  ParticleStore p = sim.particles();
  BeamStore b = sim.beams();
  // GCC 12 warns that the copied optional<CentralField> may be uninitialised (GCC bug 80635:
  // a false positive on copies of a disengaged std::optional); its members all have initialisers.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
  ForceModel model = sim.forces().model();
#pragma GCC diagnostic pop
  static const char* const kLabels[] = {"impact", "breaking off", "no plate", "bonded-pair Hertz on",
                                        "no contacts", "no beams"};
  switch (state.range(0)) {
    case 1: model.breaking = false; break;
    case 2: model.plate.reset(); break;
    case 3: model.contacts_between_bonded = true; break;
    case 4: model.contacts.reset(); break;
    case 5: model.beams.reset(); break;
    default: break;
  }
  ForceField field(model, p, model.beams ? b : BeamStore{}, 0.05e-3);
  BeamStore none;
  BeamStore& beams = model.beams ? b : none;
  field.update_neighbors(p);
  field.compute(p, beams, 0.0, nullptr);  // beams that (P5) breaks in this state break once, here
  for (auto _ : state) {
    field.update_neighbors(p);
    field.compute(p, beams, 0.0, nullptr);
  }
  state.SetLabel(kLabels[state.range(0)]);
  state.counters["threads"] = static_cast<double>(state.range(1));
  state.counters["contacts"] = static_cast<double>(field.contact_count());
}
BENCHMARK(BM_ForcePhaseSkips)
    ->ArgsProduct({{0, 1, 2, 3, 4, 5}, {1, 2}})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

/// Puts sphere perm[k] in slot k, remaps the beams' ends and sorts the beams by their ends (as
/// the bond stage stores them).
void reorder_specimen(BondedSpecimen& s, const std::vector<std::size_t>& perm) {
  std::vector<std::int32_t> new_slot(perm.size());
  for (std::size_t k = 0; k < perm.size(); ++k) new_slot[perm[k]] = static_cast<std::int32_t>(k);
  s.particles.reorder(perm);
  for (std::size_t k = 0; k < s.beams.size(); ++k) {
    std::int32_t i = new_slot[s.beams.end_i[k]], j = new_slot[s.beams.end_j[k]];
    if (i > j) {  // the beam's ends swap: so do its rest frames
      std::swap(i, j);
      std::swap(s.beams.rest_frame_i[k], s.beams.rest_frame_j[k]);
    }
    s.beams.end_i[k] = i;
    s.beams.end_j[k] = j;
  }
  std::vector<std::size_t> order(s.beams.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return std::pair(s.beams.end_i[a], s.beams.end_j[a]) < std::pair(s.beams.end_i[b], s.beams.end_j[b]);
  });
  s.beams.select(order);
}

/// The early-impact step of BM_ImpactStep (Verlet) with the block's spheres stored in lattice
/// order (0), shuffled at random (1: a packing's store after the gas, as the specimens were until
/// the packing sorted them), or shuffled and then sorted in space by spatial_order (2).
void BM_ImpactStepStoreOrder(benchmark::State& state) {
  omp_set_num_threads(static_cast<int>(state.range(1)));
  BondedSpecimen s = study_sized_block();
  if (state.range(0) >= 1) {
    std::vector<std::size_t> perm(s.particles.size());
    for (std::size_t k = 0; k < perm.size(); ++k) perm[k] = k;
    std::mt19937_64 rng(5);
    std::shuffle(perm.begin(), perm.end(), rng);
    reorder_specimen(s, perm);
  }
  if (state.range(0) == 2) reorder_specimen(s, spatial_order(s.particles, kDiameter));
  Simulation sim = falling_on_plate(std::move(s), IntegratorKind::velocity_verlet);
  sim.step();
  for (auto _ : state) sim.step();
  state.SetLabel(state.range(0) == 0 ? "lattice order" : state.range(0) == 1 ? "shuffled" : "shuffled, then Z-sorted");
  state.counters["threads"] = static_cast<double>(state.range(1));
  add_phase_counters(state, sim);
}
BENCHMARK(BM_ImpactStepStoreOrder)
    ->ArgsProduct({{0, 1, 2}, {1, 2}})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(kImpactSteps);

/// The late-impact window: the block's chunks spread as fragments (spread_as_fragments), the beams
/// between chunks broken, each fragment flying off at up to 400 m/s (the paper impact's fastest,
/// 395 m/s) in a random direction, above the plate. The same kImpactSteps steps in every run: the
/// fragments move up to 2 mm, so the neighbour list is rebuilt as in the late impact.
void BM_LateImpactStep(benchmark::State& state) {
  omp_set_num_threads(static_cast<int>(state.range(0)));
  BondedSpecimen s = study_sized_block();
  const std::vector<int> chunk_of = spread_as_fragments(s.particles);
  for (std::size_t k = 0; k < s.beams.size(); ++k)
    if (chunk_of[s.beams.end_i[k]] != chunk_of[s.beams.end_j[k]]) s.beams.intact[k] = 0;
  Rng rng(13);
  std::vector<Vec3> chunk_velocity(*std::max_element(chunk_of.begin(), chunk_of.end()) + 1);
  for (Vec3& v : chunk_velocity) {
    const double cz = 2.0 * rng.uniform() - 1.0, az = 2.0 * 3.14159265358979 * rng.uniform();
    const double sz = std::sqrt(1.0 - cz * cz);
    v = 400.0 * rng.uniform() * Vec3(sz * std::cos(az), sz * std::sin(az), cz);
  }
  for (std::size_t i = 0; i < s.particles.size(); ++i) s.particles.velocity_m_s[i] = chunk_velocity[chunk_of[i]];
  Simulation sim = falling_on_plate(std::move(s), IntegratorKind::velocity_verlet, /*speed_m_s=*/0.0);
  sim.step();
  for (auto _ : state) sim.step();
  state.SetLabel("late");
  state.counters["threads"] = static_cast<double>(state.range(0));
  add_phase_counters(state, sim);
}
BENCHMARK(BM_LateImpactStep)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(kImpactSteps);
}  // namespace

BENCHMARK_MAIN();
