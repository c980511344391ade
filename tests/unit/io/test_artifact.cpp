// Artifacts: round trip, refusal of damaged/foreign/wrong files, atomic writes, content hashes.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include "fragsim/io/artifact.hpp"
#include "fragsim/io/code_version.hpp"
#include "fragsim/io/hash.hpp"
#include "test_support.hpp"

namespace fragsim::io {
namespace {

Provenance specimen_provenance() {
  Provenance p;
  p.schema_name = "fragsim.specimen";
  p.schema_version = 1;
  p.stage = "bond";
  p.params_toml = "material.beams.youngs_modulus_Pa = 6e+09\n";
  p.inputs = {InputArtifact{"data/packing.h5", sha256_hex("packing")}};
  p.code_version = "v0.1-3-gabcdef0-dirty";
  p.seeds = {{"packing", 42}, {"thresholds", std::numeric_limits<std::uint64_t>::max()}};
  return p;
}

/// A small artifact with every dtype and shape; `radius_scale` changes one value.
void write_sample(const fs::path& target, double radius_scale = 1.0) {
  ArtifactWriter writer(target, specimen_provenance());
  const std::vector<std::int64_t> id{10, 11, 12};
  const std::vector<Vec3> position{{0, 0, 0}, {1e-3, 0, 0}, {0, 1e-3, 2e-3}};
  const std::vector<Quat> orientation{Quat::Identity(), Quat(0.5, 0.5, 0.5, 0.5), Quat(0, 1, 0, 0)};
  const std::vector<double> radius{2.5e-4 * radius_scale, 2.5e-4, 2.375e-4};
  const std::vector<std::int32_t> end_i{0, 1}, end_j{1, 2};
  const std::vector<std::uint8_t> intact{1, 0};
  const std::vector<double> rest_frame(2 * 4, 0.5);
  writer.write("particles/id", id, "1");
  writer.write("particles/position_m", position, "m");
  writer.write("particles/orientation", orientation, "1");
  writer.write("particles/radius_m", radius, "m");
  writer.write("beams/end_i", end_i, "1");
  writer.write("beams/end_j", end_j, "1");
  writer.write("beams/intact", intact, "1");
  writer.write_rows("beams/rest_frame_i", rest_frame, 4, "1");
  writer.write_rows("beams/pairs", std::vector<std::int64_t>{0, 1, 1, 2}, 2, "1");
  writer.set_attribute("/", "solid_fraction", 0.65);
  writer.set_attribute("/", "n_particles", 3);
  writer.set_attribute("particles", "note", "carved sphere");
  writer.commit();
}

/// Writes one float64 value in place with the raw HDF5 API, as a damaged or edited file would.
void overwrite_first_double(const fs::path& file, const char* dataset, double value) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t d = H5Dopen2(f, dataset, H5P_DEFAULT);
  ASSERT_GE(d, 0);
  std::vector<double> values(3);
  ASSERT_GE(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
  values[0] = value;
  ASSERT_GE(H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
  H5Dclose(d);
  H5Fclose(f);
}

TEST(Artifact, RoundTripKeepsValuesShapesUnitsAndProvenance) {
  TempDir dir;
  const auto file = dir / "specimen.h5";
  write_sample(file);
  const ArtifactReader reader(file, "fragsim.specimen", 1);

  EXPECT_EQ(reader.read<std::int64_t>("particles/id", "1", 3),
            (std::vector<std::int64_t>{10, 11, 12}));
  const auto position = reader.read_vec3("particles/position_m", "m", 3);
  ASSERT_EQ(position.size(), 3U);
  EXPECT_EQ(position[2], Vec3(0, 1e-3, 2e-3));
  const auto orientation = reader.read_quat("particles/orientation", "1", 3);
  ASSERT_EQ(orientation.size(), 3U);
  EXPECT_EQ(orientation[1].coeffs(), Quat(0.5, 0.5, 0.5, 0.5).coeffs());
  EXPECT_EQ(orientation[2].coeffs(), Quat(0, 1, 0, 0).coeffs());                     // w = 0, x = 1
  EXPECT_EQ(reader.read_rows<double>("particles/orientation", 4, "1")[4 + 3], 0.5);  // row 1, w
  EXPECT_EQ(reader.read_rows<double>("particles/orientation", 4, "1")[8 + 0], 1.0);  // row 2, x
  EXPECT_EQ(reader.read<double>("/particles/radius_m", "m"),
            (std::vector<double>{2.5e-4, 2.5e-4, 2.375e-4}));
  EXPECT_EQ(reader.read<std::int32_t>("beams/end_j", "1", 2), (std::vector<std::int32_t>{1, 2}));
  EXPECT_EQ(reader.read<std::uint8_t>("beams/intact", "1"), (std::vector<std::uint8_t>{1, 0}));
  EXPECT_EQ(reader.read_rows<double>("beams/rest_frame_i", 4, "1", 2), std::vector<double>(8, 0.5));
  EXPECT_EQ(reader.read_rows<std::int64_t>("beams/pairs", 2, "1"),
            (std::vector<std::int64_t>{0, 1, 1, 2}));
  EXPECT_EQ(reader.shape("particles/position_m"), (std::vector<std::size_t>{3, 3}));
  EXPECT_EQ(reader.shape("particles/radius_m"), (std::vector<std::size_t>{3}));
  EXPECT_TRUE(reader.has("beams/end_i"));
  EXPECT_FALSE(reader.has("beams/nothing"));
  EXPECT_FALSE(reader.has("nothing/at/all"));
  EXPECT_EQ(reader.double_attribute("/", "solid_fraction"), 0.65);
  EXPECT_EQ(reader.int_attribute("/", "n_particles"), 3);
  EXPECT_EQ(reader.string_attribute("particles", "note"), "carved sphere");
  EXPECT_EQ(reader.string_attribute("particles/radius_m", "units"), "m");

  const RecordedProvenance& p = reader.provenance();
  const Provenance expected = specimen_provenance();
  EXPECT_EQ(p.schema_name, "fragsim.specimen");
  EXPECT_EQ(p.schema_version, 1);
  EXPECT_EQ(p.stage, "bond");
  EXPECT_EQ(p.params_toml, expected.params_toml);
  EXPECT_EQ(p.params_hash, sha256_hex(expected.params_toml));
  ASSERT_EQ(p.inputs.size(), 1U);
  EXPECT_EQ(p.inputs[0].path, "data/packing.h5");
  EXPECT_EQ(p.inputs[0].content_hash, sha256_hex("packing"));
  EXPECT_EQ(p.code_version, expected.code_version);
  EXPECT_EQ(p.seeds, expected.seeds);
  ASSERT_EQ(p.created_utc.size(), 20U);  // 2024-05-01T12:00:00Z
  EXPECT_EQ(p.created_utc[10], 'T');
  EXPECT_EQ(p.created_utc.back(), 'Z');
  EXPECT_EQ(p.content_hash, reader.content_hash());
  EXPECT_NO_THROW(reader.verify_content_hash());
}

TEST(Artifact, ReadChecksUnitsShapeAndType) {
  TempDir dir;
  const auto file = dir / "specimen.h5";
  write_sample(file);
  const ArtifactReader reader(file, "fragsim.specimen", 1);
  const std::string f = file.string() + ": ";
  EXPECT_EQ(
      error_message<ArtifactError>([&] { (void)reader.read<double>("particles/radius_m", "mm"); }),
      f + "dataset '/particles/radius_m' has units 'm', expected 'mm'");
  EXPECT_EQ(error_message<ArtifactError>(
                [&] { (void)reader.read<double>("particles/radius_m", "m", 4); }),
            f + "dataset '/particles/radius_m' has shape (3), expected (4)");
  EXPECT_EQ(error_message<ArtifactError>(
                [&] { (void)reader.read_rows<double>("particles/position_m", 4, "m"); }),
            f + "dataset '/particles/position_m' has shape (3, 3), expected (N, 4)");
  EXPECT_EQ(
      error_message<ArtifactError>([&] { (void)reader.read<double>("particles/position_m", "m"); }),
      f + "dataset '/particles/position_m' has shape (3, 3), expected (N)");
  EXPECT_EQ(
      error_message<ArtifactError>([&] { (void)reader.read<std::int32_t>("particles/id", "1"); }),
      f + "dataset '/particles/id' has type int64, expected int32");
  EXPECT_EQ(
      error_message<ArtifactError>([&] { (void)reader.read<double>("particles/mass_kg", "kg"); }),
      f + "no dataset '/particles/mass_kg'");
}

TEST(Artifact, MissingFileIsNamed) {
  TempDir dir;
  const auto file = dir / "absent.h5";
  EXPECT_EQ(error_message<ArtifactError>([&] { ArtifactReader(file, "fragsim.specimen", 1); }),
            file.string() + ": no such file");
}

TEST(Artifact, TruncatedFileIsRefused) {
  TempDir dir;
  const auto file = dir / "specimen.h5";
  write_sample(file);
  fs::resize_file(file, fs::file_size(file) / 2);
  const std::string message =
      error_message<ArtifactError>([&] { ArtifactReader(file, "fragsim.specimen", 1); });
  EXPECT_TRUE(
      Contains(message, file.string() + ": cannot open the HDF5 file: truncated or damaged"));
  EXPECT_TRUE(Contains(message, "truncated file"));  // HDF5's own diagnosis, passed on

  fs::resize_file(file, 4);  // cut inside the signature
  EXPECT_TRUE(
      Contains(error_message<ArtifactError>([&] { ArtifactReader(file, "fragsim.specimen", 1); }),
               file.string() + ": not an HDF5 file"));
}

TEST(Artifact, NonHdf5FileIsRefused) {
  TempDir dir;
  const auto file = dir.write("specimen.h5", "particles: 3\n");
  EXPECT_TRUE(
      Contains(error_message<ArtifactError>([&] { ArtifactReader(file, "fragsim.specimen", 1); }),
               file.string() + ": not an HDF5 file"));
  const auto empty = dir.write("empty.h5", "");
  EXPECT_EQ(error_message<ArtifactError>([&] { ArtifactReader(empty, "fragsim.specimen", 1); }),
            empty.string() + ": empty file, not an HDF5 artifact");
}

TEST(Artifact, ForeignHdf5FileIsRefused) {
  TempDir dir;
  const auto file = dir / "foreign.h5";
  {
    const hid_t f = H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const hsize_t n = 3;
    const hid_t space = H5Screate_simple(1, &n, nullptr);
    const hid_t d =
        H5Dcreate2(f, "radius", H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(d, 0);
    H5Dclose(d);
    H5Sclose(space);
    H5Fclose(f);
  }
  const std::string message =
      error_message<ArtifactError>([&] { ArtifactReader(file, "fragsim.specimen", 1); });
  EXPECT_TRUE(Contains(message, file.string() + ": not a fragsim artifact"));
  EXPECT_TRUE(Contains(message, "'fragsim_schema'"));
}

TEST(Artifact, WrongSchemaOrVersionIsRefused) {
  TempDir dir;
  const auto file = dir / "specimen.h5";
  Provenance v2 = specimen_provenance();
  v2.schema_version = 2;
  ArtifactWriter writer(file, v2);
  writer.commit();
  EXPECT_EQ(
      error_message<ArtifactError>([&] { ArtifactReader(file, "fragsim.specimen", 1); }),
      file.string() + ": has schema version 2 of 'fragsim.specimen', this code reads version 1");
  EXPECT_EQ(error_message<ArtifactError>([&] { ArtifactReader(file, "fragsim.impact", 2); }),
            file.string() + ": is a 'fragsim.specimen' artifact, expected 'fragsim.impact'");
  EXPECT_NO_THROW(ArtifactReader(file, "fragsim.specimen", 2));
}

TEST(Artifact, NonFiniteValuesAreRefusedOnWrite) {
  TempDir dir;
  const auto file = dir / "specimen.h5";
  ArtifactWriter writer(file, specimen_provenance());
  const std::vector<double> radius{1e-4, std::nan(""), 1e-4};
  EXPECT_EQ(
      error_message<ArtifactError>([&] { writer.write("particles/radius_m", radius, "m"); }),
      file.string() +
          ": dataset '/particles/radius_m': refusing to write a non-finite value (nan) at row 1");
  const std::vector<Vec3> position{{0, 0, 0}, {0, std::numeric_limits<double>::infinity(), 0}};
  EXPECT_TRUE(Contains(
      error_message<ArtifactError>([&] { writer.write("particles/position_m", position, "m"); }),
      "non-finite value (inf) at row 1"));
  EXPECT_THROW(writer.set_attribute("/", "solid_fraction", std::nan("")), ArtifactError);
}

TEST(Artifact, NonFiniteValuesAreRefusedOnRead) {
  TempDir dir;
  const auto file = dir / "specimen.h5";
  write_sample(file);
  overwrite_first_double(file, "/particles/radius_m", std::nan(""));
  const ArtifactReader reader(file, "fragsim.specimen", 1);
  EXPECT_EQ(
      error_message<ArtifactError>([&] { (void)reader.read<double>("particles/radius_m", "m"); }),
      file.string() + ": dataset '/particles/radius_m' contains a non-finite value (nan) at row 0");
}

TEST(Artifact, EditedFileFailsContentVerification) {
  TempDir dir;
  const auto file = dir / "specimen.h5";
  write_sample(file);
  overwrite_first_double(file, "/particles/radius_m", 3e-4);
  const ArtifactReader reader(file, "fragsim.specimen", 1);
  EXPECT_TRUE(Contains(error_message<ArtifactError>([&] { reader.verify_content_hash(); }),
                       "differs from the one stored at commit"));
}

TEST(Artifact, WriterWithoutCommitLeavesNothing) {
  TempDir dir;
  const auto file = dir / "specimen.h5";
  fs::path temporary;
  {
    ArtifactWriter writer(file, specimen_provenance());
    writer.write("particles/radius_m", std::vector<double>{1e-4}, "m");
    temporary = writer.temporary();
    EXPECT_EQ(temporary.parent_path(), file.parent_path());  // same folder: rename is atomic
    EXPECT_TRUE(fs::exists(temporary));
    EXPECT_FALSE(fs::exists(file));  // nothing make could take as up to date
  }
  EXPECT_FALSE(fs::exists(file));
  EXPECT_FALSE(fs::exists(temporary));
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(Artifact, StageFailingMidwayLeavesOldTargetUntouched) {
  TempDir dir;
  const auto file = dir / "specimen.h5";
  write_sample(file);
  const std::string old_hash = ArtifactReader(file, "fragsim.specimen", 1).content_hash();
  try {
    ArtifactWriter writer(file, specimen_provenance());
    writer.write("particles/radius_m", std::vector<double>{1e-4}, "m");
    throw std::runtime_error("stage crashed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(ArtifactReader(file, "fragsim.specimen", 1).content_hash(), old_hash);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

TEST(Artifact, CommitReplacesTheTarget) {
  TempDir dir;
  const auto file = dir / "specimen.h5";
  write_sample(file);
  write_sample(file, 2.0);
  EXPECT_EQ(ArtifactReader(file, "fragsim.specimen", 1).read<double>("particles/radius_m", "m")[0],
            5e-4);
}

TEST(Artifact, ContentHashIgnoresTimeButSeesValues) {
  TempDir dir;
  write_sample(dir / "a.h5");
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));  // a later creation time
  write_sample(dir / "b.h5");
  write_sample(dir / "c.h5", 1.0 + 1e-12);
  const ArtifactReader a(dir / "a.h5", "fragsim.specimen", 1);
  const ArtifactReader b(dir / "b.h5", "fragsim.specimen", 1);
  const ArtifactReader c(dir / "c.h5", "fragsim.specimen", 1);
  EXPECT_NE(a.provenance().created_utc, b.provenance().created_utc);
  EXPECT_TRUE(is_sha256_hex(a.content_hash()));
  EXPECT_EQ(a.content_hash(), b.content_hash());
  EXPECT_EQ(a.provenance().content_hash, b.provenance().content_hash);
  EXPECT_NE(a.content_hash(), c.content_hash());
}

TEST(Artifact, ContentHashSeesProvenanceAndUnits) {
  TempDir dir;
  const auto hash_of = [&](const std::string& name, const Provenance& p, std::string_view units) {
    {
      ArtifactWriter writer(dir / name, p);
      writer.write("particles/radius_m", std::vector<double>{1e-4, 2e-4}, units);
      writer.commit();
    }
    return ArtifactReader::open_any(dir / name).content_hash();
  };
  const Provenance base = specimen_provenance();
  Provenance other_seed = base;
  other_seed.seeds["packing"] = 43;
  Provenance other_params = base;
  other_params.params_toml += "material.beams.diameter_m = 0.0005\n";
  const std::string reference = hash_of("base.h5", base, "m");
  EXPECT_EQ(hash_of("same.h5", base, "m"), reference);
  EXPECT_NE(hash_of("seed.h5", other_seed, "m"), reference);
  EXPECT_NE(hash_of("params.h5", other_params, "m"), reference);
  EXPECT_NE(hash_of("units.h5", base, "mm"), reference);
}

TEST(Artifact, DownstreamRecordsInputHash) {
  TempDir dir;
  write_sample(dir / "specimen.h5");
  const ArtifactReader specimen(dir / "specimen.h5", "fragsim.specimen", 1);
  Provenance p = specimen_provenance();
  p.schema_name = "fragsim.impact";
  p.stage = "impact";
  p.inputs = {specimen.as_input()};
  p.code_version = std::string(build_code_version());
  ArtifactWriter writer(dir / "impact.h5", p);
  writer.commit();
  const auto recorded = ArtifactReader(dir / "impact.h5", "fragsim.impact", 1).provenance();
  ASSERT_EQ(recorded.inputs.size(), 1U);
  EXPECT_EQ(recorded.inputs[0].path, (dir / "specimen.h5").string());
  EXPECT_EQ(recorded.inputs[0].content_hash, specimen.provenance().content_hash);
  EXPECT_EQ(recorded.code_version, build_code_version());
  EXPECT_FALSE(build_code_version().empty());
}

TEST(Artifact, WriterRefusesBadRequests) {
  TempDir dir;
  Provenance no_stage = specimen_provenance();
  no_stage.stage = "";
  EXPECT_THROW(ArtifactWriter(dir / "x.h5", no_stage), ArtifactError);
  EXPECT_TRUE(fs::is_empty(dir.path()));  // nothing left behind by the failed constructor
  EXPECT_TRUE(Contains(error_message<ArtifactError>(
                           [&] { ArtifactWriter(dir / "no/such/x.h5", specimen_provenance()); }),
                       "does not exist"));

  ArtifactWriter writer(dir / "x.h5", specimen_provenance());
  writer.write("a/b", std::vector<double>{1.0}, "1");
  EXPECT_TRUE(Contains(
      error_message<ArtifactError>([&] { writer.write("a/b", std::vector<double>{1.0}, "1"); }),
      "written twice"));
  EXPECT_TRUE(Contains(error_message<ArtifactError>([&] {
                         writer.write_rows("a/c", std::vector<double>{1, 2}, 3, "1");
                       }),
                       "do not fill rows of 3"));
  EXPECT_TRUE(Contains(
      error_message<ArtifactError>([&] { writer.write("a/d", std::vector<double>{1.0}, ""); }),
      "units must not be empty"));
  writer.commit();
  EXPECT_THROW(writer.commit(), std::logic_error);
}

TEST(Artifact, EmptyDatasetsRoundTrip) {
  TempDir dir;
  {
    ArtifactWriter writer(dir / "x.h5", specimen_provenance());
    writer.write("beams/end_i", std::vector<std::int32_t>{}, "1");
    writer.write("beams/midpoint_m", std::vector<Vec3>{}, "m");
    writer.commit();
  }
  const ArtifactReader reader(dir / "x.h5", "fragsim.specimen", 1);
  EXPECT_TRUE(reader.read<std::int32_t>("beams/end_i", "1", 0).empty());
  EXPECT_EQ(reader.shape("beams/midpoint_m"), (std::vector<std::size_t>{0, 3}));
}

}  // namespace
}  // namespace fragsim::io
