#include "fragsim/engine/neighbors.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fragsim {

bool NeighborList::needs_rebuild(const ParticleStore& p) const {
  if (position_at_build_.size() != p.size()) return true;
  const double limit2 = 0.25 * skin_m_ * skin_m_;
  const std::int64_t n = static_cast<std::int64_t>(p.size());
  int exceeded = 0;
#pragma omp parallel for schedule(static) reduction(| : exceeded)
  for (std::int64_t i = 0; i < n; ++i) {
    if ((p.position_m[i] - position_at_build_[i]).squaredNorm() > limit2) exceeded |= 1;
  }
  return exceeded != 0;
}

void NeighborList::build(const ParticleStore& p) {
  const std::size_t n = p.size();
  ++builds_;
  position_at_build_ = p.position_m;
  offsets_.assign(n + 1, 0);
  list_.clear();
  if (n == 0) return;

  Vec3 lo = p.position_m[0], hi = p.position_m[0];
  double r_max = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!all_finite(p.position_m[i]))
      throw std::runtime_error("neighbour list: non-finite position of sphere id " +
                               std::to_string(p.id[i]));
    lo = lo.cwiseMin(p.position_m[i]);
    hi = hi.cwiseMax(p.position_m[i]);
    r_max = std::max(r_max, p.radius_m[i]);
  }
  // Cells no smaller than the largest cut-off; at most ~2 cells per sphere so that a sparse
  // cloud (fragments flying apart) does not blow up the grid.
  double cell = 2.0 * r_max + skin_m_;
  const Vec3 extent = hi - lo;
  auto cells_for = [&](double c) {
    double total = 1.0;
    for (int d = 0; d < 3; ++d) total *= std::floor(extent[d] / c) + 1.0;
    return total;
  };
  while (cells_for(cell) > 2.0 * static_cast<double>(n) + 27.0) cell *= 1.25;
  std::int64_t dim[3];
  for (int d = 0; d < 3; ++d) dim[d] = static_cast<std::int64_t>(std::floor(extent[d] / cell)) + 1;
  const std::int64_t n_cells = dim[0] * dim[1] * dim[2];

  auto cell_coord = [&](const Vec3& x, int d) {
    return std::min<std::int64_t>(static_cast<std::int64_t>((x[d] - lo[d]) / cell), dim[d] - 1);
  };
  std::vector<std::int64_t> cell_of(n);
  std::vector<std::int64_t> cell_start(n_cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& x = p.position_m[i];
    cell_of[i] = (cell_coord(x, 2) * dim[1] + cell_coord(x, 1)) * dim[0] + cell_coord(x, 0);
    ++cell_start[cell_of[i] + 1];
  }
  for (std::int64_t c = 0; c < n_cells; ++c) cell_start[c + 1] += cell_start[c];
  std::vector<std::int32_t> cell_members(n);
  {
    std::vector<std::int64_t> fill(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) cell_members[fill[cell_of[i]]++] = static_cast<std::int32_t>(i);
  }

  // Two passes over spheres (count, then fill) so the list layout is independent of threads.
  auto visit = [&](std::size_t i, auto&& emit) {
    const Vec3& xi = p.position_m[i];
    const std::int64_t cx = cell_coord(xi, 0), cy = cell_coord(xi, 1), cz = cell_coord(xi, 2);
    for (std::int64_t z = std::max<std::int64_t>(cz - 1, 0); z <= std::min(cz + 1, dim[2] - 1); ++z)
      for (std::int64_t y = std::max<std::int64_t>(cy - 1, 0); y <= std::min(cy + 1, dim[1] - 1); ++y)
        for (std::int64_t x = std::max<std::int64_t>(cx - 1, 0); x <= std::min(cx + 1, dim[0] - 1); ++x) {
          const std::int64_t c = (z * dim[1] + y) * dim[0] + x;
          for (std::int64_t k = cell_start[c]; k < cell_start[c + 1]; ++k) {
            const std::int32_t j = cell_members[k];
            if (static_cast<std::size_t>(j) == i) continue;
            const double cut = p.radius_m[i] + p.radius_m[j] + skin_m_;
            if ((p.position_m[j] - xi).squaredNorm() < cut * cut) emit(j);
          }
        }
  };
  const std::int64_t ni = static_cast<std::int64_t>(n);
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < ni; ++i) {
    std::int64_t count = 0;
    visit(static_cast<std::size_t>(i), [&](std::int32_t) { ++count; });
    offsets_[i + 1] = count;
  }
  for (std::size_t i = 0; i < n; ++i) offsets_[i + 1] += offsets_[i];
  list_.resize(static_cast<std::size_t>(offsets_[n]));
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < ni; ++i) {
    std::int64_t k = offsets_[i];
    visit(static_cast<std::size_t>(i), [&](std::int32_t j) { list_[k++] = j; });
    std::sort(list_.begin() + offsets_[i], list_.begin() + offsets_[i + 1]);
  }
}

}  // namespace fragsim
