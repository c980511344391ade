// The maximum-likelihood power law p(m) = m^-tau / Z(tau) on [lo, hi] (SPEC §5.9,
// VALIDATION.md §Statistics): the closed form without an upper end, the truncated law's
// likelihood equation solved by GSL's Brent root finder.
#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "fragsim/analysis/fits_internal.hpp"

namespace fragsim::analysis {

using detail::refused;

namespace {
/// For w = ln m - ln lo on [0, L] with density proportional to exp(beta w) (beta = 1 - tau):
/// E[w] and Var[w]; series for |beta L| small.
void truncated_log_moments(double beta, double L, double& mean, double& var) {
  const double t = beta * L;
  if (std::abs(t) < 1e-4) {
    mean = L * (0.5 + t / 12.0);
    var = L * L * (1.0 / 12.0 - t * t / 240.0);
    return;
  }
  mean = L * (1.0 / (-std::expm1(-t)) - 1.0 / t);
  const double sh = std::sinh(0.5 * t);
  var = L * L * (1.0 / (t * t) - 1.0 / (4.0 * sh * sh));
}

struct LikelihoodEquation {
  double L, mean_u;
};
/// E_beta[w] - mean_u: zero at the maximum-likelihood beta.
double excess_mean(double beta, void* data) {
  const auto& e = *static_cast<const LikelihoodEquation*>(data);
  double mean = 0.0, var = 0.0;
  truncated_log_moments(beta, e.L, mean, var);
  return mean - e.mean_u;
}
/// The root of excess_mean in [b_lo, b_hi] (gsl_root_fsolver_brent, to 1e-13 absolute and
/// relative); false when the interval does not bracket one or the solver fails.
bool likelihood_root(double L, double mean_u, double b_lo, double b_hi, double& beta) {
  detail::GslErrorsOff guard;
  LikelihoodEquation e{L, mean_u};
  gsl_function f{&excess_mean, &e};
  gsl_root_fsolver* s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
  if (s == nullptr) return false;
  int status = gsl_root_fsolver_set(s, &f, b_lo, b_hi);
  if (status == GSL_SUCCESS) status = GSL_CONTINUE;
  for (int k = 0; k < 200 && status == GSL_CONTINUE; ++k) {
    status = gsl_root_fsolver_iterate(s);
    if (status != GSL_SUCCESS) break;
    status = gsl_root_test_interval(gsl_root_fsolver_x_lower(s), gsl_root_fsolver_x_upper(s), 1e-13, 1e-13);
  }
  beta = gsl_root_fsolver_root(s);
  gsl_root_fsolver_free(s);
  return status == GSL_SUCCESS && std::isfinite(beta);
}
}  // namespace

FitResult power_law_mle(std::span<const double> masses, double lo, double hi, std::int64_t min_fragments) {
  if (!(lo > 0.0) || !(hi > lo)) return refused(FitStatus::insufficient_data, "empty range", lo, hi);
  std::vector<double> u;
  for (double m : masses)
    if (m >= lo && m <= hi) u.push_back(std::log(m / lo));
  const auto n = static_cast<std::int64_t>(u.size());
  if (n < std::max<std::int64_t>(min_fragments, 2))
    return refused(FitStatus::insufficient_data, std::to_string(n) + " fragments in range, need " +
                   std::to_string(std::max<std::int64_t>(min_fragments, 2)), lo, hi);
  double sum = 0.0;
  for (double v : u) sum += v;
  const double mean_u = sum / static_cast<double>(n);
  if (!(mean_u > 0.0)) return refused(FitStatus::insufficient_data, "all fragments at the lower end", lo, hi);
  FitResult r;
  r.range_lo = lo;
  r.range_hi = hi;
  r.n_points = r.n_fragments = n;
  double tau = 0.0, se = 0.0;
  if (std::isinf(hi)) {
    tau = 1.0 + 1.0 / mean_u;  // VALIDATION.md: tau = 1 + n / sum ln(m_i/m_min)
    se = (tau - 1.0) / std::sqrt(static_cast<double>(n));
  } else {
    const double L = std::log(hi / lo);
    if (!(mean_u < L)) return refused(FitStatus::insufficient_data, "all fragments at the upper end", lo, hi);
    // E_beta[w] increases with beta = 1 - tau: a bracket, then Brent's method for E_beta[w] = mean_u.
    double b_lo = -1.0, b_hi = 1.0, mean = 0.0, var = 0.0;
    for (int k = 0; k < 200; ++k) {  // bracket
      truncated_log_moments(b_lo, L, mean, var);
      if (mean < mean_u) break;
      b_lo *= 2.0;
    }
    for (int k = 0; k < 200; ++k) {
      truncated_log_moments(b_hi, L, mean, var);
      if (mean > mean_u) break;
      b_hi *= 2.0;
    }
    double beta = 0.0;
    if (!likelihood_root(L, mean_u, b_lo, b_hi, beta))
      return refused(FitStatus::failed, "no root of the likelihood equation in [" + std::to_string(b_lo) + ", " +
                     std::to_string(b_hi) + "] of 1 - tau", lo, hi);
    truncated_log_moments(beta, L, mean, var);
    tau = 1.0 - beta;
    se = 1.0 / std::sqrt(static_cast<double>(n) * var);  // Fisher information n Var[ln m]
  }
  // -log-likelihood per fragment up to the constant sum ln lo: tau mean_u' + ln Z, reported for reference.
  const double beta = 1.0 - tau;
  double lnZ;
  if (std::isinf(hi)) lnZ = -std::log(tau - 1.0);
  else {
    const double L = std::log(hi / lo);
    lnZ = std::abs(beta * L) < 1e-12 ? std::log(L) : std::log(std::expm1(beta * L) / beta);
  }
  r.objective = static_cast<double>(n) * (lnZ - beta * mean_u);
  r.status = FitStatus::ok;
  r.params = {{"tau", tau, se}};
  return r;
}

}  // namespace fragsim::analysis
