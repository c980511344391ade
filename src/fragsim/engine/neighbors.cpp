#include "fragsim/engine/neighbors.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace fragsim {

bool NeighborList::needs_rebuild(const ParticleStore& p) const {
  if (position_at_build_.size() != p.size()) return true;
  const double limit2 = 0.25 * skin_m_ * skin_m_;
  const std::int64_t n = static_cast<std::int64_t>(p.size());
  int exceeded = 0;
#pragma omp parallel for schedule(static) reduction(| : exceeded) if (n >= kMinParallelLoop)
  for (std::int64_t i = 0; i < n; ++i) {
    if (displacement(position_at_build_[i], p.position_m[i]).squaredNorm() > limit2) exceeded |= 1;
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
  double cell = 2.0 * r_max + skin_m_;
  std::int64_t dim[3];
  bool wraps[3] = {false, false, false};
  if (box_) {
    // Periodic: whole cells per box length; fewer than 3 along an axis would visit a cell twice
    // through the wrap, so such an axis gets a single cell (minimum image still applies).
    lo = box_->lo_m;
    for (int d = 0; d < 3; ++d) {
      dim[d] = static_cast<std::int64_t>(std::floor(box_->length_m[d] / cell));
      if (dim[d] < 3) dim[d] = 1;
      wraps[d] = dim[d] >= 3;
    }
  } else {
    // Cells no smaller than the largest cut-off; at most ~2 cells per sphere so that a sparse
    // cloud (fragments flying apart) does not blow up the grid.
    const Vec3 extent = hi - lo;
    auto cells_for = [&](double c) {
      double total = 1.0;
      for (int d = 0; d < 3; ++d) total *= std::floor(extent[d] / c) + 1.0;
      return total;
    };
    while (cells_for(cell) > 2.0 * static_cast<double>(n) + 27.0) cell *= 1.25;
    for (int d = 0; d < 3; ++d) dim[d] = static_cast<std::int64_t>(std::floor(extent[d] / cell)) + 1;
  }
  const std::int64_t n_cells = dim[0] * dim[1] * dim[2];
  Vec3 cell_size = Vec3::Constant(cell);
  if (box_)
    for (int d = 0; d < 3; ++d) cell_size[d] = box_->length_m[d] / static_cast<double>(dim[d]);

  auto cell_coord = [&](const Vec3& x_raw, int d) {
    const double x = box_ ? box_->wrap(x_raw)[d] : x_raw[d];
    return std::clamp<std::int64_t>(static_cast<std::int64_t>((x - lo[d]) / cell_size[d]), 0, dim[d] - 1);
  };
  std::vector<std::int64_t> cell_of(n);
  std::vector<std::array<std::int64_t, 3>> coord_of(n);  // computed once: wrapping is not free
  std::vector<std::int64_t> cell_start(n_cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& x = p.position_m[i];
    coord_of[i] = {cell_coord(x, 0), cell_coord(x, 1), cell_coord(x, 2)};
    cell_of[i] = (coord_of[i][2] * dim[1] + coord_of[i][1]) * dim[0] + coord_of[i][0];
    ++cell_start[cell_of[i] + 1];
  }
  for (std::int64_t c = 0; c < n_cells; ++c) cell_start[c + 1] += cell_start[c];
  std::vector<std::int32_t> cell_members(n);
  {
    std::vector<std::int64_t> fill(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) cell_members[fill[cell_of[i]]++] = static_cast<std::int32_t>(i);
  }
  // Stencil along an axis: neighbouring cells and, when periodic, the image shift (in box
  // lengths) that brings each across the boundary, so no candidate needs a minimum image.
  auto stencil = [&](std::int64_t c, int d, std::int64_t out[3], double shift[3]) {
    int count = 0;
    for (std::int64_t o = -1; o <= 1; ++o) {
      std::int64_t k = c + o;
      double s = 0.0;
      if (wraps[d]) {
        if (k < 0) k += dim[d], s = -1.0;
        else if (k >= dim[d]) k -= dim[d], s = 1.0;
      } else if (k < 0 || k >= dim[d]) {
        continue;
      }
      out[count] = k;
      shift[count++] = s;
    }
    return count;
  };
  // Positions inside the box when periodic (computed once per build).
  std::vector<Vec3> wrapped;
  if (box_) {
    wrapped.resize(n);
    for (std::size_t i = 0; i < n; ++i) wrapped[i] = box_->wrap(p.position_m[i]);
  }
  const std::vector<Vec3>& x_cell = box_ ? wrapped : p.position_m;
  // Axes with a single periodic cell still need the minimum image per candidate.
  const bool single_cell_axis = box_ && (!wraps[0] || !wraps[1] || !wraps[2]);

  auto visit = [&](std::size_t i, auto&& emit) {
    const Vec3& xi = x_cell[i];
    std::int64_t zs[3], ys[3], xs[3];
    double sz[3], sy[3], sx[3];
    const int nz = stencil(coord_of[i][2], 2, zs, sz), ny = stencil(coord_of[i][1], 1, ys, sy),
              nx = stencil(coord_of[i][0], 0, xs, sx);
    for (int a = 0; a < nz; ++a)
      for (int bb = 0; bb < ny; ++bb)
        for (int c = 0; c < nx; ++c) {
          const std::int64_t cell_index = (zs[a] * dim[1] + ys[bb]) * dim[0] + xs[c];
          Vec3 shift = Vec3::Zero();
          if (box_) shift = Vec3(sx[c], sy[bb], sz[a]).cwiseProduct(box_->length_m);
          for (std::int64_t k = cell_start[cell_index]; k < cell_start[cell_index + 1]; ++k) {
            const std::int32_t j = cell_members[k];
            if (static_cast<std::size_t>(j) == i) continue;
            const double cut = p.radius_m[i] + p.radius_m[j] + skin_m_;
            Vec3 r = x_cell[j] + shift - xi;
            if (single_cell_axis) r = box_->minimum_image(r);
            if (r.squaredNorm() < cut * cut) emit(j);
          }
        }
  };
  const std::int64_t ni = static_cast<std::int64_t>(n);
#pragma omp parallel for schedule(static) if (ni >= kMinParallelLoop)
  for (std::int64_t i = 0; i < ni; ++i) {
    std::int64_t count = 0;
    visit(static_cast<std::size_t>(i), [&](std::int32_t) { ++count; });
    offsets_[i + 1] = count;
  }
  for (std::size_t i = 0; i < n; ++i) offsets_[i + 1] += offsets_[i];
  list_.resize(static_cast<std::size_t>(offsets_[n]));
#pragma omp parallel for schedule(static) if (ni >= kMinParallelLoop)
  for (std::int64_t i = 0; i < ni; ++i) {
    std::int64_t k = offsets_[i];
    visit(static_cast<std::size_t>(i), [&](std::int32_t j) { list_[k++] = j; });
    std::sort(list_.begin() + offsets_[i], list_.begin() + offsets_[i + 1]);
  }
}

}  // namespace fragsim
