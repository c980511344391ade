// Parameter files: every failure kind names file and key; canonical text is order-independent.
#include <gtest/gtest.h>

#include "fragsim/io/hash.hpp"
#include "fragsim/io/params.hpp"
#include "test_support.hpp"

namespace fragsim::io {
namespace {

/// One parameter file written to a fresh folder and loaded, and a reader over it.
struct ParamFile {
  TempDir dir;
  std::filesystem::path file;
  ParamSet params;
  ParamReader reader;
  ParamFile(std::string_view name, std::string_view text)
      : file(dir.write(name, text)), params(load_params({file})), reader(params) {}
};

constexpr std::string_view material_toml = R"(
[beams]
youngs_modulus_Pa = 6e9
diameter_m = 0.5e-3

[particles]
density_kg_m3 = 3000
count = 100
)";

/// material_toml as material.toml and a scale file (smoke.toml) over it, in a fresh folder.
struct ScaledMaterial {
  TempDir dir;
  std::filesystem::path material;
  std::filesystem::path scale;
  explicit ScaledMaterial(std::string_view scale_text)
      : material(dir.write("material.toml", material_toml)), scale(dir.write("smoke.toml", scale_text)) {}
  /// The message loading the two fails with.
  [[nodiscard]] std::string load_error() const {
    return error_message<ParamError>([&] { (void)load_params({material}, scale); });
  }
};

/// Reads the whole material section the way a stage would.
void read_material(ParamReader& reader) {
  reader.require<double>("material.beams.youngs_modulus_Pa", Range::greater_than(0));
  reader.require<double>("material.beams.diameter_m", Range::greater_than(0));
  reader.require<double>("material.particles.density_kg_m3", Range::greater_than(0));
  reader.require<std::int64_t>("material.particles.count", Range::at_least(1));
}

TEST(Params, ReadsTypedValues) {
  ParamFile f("material.toml", material_toml);
  EXPECT_EQ(f.reader.require<double>("material.beams.youngs_modulus_Pa"), 6e9);
  EXPECT_EQ(f.reader.require<double>("material.particles.density_kg_m3"),
            3000.0);  // integer as number
  EXPECT_EQ(f.reader.require<std::int64_t>("material.particles.count"), 100);
  EXPECT_EQ(f.reader.require<double>("material.beams.diameter_m"), 0.5e-3);
  EXPECT_NO_THROW(f.reader.finish());
}

TEST(Params, OutOfRangeNamesFileKeyAndExpectation) {
  ParamFile f("material.toml", "[beams]\nyoungs_modulus_Pa = -3\n");
  const std::string message = error_message<ParamError>(
      [&] { f.reader.require<double>("material.beams.youngs_modulus_Pa", Range::greater_than(0)); });
  EXPECT_EQ(message,
            f.file.string() + ": key 'beams.youngs_modulus_Pa': expected a number > 0, got -3");
}

TEST(Params, IntegerRangeAndIntervalsAreChecked) {
  ParamFile f("packing.toml", "n_particles = 0\npoisson = 0.5\nsteps = 2.5\n");
  std::string message = error_message<ParamError>(
      [&] { f.reader.require<std::int64_t>("packing.n_particles", Range::at_least(1)); });
  EXPECT_EQ(message, f.file.string() + ": key 'n_particles': expected an integer >= 1, got 0");
  message = error_message<ParamError>(
      [&] { f.reader.require<double>("packing.poisson", Range::half_open(0, 0.5)); });
  EXPECT_EQ(message, f.file.string() + ": key 'poisson': expected a number in [0, 0.5), got 0.5");
  message = error_message<ParamError>([&] { f.reader.require<std::int64_t>("packing.steps"); });
  EXPECT_EQ(message, f.file.string() + ": key 'steps': expected an integer, got 2.5");
}

TEST(Params, WrongTypeNamesFileAndKey) {
  ParamFile f("material.toml", "[beams]\nyoungs_modulus_Pa = \"6 GPa\"\n");
  const std::string message = error_message<ParamError>(
      [&] { f.reader.require<double>("material.beams.youngs_modulus_Pa", Range::greater_than(0)); });
  EXPECT_EQ(message, f.file.string() +
                         ": key 'beams.youngs_modulus_Pa': expected a number > 0, got \"6 GPa\" "
                         "(a string)");
}

TEST(Params, MissingKeyNamesFileAndKey) {
  ParamFile f("material.toml", "[beams]\nyoungs_modulus_Pa = 6e9\n");
  const std::string message = error_message<ParamError>(
      [&] { f.reader.require<double>("material.beams.diameter_m", Range::greater_than(0)); });
  EXPECT_EQ(message, f.file.string() + ": missing key 'beams.diameter_m': expected a number > 0");
}

TEST(Params, UnknownKeyIsRejectedByFinish) {
  ParamFile f("material.toml", "[beams]\nyoungs_modulus_Pa = 6e9\nyoungs_modulus_pa = 7e9\n");
  f.reader.require<double>("material.beams.youngs_modulus_Pa");
  const std::string message = error_message<ParamError>([&] { f.reader.finish(); });
  EXPECT_TRUE(Contains(message, f.file.string() + ": unknown key 'beams.youngs_modulus_pa'"));
  EXPECT_TRUE(Contains(message, "did you mean 'beams.youngs_modulus_Pa'?"));
}

TEST(Params, NonFiniteNumbersAreRejected) {
  ParamFile f("material.toml", "[beams]\nstrain = nan\nmodulus = inf\n");
  std::string message =
      error_message<ParamError>([&] { f.reader.require<double>("material.beams.strain"); });
  EXPECT_EQ(message, f.file.string() + ": key 'beams.strain': expected a finite number, got nan");
  message = error_message<ParamError>(
      [&] { f.reader.require<double>("material.beams.modulus", Range::greater_than(0)); });
  EXPECT_EQ(message,
            f.file.string() + ": key 'beams.modulus': expected a finite number > 0, got inf");
}

TEST(Params, MalformedTomlNamesFileLineAndText) {
  TempDir dir;
  const auto file = dir.write("material.toml", "[beams]\nyoungs_modulus_Pa = 6e9e\n");
  const std::string message = error_message<ParamError>([&] { (void)load_params({file}); });
  EXPECT_TRUE(Contains(message, file.string() + ":2:"));
  EXPECT_TRUE(Contains(message, "TOML syntax error"));
  EXPECT_TRUE(Contains(message, "youngs_modulus_Pa = 6e9e"));  // the offending line, with its key
}

TEST(Params, MissingFileIsNamed) {
  TempDir dir;
  const std::string message =
      error_message<ParamError>([&] { (void)load_params({dir / "nowhere.toml"}); });
  EXPECT_EQ(message,
            (dir / "nowhere.toml").string() + ": cannot open parameter file (no such file)");
}

TEST(Params, ScaleFileOverridesExistingKeys) {
  const ScaledMaterial f("[material.particles]\ncount = 7\n");
  const ParamSet params = load_params({f.material}, f.scale);
  ParamReader reader(params);
  EXPECT_EQ(reader.require<std::int64_t>("material.particles.count"), 7);
  EXPECT_EQ(reader.require<double>("material.beams.youngs_modulus_Pa"), 6e9);  // untouched
}

TEST(Params, ScaleFileMayNotAddKeys) {
  const ScaledMaterial f("[material.particles]\ncuont = 7\n");
  EXPECT_EQ(f.load_error(), f.scale.string() + ": key 'material.particles.cuont': overrides nothing, " +
                                f.material.string() + " has no key 'particles.cuont'");
}

TEST(Params, ScaleFileMayNotReplaceATableByAValue) {
  const ScaledMaterial f("[material]\nparticles = 3\n");
  EXPECT_TRUE(Contains(f.load_error(), f.scale.string() + ": key 'material.particles': expected a table"));
}

TEST(Params, ScaleSectionsThatAreNotLoaded) {
  const ScaledMaterial f("[impact]\nrealizations = 2\n");
  EXPECT_EQ(f.load_error(),
            f.scale.string() + ": key 'impact': no parameter section 'impact' is loaded (loaded: material)");
  // A stage that loads only its own base files skips sections of the other base files ...
  (void)f.dir.write("impact.toml", "realizations = 36\n");
  EXPECT_NO_THROW((void)load_params({f.material}, f.scale, OverrideScope::loaded_sections));
  // ... but a section that no base file provides is a typo, even then.
  const auto typo = f.dir.write("typo.toml", "[impcat]\nrealizations = 2\n");
  const std::string typo_message = error_message<ParamError>(
      [&] { (void)load_params({f.material}, typo, OverrideScope::loaded_sections); });
  EXPECT_TRUE(Contains(typo_message, typo.string() + ": key 'impcat': no parameter section 'impcat'"));
}

TEST(Params, ValueFromTheScaleFileIsBlamedOnIt) {
  const ScaledMaterial f("[material.particles]\ncount = -1\n");
  const ParamSet params = load_params({f.material}, f.scale);
  ParamReader reader(params);
  const std::string message = error_message<ParamError>(
      [&] { reader.require<std::int64_t>("material.particles.count", Range::at_least(1)); });
  EXPECT_EQ(message,
            f.scale.string() + ": key 'material.particles.count': expected an integer >= 1, got -1");
}

TEST(Params, SectionLoadedTwiceIsAnError) {
  TempDir dir;
  const auto a = dir.write("a/material.toml", material_toml);
  const auto b = dir.write("b/material.toml", material_toml);
  const std::string message = error_message<ParamError>([&] { (void)load_params({a, b}); });
  EXPECT_EQ(message, b.string() + ": section 'material' is already loaded from " + a.string());
}

/// material_toml's values in another order, as dotted keys, the density written as a float; `count`
/// particles.
std::string reordered_material(int count) {
  return "particles.count = " + std::to_string(count) +
         "\nparticles.density_kg_m3 = 3000.0\nbeams.diameter_m = 0.0005\nbeams.youngs_modulus_Pa = 6000000000\n";
}

TEST(Params, CanonicalTextIsStableUnderReordering) {
  ParamFile one("one/material.toml", material_toml);
  // Same values: other order, dotted keys instead of tables, integer written as a float.
  ParamFile two("two/material.toml", reordered_material(100));
  for (ParamFile* f : {&one, &two}) {
    read_material(f->reader);
    f->reader.finish();
  }
  EXPECT_EQ(one.reader.canonical_text(),
            "material.beams.diameter_m = 5e-04\n"  // shortest round-trip form
            "material.beams.youngs_modulus_Pa = 6e+09\n"
            "material.particles.count = 100\n"
            "material.particles.density_kg_m3 = 3000.0\n");
  EXPECT_EQ(one.reader.canonical_text(), two.reader.canonical_text());
  EXPECT_EQ(one.reader.hash(), two.reader.hash());
  EXPECT_EQ(one.reader.hash(), sha256_hex(one.reader.canonical_text()));
  EXPECT_TRUE(is_sha256_hex(one.reader.hash()));

  // A changed value changes the hash.
  ParamFile three("three/material.toml", reordered_material(101));
  read_material(three.reader);
  three.reader.finish();
  EXPECT_NE(three.reader.hash(), one.reader.hash());
}

TEST(Params, CanonicalTextRoundTripsThroughToml) {
  ParamFile f("scene.toml", R"(
name = "impact \"A\""
velocities_m_s = [80, 100.5, 1e-7]
seeds = [1, 2]
enabled = true
)");
  f.reader.require<std::string>("scene.name");
  f.reader.require<std::vector<double>>("scene.velocities_m_s", Range::greater_than(0));
  f.reader.require<std::vector<std::int64_t>>("scene.seeds");
  f.reader.require<bool>("scene.enabled");
  f.reader.finish();
  // The canonical text is itself TOML: read it back as a section and it canonicalises to itself.
  const auto again = f.dir.write("again.toml", f.reader.canonical_text());
  const ParamSet params_again = load_params({again});
  EXPECT_EQ(params_again.canonical_text(),
            "again.scene.enabled = true\n"
            "again.scene.name = \"impact \\\"A\\\"\"\n"
            "again.scene.seeds = [1, 2]\n"
            "again.scene.velocities_m_s = [80.0, 100.5, 1e-07]\n");
}

TEST(Params, ArrayElementsAreChecked) {
  ParamFile f("scene.toml", "velocities_m_s = [80, -1]\n");
  const std::string message = error_message<ParamError>(
      [&] { f.reader.require<std::vector<double>>("scene.velocities_m_s", Range::greater_than(0)); });
  EXPECT_EQ(message, f.file.string() + ": key 'velocities_m_s[1]': expected a number > 0, got -1");
}

TEST(Params, OptionalDefaultsAreRecorded) {
  ParamFile f("scene.toml", "dt_s = 1e-8\n");
  EXPECT_EQ(f.reader.optional<double>("scene.dt_s", 2e-8, Range::greater_than(0)), 1e-8);
  EXPECT_EQ(f.reader.optional<std::int64_t>("scene.realizations", 36, Range::at_least(1)), 36);
  f.reader.finish();
  EXPECT_EQ(f.reader.canonical_text(), "scene.dt_s = 1e-08\nscene.realizations = 36\n");
}

enum class Integrator { gear6, verlet };

TEST(Params, ChoicesMapToEnums) {
  ParamFile f("scene.toml", "integrator = \"verlet\"\nother = \"rk4\"\n");
  EXPECT_EQ(f.reader.choice<Integrator>(
                "scene.integrator", {{"gear6", Integrator::gear6}, {"verlet", Integrator::verlet}}),
            Integrator::verlet);
  const std::string message = error_message<ParamError>([&] {
    f.reader.choice("scene.other", {"gear6", "verlet"});
  });
  EXPECT_EQ(message,
            f.file.string() +
                ": key 'other': expected one of \"gear6\", \"verlet\", got \"rk4\" (a string)");
}

TEST(Params, ScopeLimitsFinishAndRecordedText) {
  TempDir dir;
  const auto material = dir.write("material.toml", material_toml);
  const auto scene = dir.write("scene.toml", "dt_s = 1e-8\n");
  const ParamSet params = load_params({material, scene});
  ParamReader reader(params, {"material.particles"});
  reader.require<double>("material.particles.density_kg_m3");
  EXPECT_THROW(reader.require<double>("scene.dt_s"), std::logic_error);  // outside its scope
  // particles.count is in scope and unread; beams and scene are not this reader's business.
  const std::string message = error_message<ParamError>([&] { reader.finish(); });
  EXPECT_EQ(message,
            material.string() + ": unknown key 'particles.count' (not a parameter of this stage)");
  reader.require<std::int64_t>("material.particles.count");
  reader.finish();
  EXPECT_EQ(reader.canonical_text(),
            "material.particles.count = 100\nmaterial.particles.density_kg_m3 = 3000.0\n");
}

TEST(Params, ScopedCanonicalTextIsWhatAStageInThatScopeReads) {
  // The DAG's parameter stamps (fragsim-params): the keys under a scope with their values as the
  // files give them (an integer stays an integer: the reader's record would say 3000.0), the
  // scale file's overrides applied, nothing outside the scope.
  TempDir dir;
  const auto material = dir.write("material.toml", material_toml);
  const auto scene = dir.write("scene.toml", "dt_s = 1e-8\n[design]\nspeeds = [1.0, 2.0]\n[designs]\nn = 1\n");
  const auto scale = dir.write("smoke.toml", "[material.particles]\ncount = 7\n");
  const ParamSet params = load_params({material, scene}, scale);
  EXPECT_EQ(params.canonical_text({"material.particles"}),
            "material.particles.count = 7\nmaterial.particles.density_kg_m3 = 3000\n");
  // A prefix is a whole key path: "scene.design" is not "scene.designs".
  EXPECT_EQ(params.canonical_text({"scene.designs"}), "scene.designs.n = 1\n");
  EXPECT_EQ(params.canonical_text({"scene.dt_s", "scene.designs"}), "scene.designs.n = 1\nscene.dt_s = 1e-08\n");
  EXPECT_EQ(params.canonical_text({}), params.canonical_text());
  EXPECT_EQ(params.canonical_text({"nothing"}), "");
}

TEST(Params, ScopeNamingAnUnloadedSectionFails) {
  TempDir dir;
  const auto material = dir.write("material.toml", material_toml);
  const ParamSet params = load_params({material});
  const std::string message =
      error_message<ParamError>([&] { ParamReader reader(params, {"packing"}); });
  EXPECT_EQ(message,
            "missing parameter section 'packing': no file was loaded for it (loaded: material)");
}

TEST(Params, RangeDescriptions) {
  EXPECT_EQ(Range::greater_than(0).describe(), "> 0");
  EXPECT_EQ(Range::at_least(1).describe(), ">= 1");
  EXPECT_EQ(Range::closed(0, 1).describe(), "in [0, 1]");
  EXPECT_EQ(Range::open(0, 0.25).describe(), "in (0, 0.25)");
  EXPECT_TRUE(Range::half_open(0, 0.5).contains(0));
  EXPECT_FALSE(Range::half_open(0, 0.5).contains(0.5));
  EXPECT_FALSE(Range::greater_than(0).contains(0));
}

}  // namespace
}  // namespace fragsim::io
