// calibrate: tensile test on the bar (SPEC §4) and the calibration loop of the beam parameters
// against E and strength (SPEC §3), then the quasi-static check at further rates. Writes the
// calibration artifact.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "fragsim/scenes/tensile/tensile.hpp"
#include "fragsim/stagelib/calibration_artifact.hpp"
#include "fragsim/stagelib/material.hpp"
#include "fragsim/stagelib/specimen_artifacts.hpp"
#include "fragsim/stagelib/stage_main.hpp"

using namespace fragsim;
using io::Range;

namespace {
/// A number recorded in an artifact's canonical params_toml ("key = value" lines).
double recorded_number(const io::ArtifactReader& in, const std::string& key) {
  std::istringstream text(in.provenance().params_toml);
  std::string line;
  const std::string prefix = key + " = ";
  while (std::getline(text, line))
    if (line.rfind(prefix, 0) == 0) return std::stod(line.substr(prefix.size()));
  throw io::ArtifactError(in.path().string() + ": provenance records no '" + key + "'");
}

/// The bar's thresholds were drawn (P6) with the scales the loop starts from.
void check_drawn_with(const io::ArtifactReader& in, const std::string& key, double expected) {
  const double recorded = recorded_number(in, key);
  if (std::abs(recorded - expected) > 1e-12 * std::abs(expected))
    throw io::ArtifactError(in.path().string() + ": thresholds drawn with " + key + " = " + std::to_string(recorded) +
                            ", but params give " + std::to_string(expected) + "; rebuild the specimen");
}
}  // namespace

int main(int argc, char** argv) {
  return stagelib::run_stage(
      "calibrate", argc, argv,
      [&](CLI::App& app, stagelib::StageArgs& args) {
        app.add_option("--in", args.inputs, "bar specimen artifact from bond")->required()->expected(1);
      },
      [&](const stagelib::StageArgs& args) {
        const io::ParamSet set = stagelib::load_stage_params(args);
        io::ParamReader r(set, stagelib::stage_param_scope("calibrate"));
        const stagelib::Material m = stagelib::read_material(r);
        scenes::CalibrationConfig cfg;
        scenes::TensileConfig& t = cfg.test;
        cfg.strain_rates_1_s = r.require<std::vector<double>>("calibrate.test.strain_rates_1_s", Range::greater_than(0));
        if (cfg.strain_rates_1_s.size() < 2)
          throw io::ParamError("calibrate.test.strain_rates_1_s: expected at least two rates (the quasi-static check)");
        t.layer_thickness_m = r.require<double>("calibrate.test.layer_thickness_m", Range::greater_than(0));
        t.integrator = r.choice<IntegratorKind>(
            "calibrate.test.integrator", {{"verlet", IntegratorKind::velocity_verlet}, {"gear_pc6", IntegratorKind::gear_pc6}});
        t.dt_fraction = r.require<double>("calibrate.test.dt_fraction", Range::open(0, 1));
        t.mass_scale = r.require<double>("calibrate.test.mass_scale", Range::greater_than(0));
        t.affine_start = r.require<bool>("calibrate.test.affine_start");
        t.stop_fraction = r.require<double>("calibrate.test.stop_fraction", Range::open(0, 1));
        t.max_strain = r.require<double>("calibrate.test.max_strain", Range::greater_than(0));
        t.record_strain = r.require<double>("calibrate.test.record_strain", Range::greater_than(0));
        t.contacts_between_bonded = m.contacts_between_bonded;
        cfg.window.lower_fraction = r.require<double>("calibrate.analysis.window_lower_fraction", Range::open(0, 1));
        cfg.window.upper_fraction = r.require<double>("calibrate.analysis.window_upper_fraction", Range::open(0, 1));
        if (!(cfg.window.upper_fraction > cfg.window.lower_fraction))
          throw io::ParamError("calibrate.analysis: window_upper_fraction must exceed window_lower_fraction");
        cfg.window.min_points = static_cast<std::size_t>(
            r.require<std::int64_t>("calibrate.analysis.min_window_points", Range::at_least(3)));
        auto& g = cfg.targets;
        g.youngs_modulus_Pa = r.require<double>("calibrate.targets.youngs_modulus_Pa", Range::greater_than(0));
        g.youngs_modulus_tol_Pa = r.require<double>("calibrate.targets.youngs_modulus_tol_Pa", Range::greater_than(0));
        g.strength_Pa = r.require<double>("calibrate.targets.strength_Pa", Range::greater_than(0));
        g.strength_tol_Pa = r.require<double>("calibrate.targets.strength_tol_Pa", Range::greater_than(0));
        cfg.max_iterations = static_cast<int>(r.require<std::int64_t>("calibrate.loop.max_iterations", Range::at_least(1)));
        cfg.quasi_static_tolerance = r.require<double>("calibrate.loop.quasi_static_tolerance", Range::greater_than(0));
        r.finish();

        const io::ArtifactReader in(args.inputs.at(0), stagelib::kSpecimenSchema, stagelib::kSpecimenVersion);
        if (in.string_attribute("/", "shape") != "bar")
          throw io::ArtifactError(in.path().string() + ": the tensile test needs the bar specimen, not '" +
                                  in.string_attribute("/", "shape") + "'");
        check_drawn_with(in, "beams.thresholds.strain_scale", m.strain_threshold.scale);
        check_drawn_with(in, "beams.thresholds.rotation_scale_deg", m.rotation_threshold_rad.scale * 180.0 / std::numbers::pi);
        check_drawn_with(in, "beams.thresholds.weibull_shape", m.strain_threshold.shape);
        const BondedSpecimen bar = stagelib::read_specimen(in);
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
        const scenes::CalibrationResult res = scenes::calibrate(
            bar, start, m.sphere_contact(), cfg, stagelib::progress_printer("calibrate"),
            [&](const scenes::CalibrationIteration& it) {
              const auto& x = it.result;
              std::fprintf(stderr,
                           "calibrate: iteration %d: E_b %.4g GPa, eps0 %.5g, theta0 %.5g deg -> E %.4g +- %.2g GPa, "
                           "nu %.3f +- %.3f, strength %.4g MPa, failure strain %.5f (%lld steps, dt %.3g s, %.1f s)%s\n",
                           ++count, it.micro.beam.youngs_modulus_Pa * 1e-9, it.micro.strain_threshold_scale,
                           it.micro.rotation_threshold_scale_rad * 180.0 / std::numbers::pi, x.youngs_modulus_Pa * 1e-9,
                           x.youngs_modulus_se_Pa * 1e-9, x.poisson_ratio, x.poisson_ratio_se, x.strength_Pa * 1e-6,
                           x.failure_strain, static_cast<long long>(it.steps), it.dt_s, it.wall_s,
                           it.within_targets ? " within targets" : "");
            });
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
