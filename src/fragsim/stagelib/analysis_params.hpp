// What a stage that analyses a velocity scan as fit does needs (fit itself and the tradeoff's
// realization study): the analysis configuration from params/analysis.toml (scope "analysis") and
// each fragments artifact's record as the analysis reads it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fragsim/analysis/fits.hpp"
#include "fragsim/io/params.hpp"
#include "fragsim/stagelib/fragments_artifact.hpp"

namespace fragsim::stagelib {

/// Every "analysis.*" key the fit stage reads outside [cracks], [first_damage] and [run_length]
/// (label's sections, read by read_cracks_params and read_run_length_params); a bad value fails
/// with a ParamError naming the file and key.
analysis::AnalysisConfig read_analysis_config(io::ParamReader& r);

/// The label stage's parameters, typed: its scope and its reader together.
struct LabelStageConfig {
  static std::vector<std::string> scope() { return {"analysis.cracks", "analysis.first_damage", "analysis.run_length"}; }
  CracksParams cracks;
  RunLengthParams run_length;
};
/// Reads every key of LabelStageConfig::scope() and finishes the reader.
LabelStageConfig read_label_config(io::ParamReader& r);

/// The fit stage's parameters: all of params/analysis.toml (label's sections checked too).
struct FitStageConfig {
  static std::vector<std::string> scope() { return {"analysis"}; }
  analysis::AnalysisConfig analysis;
  CracksParams cracks;  ///< label's section, compared with each fragments artifact's
};
/// Reads every key of FitStageConfig::scope() and finishes the reader.
FitStageConfig read_fit_config(io::ParamReader& r);

/// The tradeoff stage's parameters: [tradeoff.analysis], [tradeoff.scan] and the fit's analysis.
struct TradeoffStageConfig {
  static std::vector<std::string> scope() { return {"tradeoff.analysis", "tradeoff.scan", "analysis"}; }
  int bins_per_decade = 0;
  double significance = 0.0;
  std::vector<double> vth_se_targets_m_s, tau_se_targets;
  std::int64_t scan_realizations = 0;
  std::vector<std::int64_t> scan_subsets;  ///< each within [bootstrap_min_realizations, scan_realizations]
  analysis::AnalysisConfig fit;
};
/// Reads every key of TradeoffStageConfig::scope() and finishes the reader.
TradeoffStageConfig read_tradeoff_config(io::ParamReader& r);

/// One impact's fragments as analyze_study reads them.
analysis::ImpactFragments impact_fragments(const FragmentsRecord& f);

}  // namespace fragsim::stagelib
