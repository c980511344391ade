// The fit stage's analysis configuration from params/analysis.toml (scope "analysis"), read where
// a stage analyses a velocity scan as fit does: fit itself and the tradeoff's realization study.
#pragma once

#include "fragsim/analysis/fits.hpp"
#include "fragsim/io/params.hpp"

namespace fragsim::stagelib {

/// Every "analysis.*" key the fit stage reads outside [cracks], [first_damage] and [run_length]
/// (label's sections, read by read_cracks_params and read_run_length_params); a bad value fails
/// with a ParamError naming the file and key.
analysis::AnalysisConfig read_analysis_config(io::ParamReader& r);

}  // namespace fragsim::stagelib
