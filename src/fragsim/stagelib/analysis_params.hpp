// What a stage that analyses a velocity scan as fit does needs (fit itself and the tradeoff's
// realization study): the analysis configuration from params/analysis.toml (scope "analysis") and
// each fragments artifact's record as the analysis reads it.
#pragma once

#include "fragsim/analysis/fits.hpp"
#include "fragsim/io/params.hpp"
#include "fragsim/stagelib/fragments_artifact.hpp"

namespace fragsim::stagelib {

/// Every "analysis.*" key the fit stage reads outside [cracks], [first_damage] and [run_length]
/// (label's sections, read by read_cracks_params and read_run_length_params); a bad value fails
/// with a ParamError naming the file and key.
analysis::AnalysisConfig read_analysis_config(io::ParamReader& r);

/// One impact's fragments as analyze_study reads them.
analysis::ImpactFragments impact_fragments(const FragmentsRecord& f);

}  // namespace fragsim::stagelib
