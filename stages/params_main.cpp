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
// Exit status: 0 done (stamp current), 1 bad parameters or unwritable stamp, 2 bad command line.
#include <CLI/CLI.hpp>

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
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fragsim-params: the parameters a stage reads, as canonical text (the DAG's stamps)"};
  std::string stage, specimen;
  std::vector<fs::path> params;
  std::optional<fs::path> scale, variant;
  fs::path output;
  app.add_option("--stage", stage, "pack, bond, calibrate, survey, impact, label or fit")->required();
  app.add_option("--specimen", specimen, "sphere or bar (pack and bond)");
  app.add_option("--params", params, "parameter files, as given to the stage")->required();
  app.add_option("--scale", scale, "scale file, as given to the stage");
  app.add_option("--variant", variant, "model variant file, as given to the stage");
  app.add_option("-o,--output", output, "the stamp (rewritten only when its text changes)")->required();
  CLI11_PARSE(app, argc, argv);
  try {
    fragsim::io::ParamSet set = fragsim::io::load_params(params, scale, fragsim::io::OverrideScope::loaded_sections);
    if (variant) set.apply_overrides(*variant, fragsim::io::OverrideScope::loaded_sections);
    const std::string text = set.canonical_text(fragsim::stagelib::stage_param_scope(stage, specimen));
    if (file_text(output) != text) write_atomically(output, text);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fragsim-params: %s\n", e.what());
    return 1;
  }
}
