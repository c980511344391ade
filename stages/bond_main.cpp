// bond: Delaunay beams, stiffening while the field is lowered, relaxation, rest-state reset,
// carving to the sphere or the bar, thresholds (SPEC §2.3–2.5). Writes the specimen artifact.
#include <algorithm>
#include <cstdio>
#include <sstream>
#include <numbers>

#include "fragsim/engine/weibull.hpp"
#include "fragsim/specimen/bonding.hpp"
#include "fragsim/stagelib/bond_config.hpp"
#include "fragsim/stagelib/specimen_artifacts.hpp"
#include "fragsim/stagelib/stage_main.hpp"

using namespace fragsim;

namespace {
constexpr std::size_t kMinSpecimenSpheres = 8;
constexpr double kSolidFractionRange[2] = {0.4, 0.8};
}  // namespace

int main(int argc, char** argv) {
  std::string shape;
  return stagelib::run_stage(
      "bond", argc, argv,
      [&](CLI::App& app, stagelib::StageArgs& args) {
        app.add_option("--specimen", shape, "specimen to carve: sphere or bar")
            ->required()->check(CLI::IsMember({"sphere", "bar"}));
        app.add_option("--in", args.inputs, "agglomerate artifact from pack")->required()->expected(1);
      },
      [&](const stagelib::StageArgs& args, stagelib::CostNotes& /*cost*/) {
        const io::ParamSet set = stagelib::load_stage_params(args);
        io::ParamReader r(set, stagelib::BondStageConfig::scope(shape));
        const stagelib::BondStageConfig cfg = stagelib::read_bond_config(r, shape);
        const stagelib::Material& m = cfg.material;
        const double max_length_factor = cfg.max_length_factor;
        specimen::StiffeningPhase stiff = cfg.stiffening;  // gains the agglomerate's field below
        const std::int64_t rest_steps = cfg.rest_steps;
        const double rest_dt_fraction = cfg.rest_dt_fraction;
        const Vec3 size = cfg.size_m;
        const std::uint64_t threshold_seed = cfg.threshold_seed;

        const io::ArtifactReader in(args.inputs.at(0), stagelib::kAgglomerateSchema, stagelib::kAgglomerateVersion);
        stagelib::Agglomerate agg = stagelib::read_agglomerate(in);
        in.verify_content_hash();  // before using it; hashed once, recorded below
        if (agg.shape != shape)
          throw io::ArtifactError(in.path().string() + ": attribute 'shape' of '/': packed for the " + agg.shape +
                                  " specimen, but bond was asked for --specimen " + shape);
        // The shape must lie inside the agglomerate, or it keeps every sphere of a rough ball.
        const std::string& shape_key = cfg.size_key;
        {
          const Vec3 c = specimen::centre_of_mass(agg.particles);
          double farthest = 0.0;
          for (const Vec3& x : agg.particles.position_m) farthest = std::max(farthest, (x - c).norm());
          const double reach = shape == "sphere" ? 0.5 * size.x() : 0.5 * size.norm();
          if (reach > farthest) {
            std::ostringstream msg;
            msg << "the " << shape << " reaches " << reach << " m from the centre, beyond the agglomerate's farthest sphere ("
                << farthest << " m): it would keep every sphere of it; pack more spheres (packing." << shape
                << ".count) or carve a smaller " << shape;
            r.refuse(shape_key, msg.str());
          }
        }
        const auto progress = stagelib::progress_printer("bond");
        stiff.initial_field = agg.compaction_field;

        stagelib::SpecimenRecord rec;
        rec.shape = shape;
        rec.shape_size_m = size;
        BeamStore beams = specimen::delaunay_beams(agg.particles, max_length_factor, &rec.delaunay);
        std::fprintf(stderr, "bond: %zu Delaunay edges, %zu dropped by the length rule, %zu beams\n",
                     rec.delaunay.finite_edges, rec.delaunay.dropped_long, beams.size());
        if (beams.size() == 0)
          r.refuse("bonding.delaunay.max_length_factor", "the length rule drops every one of the " +
                                                             std::to_string(rec.delaunay.finite_edges) + " Delaunay edges: no beam");
        rec.stiffening = specimen::stiffen_and_relax(agg.particles, beams, m.sphere_contact(), stiff, progress);

        const Vec3 centre = specimen::centre_of_mass(agg.particles);
        BondedSpecimen s = specimen::carve(agg.particles, beams, [&](const Vec3& x) {
          const Vec3 d = x - centre;
          if (shape == "sphere") return d.norm() <= 0.5 * size.x();
          return std::abs(d.x()) <= 0.5 * size.x() && std::abs(d.y()) <= 0.5 * size.y() &&
                 std::abs(d.z()) <= 0.5 * size.z();
        });
        // The specimen's own frame: centre of mass at the origin.
        const Vec3 com = specimen::centre_of_mass(s.particles);
        for (auto& x : s.particles.position_m) x -= com;
        if (s.particles.size() < kMinSpecimenSpheres || s.beams.size() == 0) {
          std::ostringstream msg;
          msg << "the " << shape << " carves " << s.particles.size() << " spheres and " << s.beams.size()
              << " beams from the agglomerate (at least " << kMinSpecimenSpheres << " spheres and a beam needed; D1 = "
              << m.particle_diameter_large_m << " m)";
          r.refuse(shape_key, msg.str());
        }
        draw_thresholds(s.beams, m.strain_threshold, m.rotation_threshold_rad, threshold_seed);

        const double volume = shape == "sphere" ? std::numbers::pi * std::pow(size.x(), 3) / 6.0
                                                : size.x() * size.y() * size.z();
        rec.figures = specimen::measure(s.particles, s.beams, m.beam, m.sphere_contact(), volume);
        rec.rest = specimen::rest_check(s.particles, s.beams, m.beam, m.sphere_contact(), rest_steps,
                                        rest_dt_fraction, progress);
        const auto& f = rec.figures;
        // After the run: a carved random packing holds 0.55-0.72 of its shape (the boundary
        // spheres count whole); far outside, the shape and the agglomerate do not match.
        if (!(f.solid_fraction >= kSolidFractionRange[0] && f.solid_fraction <= kSolidFractionRange[1])) {
          std::ostringstream msg;
          msg << "the carved " << shape << " has a solid fraction of " << f.solid_fraction << ", outside ["
              << kSolidFractionRange[0] << ", " << kSolidFractionRange[1] << "] (its spheres' volume over the shape's)";
          r.refuse(shape_key, msg.str());
        }
        std::fprintf(stderr,
                     "bond: %s: %zu particles, %zu beams (%.3f per particle), solid fraction %.4f, "
                     "fabric eigenvalues %.4f %.4f %.4f, residual max force %.3g N, "
                     "rest check: max speed %.3g m/s after %lld steps (max displacement %.3g m)\n",
                     shape.c_str(), f.particles, f.beams, f.beams_per_particle, f.solid_fraction,
                     f.fabric_eigenvalues[0], f.fabric_eigenvalues[1], f.fabric_eigenvalues[2], f.max_force_N,
                     rec.rest.max_speed_end_m_s, static_cast<long long>(rec.rest.steps), rec.rest.max_displacement_m);
        stagelib::write_specimen(args.output, s, rec,
                                 stagelib::make_provenance("bond", r, {in.as_input()}, {{"thresholds", threshold_seed}}));
      });
}
