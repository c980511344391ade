// The two-parameter Weibull Q3(s) = 1 - exp(-(s/s_c)^k_s) (SPEC §5.10), least squares on the
// mid-steps of the cumulative curve.
#include <cmath>
#include <string>
#include <vector>

#include "fragsim/analysis/fits_internal.hpp"

namespace fragsim::analysis {

using namespace detail;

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

}  // namespace fragsim::analysis
