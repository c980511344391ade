// XDMF sidecars: point sets reference the artifact's datasets with their true types and shapes.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "fragsim/io/artifact.hpp"
#include "fragsim/io/xdmf.hpp"
#include "test_support.hpp"

namespace fragsim::io {
namespace {

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::size_t count(const std::string& text, const std::string& part) {
  std::size_t n = 0;
  for (auto at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

/// Specimen-like artifact: 3 particles with radius and fragment id, 2 broken-beam midpoints.
fs::path write_points(const TempDir& dir, std::size_t broken = 2, const std::string& name = "specimen.h5") {
  Provenance p;
  p.schema_name = "fragsim.specimen";
  p.schema_version = 1;
  p.stage = "label";
  p.code_version = "test";
  const auto file = dir / name;
  fs::create_directories(file.parent_path());
  ArtifactWriter writer(file, p);
  writer.write("particles/position_m", std::vector<Vec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, "m");
  writer.write("particles/radius_m", std::vector<double>{0.5, 0.5, 0.475}, "m");
  writer.write("particles/fragment", std::vector<std::int64_t>{0, 0, 1}, "1");
  writer.write("particles/velocity_m_s", std::vector<Vec3>(3, Vec3(0, 0, -100)), "m/s");
  writer.write("particles/intact", std::vector<std::uint8_t>{1, 1, 0}, "1");
  writer.write("beams/broken_midpoint_m", std::vector<Vec3>(broken, Vec3(0.5, 0, 0)), "m");
  writer.write("beams/broken_time_s", std::vector<double>(broken, 1e-6), "s");
  writer.commit();
  return file;
}

TEST(Xdmf, PointSetsReferenceDatasetsWithTypesAndShapes) {
  TempDir dir;
  const auto file = write_points(dir);
  const auto sidecar = write_xdmf_sidecar(
      file,
      {{"particles",
        "particles/position_m",
        {"particles/radius_m", "particles/fragment", "particles/velocity_m_s", "particles/intact"},
        {}},
       {"broken_beams", "beams/broken_midpoint_m", {"beams/broken_time_s"}, {}}});
  EXPECT_EQ(sidecar, dir / "specimen.xmf");
  const std::string xml = read_text(sidecar);
  EXPECT_TRUE(Contains(xml, "<Xdmf Version=\"3.0\">"));
  EXPECT_TRUE(Contains(xml, "<Grid Name=\"particles\" GridType=\"Uniform\">"));
  EXPECT_TRUE(Contains(
      xml, "<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"3\" NodesPerElement=\"1\"/>"));
  EXPECT_TRUE(Contains(xml,
                       "<DataItem Dimensions=\"3 3\" NumberType=\"Float\" Precision=\"8\" "
                       "Format=\"HDF\">specimen.h5:/particles/position_m</DataItem>"));
  EXPECT_TRUE(
      Contains(xml, "<Attribute Name=\"radius_m\" AttributeType=\"Scalar\" Center=\"Node\">"));
  EXPECT_TRUE(Contains(xml,
                       "<DataItem Dimensions=\"3\" NumberType=\"Int\" Precision=\"8\" "
                       "Format=\"HDF\">specimen.h5:/particles/fragment</DataItem>"));
  EXPECT_TRUE(
      Contains(xml, "<Attribute Name=\"velocity_m_s\" AttributeType=\"Vector\" Center=\"Node\">"));
  EXPECT_TRUE(Contains(
      xml, "NumberType=\"UChar\" Precision=\"1\" Format=\"HDF\">specimen.h5:/particles/intact<"));
  EXPECT_TRUE(Contains(xml, "<Grid Name=\"broken_beams\" GridType=\"Uniform\">"));
  EXPECT_TRUE(Contains(xml, "NumberOfElements=\"2\""));
  EXPECT_EQ(count(xml, "<Grid "), count(xml, "</Grid>"));
  EXPECT_EQ(count(xml, "<Attribute "), 5U);
  EXPECT_EQ(count(xml, "<DataItem "), count(xml, "</DataItem>"));
  EXPECT_FALSE(Contains(xml, "CollectionType"));
  EXPECT_FALSE(fs::exists(dir / ("specimen.xmf.tmp." + std::to_string(::getpid()))));
}

TEST(Xdmf, TimesMakeATemporalCollection) {
  TempDir dir;
  const auto file = write_points(dir);
  const auto sidecar =
      write_xdmf_sidecar(file, {{"t0", "particles/position_m", {"particles/radius_m"}, 0.0},
                                {"t1", "particles/position_m", {"particles/radius_m"}, 2.5e-6}});
  const std::string xml = read_text(sidecar);
  EXPECT_TRUE(Contains(xml, "GridType=\"Collection\" CollectionType=\"Temporal\""));
  EXPECT_TRUE(Contains(xml, "<Time Value=\"0\"/>"));
  EXPECT_TRUE(Contains(xml, "<Time Value=\"2.5e-06\"/>"));
  EXPECT_EQ(count(xml, "<Grid "), 3U);
}

// Static point sets beside a temporal collection whose steps take positions and some
// fields from another artifact (the impact's snapshots), named relative to the sidecar's folder.
TEST(Xdmf, SeriesBesideStaticSetsWithAnExternalFile) {
  TempDir dir;
  const auto mine = write_points(dir, 2, "fragments/v100/r0.h5");
  const auto other = write_points(dir, 2, "impact/v100/r0.h5");
  XdmfTimeSeries series{"snapshots", {}, other, {"particles/fragment"}};
  for (double t : {1e-6, 2e-6}) series.steps.push_back({"s", "particles/position_m", {"particles/velocity_m_s"}, t});
  const std::string xml = read_text(write_xdmf_sidecar(
      mine, {{"final", "particles/position_m", {"particles/radius_m"}, {}}}, {series, XdmfTimeSeries{"none", {}, {}, {}}}));
  EXPECT_EQ(count(xml, "CollectionType=\"Temporal\""), 1U);  // the empty series is left out
  EXPECT_FALSE(Contains(xml, "Name=\"none\""));
  EXPECT_EQ(count(xml, "<Grid "), 4U);  // final, the collection, two steps
  EXPECT_EQ(count(xml, ">../../impact/v100/r0.h5:/particles/position_m<"), 2U);
  EXPECT_EQ(count(xml, ">../../impact/v100/r0.h5:/particles/velocity_m_s<"), 2U);
  EXPECT_EQ(count(xml, ">r0.h5:/particles/fragment<"), 2U);
  EXPECT_EQ(count(xml, ">r0.h5:/particles/radius_m<"), 1U);
  EXPECT_TRUE(Contains(xml, "<Time Value=\"2e-06\"/>"));
  // a step without a time, times out of order, a timed static set: refused
  XdmfTimeSeries untimed{"u", {{"s", "particles/position_m", {}, {}}}, {}, {}};
  EXPECT_TRUE(Contains(error_message<ArtifactError>([&] { (void)write_xdmf_sidecar(mine, {}, {untimed}); }),
                       "needs a time per step"));
  XdmfTimeSeries backwards{"b", {{"s", "particles/position_m", {}, 2.0}, {"s", "particles/position_m", {}, 1.0}}, {}, {}};
  EXPECT_TRUE(Contains(error_message<ArtifactError>([&] { (void)write_xdmf_sidecar(mine, {}, {backwards}); }),
                       "ascending"));
  EXPECT_TRUE(Contains(error_message<ArtifactError>([&] {
                         (void)write_xdmf_sidecar(mine, {{"t", "particles/position_m", {}, 1.0}}, {});
                       }),
                       "has a time"));
  // an artifact field with another row count than the other file's positions
  XdmfTimeSeries mismatched{"m", {{"s", "beams/broken_midpoint_m", {}, 1.0}}, other, {"particles/fragment"}};
  EXPECT_TRUE(Contains(error_message<ArtifactError>([&] { (void)write_xdmf_sidecar(mine, {}, {mismatched}); }),
                       "field '/particles/fragment' has 3 rows"));
}

TEST(Xdmf, EmptyPointSetsAreLeftOut) {
  TempDir dir;
  const auto file = write_points(dir, 0);
  const std::string xml = read_text(write_xdmf_sidecar(
      file, {{"particles", "particles/position_m", {}, {}},
             {"broken_beams", "beams/broken_midpoint_m", {"beams/broken_time_s"}, {}}}));
  EXPECT_TRUE(Contains(xml, "Name=\"particles\""));
  EXPECT_FALSE(Contains(xml, "broken_beams"));
}

TEST(Xdmf, MismatchedFieldsAreRefused) {
  TempDir dir;
  const auto file = write_points(dir);
  EXPECT_TRUE(Contains(
      error_message<ArtifactError>([&] {
        (void)write_xdmf_sidecar(
            file, {{"particles", "particles/position_m", {"beams/broken_time_s"}, {}}});
      }),
      "field '/beams/broken_time_s' has 2 rows, positions '/particles/position_m' have 3"));
  EXPECT_TRUE(
      Contains(error_message<ArtifactError>([&] {
                 (void)write_xdmf_sidecar(file, {{"particles", "particles/radius_m", {}, {}}});
               }),
               "positions '/particles/radius_m' must be float64 (N, 3)"));
  EXPECT_TRUE(Contains(error_message<ArtifactError>([&] {
                         (void)write_xdmf_sidecar(
                             file,
                             {{"particles", "particles/position_m", {"particles/mass_kg"}, {}}});
                       }),
                       "no dataset '/particles/mass_kg'"));
  EXPECT_FALSE(fs::exists(dir / "specimen.xmf"));
}

}  // namespace
}  // namespace fragsim::io
