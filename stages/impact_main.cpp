// impact: one realization of the sphere hitting the plate at v_i (SPEC §4, §5.2). Checkpoints
// every few steps; rerunning resumes from the newest valid checkpoint; SIGINT/SIGTERM write one
// and exit non-zero.
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "fragsim/engine/timestep.hpp"
#include "fragsim/scenes/impact/hertz_reference.hpp"
#include "fragsim/scenes/impact/impact.hpp"
#include "fragsim/stagelib/calibration_artifact.hpp"
#include "fragsim/stagelib/impact_artifacts.hpp"
#include "fragsim/stagelib/impact_config.hpp"
#include "fragsim/stagelib/material.hpp"
#include "fragsim/stagelib/specimen_artifacts.hpp"
#include "fragsim/stagelib/stage_main.hpp"
#include "fragsim/util/number_text.hpp"
#include "fragsim/util/progress.hpp"

using namespace fragsim;
using io::Range;

namespace {
volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void on_stop_signal(int sig) { g_stop_signal = sig; }

constexpr double kMinSeriesRows = 10;
constexpr std::int64_t kWallProbeSteps = 100;  ///< steps timed for the wall-time estimate

/// Provenance fields a checkpoint must share with the run that wants to resume from it.
std::string resume_key(const io::Provenance& p) {
  std::string key = p.params_toml + "\ncode " + p.code_version;
  for (const auto& in : p.inputs) key += "\ninput " + in.content_hash;
  return key;
}
}  // namespace

int main(int argc, char** argv) {
  double speed = 0.0;
  std::int64_t realization = 0;
  std::optional<double> weibull_shape;  // absent: the calibrated material's
  std::filesystem::path specimen_path, calibration_path;
  return stagelib::run_stage(
      "impact", argc, argv,
      [&](CLI::App& app, stagelib::StageArgs&) {
        app.add_option("--specimen", specimen_path, "sphere specimen artifact (bond)")->required();
        app.add_option("--calibration", calibration_path, "calibrated material artifact (calibrate)")->required();
        app.add_option("--speed", speed, "impact speed v_i in m/s (> 0)")->required();
        app.add_option("--realization", realization, "realization index (orientation and thresholds)")
            ->required()->check(CLI::NonNegativeNumber);
        app.add_option("--weibull-shape", weibull_shape,
                       "Weibull shape k of both thresholds (P6), replacing the calibrated one "
                       "(same scales): the study's disorder comparison, k = 3 and 10");
      },
      [&](const stagelib::StageArgs& args, stagelib::CostNotes& cost) {
        if (!std::isfinite(speed) || !(speed > 0.0))
          throw io::ParamError("--speed: expected an impact speed v_i > 0 m/s, got " + std::to_string(speed));
        const io::ParamSet set = stagelib::load_stage_params(args);
        io::ParamReader r(set, stagelib::ImpactStageConfig::scope());
        const stagelib::ImpactStageConfig cfg = stagelib::read_impact_config(r);
        const stagelib::Material& m = cfg.material;
        scenes::ImpactConfig c = cfg.scene;
        c.speed_m_s = speed;
        c.realization_seed = scenes::stream_seed(cfg.base_seed, static_cast<std::uint64_t>(realization));
        if (realization >= cfg.snapshot_realizations) c.snapshot_interval_steps = 0;
        const char* dt_key = cfg.dt_key();
        // A run without end is refused before it starts (dt_fraction: once the step is resolved).
        const auto refuse_endless = [&](double dt_s) {
          if (const double steps = std::ceil(c.max_time_s / dt_s); !(steps <= kMaxRunSteps))
            r.refuse(dt_key, "the run to impact.scene.max_time_s = " + number_text(c.max_time_s) + " s would take " +
                                 number_text(steps) + " steps of " + number_text(dt_s) + " s, more than the " +
                                 number_text(kMaxRunSteps) + " any scene of the study needs");
        };
        if (c.dt_fraction == 0.0) refuse_endless(c.dt_s);

        const io::ArtifactReader spec_in(specimen_path, stagelib::kSpecimenSchema, stagelib::kSpecimenVersion);
        const io::ArtifactReader cal_in(calibration_path, stagelib::kCalibrationSchema, stagelib::kCalibrationVersion);
        if (const std::string shape = spec_in.string_attribute("/", "shape"); shape != "sphere")
          throw io::ArtifactError(spec_in.path().string() + ": attribute 'shape' of '/' is '" + shape +
                                  "': the impact needs the sphere specimen (specimen_sphere.h5)");
        stagelib::CalibratedMaterial cal = stagelib::read_calibrated_material(cal_in);
        cal_in.verify_content_hash();  // before using it; hashed once, recorded below
        if (weibull_shape) {
          if (!std::isfinite(*weibull_shape) || !(*weibull_shape >= stagelib::kMinWeibullShape))
            throw io::ParamError("--weibull-shape: expected a Weibull shape k >= " + number_text(stagelib::kMinWeibullShape) +
                                 " (smaller k draws thresholds spanning hundreds of decades, then infinite ones), got " +
                                 number_text(*weibull_shape));
          cal.strain_threshold.shape = *weibull_shape;
          cal.rotation_threshold_rad.shape = *weibull_shape;
        }
        scenes::ImpactMaterial mat{cal.beam, cal.strain_threshold, cal.rotation_threshold_rad,
                                   m.sphere_contact(), m.plate_contact(), cal.macroscopic.youngs_modulus_Pa,
                                   cal.macroscopic.poisson_ratio, m.plate_modulus_Pa, m.plate_poisson_ratio,
                                   m.contacts_between_bonded};
        c.specimen_diameter_m = spec_in.double_attribute("/", "shape_x_m");  // the carving diameter D
        BondedSpecimen specimen = stagelib::read_specimen(spec_in);
        spec_in.verify_content_hash();
        stagelib::check_specimen_matches(specimen.particles, m, r, spec_in.path().string());
        {  // Hertz (P1) on the plate must hold for a free sphere hitting it at v_i: overlap < radius.
          const scenes::PlateCollisionBound hardest =
              scenes::plate_collision_bound(specimen.particles, m.plate_contact(), speed);
          const std::string why = "a sphere hitting the plate at " + number_text(speed) + " m/s would overlap it by " +
                                  number_text(hardest.overlap_m) + " m, more than its radius " +
                                  number_text(hardest.radius_m) +
                                  " m: Hertz contact cannot hold (these moduli resolve impacts up to " +
                                  number_text(hardest.max_speed_m_s) + " m/s)";
          if (!(hardest.overlap_m < hardest.radius_m)) {
            if (hardest.max_speed_m_s >= 1.0) throw io::ParamError("--speed: " + why);  // the speed, not the moduli
            r.refuse(m.plate_modulus_Pa < m.particle_hertz_modulus_Pa ? "particles.plate.youngs_modulus_Pa"
                                                                      : "particles.spheres.hertz_modulus_Pa",
                     why);
          }
        }
        // Hertz contact time of the calibrated sphere on the plate at v_i: the quiet time's unit, and
        // the shortest run that does not end while the sphere still presses on the plate.
        const scenes::HertzSphereOnPlate hertz_sphere = [&] {
          double mass = 0.0;
          for (double mi : specimen.particles.mass_kg) mass += mi;
          return scenes::HertzSphereOnPlate{
              mass, 0.5 * c.specimen_diameter_m,
              effective_modulus(cal.macroscopic.youngs_modulus_Pa, cal.macroscopic.poisson_ratio, m.plate_modulus_Pa,
                                m.plate_poisson_ratio),
              speed};
        }();
        const double hertz_contact_s = scenes::hertz_contact_time_closed_form_s(hertz_sphere);
        if (!(c.initial_gap_m / speed + hertz_contact_s < c.max_time_s))
          r.refuse("impact.scene.max_time_s",
                   "a sphere at --speed " + number_text(speed) + " m/s reaches the plate after " + number_text(c.initial_gap_m / speed) +
                       " s and stays on it for " + number_text(hertz_contact_s) +
                       " s (Hertz contact time of the calibrated sphere), longer than the run: it would end "
                       "mid-contact");
        if (cfg.quiet_contact_times > 0.0) {
          c.quiet_time_s = cfg.quiet_contact_times * hertz_contact_s;
          std::fprintf(stderr, "impact: quiet time %g Hertz contact times = %.3g us\n", cfg.quiet_contact_times,
                       c.quiet_time_s * 1e6);
        }
        scenes::ImpactRun run = [&] {
          try {
            return scenes::ImpactRun(std::move(specimen), mat, c);
          } catch (const UnstableTimeStep& e) {
            stagelib::refuse_unstable_step(e, r, m, dt_key);
          }
        }();
        refuse_endless(run.config().dt_s);
        // A series that cannot hold the pulse and the energy balance.
        if (const double rows = c.max_time_s / (run.config().dt_s * static_cast<double>(c.series_interval_steps));
            rows < kMinSeriesRows)
          r.refuse("impact.recording.series_interval_steps",
                   "it records the series every " + number_text(c.series_interval_steps * run.config().dt_s) + " s, " + number_text(rows) +
                       " rows up to impact.scene.max_time_s; the energy balance and the plate force need at least " +
                       number_text(kMinSeriesRows));

        io::Provenance prov = stagelib::make_provenance(
            "impact", r, {spec_in.as_input(), cal_in.as_input()},
            {{"realization", c.realization_seed}, {"base", cfg.base_seed}});
        // The command line's inputs are parameters too: recorded (and hashed) with the rest.
        char cli[200];
        std::snprintf(cli, sizeof cli, "cli.realization = %lld\ncli.speed_m_s = %.17g\ncli.weibull_shape = %.17g\n",
                      static_cast<long long>(realization), speed, cal.strain_threshold.shape);
        prov.params_toml += cli;
        const std::filesystem::path ckpt = args.output.string() + ".ckpt";
        // A checkpoint whose content hash does not match (changed or damaged after it was written)
        // is discarded and the run starts from step 0, with a message: it is a cache of this run,
        // not an input, so the result from step 0 is the same, bit for bit, and a long design
        // under make goes on instead of stopping at one damaged file.
        std::optional<io::ArtifactReader> ck;
        if (std::filesystem::exists(ckpt)) {
          try {
            ck.emplace(ckpt, stagelib::kImpactCheckpointSchema, stagelib::kImpactCheckpointVersion);
            ck->verify_content_hash();
          } catch (const io::ArtifactError& e) {
            ck.reset();
            std::fprintf(stderr, "impact: discarding the damaged checkpoint (%s); starting from step 0\n", e.what());
            std::filesystem::remove(ckpt);
          }
        }
        if (ck) {
          if (resume_key(ck->provenance()) != resume_key(prov))
            throw std::runtime_error("checkpoint " + ckpt.string() +
                                     " was written with other parameters, inputs or code (" +
                                     ck->provenance().code_version + "); delete it to start this run afresh");
          run.restore(stagelib::read_impact_checkpoint(*ck, run.simulation().particles(), run.simulation().beams().size()));
          ck.reset();
          cost.resumed_from_step = run.simulation().step_index();
          std::fprintf(stderr, "impact: resumed from %s at step %lld (t = %.4g s)\n", ckpt.string().c_str(),
                       static_cast<long long>(run.simulation().step_index()), run.simulation().time_s());
        }
        std::signal(SIGINT, on_stop_signal);
        std::signal(SIGTERM, on_stop_signal);
        std::fprintf(stderr, "impact: v = %g m/s, realization %lld, %zu spheres, %zu beams, %s, dt = %g s (critical %g s)\n",
                     speed, static_cast<long long>(realization), run.simulation().particles().size(),
                     run.simulation().beams().size(), std::string(to_string(c.integrator)).c_str(), run.config().dt_s,
                     run.simulation().time_step().dt_critical_s);
        Progress progress("impact v" + std::to_string(static_cast<int>(speed)) + " r" + std::to_string(realization),
                          run.max_steps());
        double checkpoints_s = 0.0;
        // The wall-time limit: the first kWallProbeSteps steps (of this run or of its resumption)
        // time the rest, up to the step cap; a run that would exceed the limit stops at once.
        const std::int64_t probe_from = run.simulation().step_index();
        const auto probe_start = std::chrono::steady_clock::now();
        while (!run.finished()) {
          run.step();
          const std::int64_t k = run.simulation().step_index();
          if (k - probe_from == kWallProbeSteps) {
            const double probe_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - probe_start).count();
            const double estimate_s = probe_s / kWallProbeSteps * static_cast<double>(run.max_steps() - probe_from);
            if (!(estimate_s <= cfg.max_wall_time_s)) {
              std::filesystem::remove(ckpt);
              r.refuse("impact.scene.max_wall_time_s",
                       "the run to impact.scene.max_time_s would take about " + number_text(estimate_s) + " s of wall time (" +
                           number_text(run.max_steps() - probe_from) + " steps at " + number_text(probe_s / kWallProbeSteps) +
                           " s a step, timed over the first " + number_text(kWallProbeSteps) + "), more than the limit " +
                           number_text(cfg.max_wall_time_s) + " s; stopped at once, no artifact written");
            }
          }
          if (k % cfg.checkpoint_interval_steps == 0) {
            PhaseClock clock;
            stagelib::write_impact_checkpoint(ckpt, run.capture(), prov);
            checkpoints_s += clock.lap();
          }
          if (g_stop_signal) {
            stagelib::write_impact_checkpoint(ckpt, run.capture(), prov);
            std::fprintf(stderr, "impact: signal %d: wrote checkpoint %s at step %lld; rerun to resume\n",
                         static_cast<int>(g_stop_signal), ckpt.string().c_str(), static_cast<long long>(k));
            std::exit(128 + g_stop_signal);
          }
          if (k % 200 == 0) {
            char extra[96];
            std::snprintf(extra, sizeof extra, "t = %.1f us, broken %zu", run.simulation().time_s() * 1e6,
                          run.simulation().break_events().size());
            progress.update(k, extra);
          }
        }
        PhaseTimes phases = run.phase_times();
        phases.checkpoints_s = checkpoints_s;
        cost.phase_times = phases;
        const scenes::ImpactSummary sum = run.summarize();
        std::vector<double> since_contact;
        for (double t : run.series().time_s) since_contact.push_back(t - sum.first_contact_time_s);
        const scenes::HertzReference hertz = scenes::integrate_hertz_reference(hertz_sphere, since_contact);
        std::fprintf(stderr,
                     "impact: %s after %lld steps (t = %.1f us): %zu of %zu beams broken; contact time %.3g us "
                     "(Hertz %.3g us); wave speed %.0f +- %.0f m/s (%zu spheres); energy balance %.2e\n",
                     sum.end_reason.c_str(), static_cast<long long>(sum.steps), sum.end_time_s * 1e6, sum.broken,
                     sum.beams, sum.contact_time_s * 1e6, hertz.contact_time_s * 1e6, sum.wave_speed_m_s,
                     sum.wave_speed_stderr_m_s, sum.wave_points, sum.energy_balance_max_rel_error);
        if (!(sum.energy_balance_max_rel_error <= cfg.max_energy_balance_error)) {
          std::filesystem::remove(ckpt);  // the run is void: resuming it would only end here again
          r.refuse("impact.scene.max_energy_balance_error",
                   "the run's energy balance is off by " + number_text(sum.energy_balance_max_rel_error) +
                       " of E(0), more than the limit " + number_text(cfg.max_energy_balance_error) +
                       ": its result is void (a time step too close to the critical one, or damping the step "
                       "cannot resolve); no artifact written");
        }
        stagelib::write_impact(args.output, run, sum, hertz, prov);
        std::filesystem::remove(ckpt);
      });
}
