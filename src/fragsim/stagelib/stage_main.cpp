#include "fragsim/stagelib/stage_main.hpp"

#include <omp.h>

#include <cstdio>
#include <cstdlib>
#include <unistd.h>
#include <memory>

#include "fragsim/io/code_version.hpp"
#include "fragsim/util/progress.hpp"

namespace fragsim::stagelib {

int run_stage(const std::string& stage, int argc, char** argv,
              const std::function<void(CLI::App&, StageArgs&)>& extra,
              const std::function<void(const StageArgs&)>& body) {
  // Idle OpenMP threads sleep instead of spinning unless the user says otherwise: with
  // `make -jN` several stages share the cores, and spinning threads then starve the working ones
  // (measured: 6x slower on 2 busy cores). libgomp reads the variable when it is loaded, before
  // main, so the stage re-executes itself once with it set.
  if (std::getenv("OMP_WAIT_POLICY") == nullptr) {
    setenv("OMP_WAIT_POLICY", "passive", 1);
    execv("/proc/self/exe", argv);  // returns only on failure: then run as we are
  }
  CLI::App app{"fragsim " + stage + " stage"};
  StageArgs args;
  app.add_option("--params", args.params, "base parameter file (repeatable)")->required()->check(CLI::ExistingFile);
  app.add_option("--scale", args.scale, "scale file overriding counts and sizes")->check(CLI::ExistingFile);
  app.add_option("--out,-o", args.output, "artifact to write")->required();
  app.add_option("--threads", args.threads, "OpenMP threads (0: default)")->check(CLI::NonNegativeNumber);
  if (extra) extra(app, args);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    if (args.threads > 0) omp_set_num_threads(args.threads);
    if (!args.output.parent_path().empty()) std::filesystem::create_directories(args.output.parent_path());
    body(args);
    std::fprintf(stderr, "%s: wrote %s\n", stage.c_str(), args.output.string().c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", stage.c_str(), e.what());
    return 1;
  }
}

io::ParamSet load_stage_params(const StageArgs& args) {
  return io::load_params(args.params, args.scale, io::OverrideScope::loaded_sections);
}

io::Provenance make_provenance(const std::string& stage, const io::ParamReader& params,
                               const std::vector<io::InputArtifact>& inputs,
                               std::map<std::string, std::uint64_t> seeds) {
  io::Provenance p;
  p.stage = stage;
  p.params_toml = params.canonical_text();
  p.inputs = inputs;
  p.code_version = std::string(io::build_code_version());
  p.seeds = std::move(seeds);
  return p;
}

std::function<void(std::string_view, std::int64_t, std::int64_t)> progress_printer(const std::string& stage) {
  auto current = std::make_shared<std::unique_ptr<Progress>>();
  auto phase_name = std::make_shared<std::string>();
  return [=](std::string_view phase, std::int64_t done, std::int64_t total) {
    if (!*current || *phase_name != phase) {
      if (*current) (*current)->finish();
      *phase_name = std::string(phase);
      *current = std::make_unique<Progress>(stage + " " + std::string(phase), total);
    }
    (*current)->update(done);
  };
}

}  // namespace fragsim::stagelib
