// fragsim-schema: the artifact schemas as the stages declare them (io/schema.hpp): the tables of
// docs/artifacts.md section 8 (--markdown, --write-doc, --check-doc) and the JSON the Python
// readers use (--json, --write-json, --check-json). A check prints what differs and exits 1.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include <CLI/CLI.hpp>

#include "fragsim/stagelib/schema_tables.hpp"

using namespace fragsim;

namespace {
std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot read");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error(path + ": cannot write");
}
/// 0 when `path` holds `want`; else names the first differing line.
int check(const std::string& path, const std::string& want, const std::string& how) {
  const std::string have = read_text(path);
  if (have == want) return 0;
  std::istringstream a(have), b(want);
  std::string la, lb;
  int line = 1;
  while (std::getline(a, la) && std::getline(b, lb) && la == lb) ++line;
  std::fprintf(stderr, "fragsim-schema: %s drifted from the schemas at line %d:\n  file:   %s\n  schema: %s\n"
               "regenerate it: %s\n", path.c_str(), line, la.c_str(), lb.c_str(), how.c_str());
  return 1;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fragsim-schema: the artifact schemas as tables (Markdown) and JSON"};
  bool markdown = false, json = false;
  std::string write_doc, check_doc, write_json, check_json;
  app.add_flag("--markdown", markdown, "print every schema's tables");
  app.add_flag("--json", json, "print the schemas as JSON");
  app.add_option("--write-doc", write_doc, "regenerate the tables between the markers of this Markdown file");
  app.add_option("--check-doc", check_doc, "fail unless this Markdown file's tables are the schemas'");
  app.add_option("--write-json", write_json, "write the JSON to this file");
  app.add_option("--check-json", check_json, "fail unless this file holds the schemas' JSON");
  CLI11_PARSE(app, argc, argv);
  try {
    const auto tables = stagelib::schema_tables();
    int rc = 0;
    if (markdown)
      for (const auto& t : tables) std::cout << "### " << t.name << ", version " << t.version << "\n\n"
                                             << stagelib::schema_markdown(t) << "\n";
    if (json) std::cout << stagelib::schema_json(tables);
    if (!write_doc.empty()) write_text(write_doc, stagelib::regenerate_doc(read_text(write_doc), tables));
    if (!write_json.empty()) write_text(write_json, stagelib::schema_json(tables));
    if (!check_doc.empty())
      rc |= check(check_doc, stagelib::regenerate_doc(read_text(check_doc), tables),
                  "fragsim-schema --write-doc " + check_doc);
    if (!check_json.empty())
      rc |= check(check_json, stagelib::schema_json(tables), "fragsim-schema --write-json " + check_json);
    return rc;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fragsim-schema: error: %s\n", e.what());
    return 1;
  }
}
