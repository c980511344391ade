// params: the parameters one stage reads, as canonical text — the DAG's parameter stamps.
//
//   fragsim-params --stage STAGE [--specimen sphere|bar] --params FILE... [--scale FILE] -o STAMP
//
// Loads the files as the stage does (base files, then the scale file's overrides), keeps the keys
// under the stage's scope (stagelib::stage_param_scope: the same list the stage's ParamReader
// uses) and writes their canonical text (sorted `key = value` lines, comments and layout gone) to
// STAMP — only when it differs from what STAMP holds, so that make reruns a stage when a value it
// reads changes, not when a file is touched, a comment edited, or another stage's key (the impact
// design's speeds, say) changes. It is not a stage: no artifact, no provenance, no cost record.
//
//   fragsim-params --design --params params/impact.toml [--scale FILE] [--variant FILE] -o DESIGN_MK
//
// Reads the impact design ([design] of impact.toml, with the scale's and the variant's
// impact.design overrides) through the same validated reader as every stage's keys, and writes it
// as make variables: SPEEDS, REALIZATIONS, SHAPES (numbers in shortest round-trip form, so that
// distinct values give distinct targets) and TWO_PART_SPEED (empty, with a note, when the
// two-part fit's speed is not one of the speeds).
//
//   fragsim-params --tradeoff-design --params params/tradeoff.toml [--scale FILE] -o TRADEOFF_MK
//
// The same for the speed-accuracy map's design (params/tradeoff.toml [elastic], [ensemble]): the
// TRADEOFF_* make variables of pipeline/tradeoff.mk.
// Exit status: 0 done (stamp current), 1 bad parameters or unwritable stamp, 2 bad command line.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "fragsim/io/params.hpp"
#include "fragsim/stagelib/stage_main.hpp"

namespace fs = std::filesystem;

namespace {
using fragsim::io::Range;

std::string word(double v) {  // shortest round-trip: 120.0 -> 120, 1234567.8 -> 1234567.8
  char buf[40];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

/// The design as make variables (see the file comment); throws ParamError naming file and key.
std::string design_make_text(const fragsim::io::ParamSet& set) {
  fragsim::io::ParamReader r(set, {"impact.design"});
  const auto speeds = r.require<std::vector<double>>("impact.design.speeds_m_s", Range::greater_than(0));
  if (speeds.empty()) r.reject("impact.design.speeds_m_s", "at least one speed", "[]");
  for (std::size_t k = 1; k < speeds.size(); ++k)
    if (!(speeds[k] > speeds[k - 1]))
      r.reject("impact.design.speeds_m_s", "distinct speeds in ascending order",
               word(speeds[k - 1]) + " then " + word(speeds[k]));
  const auto realizations = r.require<std::int64_t>("impact.design.realizations", Range::closed(1, 1e6));
  const auto shapes = r.require<std::vector<double>>("impact.design.weibull_shapes", Range::greater_than(0));
  if (shapes.empty() || shapes.size() > 2 || (shapes.size() == 2 && shapes[0] == shapes[1]))
    r.reject("impact.design.weibull_shapes",
             "one or two distinct shapes k > 0 (the first is the report's main scan, the second its disorder comparison)",
             std::to_string(shapes.size()) + " values");
  const double two_part = r.require<double>("impact.design.two_part_speed_m_s", Range::greater_than(0));
  r.finish();
  std::string text = "SPEEDS :=";
  for (double v : speeds) text += " " + word(v);
  text += "\nREALIZATIONS := " + std::to_string(realizations) + "\nSHAPES :=";
  for (double k : shapes) text += " " + word(k);
  const bool quoted = std::find(speeds.begin(), speeds.end(), two_part) != speeds.end();
  if (!quoted)
    std::fprintf(stderr,
                 "fragsim-params: impact.design.two_part_speed_m_s = %s m/s is not one of the design's speeds: "
                 "no two-part fit quoted (n/a in the report)\n",
                 word(two_part).c_str());
  text += "\nTWO_PART_SPEED := " + (quoted ? word(two_part) : std::string()) + "\n";
  return text;
}

std::optional<std::string> file_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return std::nullopt;
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// Writes `text` to `file` through a temporary in the same folder and a rename (never half-written).
void write_atomically(const fs::path& file, const std::string& text) {
  if (file.has_parent_path()) fs::create_directories(file.parent_path());
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();
    if (!out) throw std::runtime_error(tmp.string() + ": cannot write the parameter stamp");
  }
  fs::rename(tmp, file);
}

/// The scale's resolution: spheres of diameter D1 across the impact sphere's D.
double elements_across(const fragsim::io::ParamSet& set) {
  fragsim::io::ParamReader g(set, {"particles.spheres", "bonding.sphere"});
  return g.require<double>("bonding.sphere.diameter_m", Range::greater_than(0)) /
         g.require<double>("particles.spheres.diameter_large_m", Range::greater_than(0));
}

/// The resolution overlay for `elements` spheres across the sphere's D: D1 = D /
/// elements, the beam diameter d scaled with D1 (d / D1 held) and both packings' counts with its
/// inverse cube (the solid volume held); the sphere's D, the bar's size, the material and every
/// ratio unchanged. Needs the files of these sections (--params) beside params/tradeoff.toml.
std::string resolution_overlay(const fragsim::io::ParamSet& set, double elements) {
  fragsim::io::ParamReader g(set, {"particles.spheres", "beams.elastic", "packing.sphere", "packing.bar", "bonding.sphere"});
  const double d1 = g.require<double>("particles.spheres.diameter_large_m", Range::greater_than(0));
  const double d = g.require<double>("beams.elastic.diameter_m", Range::greater_than(0));
  const double diameter = g.require<double>("bonding.sphere.diameter_m", Range::greater_than(0));
  const auto sphere_count = g.require<std::int64_t>("packing.sphere.count", Range::at_least(1));
  const auto bar_count = g.require<std::int64_t>("packing.bar.count", Range::at_least(1));
  const double d1_new = diameter / elements, length = d1_new / d1, volume = 1.0 / (length * length * length);
  const auto count = [&](std::int64_t n) { return std::to_string(std::llround(static_cast<double>(n) * volume)); };
  return "# " + word(elements) + " spheres across the sphere of " + word(diameter) + " m, written by fragsim-params\n"
         "# --tradeoff-design: the scale's D1 and d times " + word(length) + ", its packings' counts times " +
         word(volume) + "\n[particles]\nspheres.diameter_large_m = " + word(d1_new) + "\n"
         "[beams]\nelastic.diameter_m = " + word(d * d1_new / d1) + "\n"
         "[packing]\nsphere.count = " + count(sphere_count) + "\nbar.count = " + count(bar_count) + "\n";
}

/// The speed-accuracy design (params/tradeoff.toml) as make variables: TRADEOFF_* lists of
/// numbers in shortest round-trip form (one target each). The resolution rows' overlays are
/// written into `resolution_dir` as n<elements>.toml (each rewritten only when its text changes).
std::string tradeoff_make_text(const fragsim::io::ParamSet& set, const fs::path& resolution_dir) {
  fragsim::io::ParamReader r(set, {"tradeoff.elastic", "tradeoff.ensemble", "tradeoff.tensile", "tradeoff.scan",
                                   "tradeoff.resolution"});
  std::string text;
  const auto list = [&](const std::string& var, const std::string& key, Range range) {
    const auto values = r.require<std::vector<double>>(key, range);
    for (std::size_t k = 1; k < values.size(); ++k)
      if (!(values[k] > values[k - 1]))
        r.reject(key, "distinct values in ascending order", word(values[k - 1]) + " then " + word(values[k]));
    text += var + " :=";
    for (double v : values) text += " " + word(v);
    text += "\n";
  };
  const auto number = [&](const std::string& var, const std::string& key, Range range) {
    text += var + " := " + word(r.require<double>(key, range)) + "\n";
  };
  const Range fraction{0.0, 1.0, false, false};
  number("TRADEOFF_ELASTIC_SPEED", "tradeoff.elastic.speed_m_s", Range::greater_than(0));
  list("TRADEOFF_ELASTIC_VERLET_DT", "tradeoff.elastic.verlet_dt_fractions", fraction);
  list("TRADEOFF_ELASTIC_GEAR_DT", "tradeoff.elastic.gear_dt_fractions", fraction);
  const double ref = r.require<double>("tradeoff.elastic.reference_dt_fraction", fraction);
  text += "TRADEOFF_REFERENCE_DT := " + word(ref) + " " + word(0.5 * ref) + "\n";
  number("TRADEOFF_ELASTIC_QUIET", "tradeoff.elastic.quiet_contact_times", Range::greater_than(0));
  number("TRADEOFF_ENSEMBLE_SPEED", "tradeoff.ensemble.speed_m_s", Range::greater_than(0));
  text += "TRADEOFF_REALIZATIONS := " +
          std::to_string(r.require<std::int64_t>("tradeoff.ensemble.realizations", Range::closed(2, 1e6))) + "\n";
  list("TRADEOFF_ENSEMBLE_VERLET_DT", "tradeoff.ensemble.verlet_dt_fractions", fraction);
  list("TRADEOFF_ENSEMBLE_GEAR_DT", "tradeoff.ensemble.gear_dt_fractions", fraction);
  list("TRADEOFF_ENSEMBLE_QUIET", "tradeoff.ensemble.quiet_contact_times", Range::greater_than(0));
  list("TRADEOFF_ENSEMBLE_SKIN", "tradeoff.ensemble.neighbor_skin_diameters", Range::greater_than(0));
  list("TRADEOFF_TENSILE_RATES", "tradeoff.tensile.strain_rates_1_s", Range::greater_than(0));
  list("TRADEOFF_TENSILE_MASS_SCALES", "tradeoff.tensile.mass_scales", Range::greater_than(0));
  {  // the mass scales run at the calibration's own rate (the first of its loop's)
    fragsim::io::ParamReader loop(set, {"calibrate.loop"});
    const auto rates = loop.require<std::vector<double>>("calibrate.loop.strain_rates_1_s", Range::greater_than(0));
    if (rates.empty()) loop.reject("calibrate.loop.strain_rates_1_s", "at least one rate", "[]");
    text += "TRADEOFF_TENSILE_MASS_SCALE_RATE := " + word(rates.front()) + "\n";
  }
  number("TRADEOFF_TENSILE_REFERENCE_RATE", "tradeoff.tensile.reference_strain_rate_1_s", Range::greater_than(0));
  text += "TRADEOFF_SCAN_REALIZATIONS := " +
          std::to_string(r.require<std::int64_t>("tradeoff.scan.realizations", Range::closed(2, 1e6))) + "\n";
  (void)r.require<std::vector<std::int64_t>>("tradeoff.scan.subsets", Range::at_least(2));  // the stage checks them
  const auto elements = r.require<std::vector<double>>("tradeoff.resolution.elements_across", Range::at_least(2));
  std::string names;
  const double elements_default = elements_across(set);
  for (std::size_t k = 0; k < elements.size(); ++k) {
    if (k > 0 && !(elements[k] > elements[k - 1]))
      r.reject("tradeoff.resolution.elements_across", "distinct values in ascending order",
               word(elements[k - 1]) + " then " + word(elements[k]));
    const std::string name = "n" + word(elements[k]);
    const std::string overlay = resolution_overlay(set, elements[k]);
    if (std::abs(elements[k] - elements_default) <= 1e-9 * elements_default)
      r.refuse("tradeoff.resolution.elements_across", word(elements[k]) + " is the scale's own resolution (D / D1 = " +
               word(elements_default) + "): the reference ensemble, measured already");
    const fs::path file = resolution_dir / (name + ".toml");
    if (file_text(file) != overlay) write_atomically(file, overlay);
    names += " " + name;
    text += "TRADEOFF_RESOLUTION_ELEMENTS_" + name + " := " + word(elements[k]) + "\n";
  }
  text += "TRADEOFF_RESOLUTIONS :=" + names + "\n";
  text += "TRADEOFF_RESOLUTION_DEFAULT := " + word(elements_default) + "\n";
  r.finish();
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fragsim-params: the parameters a stage reads, as canonical text (the DAG's stamps)"};
  std::string stage, specimen;
  std::vector<fs::path> params;
  std::optional<fs::path> scale;
  std::vector<fs::path> variants;
  fs::path output;
  bool design = false;
  auto* stage_opt = app.add_option("--stage", stage, "pack, bond, calibrate, survey, impact, label or fit");
  auto* design_opt = app.add_flag("--design", design, "write the impact design as make variables instead of a stamp");
  stage_opt->excludes(design_opt);
  app.add_option("--specimen", specimen, "sphere or bar (pack and bond)");
  app.add_option("--params", params, "parameter files, as given to the stage")->required();
  app.add_option("--scale", scale, "scale file, as given to the stage");
  app.add_option("--variant", variants, "overlay files (model variant, preset), as given to the stage");
  std::vector<std::string> sets;
  app.add_option("--set", sets, "dotted.key=value overrides, as given to the stage");
  bool tradeoff = false;
  auto* tradeoff_opt =
      app.add_flag("--tradeoff-design", tradeoff, "write the speed-accuracy design (params/tradeoff.toml) as make variables");
  tradeoff_opt->excludes(stage_opt)->excludes(design_opt);
  fs::path resolution_dir;
  app.add_option("--resolution-dir", resolution_dir,
                 "with --tradeoff-design: the folder of the resolution overlays (default: the output's folder)");
  app.add_option("-o,--output", output, "the stamp (rewritten only when its text changes)")->required();
  CLI11_PARSE(app, argc, argv);
  if (stage.empty() && !design && !tradeoff) {
    std::fprintf(stderr, "fragsim-params: one of --stage, --design or --tradeoff-design is required\n");
    return 2;
  }
  if (resolution_dir.empty()) resolution_dir = output.parent_path();
  try {
    fragsim::io::ParamSet set = fragsim::io::load_params(params, scale, fragsim::io::OverrideScope::loaded_sections);
    for (const auto& overlay : variants) set.apply_overrides(overlay, fragsim::io::OverrideScope::loaded_sections);
    fragsim::stagelib::apply_set_overrides(set, sets);
    set.refuse_keys_outside(fragsim::stagelib::all_param_scopes());
    const std::string text = design     ? design_make_text(set)
                             : tradeoff ? tradeoff_make_text(set, resolution_dir)
                                        : set.canonical_text(fragsim::stagelib::stage_param_scope(stage, specimen));
    if (file_text(output) != text) write_atomically(output, text);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fragsim-params: %s\n", e.what());
    return 1;
  }
}
