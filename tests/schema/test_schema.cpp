// The schema visitors (io/schema.hpp) on a small record, and the fit artifact's table: what it
// writes reads back, and written again gives the same content hash.
#include <gtest/gtest.h>

#include <filesystem>
#include <unistd.h>

#include "fragsim/io/schema.hpp"
#include "fragsim/stagelib/fit_artifact.hpp"
#include "fragsim/stagelib/schema_tables.hpp"
#include "support/impact_fragments.hpp"

using namespace fragsim;
namespace fs = std::filesystem;

namespace {
enum class Colour { red, green };
std::string_view to_string(Colour c) { return c == Colour::red ? "red" : "green"; }

struct Item {
  std::string name;
  double weight = 0.0;
  std::vector<double> samples;
};
struct Record {
  std::vector<double> x;
  std::vector<std::int64_t> table;  ///< (N, C) row-major
  std::vector<double> columns;      ///< (C)
  std::vector<Vec3> position;
  std::vector<Item> items;
  std::vector<Item> params;
  Colour colour = Colour::red;
  bool flag = false;
  std::string label;
};

template <class V, class R>
void describe(V& v, R& r) {
  v.group("a", [&] {
    v.data("x_m", "m", r.x, "N", "positions along x");
    v.data("columns", "1", r.columns, "C", "");
    v.data("table", "1", r.table, "N, C", "");
    v.data("position_m", "m", r.position, "N+1", "");
  });
  v.attr_enum("colour", r.colour, {Colour::red, Colour::green}, "");
  v.attr("flag", r.flag, "");
  v.attr("label", r.label, "");
  v.size_attr("n_items", r.items, "K", "");
  v.group("items", [&] {
    v.each("<item>", r.items, [](std::size_t k, const auto&) { return std::string(1, 'i') += std::to_string(k); }, [&](auto& it) {
      v.attr("weight", it.weight, "");
      v.data("samples", "1", it.samples, "S", "per item");
    });
  });
  v.named("names", "<p>", r.params, [](auto& p) -> auto& { return p.name; }, [&](auto& p) { v.attr("_w", p.weight, ""); });
  v.template column<double>("weights", "1", r.items, [](auto& it) -> auto& { return it.weight; }, "K", "");
  v.derived("n_x", static_cast<std::int64_t>(r.x.size()), "");
}

Record sample() {
  Record r;
  r.x = {1.0, 2.0};
  r.columns = {0.5, 1.5, 2.5};
  r.table = {1, 2, 3, 4, 5, 6};
  r.position = {Vec3(1, 2, 3), Vec3(4, 5, 6), Vec3(7, 8, 9)};
  r.items = {{"", 1.5, {1.0}}, {"", 2.5, {1.0, 2.0, 3.0}}};
  r.params = {{"tau", 1.25, {}}, {"k_s", 3.5, {}}};
  r.colour = Colour::green;
  r.flag = true;
  r.label = "hello";
  return r;
}

io::Provenance provenance() {
  io::Provenance p;
  p.schema_name = "fragsim.test";
  p.schema_version = 1;
  p.stage = "test";
  p.params_toml = "a = 1\n";
  p.code_version = "test";
  return p;
}

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("fragsim_test_schema_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}

std::string write(const fs::path& path, const Record& r) {
  io::ArtifactWriter w(path, provenance());
  io::schema::Writer v(w);
  describe(v, r);
  w.commit();
  return io::ArtifactReader(path, "fragsim.test", 1).content_hash();
}
}  // namespace

TEST(Visitors, RoundTripThroughTheTable) {
  const Record r = sample();
  const std::string hash = write(scratch("a.h5"), r);
  Record back;
  io::ArtifactReader in(scratch("a.h5"), "fragsim.test", 1);
  io::schema::Reader v(in);
  describe(v, back);
  EXPECT_EQ(back.x, r.x);
  EXPECT_EQ(back.table, r.table);
  EXPECT_EQ(back.position, r.position);
  ASSERT_EQ(back.items.size(), 2u);
  EXPECT_EQ(back.items[1].samples, r.items[1].samples);
  EXPECT_EQ(back.items[1].weight, 2.5);
  ASSERT_EQ(back.params.size(), 2u);
  EXPECT_EQ(back.params[1].name, "k_s");
  EXPECT_EQ(back.params[1].weight, 3.5);
  EXPECT_EQ(back.colour, Colour::green);
  EXPECT_TRUE(back.flag);
  EXPECT_EQ(back.label, "hello");
  EXPECT_EQ(write(scratch("b.h5"), back), hash);
}

TEST(Visitors, WriterRefusesTablesThatDisagree) {
  Record r = sample();
  r.position.pop_back();  // N+1 rows expected
  EXPECT_THROW(write(scratch("c.h5"), r), std::invalid_argument);
  r = sample();
  r.table.pop_back();  // not whole rows of C
  EXPECT_THROW(write(scratch("c.h5"), r), std::invalid_argument);
  EXPECT_FALSE(fs::exists(scratch("c.h5")));
}

TEST(Visitors, ReaderRefusesWhatTheTableDoesNotAllow) {
  write(scratch("d.h5"), sample());
  // the same file read with a schema that expects other units or other rows
  io::ArtifactReader in(scratch("d.h5"), "fragsim.test", 1);
  std::vector<double> x;
  io::schema::Reader v(in);
  EXPECT_THROW(v.data("a/x_m", "s", x, "N", ""), io::ArtifactError);
  v.size("N", 5);
  EXPECT_THROW(v.data("a/x_m", "m", x, "N", ""), io::ArtifactError);
  Colour c{};
  EXPECT_THROW(v.attr_enum("label", c, {Colour::red, Colour::green}, ""), io::ArtifactError);
}

TEST(Visitors, CatalogueListsEveryFieldOnce) {
  io::schema::Catalogue v;
  Record r;
  describe(v, r);
  std::vector<std::string> names;
  for (const auto& f : v.fields()) names.push_back(f.object + (f.name.empty() ? "" : "@" + f.name));
  const std::vector<std::string> want{"a/x_m", "a/columns", "a/table", "a/position_m", "/@colour", "/@flag",
                                      "/@label", "/@n_items", "items/<item>@weight", "items/<item>/samples",
                                      "/@names", "/@<p>_w", "weights", "/@n_x"};
  EXPECT_EQ(names, want);
  EXPECT_EQ(v.fields()[2].shape, "(N, C)");
  EXPECT_EQ(v.fields()[3].shape, "(N+1, 3)");
  EXPECT_EQ(v.fields()[0].units, "m");
}

namespace {
struct Row {
  std::string status;
  double rate = 0.0;
  double shared_rate = 0.0;  ///< alike in every row: stored once
};
struct Rows {
  std::vector<Row> rows;
};
template <class V, class R>
void describe_rows(V& v, R& r) {
  v.template column<double>("rate", "1/s", r.rows, [](auto& x) -> auto& { return x.rate; }, "R", "");
  v.text_column("status", r.rows, [](auto& x) -> auto& { return x.status; }, "R", "");
  v.of_first(r.rows, [&](auto& x) { v.attr("shared_rate", x.shared_rate, ""); });
  v.derived("legend", std::string("0 off, 1 on"), "");
}
}  // namespace

TEST(Visitors, TextColumnsSharedFieldsAndLegends) {
  const Rows r{{{"ok", 1.5, 7.0}, {"failed", 2.5, 7.0}}};
  const auto describe = [](auto& v, auto& x) { describe_rows(v, x); };
  io::schema::write_artifact(scratch("rows.h5"), provenance(), "fragsim.test", 1, r, describe);
  const io::ArtifactReader in(scratch("rows.h5"), "fragsim.test", 1);
  EXPECT_EQ(in.string_attribute("/", "status"), "ok,failed");
  EXPECT_EQ(in.double_attribute("/", "shared_rate"), 7.0);
  const Rows back = io::schema::read_record<Rows>(in, describe);
  ASSERT_EQ(back.rows.size(), 2u);
  EXPECT_EQ(back.rows[1].status, "failed");
  EXPECT_EQ(back.rows[1].rate, 2.5);
  EXPECT_EQ(back.rows[1].shared_rate, 7.0);  // the shared field reaches every row, not the first only
  // a status list that does not match the rows, and another legend, are refused
  Rows bad = r;
  bad.rows[1].status = "a,b";
  EXPECT_THROW(io::schema::write_artifact(scratch("bad.h5"), provenance(), "fragsim.test", 1, bad, describe),
               std::invalid_argument);
  io::schema::Reader v(in);
  EXPECT_THROW(v.derived("legend", std::string("0 on"), ""), io::ArtifactError);
  // a text column too short for its dimension says so, not "expected 0"
  io::schema::Reader fresh(in);
  std::vector<Row> rows;
  try {
    fresh.text_column("status", rows, [](auto& x) -> auto& { return x.status; }, "R+3", "");
    ADD_FAILURE() << "two entries bound R+3";
  } catch (const io::ArtifactError& e) {
    EXPECT_NE(std::string(e.what()).find("2 entries, too few for its dimension 'R+3'"), std::string::npos) << e.what();
  }
  const auto fields = io::schema::fields_of<Rows>(describe);
  ASSERT_EQ(fields.size(), 4u);
  EXPECT_EQ(fields[2].name, "shared_rate");
}

using fragsim::test::impact;

TEST(FitArtifact, WrittenFromTheAnalysisReadBackTheSame) {
  analysis::AnalysisConfig c;
  c.bootstrap_resamples = 20;
  c.bootstrap_min_realizations = 2;
  std::vector<analysis::ImpactFragments> in;
  for (std::uint64_t r = 0; r < 2; ++r) {
    in.push_back(impact(100, r, {1.0}));
    in.push_back(impact(150, 10 + r, {0.4, 0.2, 0.1, 0.05, 0.02, 0.01}));
    in.push_back(impact(200, 20 + r, {0.2, 0.1, 0.05, 0.02, 0.01}));
  }
  stagelib::FitRecord f;
  f.study = analysis::analyze_study(in, c);
  f.n_particles = 1000;
  f.bins_per_decade = c.bins_per_decade;
  f.two_part_speed_m_s = 150;
  for (const auto& i : in) f.realizations.push_back({i.speed_m_s, static_cast<std::int64_t>(i.realization_seed),
                                                     analysis::summarize(i.mass_fraction, i.particles), 2, 3.14});
  for (std::size_t k = 0; k < f.study.velocities.size(); ++k)
    f.crack_spacing.push_back({static_cast<std::int64_t>(k), {1.0 + k, 0.1, 2}, {4.0, 0.5, 2}});
  io::Provenance p = provenance();
  stagelib::write_fit(scratch("fit.h5"), f, p);
  const io::ArtifactReader r1(scratch("fit.h5"), stagelib::kFitSchema, stagelib::kFitVersion);
  const stagelib::FitRecord back = stagelib::read_fit(r1);
  ASSERT_EQ(back.study.velocities.size(), 3u);
  EXPECT_EQ(back.study.threshold.rule, f.study.threshold.rule);
  EXPECT_EQ(back.study.threshold_other.rule, f.study.threshold_other.rule);
  EXPECT_EQ(back.study.velocities[1].two_part.params.size(), f.study.velocities[1].two_part.params.size());
  EXPECT_EQ(back.study.velocities[1].two_part.range_split, f.study.velocities[1].two_part.range_split);
  EXPECT_EQ(back.study.velocities[2].q3.mid, f.study.velocities[2].q3.mid);
  EXPECT_EQ(back.realizations.size(), in.size());
  stagelib::write_fit(scratch("fit2.h5"), back, p);
  EXPECT_EQ(io::ArtifactReader(scratch("fit2.h5"), stagelib::kFitSchema, stagelib::kFitVersion).content_hash(),
            r1.content_hash());
}

TEST(Tables, EverySchemaHasItsFieldsAndJson) {
  const auto tables = stagelib::schema_tables();
  ASSERT_EQ(tables.size(), 8u);
  for (const auto& t : tables) EXPECT_GT(t.fields.size(), 10u) << t.name;
  const std::string js = stagelib::schema_json(tables);
  EXPECT_NE(js.find("\"fragsim.fit\""), std::string::npos);
  EXPECT_NE(js.find("\"distributions/v<speed>/counts\""), std::string::npos);
  EXPECT_THROW(stagelib::regenerate_doc("no markers here", tables), std::runtime_error);
}
