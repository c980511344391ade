#include "fragsim/analysis/fits.hpp"

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit_nlinear.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <stdexcept>

namespace fragsim::analysis {

std::string_view to_string(FitStatus s) {
  switch (s) {
    case FitStatus::ok: return "ok";
    case FitStatus::not_fragmented: return "not_fragmented";
    case FitStatus::insufficient_data: return "insufficient_data";
    case FitStatus::failed: return "failed";
    case FitStatus::out_of_limits: return "out_of_limits";
  }
  return "failed";
}

const Estimate& FitResult::param(std::string_view name) const {
  for (const Estimate& e : params)
    if (e.name == name) return e;
  throw std::out_of_range("FitResult: no parameter '" + std::string(name) + "'");
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

FitResult refused(FitStatus status, std::string note, double lo = 0.0, double hi = 0.0) {
  FitResult r;
  r.status = status;
  r.note = std::move(note);
  r.range_lo = lo;
  r.range_hi = hi;
  return r;
}

// ---- GSL nonlinear least squares -------------------------------------------------------------

/// Residuals f (n) and, when J is not null, the Jacobian (n x p, row-major) at x (p).
using Residuals = std::function<void(const double* x, double* f, double* J)>;

struct Problem {
  std::size_t n, p;
  Residuals eval;
};

struct Solution {
  std::vector<double> x;
  bool converged = false;
  std::string note;
  std::vector<double> f;  ///< residuals at x
  std::vector<double> J;  ///< Jacobian at x, row-major
};

/// GSL's default error handler aborts; the fits report errors through return codes instead.
class GslErrorsOff {
 public:
  GslErrorsOff() : previous_(gsl_set_error_handler_off()) {}
  ~GslErrorsOff() { gsl_set_error_handler(previous_); }
  GslErrorsOff(const GslErrorsOff&) = delete;
  GslErrorsOff& operator=(const GslErrorsOff&) = delete;

 private:
  gsl_error_handler_t* previous_;
};

int gsl_f(const gsl_vector* xv, void* data, gsl_vector* fv) {
  const auto& P = *static_cast<const Problem*>(data);
  std::vector<double> x(P.p), f(P.n);
  for (std::size_t j = 0; j < P.p; ++j) x[j] = gsl_vector_get(xv, j);
  P.eval(x.data(), f.data(), nullptr);
  for (std::size_t i = 0; i < P.n; ++i) {
    if (!std::isfinite(f[i])) return GSL_EDOM;
    gsl_vector_set(fv, i, f[i]);
  }
  return GSL_SUCCESS;
}

int gsl_df(const gsl_vector* xv, void* data, gsl_matrix* Jm) {
  const auto& P = *static_cast<const Problem*>(data);
  std::vector<double> x(P.p), f(P.n), J(P.n * P.p);
  for (std::size_t j = 0; j < P.p; ++j) x[j] = gsl_vector_get(xv, j);
  P.eval(x.data(), f.data(), J.data());
  for (std::size_t i = 0; i < P.n; ++i)
    for (std::size_t j = 0; j < P.p; ++j) {
      if (!std::isfinite(J[i * P.p + j])) return GSL_EDOM;
      gsl_matrix_set(Jm, i, j, J[i * P.p + j]);
    }
  return GSL_SUCCESS;
}

Solution solve(const Problem& P, const std::vector<double>& x0, int max_iterations) {
  GslErrorsOff guard;
  Solution s;
  gsl_multifit_nlinear_fdf fdf;
  fdf.f = gsl_f;
  fdf.df = gsl_df;
  fdf.fvv = nullptr;
  fdf.n = P.n;
  fdf.p = P.p;
  fdf.params = const_cast<Problem*>(&P);
  gsl_multifit_nlinear_parameters params = gsl_multifit_nlinear_default_parameters();  // LM, scale "more"
  gsl_multifit_nlinear_workspace* w =
      gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &params, P.n, P.p);
  if (!w) {
    s.note = "gsl_multifit_nlinear_alloc failed";
    return s;
  }
  gsl_vector_const_view xv = gsl_vector_const_view_array(x0.data(), P.p);
  int status = gsl_multifit_nlinear_init(&xv.vector, &fdf, w);
  int info = 0;
  if (status == GSL_SUCCESS)
    status = gsl_multifit_nlinear_driver(static_cast<std::size_t>(max_iterations), 1e-10, 1e-12, 1e-14, nullptr,
                                         nullptr, &info, w);
  const gsl_vector* x = gsl_multifit_nlinear_position(w);
  s.x.resize(P.p);
  for (std::size_t j = 0; j < P.p; ++j) s.x[j] = gsl_vector_get(x, j);
  s.f.resize(P.n);
  s.J.resize(P.n * P.p);
  bool finite = std::all_of(s.x.begin(), s.x.end(), [](double v) { return std::isfinite(v); });
  if (finite) {
    P.eval(s.x.data(), s.f.data(), s.J.data());
    finite = std::all_of(s.f.begin(), s.f.end(), [](double v) { return std::isfinite(v); }) &&
             std::all_of(s.J.begin(), s.J.end(), [](double v) { return std::isfinite(v); });
  }
  if (status == GSL_ENOPROG && finite) {
    // No further progress: accept when the gradient J^T f is small on the scale of the objective
    // (the minimum reached to working precision), as GSL's own gtol test would with a looser tol.
    double phi = 0.0, gmax = 0.0;
    for (double v : s.f) phi += 0.5 * v * v;
    for (std::size_t j = 0; j < P.p; ++j) {
      double g = 0.0;
      for (std::size_t i = 0; i < P.n; ++i) g += s.J[i * P.p + j] * s.f[i];
      gmax = std::max(gmax, std::abs(g) * std::max(std::abs(s.x[j]), 1.0));
    }
    if (gmax <= 1e-6 * std::max(phi, 1.0)) status = GSL_SUCCESS;
  }
  s.converged = status == GSL_SUCCESS && finite;
  if (!s.converged) s.note = std::string("solver: ") + (finite ? gsl_strerror(status) : "non-finite values");
  gsl_multifit_nlinear_free(w);
  return s;
}

/// Inverse of a symmetric positive definite matrix; false when (numerically) singular.
bool invert_spd(const Eigen::MatrixXd& a, Eigen::MatrixXd& inverse) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(a);
  if (es.info() != Eigen::Success) return false;
  const auto& ev = es.eigenvalues();
  if (!(ev.minCoeff() > 1e-12 * std::abs(ev.maxCoeff()))) return false;
  inverse = es.eigenvectors() * ev.cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
  return inverse.allFinite();
}

// ---- binned Poisson likelihood ---------------------------------------------------------------

/// Density F(m; x) and its gradient in x (p values) written to grad.
using Density = std::function<double(double m, const double* x, double* grad)>;

constexpr double kGaussNodes[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526};
constexpr double kGaussWeights[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538};

/// mu_k = N * integral of F over bin k (Gauss–Legendre in ln m) and d mu_k / dx (p values).
double bin_expectation(const Density& F, std::size_t p, const double* x, double lo, double hi, double N, double* grad) {
  const double a = std::log(lo), b = std::log(hi);
  const double half = 0.5 * (b - a), mid = 0.5 * (a + b);
  double mu = 0.0;
  std::vector<double> g(p);
  for (std::size_t j = 0; j < p; ++j) grad[j] = 0.0;
  for (int q = 0; q < 4; ++q) {
    const double m = std::exp(mid + half * kGaussNodes[q]);
    const double w = N * half * kGaussWeights[q] * m;
    mu += w * F(m, x, g.data());
    for (std::size_t j = 0; j < p; ++j) grad[j] += w * g[j];
  }
  return mu;
}

struct BinnedSolution {
  bool ok = false;
  std::string note;
  std::vector<double> x;
  Eigen::MatrixXd cov;
  double deviance = 0.0;
};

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

double sd(const Eigen::MatrixXd& cov, int j) { return std::sqrt(std::max(cov(j, j), 0.0)); }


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
}  // namespace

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

// ---- power law, maximum likelihood -----------------------------------------------------------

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
    // E_beta[w] increases with beta = 1 - tau: bisection for E_beta[w] = mean_u.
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
    for (int k = 0; k < 200 && b_hi - b_lo > 1e-13 * std::max(1.0, std::abs(b_lo)); ++k) {
      const double b = 0.5 * (b_lo + b_hi);
      truncated_log_moments(b, L, mean, var);
      (mean < mean_u ? b_lo : b_hi) = b;
    }
    const double beta = 0.5 * (b_lo + b_hi);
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

// ---- power law, binned -----------------------------------------------------------------------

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

// ---- combined law (SPEC §5.10) ---------------------------------------------------------------

namespace {
/// ok when tau, m_o, m_l and k_l lie inside the plausible limits, out_of_limits (values kept) if not.
void set_status_from_limits(FitResult& r, double tau, double m_o, double m_l, double k_l,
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

// ---- the study's two-part fit (SPEC §5.10, issue 15) -----------------------------------------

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

// ---- Q3 Weibull ------------------------------------------------------------------------------

FitResult fit_q3_weibull(const Q3Curve& c, double shape_start, int max_iterations, const Q3Limits& lim,
                         double size_lo, double size_hi) {
  std::vector<double> size, mid;  // the points in [size_lo, size_hi]
  for (std::size_t j = 0; j < c.size.size(); ++j)
    if (c.size[j] >= size_lo && c.size[j] <= size_hi) {
      size.push_back(c.size[j]);
      mid.push_back(c.mid[j]);
    }
  const std::size_t n = size.size();
  const double lo = n ? size.front() : size_lo, hi = n ? size.back() : size_hi;
  if (n < 4)
    return refused(FitStatus::insufficient_data, std::to_string(n) + " distinct sizes in [" + std::to_string(size_lo) +
                       ", " + std::to_string(size_hi) + "], need 4", lo, hi);
  double sc0 = c.size.back();
  for (std::size_t j = 0; j < c.size.size(); ++j)
    if (c.q3[j] >= 1.0 - std::exp(-1.0)) {
      sc0 = c.size[j];
      break;
    }
  // x = (ln s_c, ln k); Q = 1 - exp(-z), z = (s/s_c)^k.
  Problem P{n, 2, [&](const double* x, double* f, double* J) {
              const double k = std::exp(x[1]);
              for (std::size_t j = 0; j < n; ++j) {
                const double lr = std::log(size[j]) - x[0];
                const double z = std::exp(k * lr);
                const double e = std::exp(-z);
                f[j] = (1.0 - e) - mid[j];
                if (J) {
                  J[2 * j] = -e * k * z;
                  J[2 * j + 1] = e * z * k * lr;
                }
              }
            }};
  const Solution s = solve(P, {std::log(sc0), std::log(shape_start)}, max_iterations);
  FitResult r;
  r.range_lo = lo;
  r.range_hi = hi;
  r.n_points = static_cast<std::int64_t>(n);
  r.dof = r.n_points - 2;
  if (!s.converged) {
    r.status = FitStatus::failed;
    r.note = s.note;
    return r;
  }
  double ssr = 0.0;
  for (double v : s.f) ssr += v * v;
  Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>> J(s.J.data(), static_cast<Eigen::Index>(n), 2);
  Eigen::MatrixXd cov;
  if (!invert_spd(J.transpose() * J, cov)) {
    r.status = FitStatus::failed;
    r.note = "singular least-squares Jacobian";
    return r;
  }
  cov *= ssr / static_cast<double>(std::max<std::int64_t>(r.dof, 1));
  r.status = FitStatus::ok;
  r.objective = ssr;
  const double sc = std::exp(s.x[0]), k = std::exp(s.x[1]);
  r.params = {{"s_c", sc, sc * sd(cov, 0)}, {"k_s", k, k * sd(cov, 1)}};
  if (!(sc >= lim.s_c_min && sc <= lim.s_c_max && k >= lim.k_s_min && k <= lim.k_s_max)) {
    r.status = FitStatus::out_of_limits;
    r.note = "a parameter outside the limits of params/analysis.toml [q3]";
  }
  return r;
}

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

// ---- a whole scan ----------------------------------------------------------------------------

namespace {

struct VelocityFits {
  FitResult power_law, power_law_mle, q3_weibull, combined, q3_weibull_large, two_part;
  /// In this order: the bootstrap's targets and its replicates' fits.
  std::vector<FitResult*> all() {
    return {&power_law, &power_law_mle, &q3_weibull, &combined, &q3_weibull_large, &two_part};
  }
};

struct Pooled {
  std::vector<std::vector<double>> masses, sizes;
  std::int64_t n_multi = 0;  ///< realizations with two or more fragments
};

Pooled pool(const std::vector<const ImpactFragments*>& rs, std::span<const std::size_t> pick) {
  Pooled p;
  for (std::size_t i : pick) {
    const ImpactFragments& r = *rs[i];
    p.masses.push_back(r.mass_fraction);
    std::vector<double> s;
    for (double m : r.mass_fraction) s.push_back(std::cbrt(m));
    p.sizes.push_back(std::move(s));
    p.n_multi += r.mass_fraction.size() >= 2;
  }
  return p;
}

VelocityFits fit_velocity(const Pooled& p, std::span<const double> edges, double n_particles, const AnalysisConfig& c,
                          const VelocityFits* start) {
  VelocityFits f;
  const double lo = c.range_min_particles / n_particles, hi = c.range_max_mass;
  if (p.n_multi == 0) {
    const std::string note = "no realization broke into two or more fragments";
    for (FitResult* r : f.all()) *r = refused(FitStatus::not_fragmented, note);
    return f;
  }
  const MassHistogram h = mass_histogram(p.masses, edges);
  const BinnedCounts counts{h.edges, h.counts, h.n_fragments};
  const auto has = [](const VelocityFits* s, FitResult VelocityFits::*m) { return s && (s->*m).has_values(); };
  const double tau0 = has(start, &VelocityFits::power_law) ? start->power_law.param("tau").value : c.combined_start.tau;
  f.power_law = fit_power_law_binned(counts, lo, hi, c.min_fragments, tau0, c.max_iterations);
  // The MLE on the same bins' range as the binned fit (or the rule's range when that is empty).
  const auto [first, last] = bins_within(edges, lo, hi);
  const double mlo = last > first ? edges[first] : lo, mhi = last > first ? edges[last] : hi;
  std::vector<double> all;
  for (const auto& m : p.masses) all.insert(all.end(), m.begin(), m.end());
  f.power_law_mle = power_law_mle(all, mlo, mhi, c.min_fragments);
  const double k0 = has(start, &VelocityFits::q3_weibull) ? start->q3_weibull.param("k_s").value : c.q3_shape_start;
  const Q3Curve q3 = q3_curve(p.sizes, p.masses);
  f.q3_weibull = fit_q3_weibull(q3, k0, c.max_iterations, c.q3_limits);
  const double kl0 =
      has(start, &VelocityFits::q3_weibull_large) ? start->q3_weibull_large.param("k_s").value : c.q3_shape_start;
  f.q3_weibull_large = fit_q3_weibull(q3, kl0, c.max_iterations, c.q3_limits, c.q3_large_size_lo, c.q3_large_size_hi);
  CombinedStart cs = c.combined_start;
  if (has(start, &VelocityFits::combined)) {
    const FitResult& s = start->combined;
    cs = {s.param("tau").value, s.param("m_o").value, s.param("m_l").value, s.param("k_l").value};
  }
  f.combined = fit_combined(counts, c.combined_min_particles / n_particles, c.min_fragments, cs, c.combined_limits,
                            c.max_iterations, start != nullptr);
  CombinedStart ts = c.combined_start;
  if (has(start, &VelocityFits::two_part)) {
    const FitResult& s = start->two_part;
    ts = {s.param("tau").value, s.param("m_o").value, s.param("m_l").value, s.param("k_l").value};
  }
  f.two_part = fit_two_part(counts, c.two_part_min_particles / n_particles, c.two_part_split_mass, c.min_fragments,
                            c.two_part_min_large_fragments, ts, c.combined_limits, c.max_iterations, start != nullptr);
  return f;
}

Regimes regimes_of(const std::vector<const ImpactFragments*>& rs, std::span<const std::size_t> pick, double level) {
  Regimes g;
  std::vector<double> largest, second, m2m1, count;
  for (std::size_t i : pick) {
    const FragmentSummary s = summarize(rs[i]->mass_fraction, rs[i]->particles);
    largest.push_back(s.largest);
    second.push_back(s.second);
    m2m1.push_back(s.m2_over_m1);
    count.push_back(static_cast<double>(s.n_fragments));
    g.n_not_fragmented += s.n_fragments < 2;
    g.n_below_level += s.largest < level;
  }
  g.n_realizations = static_cast<std::int64_t>(pick.size());
  g.largest = mean_and_se(largest);
  g.second = mean_and_se(second);
  g.m2_over_m1 = mean_and_se(m2m1);
  g.n_fragments = mean_and_se(count);
  return g;
}

std::vector<std::size_t> all_of(std::size_t n) {
  std::vector<std::size_t> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = i;
  return v;
}

}  // namespace

StudyAnalysis analyze_study(std::vector<ImpactFragments> impacts, const AnalysisConfig& c) {
  if (impacts.empty()) throw std::invalid_argument("analyze_study: no impacts");
  std::sort(impacts.begin(), impacts.end(), [](const ImpactFragments& a, const ImpactFragments& b) {
    return a.speed_m_s != b.speed_m_s ? a.speed_m_s < b.speed_m_s : a.realization_seed < b.realization_seed;
  });
  const std::int64_t n_particles = impacts.front().n_particles;
  double smallest = 1.0;
  for (const ImpactFragments& r : impacts) {
    if (r.n_particles != n_particles)
      throw std::invalid_argument("analyze_study: impacts of specimens with different particle counts (" +
                                  std::to_string(n_particles) + ", " + std::to_string(r.n_particles) + ")");
    if (r.mass_fraction.empty() || r.mass_fraction.size() != r.particles.size())
      throw std::invalid_argument("analyze_study: an impact without fragments");
    for (double m : r.mass_fraction) {
      if (!(m > 0.0 && m <= 1.0)) throw std::invalid_argument("analyze_study: mass fraction outside (0, 1]");
      smallest = std::min(smallest, m);
    }
  }
  StudyAnalysis out;
  out.n_impacts = static_cast<std::int64_t>(impacts.size());
  out.edges = log_bin_edges(smallest, 1.0, c.bins_per_decade);
  // Group by speed.
  std::vector<std::vector<const ImpactFragments*>> groups;
  for (const ImpactFragments& r : impacts) {
    if (groups.empty() || groups.back().front()->speed_m_s != r.speed_m_s) groups.emplace_back();
    groups.back().push_back(&r);
  }
  const auto N = static_cast<double>(n_particles);
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const auto& rs = groups[g];
    VelocityAnalysis va;
    va.speed_m_s = rs.front()->speed_m_s;
    const auto every = all_of(rs.size());
    va.regimes = regimes_of(rs, every, c.largest_level);
    const Pooled p = pool(rs, every);
    va.histogram = mass_histogram(p.masses, out.edges);
    va.q3 = q3_curve(p.sizes, p.masses);
    VelocityFits full = fit_velocity(p, out.edges, N, c, nullptr);
    const auto min_r = static_cast<std::size_t>(std::max<std::int64_t>(2, c.bootstrap_min_realizations));
    if (rs.size() >= min_r && c.bootstrap_resamples > 0 && p.n_multi > 0) {
      Rng rng(stream_seed(c.bootstrap_seed, g));
      const std::vector<FitResult*> targets = full.all();
      bootstrap_fits(targets, rs.size(), c.bootstrap_resamples, rng, c.confidence, [&](std::span<const std::size_t> pick) {
        VelocityFits f = fit_velocity(pool(rs, pick), out.edges, N, c, &full);
        std::vector<FitResult> fits;
        for (FitResult* r : f.all()) fits.push_back(std::move(*r));
        return fits;
      });
    }
    va.power_law = full.power_law;
    va.power_law_mle = full.power_law_mle;
    va.q3_weibull = full.q3_weibull;
    va.combined = full.combined;
    va.q3_weibull_large = full.q3_weibull_large;
    va.two_part = full.two_part;
    out.velocities.push_back(std::move(va));
  }
  // v_th by both rules and the study's definitions, bootstrap over the realizations of every
  // speed at once (the same replicates for all).
  std::vector<double> speeds, largest, second, m2m1;
  for (const VelocityAnalysis& v : out.velocities) {
    speeds.push_back(v.speed_m_s);
    largest.push_back(v.regimes.largest.mean);
    second.push_back(v.regimes.second.mean);
    m2m1.push_back(v.regimes.m2_over_m1.mean);
  }
  ThresholdDefinitions& defs = out.definitions;
  defs.onset.estimate = level_crossing_speed(speeds, largest, c.onset_level);
  defs.second_peak.estimate = peak_speed(speeds, second);
  defs.m2m1_peak.estimate = peak_speed(speeds, m2m1);
  out.two_part_split_edge = split_edge(out.edges, c.two_part_split_mass);
  const ThresholdRule other = c.rule == ThresholdRule::m2m1_peak ? ThresholdRule::largest_level : ThresholdRule::m2m1_peak;
  out.threshold.rule = c.rule;
  out.threshold_other.rule = other;
  out.threshold.estimate = threshold_velocity(speeds, largest, m2m1, c.rule, c.largest_level);
  out.threshold_other.estimate = threshold_velocity(speeds, largest, m2m1, other, c.largest_level);
  const auto min_r = static_cast<std::size_t>(std::max<std::int64_t>(2, c.bootstrap_min_realizations));
  const bool resamplable = std::all_of(groups.begin(), groups.end(), [&](const auto& g) { return g.size() >= min_r; });
  if (resamplable && c.bootstrap_resamples > 0) {
    Rng rng(stream_seed(c.bootstrap_seed, groups.size()));
    std::vector<double> a, b, onset, second_peak, m2m1_peak;
    const auto keep = [](const ThresholdEstimate& e, std::vector<double>& v) {
      if (e.status == ThresholdStatus::ok) v.push_back(e.speed_m_s);
    };
    for (std::int64_t k = 0; k < c.bootstrap_resamples; ++k) {
      std::vector<double> L, S, M;
      for (const auto& rs : groups) {
        const Regimes r = regimes_of(rs, resample(rng, rs.size()), c.largest_level);
        L.push_back(r.largest.mean);
        S.push_back(r.second.mean);
        M.push_back(r.m2_over_m1.mean);
      }
      keep(threshold_velocity(speeds, L, M, c.rule, c.largest_level), a);
      keep(threshold_velocity(speeds, L, M, other, c.largest_level), b);
      keep(level_crossing_speed(speeds, L, c.onset_level), onset);
      keep(peak_speed(speeds, S), second_peak);
      keep(peak_speed(speeds, M), m2m1_peak);
    }
    for (auto [t, v] : {std::pair<ScanSpeed*, std::vector<double>*>{&out.threshold, &a}, {&out.threshold_other, &b},
                        {&defs.onset, &onset}, {&defs.second_peak, &second_peak}, {&defs.m2m1_peak, &m2m1_peak}}) {
      t->boot_resamples = c.bootstrap_resamples;
      t->boot_valid = static_cast<std::int64_t>(v->size());
      if (t->estimate.status == ThresholdStatus::ok && v->size() >= 2) {
        t->bootstrapped = true;
        t->boot = percentile_interval(*v, c.confidence);
      }
    }
  }
  return out;
}

}  // namespace fragsim::analysis
