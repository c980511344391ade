// The power law F(m) = A m^-tau on the intermediate range (SPEC §5.9), binned Poisson likelihood.
#include <cmath>
#include <string>
#include <vector>

#include "fragsim/analysis/fits_internal.hpp"

namespace fragsim::analysis {

using namespace detail;

FitResult fit_power_law_binned(const BinnedCounts& d, double lo, double hi, std::int64_t min_fragments, double tau_start,
                               int max_iterations) {
  const auto [first, last] = bins_within(d.edges, lo, hi);
  std::int64_t in = 0, nonempty = 0;
  for (std::size_t k = first; k < last; ++k) {
    in += d.counts[k];
    nonempty += d.counts[k] > 0;
  }
  const double rlo = last > first ? d.edges[first] : lo, rhi = last > first ? d.edges[last] : hi;
  if (last - first < 3 || nonempty < 3 || in < min_fragments)
    return refused(FitStatus::insufficient_data,
                   std::to_string(last - first) + " bins, " + std::to_string(nonempty) + " non-empty, " +
                       std::to_string(in) + " fragments in range (need 3, 3, " + std::to_string(min_fragments) + ")",
                   rlo, rhi);
  const Density F = [](double m, const double* x, double* g) {
    const double f = std::exp(x[0] - x[1] * std::log(m));
    g[0] = f;
    g[1] = -std::log(m) * f;
    return f;
  };
  // Start: the amplitude that reproduces the fragments in range at tau_start.
  std::vector<double> x0{0.0, tau_start}, g(2);
  double mu0 = 0.0;
  for (std::size_t k = first; k < last; ++k)
    mu0 += bin_expectation(F, 2, x0.data(), d.edges[k], d.edges[k + 1], static_cast<double>(d.n_total), g.data());
  x0[0] = std::log(static_cast<double>(in) / mu0);
  const BinnedSolution s = fit_binned(d, first, last, F, 2, x0, max_iterations);
  FitResult r = binned_result(rlo, rhi, first, last, in, 2);
  if (!s.ok) {
    r.status = FitStatus::failed;
    r.note = s.note;
    return r;
  }
  r.status = FitStatus::ok;
  r.objective = s.deviance;
  const double A = std::exp(s.x[0]);
  r.params = {{"tau", s.x[1], sd(s.cov, 1)}, {"amplitude", A, A * sd(s.cov, 0)}};
  return r;
}

}  // namespace fragsim::analysis
