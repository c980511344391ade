// What every fit shares: the status names, the refused result, and the GSL nonlinear least-squares
// solver (trust region, Levenberg–Marquardt) with the inverse of its covariance matrices.
#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit_nlinear.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "fragsim/analysis/fits_internal.hpp"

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

namespace detail {

FitResult refused(FitStatus status, std::string note, double lo, double hi) {
  FitResult r;
  r.status = status;
  r.note = std::move(note);
  r.range_lo = lo;
  r.range_hi = hi;
  return r;
}

namespace {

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

}  // namespace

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

double sd(const Eigen::MatrixXd& cov, int j) { return std::sqrt(std::max(cov(j, j), 0.0)); }

}  // namespace detail
}  // namespace fragsim::analysis
