// survey: the tensile test on the bar with the study's own micro parameters, uncalibrated, for one
// model variant (beam law, (P5) strain term, Hertz between bonded spheres) at every rate of
// [calibrate.survey] (which model gives the study's Table 1). Writes the survey artifact.
#include <cmath>
#include <cstdio>

#include "fragsim/scenes/tensile/tensile.hpp"
#include "fragsim/engine/timestep.hpp"
#include "fragsim/stagelib/material.hpp"
#include "fragsim/stagelib/specimen_artifacts.hpp"
#include "fragsim/stagelib/stage_main.hpp"
#include "fragsim/stagelib/survey_artifact.hpp"
#include "fragsim/stagelib/tensile_settings.hpp"

using namespace fragsim;

int main(int argc, char** argv) {
  std::string variant, strain_term;
  int between_bonded = -1;
  return stagelib::run_stage(
      "survey", argc, argv,
      [&](CLI::App& app, stagelib::StageArgs& args) {
        app.add_option("--in", args.inputs, "bar specimen artifact from bond")->required()->expected(1);
        app.add_option("--bending-variant", variant,
                       "beam law: euler_bernoulli, printed, study_literal (default: params' beams.elastic.bending_variant)");
        app.add_option("--strain-term", strain_term,
                       "(P5) first term: squared or stretching (default: params' beams.thresholds.strain_term)");
        app.add_option("--hertz-between-bonded", between_bonded,
                       "1: Hertz (P1) between bonded spheres too (default: params' particles.contacts.hertz_between_bonded)")
            ->check(CLI::Range(0, 1));
      },
      [&](const stagelib::StageArgs& args, stagelib::CostNotes& /*cost*/) {
        // The command line picks the variant: it overrides the three keys and is recorded with them
        // (a flag left out keeps the parameter files' value: the default model, as the tradeoff runs it).
        io::ParamSet set = stagelib::load_stage_params(args);
        if (!variant.empty())
          set.override_value("beams.elastic.bending_variant", "\"" + variant + "\"", "--bending-variant");
        if (!strain_term.empty())
          set.override_value("beams.thresholds.strain_term", "\"" + strain_term + "\"", "--strain-term");
        if (between_bonded >= 0)
          set.override_value("particles.contacts.hertz_between_bonded", between_bonded == 1 ? "true" : "false",
                             "--hertz-between-bonded");
        io::ParamReader r(set, stagelib::SurveyStageConfig::scope());
        const stagelib::SurveyStageConfig config = stagelib::read_survey_config(r);
        const stagelib::Material& m = config.material;
        const stagelib::TensileSettings& settings = config.settings;
        const scenes::CalibrationTargets& targets = config.targets;
        const std::vector<double>& rates = config.strain_rates_1_s;

        const io::ArtifactReader in = stagelib::open_tensile_bar(args.inputs.at(0), m, r);
        const BondedSpecimen bar = stagelib::read_specimen(in);
        in.verify_content_hash();  // before using it; hashed once, recorded below
        stagelib::check_tensile_bar(bar, m, settings.test, r, in.path().string());
        scenes::TensileConfig test = settings.test;
        test.cross_section_m2 = in.double_attribute("/", "shape_x_m") * in.double_attribute("/", "shape_y_m");
        test.contacts_between_bonded = m.contacts_between_bonded;
        const scenes::MicroParams micro{m.beam, m.strain_threshold.scale, m.rotation_threshold_rad.scale,
                                        m.strain_threshold.shape};
        std::vector<stagelib::SurveyRun> runs;
        for (double rate : rates) {
          test.strain_rate_1_s = rate;
          std::fprintf(stderr, "survey: %s, %s, bonded Hertz %s: rate %g 1/s, mass scale %g, %zu spheres\n",
                       bending_variant_name(m.beam.variant), m.beam.compression_breaks ? "squared" : "stretching",
                       m.contacts_between_bonded ? "on" : "off", rate, test.mass_scale, bar.particles.size());
          stagelib::SurveyRun run;
          run.strain_rate_1_s = rate;
          try {
            run.curve = scenes::run_tensile(bar, micro.beam, m.sphere_contact(), test, stagelib::progress_printer("survey"));
          } catch (const scenes::TensileTooLong& e) {
            stagelib::refuse_too_long(e, r, test);
          } catch (const UnstableTimeStep& e) {
            stagelib::refuse_unstable_step(e, r, m, "calibrate.test.dt_fraction");
          }
          run.result = scenes::analyse_tensile(run.curve, settings.window);
          const auto& x = run.result;
          std::fprintf(stderr,
                       "survey: rate %g 1/s: E %.4g GPa, nu %.3f, strength %.4g MPa, failure strain %.5f, "
                       "linearity %.3f\n",
                       rate, x.youngs_modulus_Pa * 1e-9, x.poisson_ratio, x.strength_Pa * 1e-6, x.failure_strain,
                       x.linearity());
          runs.push_back(std::move(run));
        }
        stagelib::write_survey(args.output, micro, m.contacts_between_bonded, targets, bar.particles.size(), bar.beams.size(), runs,
                               stagelib::make_provenance("survey", r, {in.as_input()}, {}));
      });
}
