// The analysis of a tensile curve (SPEC §5.1): least-squares lines, the peak, and E, nu, strength
// and failure strain from the window before the peak.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "fragsim/scenes/tensile/tensile.hpp"

namespace fragsim::scenes {

LinearFit fit_line(std::span<const double> x, std::span<const double> y, std::span<const std::uint8_t> use) {
  if (x.size() != y.size() || (!use.empty() && use.size() != x.size()))
    throw std::invalid_argument("fit_line: x, y and use differ in length");
  auto used = [&](std::size_t i) { return use.empty() || use[i] != 0; };
  LinearFit f;
  double sx = 0.0, sy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (used(i)) {
      sx += x[i];
      sy += y[i];
      ++f.n;
    }
  if (f.n < 3) throw std::runtime_error("fit_line: fewer than 3 points");
  const double mx = sx / f.n, my = sy / f.n;
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (used(i)) {
      sxx += (x[i] - mx) * (x[i] - mx);
      sxy += (x[i] - mx) * (y[i] - my);
    }
  if (!(sxx > 0.0)) throw std::runtime_error("fit_line: x is constant over the fitted points");
  f.slope = sxy / sxx;
  f.intercept = my - f.slope * mx;
  double ssr = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (used(i)) {
      const double r = y[i] - f.intercept - f.slope * x[i];
      ssr += r * r;
    }
  f.residual_rms = std::sqrt(ssr / static_cast<double>(f.n - 2));
  f.slope_se = f.residual_rms / std::sqrt(sxx);
  return f;
}

std::size_t peak_index(std::span<const double> y) {
  if (y.empty()) throw std::invalid_argument("peak_index: empty series");
  return static_cast<std::size_t>(std::max_element(y.begin(), y.end()) - y.begin());
}

TensileResult analyse_tensile(const TensileCurve& c, const TensileWindow& w) {
  TensileResult r;
  r.peak = peak_index(c.stress_Pa);
  r.strength_Pa = c.stress_Pa[r.peak];
  r.failure_strain = c.strain[r.peak];
  r.failed = c.failed;
  if (!(r.strength_Pa > 0.0)) throw std::runtime_error("tensile analysis: the stress never became positive");
  std::vector<std::uint8_t> use(c.size(), 0);
  for (std::size_t i = 0; i <= r.peak; ++i) {
    const double s = c.stress_Pa[i];
    use[i] = s >= w.lower_fraction * r.strength_Pa && s <= w.upper_fraction * r.strength_Pa;
    r.window_points += use[i];
  }
  if (r.window_points < w.min_points) {
    std::ostringstream msg;
    msg << "tensile analysis: only " << r.window_points << " records with stress in [" << w.lower_fraction << ", "
        << w.upper_fraction << "] x peak before the peak (need " << w.min_points << "); lower record_strain";
    throw std::runtime_error(msg.str());
  }
  const LinearFit e = fit_line(c.strain, c.stress_Pa, use);
  r.youngs_modulus_Pa = e.slope;
  r.youngs_modulus_se_Pa = e.slope_se;
  r.stress_intercept_Pa = e.intercept;
  r.strength_se_Pa = e.residual_rms;
  r.youngs_modulus_local_Pa = fit_line(c.strain_zz, c.stress_Pa, use).slope;
  const std::vector<double> lateral = c.strain_lateral();
  const LinearFit nu = fit_line(c.strain_zz, lateral, use);
  r.poisson_ratio = -nu.slope;
  r.poisson_ratio_se = nu.slope_se;
  r.lateral_intercept = nu.intercept;
  r.failure_strain_se = c.size() > 1 ? 0.5 * (c.strain[1] - c.strain[0]) : 0.0;
  r.in_window = std::move(use);
  return r;
}

}  // namespace fragsim::scenes
