#include "fragsim/analysis/fragments.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace fragsim::analysis {

std::vector<std::int32_t> connected_components(std::size_t n, std::span<const std::int32_t> end_i,
                                               std::span<const std::int32_t> end_j,
                                               std::span<const std::uint8_t> intact, std::size_t* count) {
  if (end_i.size() != end_j.size() || end_i.size() != intact.size())
    throw std::invalid_argument("connected_components: beam arrays of different lengths");
  std::vector<std::size_t> parent(n), size(n, 1);
  std::iota(parent.begin(), parent.end(), std::size_t{0});
  const auto root = [&](std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];  // path halving
    return x;
  };
  for (std::size_t b = 0; b < end_i.size(); ++b) {
    if (!intact[b]) continue;
    const auto i = end_i[b], j = end_j[b];
    if (i < 0 || j < 0 || static_cast<std::size_t>(i) >= n || static_cast<std::size_t>(j) >= n)
      throw std::invalid_argument("connected_components: beam " + std::to_string(b) + " joins spheres " +
                                  std::to_string(i) + ", " + std::to_string(j) + " outside [0, " +
                                  std::to_string(n) + ")");
    std::size_t a = root(static_cast<std::size_t>(i)), c = root(static_cast<std::size_t>(j));
    if (a == c) continue;
    if (size[a] < size[c]) std::swap(a, c);
    parent[c] = a;
    size[a] += size[c];
  }
  // Number components by their lowest sphere index (independent of the union order).
  std::vector<std::int32_t> label(n, -1), of_root(n, -1);
  std::int32_t next = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t r = root(k);
    if (of_root[r] < 0) of_root[r] = next++;
    label[k] = of_root[r];
  }
  if (count) *count = static_cast<std::size_t>(next);
  return label;
}

double moment_excluding_largest(std::span<const double> m, int k) {
  if (m.empty()) return 0.0;
  // Sum in ascending order (the small terms first), then drop the largest: sum_i m_i^k - m_max^k
  // computed as the sum over the others, so no cancellation.
  std::vector<double> others(m.begin(), m.end());
  std::sort(others.begin(), others.end());
  others.pop_back();  // one copy of the maximum (SPEC §5.8)
  double sum = 0.0;
  for (double x : others) sum += std::pow(x, k);
  return sum;
}

FragmentSummary summarize(std::span<const double> m, std::span<const std::int64_t> particles) {
  if (m.size() != particles.size()) throw std::invalid_argument("summarize: masses and counts of different lengths");
  FragmentSummary s;
  s.n_fragments = static_cast<std::int64_t>(m.size());
  s.n_singletons = std::count(particles.begin(), particles.end(), std::int64_t{1});
  std::vector<double> sorted(m.begin(), m.end());
  std::sort(sorted.begin(), sorted.end(), std::greater<>());
  s.largest = sorted.empty() ? 0.0 : sorted[0];
  s.second = sorted.size() < 2 ? 0.0 : sorted[1];
  s.moment_1 = moment_excluding_largest(m, 1);
  s.moment_2 = moment_excluding_largest(m, 2);
  s.m2_over_m1 = s.moment_1 > 0.0 ? s.moment_2 / s.moment_1 : 0.0;  // see FragmentSummary
  return s;
}

Labelling label_fragments(const ImpactState& st) {
  const std::size_t n = st.mass_kg.size();
  if (st.initial_position_m.size() != n || st.final_position_m.size() != n || st.final_velocity_m_s.size() != n)
    throw std::invalid_argument("label_fragments: particle arrays of different lengths");
  if (n == 0) throw std::invalid_argument("label_fragments: no particles");
  std::size_t count = 0;
  const std::vector<std::int32_t> component = connected_components(n, st.end_i, st.end_j, st.intact, &count);

  std::vector<Fragment> f(count);
  double total = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double mk = st.mass_kg[k];
    if (!(mk > 0.0) || !std::isfinite(mk))
      throw std::invalid_argument("label_fragments: sphere " + std::to_string(k) + " has mass " + std::to_string(mk));
    Fragment& g = f[static_cast<std::size_t>(component[k])];
    g.particles += 1;
    g.mass_kg += mk;
    g.centre_of_mass_m += mk * st.final_position_m[k];
    g.velocity_m_s += mk * st.final_velocity_m_s[k];
    g.initial_centroid_m += mk * st.initial_position_m[k];
    total += mk;
  }
  for (Fragment& g : f) {
    g.centre_of_mass_m /= g.mass_kg;
    g.velocity_m_s /= g.mass_kg;
    g.initial_centroid_m /= g.mass_kg;
    g.mass_fraction = g.mass_kg / total;
    g.size = std::cbrt(g.mass_fraction);
  }
  // Largest first; components are numbered by their lowest sphere, so a stable sort breaks ties.
  std::vector<std::int32_t> order(count);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) {
    return f[static_cast<std::size_t>(a)].mass_kg > f[static_cast<std::size_t>(b)].mass_kg;
  });
  std::vector<std::int32_t> rank(count);
  for (std::size_t r = 0; r < count; ++r) rank[static_cast<std::size_t>(order[r])] = static_cast<std::int32_t>(r);

  Labelling out;
  out.total_mass_kg = total;
  out.fragment.resize(n);
  for (std::size_t k = 0; k < n; ++k) out.fragment[k] = rank[static_cast<std::size_t>(component[k])];
  out.fragments.reserve(count);
  for (std::int32_t c : order) out.fragments.push_back(f[static_cast<std::size_t>(c)]);
  std::vector<double> m;
  std::vector<std::int64_t> p;
  for (const Fragment& g : out.fragments) {
    m.push_back(g.mass_fraction);
    p.push_back(g.particles);
  }
  out.summary = summarize(m, p);
  return out;
}

std::vector<FragmentsAtTime> fragments_at_times(const ImpactState& end, std::span<const double> break_time_s,
                                                std::span<const std::int32_t> break_beam,
                                                std::span<const double> times_s) {
  const std::size_t m = end.intact.size();
  if (break_time_s.size() != break_beam.size())
    throw std::invalid_argument("fragments_at_times: break times and beams of different lengths");
  // The beams intact before the first break: those intact at the end and those that broke.
  std::vector<std::uint8_t> before(end.intact.begin(), end.intact.end());
  for (std::size_t k = 0; k < break_beam.size(); ++k) {
    const std::int32_t b = break_beam[k];
    if (b < 0 || static_cast<std::size_t>(b) >= m)
      throw std::invalid_argument("fragments_at_times: break " + std::to_string(k) + " of beam " + std::to_string(b) +
                                  " outside [0, " + std::to_string(m) + ")");
    if (end.intact[static_cast<std::size_t>(b)])
      throw std::invalid_argument("fragments_at_times: break " + std::to_string(k) + ": beam " + std::to_string(b) +
                                  " is intact at the end");
    if (before[static_cast<std::size_t>(b)])
      throw std::invalid_argument("fragments_at_times: beam " + std::to_string(b) + " breaks twice");
    before[static_cast<std::size_t>(b)] = 1;
  }
  std::vector<FragmentsAtTime> out;
  out.reserve(times_s.size());
  std::vector<std::uint8_t> intact(m);
  for (const double t : times_s) {
    intact = before;
    std::int64_t broken = 0;
    for (std::size_t k = 0; k < break_beam.size(); ++k)
      if (break_time_s[k] <= t) {
        intact[static_cast<std::size_t>(break_beam[k])] = 0;
        ++broken;
      }
    ImpactState at = end;
    at.intact = intact;
    out.push_back({t, broken, label_fragments(at).summary});
  }
  return out;
}

}  // namespace fragsim::analysis
