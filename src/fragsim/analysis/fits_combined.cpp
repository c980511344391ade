// The combined law of SPEC §5.10, F(m) = A m^-tau exp(-m/m_o) + w (k_l/m_l) (m/m_l)^(k_l-1)
// exp(-(m/m_l)^k_l) on the bins within [lo, 1], binned Poisson likelihood.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "fragsim/analysis/fits_internal.hpp"

namespace fragsim::analysis {

using namespace detail;

void detail::set_status_from_limits(FitResult& r, double tau, double m_o, double m_l, double k_l,
                                    const CombinedLimits& lim) {
  const auto inside = [](double v, double lower, double upper) { return v >= lower && v <= upper; };
  if (inside(tau, lim.tau_min, lim.tau_max) && inside(m_o, lim.m_o_min, lim.m_o_max) &&
      inside(m_l, lim.m_l_min, lim.m_l_max) && inside(k_l, lim.k_l_min, lim.k_l_max)) {
    r.status = FitStatus::ok;
  } else {
    r.status = FitStatus::out_of_limits;
    r.note = "a parameter outside the limits of params/analysis.toml [combined]";
  }
}

namespace {
/// x = (ln A, tau, ln m_o, ln w, ln m_l, ln k_l).
double combined_F(double m, const double* x, double* g) {
  const double lm = std::log(m);
  const double mo = std::exp(x[2]), k = std::exp(x[5]);
  const double f1 = std::exp(x[0] - x[1] * lm - m / mo);
  const double lr = lm - x[4];  // ln(m/m_l)
  const double z = std::exp(k * lr);
  const double f2 = std::exp(x[3] + x[5] - x[4] + (k - 1.0) * lr - z);
  if (g) {
    g[0] = f1;
    g[1] = -lm * f1;
    g[2] = f1 * m / mo;
    g[3] = f2;
    g[4] = f2 * k * (z - 1.0);
    g[5] = f2 * (1.0 + k * lr * (1.0 - z));
  }
  return f1 + f2;
}
}  // namespace

double combined_density(const FitResult& fit, double m) {
  const double x[6] = {std::log(fit.param("amplitude").value), fit.param("tau").value, std::log(fit.param("m_o").value),
                       std::log(fit.param("weibull_weight").value), std::log(fit.param("m_l").value),
                       std::log(fit.param("k_l").value)};
  return combined_F(m, x, nullptr);
}

FitResult fit_combined(const BinnedCounts& d, double lo, std::int64_t min_fragments, const CombinedStart& st,
                       const CombinedLimits& lim, int max_iterations, bool single_start) {
  const auto [first, last] = bins_within(d.edges, lo, 1.0);
  std::int64_t in = 0, nonempty = 0;
  for (std::size_t k = first; k < last; ++k) {
    in += d.counts[k];
    nonempty += d.counts[k] > 0;
  }
  const double rlo = last > first ? d.edges[first] : lo, rhi = last > first ? d.edges[last] : 1.0;
  if (last - first < 8 || nonempty < 4 || in < min_fragments)
    return refused(FitStatus::insufficient_data,
                   std::to_string(last - first) + " bins, " + std::to_string(nonempty) + " non-empty, " +
                       std::to_string(in) + " fragments in range (need 8, 4, " + std::to_string(min_fragments) + ")",
                   rlo, rhi);
  const Density F = combined_F;
  const double N = static_cast<double>(d.n_total);
  const auto start_from = [&](double mo) {
    // Amplitudes: the power-law part carries the fragments below m_l/3, the Weibull part the rest.
    std::vector<double> x{0.0, st.tau, std::log(mo), -700.0, std::log(st.m_l), std::log(st.k_l)}, g(6);
    double mu_small = 0.0;
    std::int64_t n_small = 0, n_large = 0;
    for (std::size_t k = first; k < last; ++k) {
      if (d.edges[k + 1] <= st.m_l / 3.0) {
        mu_small += bin_expectation(F, 6, x.data(), d.edges[k], d.edges[k + 1], N, g.data());
        n_small += d.counts[k];
      } else {
        n_large += d.counts[k];
      }
    }
    if (mu_small <= 0.0) {  // no bin below m_l/3: match the first bin
      mu_small = bin_expectation(F, 6, x.data(), d.edges[first], d.edges[first + 1], N, g.data());
      n_small = d.counts[first];
    }
    x[0] = std::log(std::max<double>(static_cast<double>(n_small), 1.0) / std::max(mu_small, 1e-300));
    x[3] = std::log(std::max<double>(static_cast<double>(n_large), 1.0) / N);
    return x;
  };
  std::vector<double> starts{st.m_o};
  if (!single_start) starts = {st.m_o, 0.1 * st.m_o, 10.0 * st.m_o};
  BinnedSolution best;
  std::string notes;
  for (double mo : starts) {
    BinnedSolution s = fit_binned(d, first, last, F, 6, start_from(mo), max_iterations);
    if (!s.ok) {
      notes += (notes.empty() ? "" : "; ") + s.note;
      continue;
    }
    if (!best.ok || s.deviance < best.deviance) best = std::move(s);
  }
  FitResult r = binned_result(rlo, rhi, first, last, in, 6);
  if (!best.ok) {
    r.status = FitStatus::failed;
    r.note = notes;
    return r;
  }
  const auto& x = best.x;
  const auto& c = best.cov;
  const double A = std::exp(x[0]), mo = std::exp(x[2]), w = std::exp(x[3]), ml = std::exp(x[4]), k = std::exp(x[5]);
  r.objective = best.deviance;
  r.params = {{"tau", x[1], sd(c, 1)},     {"m_o", mo, mo * sd(c, 2)},      {"m_l", ml, ml * sd(c, 4)},
              {"k_l", k, k * sd(c, 5)},    {"amplitude", A, A * sd(c, 0)}, {"weibull_weight", w, w * sd(c, 3)}};
  set_status_from_limits(r, x[1], mo, ml, k, lim);
  return r;
}

}  // namespace fragsim::analysis
