// calibrate: tensile test on the bar (SPEC §4) and the calibration loop of the beam parameters
// against E and strength (SPEC §3), then the quasi-static check at further rates. Writes the
// calibration artifact.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "fragsim/scenes/tensile/tensile.hpp"
#include "fragsim/engine/timestep.hpp"
#include "fragsim/stagelib/calibration_artifact.hpp"
#include "fragsim/stagelib/material.hpp"
#include "fragsim/stagelib/specimen_artifacts.hpp"
#include "fragsim/stagelib/stage_main.hpp"
#include "fragsim/stagelib/tensile_settings.hpp"

using namespace fragsim;


int main(int argc, char** argv) {
  return stagelib::run_stage(
      "calibrate", argc, argv,
      [&](CLI::App& app, stagelib::StageArgs& args) {
        app.add_option("--in", args.inputs, "bar specimen artifact from bond")->required()->expected(1);
      },
      [&](const stagelib::StageArgs& args, stagelib::CostNotes& /*cost*/) {
        const io::ParamSet set = stagelib::load_stage_params(args);
        io::ParamReader r(set, stagelib::CalibrateStageConfig::scope());
        const stagelib::CalibrateStageConfig config = stagelib::read_calibrate_config(r);
        const stagelib::Material& m = config.material;
        scenes::CalibrationConfig cfg = config.calibration;  // the test's cross section from the bar, below
        scenes::TensileConfig& t = cfg.test;

        const io::ArtifactReader in = stagelib::open_tensile_bar(args.inputs.at(0), m, r);
        const BondedSpecimen bar = stagelib::read_specimen(in);
        in.verify_content_hash();  // before using it; hashed once, recorded below
        stagelib::check_tensile_bar(bar, m, t, r, in.path().string());
        stagelib::CalibrationRecord rec;
        rec.bar_size_x_m = in.double_attribute("/", "shape_x_m");
        rec.bar_size_y_m = in.double_attribute("/", "shape_y_m");
        rec.bar_size_z_m = in.double_attribute("/", "shape_z_m");
        rec.bulk_density_kg_m3 = in.double_attribute("/", "bulk_density_kg_m3");
        rec.n_particles = bar.particles.size();
        rec.n_beams = bar.beams.size();
        t.cross_section_m2 = rec.bar_size_x_m * rec.bar_size_y_m;  // W x D (tensile axis z)

        const scenes::MicroParams start{m.beam, m.strain_threshold.scale, m.rotation_threshold_rad.scale,
                                        m.strain_threshold.shape};
        std::fprintf(stderr, "calibrate: bar %zu particles, %zu beams, A = %.4g m^2, rates", rec.n_particles,
                     rec.n_beams, t.cross_section_m2);
        for (double rate : cfg.strain_rates_1_s) std::fprintf(stderr, " %g", rate);
        std::fprintf(stderr, " 1/s\n");
        int count = 0;
        const auto t0 = std::chrono::steady_clock::now();
        const scenes::CalibrationResult res = [&] {
          try {
            return scenes::calibrate(
            bar, start, m.sphere_contact(), cfg, stagelib::progress_printer("calibrate"),
            [&](const scenes::CalibrationIteration& it) {
              const auto& x = it.result;
              std::fprintf(stderr,
                           "calibrate: iteration %d: E_b %.4g GPa, d %.4g mm, eps0 %.5g, theta0 %.5g deg -> E %.4g +- %.2g GPa, "
                           "nu %.3f +- %.3f, strength %.4g MPa, failure strain %.5f (%lld steps, dt %.3g s, %.1f s)%s\n",
                           ++count, it.micro.beam.youngs_modulus_Pa * 1e-9, it.micro.beam.section.diameter_m * 1e3,
                           it.micro.strain_threshold_scale,
                           it.micro.rotation_threshold_scale_rad * 180.0 / std::numbers::pi, x.youngs_modulus_Pa * 1e-9,
                           x.youngs_modulus_se_Pa * 1e-9, x.poisson_ratio, x.poisson_ratio_se, x.strength_Pa * 1e-6,
                           x.failure_strain, static_cast<long long>(it.steps), it.dt_s, it.wall_s,
                           it.within_targets ? " within targets" : "");
            });
          } catch (const scenes::TensileTooLong& e) {
            stagelib::refuse_too_long(e, r, t);
          } catch (const UnstableTimeStep& e) {
            stagelib::refuse_unstable_step(e, r, m, "calibrate.test.dt_fraction");
          }
        }();
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        for (const auto& run : res.rates)
          std::fprintf(stderr, "calibrate: rate %g 1/s: E %.4g GPa, nu %.3f, strength %.4g MPa, failure strain %.5f (%.1f s)\n",
                       run.strain_rate_1_s, run.result.youngs_modulus_Pa * 1e-9, run.result.poisson_ratio,
                       run.result.strength_Pa * 1e-6, run.result.failure_strain, run.wall_s);
        std::fprintf(stderr,
                     "calibrate: converged in %zu iterations; rate check: E %+.2f %%, strength %+.2f %% (%s); "
                     "wall time %.1f s\n",
                     res.iterations.size(), 100.0 * res.rate_rel_change_youngs_modulus,
                     100.0 * res.rate_rel_change_strength, res.quasi_static ? "quasi-static" : "NOT within tolerance",
                     wall);
        stagelib::write_calibration(args.output, res, cfg, rec, stagelib::make_provenance("calibrate", r, {in.as_input()}, {}));
      });
}
