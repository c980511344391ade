// Private to fragsim_analysis: what the fit files (fits_*.cpp) share, the GSL least-squares
// solver and the binned Poisson likelihood of SPEC §5.9–5.10. Not installed, not included by any
// public header.
#pragma once

#include <gsl/gsl_errno.h>

#include <Eigen/Dense>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "fragsim/analysis/fits.hpp"

namespace fragsim::analysis::detail {

/// A result with only a status, its note and a range (a fit that was refused or not run).
FitResult refused(FitStatus status, std::string note, double lo = 0.0, double hi = 0.0);

// ---- GSL nonlinear least squares (fits_solver.cpp) -------------------------------------------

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

/// Minimises sum f_i^2 from x0 with gsl_multifit_nlinear (trust region, Levenberg–Marquardt).
Solution solve(const Problem& P, const std::vector<double>& x0, int max_iterations);

/// Inverse of a symmetric positive definite matrix; false when (numerically) singular.
bool invert_spd(const Eigen::MatrixXd& a, Eigen::MatrixXd& inverse);

/// Standard deviation of parameter j from a covariance (0 for a negative variance).
double sd(const Eigen::MatrixXd& cov, int j);

// ---- binned Poisson likelihood (fits_binned.cpp) ---------------------------------------------

/// Density F(m; x) and its gradient in x (p values) written to grad.
using Density = std::function<double(double m, const double* x, double* grad)>;

/// mu_k = N * integral of F over bin k (Gauss–Legendre in ln m) and d mu_k / dx (p values).
double bin_expectation(const Density& F, std::size_t p, const double* x, double lo, double hi, double N, double* grad);

struct BinnedSolution {
  bool ok = false;
  std::string note;
  std::vector<double> x;
  Eigen::MatrixXd cov;
  double deviance = 0.0;
};

/// Minimum Poisson deviance of F (p parameters, from x0) on bins [first, last), with the inverse
/// expected Fisher information as covariance.
BinnedSolution fit_binned(const BinnedCounts& d, std::size_t first, std::size_t last, const Density& F, std::size_t p,
                          const std::vector<double>& x0, int max_iterations);

/// The result of a binned fit over bins [first, last) of the range [rlo, rhi] with `n_params`
/// free parameters, before its status and parameters are filled in.
FitResult binned_result(double rlo, double rhi, std::size_t first, std::size_t last, std::int64_t in,
                        std::int64_t n_params);

// ---- the laws with a cut-off power law and a Weibull part (fits_combined.cpp) ----------------

/// ok when tau, m_o, m_l and k_l lie inside the plausible limits, out_of_limits (values kept) if not.
void set_status_from_limits(FitResult& r, double tau, double m_o, double m_l, double k_l,
                            const CombinedLimits& lim);

}  // namespace fragsim::analysis::detail
