// The bootstrap of the fits over realizations (the unit of independent data): percentile
// intervals and standard deviations of the replicates' parameters.
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "fragsim/analysis/fits.hpp"

namespace fragsim::analysis {

void bootstrap_fits(std::span<FitResult* const> targets, std::size_t n_units, std::int64_t resamples, Rng& rng,
                    double confidence,
                    const std::function<std::vector<FitResult>(std::span<const std::size_t>)>& refit) {
  std::vector<std::map<std::string, std::vector<double>>> values(targets.size());
  for (FitResult* t : targets) {
    t->boot_resamples = resamples;
    t->boot_valid = 0;
  }
  for (std::int64_t b = 0; b < resamples; ++b) {
    const std::vector<std::size_t> pick = resample(rng, n_units);
    const std::vector<FitResult> fits = refit(pick);
    if (fits.size() != targets.size()) throw std::logic_error("bootstrap_fits: one fit per target expected");
    for (std::size_t t = 0; t < targets.size(); ++t) {
      if (fits[t].status != FitStatus::ok) continue;
      ++targets[t]->boot_valid;
      for (const Estimate& e : fits[t].params) values[t][e.name].push_back(e.value);
    }
  }
  for (std::size_t t = 0; t < targets.size(); ++t) {
    FitResult& target = *targets[t];
    if (!target.has_values() || target.boot_valid < 2) continue;
    for (Estimate& e : target.params) {
      const Interval iv = percentile_interval(values[t][e.name], confidence);
      e.bootstrapped = true;
      e.boot_lo = iv.lo;
      e.boot_hi = iv.hi;
      e.boot_se = iv.se;
    }
  }
}

}  // namespace fragsim::analysis
