#include "fragsim/stagelib/stage_main.hpp"

#include "fragsim/stagelib/analysis_params.hpp"
#include "fragsim/stagelib/bond_config.hpp"
#include "fragsim/stagelib/impact_config.hpp"
#include "fragsim/stagelib/pack_config.hpp"
#include "fragsim/stagelib/tensile_settings.hpp"

#include <omp.h>

#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>

#include "fragsim/io/code_version.hpp"
#include "fragsim/stagelib/analysis_params.hpp"
#include "fragsim/stagelib/bond_config.hpp"
#include "fragsim/stagelib/impact_config.hpp"
#include "fragsim/stagelib/pack_config.hpp"
#include "fragsim/stagelib/tensile_settings.hpp"
#include "fragsim/util/progress.hpp"

namespace fragsim::stagelib {

namespace {
std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      return colon == std::string::npos ? line : line.substr(line.find_first_not_of(' ', colon + 1));
    }
  return "unknown";
}

/// The process's peak resident set (MiB; Linux reports ru_maxrss in KiB).
double peak_memory_MiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

double process_cpu_s() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}
}  // namespace

void remove_stale_temporaries(const std::filesystem::path& output) {
  namespace fs = std::filesystem;
  const fs::path folder = output.parent_path().empty() ? fs::path(".") : output.parent_path();
  const std::string name = output.filename().string();
  const std::string stem = output.stem().string();
  const std::string prefixes[] = {name + ".tmp.", name + ".ckpt.tmp.", stem + ".xmf.tmp."};
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const std::string file = entry.path().filename().string();
    bool stale = file == name + ".cost.tmp";  // written and renamed by this process only
    for (const std::string& prefix : prefixes) {
      if (file.size() <= prefix.size() || file.compare(0, prefix.size(), prefix) != 0) continue;
      const std::string pid_text = file.substr(prefix.size());
      if (pid_text.find_first_not_of("0123456789") != std::string::npos || pid_text.size() > 9) continue;
      const pid_t pid = static_cast<pid_t>(std::stol(pid_text));
      // A process of that id on this host still writing it keeps it (kill 0 probes, sends nothing).
      if (pid != ::getpid() && (::kill(pid, 0) != 0 && errno == ESRCH)) stale = true;
    }
    if (stale && fs::remove(entry.path(), ec))
      std::fprintf(stderr, "removed %s, a temporary left by an interrupted run\n", entry.path().string().c_str());
  }
}

void write_cost_record(const std::string& stage, const std::filesystem::path& artifact,
                       double wall_s, double cpu_s, int threads, const CostNotes& notes) {
  const std::filesystem::path target = artifact.string() + ".cost";
  const std::filesystem::path tmp = target.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << "stage = \"" << stage << "\"\n"
        << "wall_s = " << wall_s << "\n"
        << "cpu_s = " << cpu_s << "\n"
        << "threads = " << threads << "\n"
        << "cpu_model = \"" << cpu_model() << "\"\n"
        << "peak_memory_MiB = " << peak_memory_MiB() << "\n";
    if (notes.resumed_from_step) out << "resumed_from_step = " << *notes.resumed_from_step << "\n";
    if (notes.phase_times) {
      const PhaseTimes& t = *notes.phase_times;
      out << "phase_neighbors_s = " << t.neighbors_s << "\nphase_beams_s = " << t.beams_s
          << "\nphase_contacts_s = " << t.contacts_s << "\nphase_integration_s = " << t.integration_s
          << "\nphase_recording_s = " << t.recording_s << "\nphase_checkpoints_s = " << t.checkpoints_s
          << "\nneighbor_builds = " << t.neighbor_builds << "\n";
    }
    if (!out) throw std::runtime_error(tmp.string() + ": cannot write the cost record");
  }
  std::filesystem::rename(tmp, target);
}

int run_stage(const std::string& stage, int argc, char** argv,
              const std::function<void(CLI::App&, StageArgs&)>& extra,
              const std::function<void(const StageArgs&, CostNotes&)>& body) {
  CLI::App app{"fragsim " + stage + " stage"};
  StageArgs args;
  app.add_option("--params", args.params, "base parameter file (repeatable)")->required()->check(CLI::ExistingFile);
  app.add_option("--scale", args.scale, "scale file overriding counts and sizes")->check(CLI::ExistingFile);
  app.add_option("--variant", args.variants,
                 "overlay after the scale, repeatable, in order: a resolution of the speed-accuracy map, a model "
                 "variant (params/variants/), a preset (params/preset/)")
      ->check(CLI::ExistingFile);
  app.add_option("--set", args.sets,
                 "override one existing key after the scale and the variant: dotted.key=value (TOML value; repeatable)");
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
    remove_stale_temporaries(args.output);
    const auto start = std::chrono::steady_clock::now();
    CostNotes notes;
    body(args, notes);
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    write_cost_record(stage, args.output, wall_s, process_cpu_s(), omp_get_max_threads(), notes);
    std::fprintf(stderr, "%s: wrote %s (%.1f s)\n", stage.c_str(), args.output.string().c_str(), wall_s);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", stage.c_str(), e.what());
    return 1;
  }
}

std::vector<std::string> stage_param_scope(std::string_view stage, std::string_view variant) {
  const std::string v(variant);
  if ((stage == "pack" || stage == "bond") && v != "sphere" && v != "bar")
    throw std::invalid_argument("stage '" + std::string(stage) + "' needs the specimen (sphere or bar), got '" + v + "'");
  if (stage == "pack") return PackStageConfig::scope(v);
  if (stage == "bond") return BondStageConfig::scope(v);
  if (stage == "calibrate") return CalibrateStageConfig::scope();
  if (stage == "survey") return SurveyStageConfig::scope();
  if (stage == "impact") return ImpactStageConfig::scope();
  if (stage == "label") return LabelStageConfig::scope();
  if (stage == "fit") return FitStageConfig::scope();
  if (stage == "tradeoff") return TradeoffStageConfig::scope();
  throw std::invalid_argument("no stage '" + std::string(stage) +
                              "' (expected pack, bond, calibrate, survey, impact, label, fit or tradeoff)");
}

std::vector<std::string> all_param_scopes() {
  // the DAG's (fragsim-params --design, --tradeoff-design)
  std::vector<std::string> all = {"impact.design", "tradeoff.elastic", "tradeoff.ensemble", "tradeoff.tensile",
                                  "tradeoff.resolution"};
  for (const char* stage : {"calibrate", "survey", "impact", "label", "fit", "tradeoff"})
    for (auto& s : stage_param_scope(stage)) all.push_back(std::move(s));
  for (const char* stage : {"pack", "bond"})
    for (const char* shape : {"sphere", "bar"})
      for (auto& s : stage_param_scope(stage, shape)) all.push_back(std::move(s));
  return all;
}

void apply_set_overrides(io::ParamSet& set, const std::vector<std::string>& sets) {
  for (const std::string& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == s.size())
      throw io::ParamError("--set '" + s + "': expected dotted.key=value (a TOML value: 0.5, true, \"verlet\")");
    set.override_value(s.substr(0, eq), s.substr(eq + 1), "--set " + s.substr(0, eq));
  }
}

io::ParamSet load_stage_params(const StageArgs& args) {
  io::ParamSet set = io::load_params(args.params, args.scale, io::OverrideScope::loaded_sections);
  for (const auto& overlay : args.variants) set.apply_overrides(overlay, io::OverrideScope::loaded_sections);
  apply_set_overrides(set, args.sets);
  set.refuse_keys_outside(all_param_scopes());
  return set;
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
