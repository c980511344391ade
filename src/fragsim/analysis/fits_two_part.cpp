// The study's two-part fit of F(m) (SPEC §5.10): A m^-tau exp(-m/m_o) below the split edge,
// w (k_l/m_l) (m/m_l)^(k_l-1) exp(-(m/m_l)^k_l) above it, each by the binned Poisson likelihood.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "fragsim/analysis/fits_internal.hpp"

namespace fragsim::analysis {

using namespace detail;

namespace {
/// Small masses, x = (ln A, tau, ln m_o): A m^-tau exp(-m/m_o).
double cutoff_power_law_F(double m, const double* x, double* g) {
  const double lm = std::log(m), mo = std::exp(x[2]);
  const double f = std::exp(x[0] - x[1] * lm - m / mo);
  if (g) {
    g[0] = f;
    g[1] = -lm * f;
    g[2] = f * m / mo;
  }
  return f;
}
/// Large masses, x = (ln w, ln m_l, ln k_l): w (k_l/m_l)(m/m_l)^(k_l-1) exp(-(m/m_l)^k_l).
double weibull_density_F(double m, const double* x, double* g) {
  const double k = std::exp(x[2]);
  const double lr = std::log(m) - x[1];
  const double z = std::exp(k * lr);
  const double f = std::exp(x[0] + x[2] - x[1] + (k - 1.0) * lr - z);
  if (g) {
    g[0] = f;
    g[1] = f * k * (z - 1.0);
    g[2] = f * (1.0 + k * lr * (1.0 - z));
  }
  return f;
}

/// Fragments and non-empty bins in [first, last).
std::pair<std::int64_t, std::int64_t> occupancy(const BinnedCounts& d, std::size_t first, std::size_t last) {
  std::int64_t in = 0, nonempty = 0;
  for (std::size_t k = first; k < last; ++k) {
    in += d.counts[k];
    nonempty += d.counts[k] > 0;
  }
  return {in, nonempty};
}

/// x[0] (the log amplitude) set so that the model reproduces the n fragments in [first, last).
void match_count(const BinnedCounts& d, std::size_t first, std::size_t last, const Density& F, std::size_t p,
                 std::vector<double>& x, std::int64_t n) {
  std::vector<double> g(p);
  x[0] = 0.0;
  double mu = 0.0;
  for (std::size_t k = first; k < last; ++k)
    mu += bin_expectation(F, p, x.data(), d.edges[k], d.edges[k + 1], static_cast<double>(d.n_total), g.data());
  x[0] = std::log(std::max<double>(static_cast<double>(n), 1.0) / std::max(mu, 1e-300));
}
}  // namespace

double split_edge(std::span<const double> edges, double split_mass) {
  if (edges.empty() || !(split_mass > 0.0)) throw std::invalid_argument("split_edge: no edges or split mass <= 0");
  double best = edges.front();
  for (double e : edges)
    if (std::abs(std::log(e / split_mass)) < std::abs(std::log(best / split_mass))) best = e;
  return best;
}

FitResult fit_two_part(const BinnedCounts& d, double lo, double split_mass, std::int64_t min_small,
                       std::int64_t min_large, const CombinedStart& st, const CombinedLimits& lim, int max_iterations,
                       bool single_start) {
  const double es = split_edge(d.edges, split_mass);
  const auto [s_first, s_last] = bins_within(d.edges, lo, es);
  const auto [l_first, l_last] = bins_within(d.edges, es, 1.0);
  const auto [s_in, s_nonempty] = occupancy(d, s_first, s_last);
  const auto [l_in, l_nonempty] = occupancy(d, l_first, l_last);
  const double rlo = s_last > s_first ? d.edges[s_first] : lo;
  const auto refuse = [&](FitStatus status, std::string note) {
    FitResult r = refused(status, std::move(note), rlo, 1.0);
    r.range_split = es;
    return r;
  };
  const auto need = [](const char* part, std::size_t bins, std::int64_t nonempty, std::int64_t in, std::int64_t min) {
    return std::string(part) + ": " + std::to_string(bins) + " bins, " + std::to_string(nonempty) + " non-empty, " +
           std::to_string(in) + " fragments (need 4, 3, " + std::to_string(min) + ")";
  };
  if (s_last - s_first < 4 || s_nonempty < 3 || s_in < min_small)
    return refuse(FitStatus::insufficient_data, need("below the split", s_last - s_first, s_nonempty, s_in, min_small));
  if (l_last - l_first < 4 || l_nonempty < 3 || l_in < min_large)
    return refuse(FitStatus::insufficient_data, need("above the split", l_last - l_first, l_nonempty, l_in, min_large));

  // Small masses: from m_o and (unless single_start) 0.1 m_o and 10 m_o, the least deviance kept.
  const Density small_F = cutoff_power_law_F;
  std::vector<double> starts{st.m_o};
  if (!single_start) starts = {st.m_o, 0.1 * st.m_o, 10.0 * st.m_o};
  BinnedSolution small;
  std::string notes;
  for (double mo : starts) {
    std::vector<double> x0{0.0, st.tau, std::log(mo)};
    match_count(d, s_first, s_last, small_F, 3, x0, s_in);
    BinnedSolution s = fit_binned(d, s_first, s_last, small_F, 3, x0, max_iterations);
    if (!s.ok) {
      notes += (notes.empty() ? "" : "; ") + s.note;
      continue;
    }
    if (!small.ok || s.deviance < small.deviance) small = std::move(s);
  }
  if (!small.ok) return refuse(FitStatus::failed, "below the split: " + notes);
  // Large masses: the Weibull density.
  const Density large_F = weibull_density_F;
  std::vector<double> x0{0.0, std::log(st.m_l), std::log(st.k_l)};
  match_count(d, l_first, l_last, large_F, 3, x0, l_in);
  const BinnedSolution large = fit_binned(d, l_first, l_last, large_F, 3, x0, max_iterations);
  if (!large.ok) return refuse(FitStatus::failed, "above the split: " + large.note);

  FitResult r;
  r.range_lo = rlo;
  r.range_hi = d.edges[l_last];
  r.range_split = es;
  r.n_points = static_cast<std::int64_t>((s_last - s_first) + (l_last - l_first));
  r.n_fragments = s_in + l_in;
  r.dof = r.n_points - 6;
  r.objective = small.deviance + large.deviance;
  const auto& a = small.x;
  const auto& b = large.x;
  const double A = std::exp(a[0]), mo = std::exp(a[2]), w = std::exp(b[0]), ml = std::exp(b[1]), k = std::exp(b[2]);
  const Eigen::MatrixXd &ca = small.cov, &cb = large.cov;
  r.params = {{"tau", a[1], sd(ca, 1)},   {"m_o", mo, mo * sd(ca, 2)},    {"m_l", ml, ml * sd(cb, 1)},
              {"k_l", k, k * sd(cb, 2)}, {"amplitude", A, A * sd(ca, 0)}, {"weibull_weight", w, w * sd(cb, 0)}};
  set_status_from_limits(r, a[1], mo, ml, k, lim);
  return r;
}

double two_part_density(const FitResult& fit, double m) {
  if (m < fit.range_split) {
    const double x[3] = {std::log(fit.param("amplitude").value), fit.param("tau").value, std::log(fit.param("m_o").value)};
    return cutoff_power_law_F(m, x, nullptr);
  }
  const double x[3] = {std::log(fit.param("weibull_weight").value), std::log(fit.param("m_l").value),
                       std::log(fit.param("k_l").value)};
  return weibull_density_F(m, x, nullptr);
}

}  // namespace fragsim::analysis
