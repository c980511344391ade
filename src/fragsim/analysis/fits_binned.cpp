// The binned Poisson likelihood of the fits of F(m) (SPEC §5.9–5.10): bin expectations by 4-point
// Gauss–Legendre in ln m, the deviance residuals the solver minimises, the Fisher covariance.
#include <gsl/gsl_integration.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "fragsim/analysis/fits_internal.hpp"

namespace fragsim::analysis {

namespace detail {

namespace {
/// The 4-point Gauss–Legendre rule on [-1, 1], ascending nodes (GSL's table).
struct GaussLegendre4 {
  double node[4], weight[4];
};
const GaussLegendre4& gauss_legendre_4() {
  static const GaussLegendre4 rule = [] {
    GaussLegendre4 r{};
    gsl_integration_glfixed_table* table = gsl_integration_glfixed_table_alloc(4);
    if (table == nullptr) throw std::runtime_error("gsl_integration_glfixed_table_alloc failed");
    for (std::size_t q = 0; q < 4; ++q) gsl_integration_glfixed_point(-1.0, 1.0, q, &r.node[q], &r.weight[q], table);
    gsl_integration_glfixed_table_free(table);
    return r;
  }();
  return rule;
}
}  // namespace

/// mu_k = N * integral of F over bin k (Gauss–Legendre in ln m) and d mu_k / dx (p values).
double bin_expectation(const Density& F, std::size_t p, const double* x, double lo, double hi, double N, double* grad) {
  const double a = std::log(lo), b = std::log(hi);
  const double half = 0.5 * (b - a), mid = 0.5 * (a + b);
  const GaussLegendre4& rule = gauss_legendre_4();
  double mu = 0.0;
  std::vector<double> g(p);
  for (std::size_t j = 0; j < p; ++j) grad[j] = 0.0;
  for (int q = 0; q < 4; ++q) {
    const double m = std::exp(mid + half * rule.node[q]);
    const double w = N * half * rule.weight[q] * m;
    mu += w * F(m, x, g.data());
    for (std::size_t j = 0; j < p; ++j) grad[j] += w * g[j];
  }
  return mu;
}

BinnedSolution fit_binned(const BinnedCounts& d, std::size_t first, std::size_t last, const Density& F, std::size_t p,
                          const std::vector<double>& x0, int max_iterations) {
  const std::size_t n = last - first;
  const double N = static_cast<double>(d.n_total);
  // Deviance residual r_k = sign(n_k - mu_k) sqrt(2 [n_k ln(n_k/mu_k) - n_k + mu_k]), so sum r_k^2
  // is the Poisson deviance; dr/dmu = (1 - n/mu)/r, -1/sqrt(mu) in the limit r -> 0.
  Problem P{n, p, [&](const double* x, double* f, double* J) {
              std::vector<double> g(p);
              for (std::size_t k = 0; k < n; ++k) {
                const std::size_t b = first + k;
                double mu = bin_expectation(F, p, x, d.edges[b], d.edges[b + 1], N, g.data());
                mu = std::max(mu, 1e-300);
                const double c = static_cast<double>(d.counts[b]);
                const double dev = 2.0 * ((c > 0.0 ? c * std::log(c / mu) : 0.0) - c + mu);
                const double r = (c >= mu ? 1.0 : -1.0) * std::sqrt(std::max(dev, 0.0));
                f[k] = r;
                if (J) {
                  const double drdmu = std::abs(r) > 1e-8 ? (1.0 - c / mu) / r : -1.0 / std::sqrt(mu);
                  for (std::size_t j = 0; j < p; ++j) J[k * p + j] = drdmu * g[j];
                }
              }
            }};
  const Solution s = solve(P, x0, max_iterations);
  BinnedSolution out;
  out.x = s.x;
  if (!s.converged) {
    out.note = s.note;
    return out;
  }
  for (double r : s.f) out.deviance += r * r;
  Eigen::MatrixXd fisher = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(p), static_cast<Eigen::Index>(p));
  std::vector<double> g(p);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t b = first + k;
    const double mu = std::max(bin_expectation(F, p, s.x.data(), d.edges[b], d.edges[b + 1], N, g.data()), 1e-300);
    const Eigen::Map<const Eigen::VectorXd> gv(g.data(), static_cast<Eigen::Index>(p));
    fisher += gv * gv.transpose() / mu;
  }
  if (!invert_spd(fisher, out.cov)) {
    out.note = "singular Fisher information (parameters not identified by the data)";
    return out;
  }
  out.ok = true;
  return out;
}

/// The result of a binned fit over bins [first, last) of the range [rlo, rhi] with `n_params`
/// free parameters, before its status and parameters are filled in.
FitResult binned_result(double rlo, double rhi, std::size_t first, std::size_t last, std::int64_t in,
                        std::int64_t n_params) {
  FitResult r;
  r.range_lo = rlo;
  r.range_hi = rhi;
  r.n_points = static_cast<std::int64_t>(last - first);
  r.n_fragments = in;
  r.dof = r.n_points - n_params;
  return r;
}

}  // namespace detail

std::pair<std::size_t, std::size_t> bins_within(std::span<const double> edges, double lo, double hi) {
  std::size_t first = 0, last = 0;
  bool started = false;
  for (std::size_t k = 0; k + 1 < edges.size(); ++k) {
    const bool inside = edges[k] >= lo * (1.0 - 1e-9) && edges[k + 1] <= hi * (1.0 + 1e-9);
    if (inside && !started) {
      first = k;
      started = true;
    }
    if (inside) last = k + 1;
  }
  return started ? std::pair{first, last} : std::pair<std::size_t, std::size_t>{0, 0};
}

}  // namespace fragsim::analysis
