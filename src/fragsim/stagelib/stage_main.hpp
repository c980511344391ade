// What every stage main shares: the command line (params, scale, inputs, output), loading and
// checking the parameters, provenance, and turning any failure into one clear message and a
// non-zero exit (the artifact writer guarantees no half-written target).
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "fragsim/engine/phase_times.hpp"
#include "fragsim/io/artifact.hpp"
#include "fragsim/io/params.hpp"

namespace fragsim::stagelib {

struct StageArgs {
  std::vector<std::filesystem::path> params;  ///< base files, each its own section
  std::optional<std::filesystem::path> scale;  ///< counts and sizes override
  /// overlays after the scale, in order: a model variant (params/variants/) and a preset
  /// (params/preset/), each overriding existing keys
  std::vector<std::filesystem::path> variants;
  /// "dotted.key=toml value" overrides of existing keys, after the variant, in order (--set): one
  /// knob changed from the command line, as the speed-accuracy map's rules do
  std::vector<std::string> sets;
  std::vector<std::filesystem::path> inputs;   ///< input artifacts
  std::filesystem::path output;
  int threads = 0;  ///< OpenMP threads (0: OMP_NUM_THREADS or all cores)
};

/// What a stage's body tells its cost record beyond wall and CPU time.
struct CostNotes {
  std::optional<std::int64_t> resumed_from_step;  ///< the run resumed from a checkpoint there
  std::optional<PhaseTimes> phase_times;          ///< where the wall time went (phase_*_s)
};

/// Parses the common options plus the stage's own (added by `extra`), then runs `body`.
/// Exit codes: 0 done, 1 a failure (message on stderr naming file/key), 2 bad command line.
/// Idle OpenMP threads spin unless OMP_WAIT_POLICY=passive, which the Makefile exports: set it
/// when several stages share the cores outside make.
int run_stage(const std::string& stage, int argc, char** argv,
              const std::function<void(CLI::App&, StageArgs&)>& extra,
              const std::function<void(const StageArgs&, CostNotes&)>& body);

/// `<artifact>.cost` beside a finished artifact (TOML: stage, wall_s, cpu_s, threads, cpu_model,
/// and resumed_from_step when the run resumed from a checkpoint): what the run that wrote it
/// cost. Outside the artifact, so that its content hash stays reproducible; a resumed run records
/// its last segment only (and says so). run_stage writes it.
void write_cost_record(const std::string& stage, const std::filesystem::path& artifact,
                       double wall_s, double cpu_s, int threads, const CostNotes& notes = {});

/// Removes the temporaries an interrupted run of the same target left beside `output`
/// (`<output>.tmp.<pid>`, `<output>.ckpt.tmp.<pid>`, `<stem>.xmf.tmp.<pid>` of a process that no
/// longer exists, and `<output>.cost.tmp`), each with a message. run_stage calls it first.
void remove_stale_temporaries(const std::filesystem::path& output);

/// The parameter sections (dotted prefixes) stage `stage` reads; `variant` is the specimen
/// ("sphere", "bar") for pack and bond. The stage's ParamReader scope, and what its parameter
/// stamp in the DAG covers (fragsim-params): one list for both.
std::vector<std::string> stage_param_scope(std::string_view stage, std::string_view variant = {});

/// Every stage's scopes together, and the DAG's impact.design: what some reader reads.
std::vector<std::string> all_param_scopes();

/// Applies "dotted.key=toml value" overrides (--set) in order; a malformed one, or one naming a
/// key no loaded file has, fails naming the option and the key.
void apply_set_overrides(io::ParamSet& set, const std::vector<std::string>& sets);

/// Loads args.params (+ scale, + variants, + --set) for a stage that depends on exactly those files, and
/// refuses keys no stage reads (ParamSet::refuse_keys_outside).
io::ParamSet load_stage_params(const StageArgs& args);

/// Provenance of the artifact a stage writes (schema is filled by the schema's writer).
io::Provenance make_provenance(const std::string& stage, const io::ParamReader& params,
                               const std::vector<io::InputArtifact>& inputs,
                               std::map<std::string, std::uint64_t> seeds);

/// Prints a progress line for long phases (percent, rate, ETA) under the stage's name.
std::function<void(std::string_view, std::int64_t, std::int64_t)> progress_printer(const std::string& stage);

}  // namespace fragsim::stagelib
