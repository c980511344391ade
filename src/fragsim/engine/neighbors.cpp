#include "fragsim/engine/neighbors.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include <omp.h>

namespace fragsim {

namespace {
/// The occupied cells of a grid and the sphere slots in each (ascending slot order within a
/// cell), found from a cell key per sphere. Lookup of a key is a dense array when the grid is
/// small, otherwise an open-addressing hash table of the occupied cells only: a spreading cloud of
/// fragments (a bounding box 100 times the spheres' volume) keeps cells of the natural size.
class OccupiedCells {
 public:
  OccupiedCells(const std::vector<std::int64_t>& cell_of, std::int64_t n_cells) : members_(cell_of.size()) {
    const std::size_t n = cell_of.size();
    hashed_ = static_cast<double>(n_cells) > 4.0 * static_cast<double>(n) + 64.0;
    if (!hashed_) {  // counting sort by cell
      std::vector<std::int64_t> count(static_cast<std::size_t>(n_cells) + 1, 0);
      for (std::size_t i = 0; i < n; ++i) ++count[cell_of[i] + 1];
      for (std::int64_t c = 0; c < n_cells; ++c) count[c + 1] += count[c];
      for (std::size_t i = 0; i < n; ++i) members_[count[cell_of[i]]++] = static_cast<std::int32_t>(i);
    } else {
      for (std::size_t i = 0; i < n; ++i) members_[i] = static_cast<std::int32_t>(i);
      std::stable_sort(members_.begin(), members_.end(),
                       [&](std::int32_t a, std::int32_t b) { return cell_of[a] < cell_of[b]; });
    }
    for (std::size_t k = 0; k < n; ++k) {
      if (k == 0 || cell_of[members_[k]] != key_.back()) {
        key_.push_back(cell_of[members_[k]]);
        start_.push_back(static_cast<std::int64_t>(k));
      }
    }
    start_.push_back(static_cast<std::int64_t>(n));
    if (!hashed_) {
      dense_.assign(static_cast<std::size_t>(n_cells), -1);
      for (std::size_t c = 0; c < key_.size(); ++c) dense_[key_[c]] = static_cast<std::int32_t>(c);
      return;
    }
    std::size_t capacity = 16;
    while (capacity < 4 * key_.size()) capacity *= 2;  // load <= 1/4: short probes for misses
    mask_ = capacity - 1;
    slot_.assign(capacity, Slot{-1, -1});
    for (std::size_t c = 0; c < key_.size(); ++c) {
      std::size_t h = hash(key_[c]);
      while (slot_[h].key >= 0) h = (h + 1) & mask_;
      slot_[h] = Slot{key_[c], static_cast<std::int32_t>(c)};
    }
  }

  [[nodiscard]] std::size_t size() const { return key_.size(); }
  [[nodiscard]] std::int64_t key(std::size_t c) const { return key_[c]; }
  /// The occupied cells' keys, ascending (occupied cell c has key keys()[c]).
  [[nodiscard]] const std::vector<std::int64_t>& keys() const { return key_; }
  /// Whether find() probes a hash table (a grid much larger than the spheres), not a dense array.
  [[nodiscard]] bool hashed() const { return hashed_; }
  /// The occupied cell of `key`, -1 if it holds no sphere.
  [[nodiscard]] std::int32_t find(std::int64_t key) const {
    if (!hashed_) return dense_[key];
    for (std::size_t h = hash(key);; h = (h + 1) & mask_) {
      if (slot_[h].key == key) return slot_[h].cell;
      if (slot_[h].key < 0) return -1;
    }
  }
  [[nodiscard]] std::int64_t begin(std::size_t c) const { return start_[c]; }
  [[nodiscard]] std::int64_t end(std::size_t c) const { return start_[c + 1]; }
  [[nodiscard]] std::int32_t member(std::int64_t k) const { return members_[k]; }

 private:
  struct Slot {
    std::int64_t key;  ///< -1: empty
    std::int32_t cell;
  };
  [[nodiscard]] std::size_t hash(std::int64_t key) const {  // Fibonacci hashing: the top bits
    return static_cast<std::size_t>((static_cast<std::uint64_t>(key) * 0x9E3779B97F4A7C15ull) >> 32) & mask_;
  }
  bool hashed_ = false;
  std::vector<std::int32_t> members_;
  std::vector<std::int64_t> key_;    ///< occupied cells, ascending
  std::vector<std::int64_t> start_;  ///< per occupied cell into members_, then n
  std::vector<std::int32_t> dense_;  ///< small grid: occupied cell of each key, -1 empty
  std::vector<Slot> slot_;           ///< large grid: open addressing, linear probing
  std::size_t mask_ = 0;
};
}  // namespace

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
    // Cells of the largest cut-off. Only an absurd extent (clusters kilometres apart) coarsens
    // them, so that the linear cell index stays far inside 64 bits.
    const Vec3 extent = hi - lo;
    auto cells_for = [&](double c) {
      double total = 1.0;
      for (int d = 0; d < 3; ++d) total *= std::floor(extent[d] / c) + 1.0;
      return total;
    };
    while (cells_for(cell) > 1e15) cell *= 2.0;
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
  std::vector<std::int64_t> cell_of(n);  // linear cell index (z, y, x)
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& x = p.position_m[i];
    cell_of[i] = (cell_coord(x, 2) * dim[1] + cell_coord(x, 1)) * dim[0] + cell_coord(x, 0);
  }
  const OccupiedCells cells(cell_of, n_cells);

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
  // Each occupied cell's occupied neighbour cells (itself included) with their image shifts: found
  // once per cell, not once per sphere.
  struct NeighborCell {
    std::int32_t cell;
    std::int8_t shift[3];  ///< image shift in box lengths (periodic)
  };
  const std::int64_t n_occupied = static_cast<std::int64_t>(cells.size());
  std::vector<std::int32_t> near_count(static_cast<std::size_t>(n_occupied), 0);  // entries at near[27 c ...]
  // Not value-initialised: each cell writes the entries it uses.
  const std::unique_ptr<NeighborCell[]> near(new NeighborCell[static_cast<std::size_t>(n_occupied) * 27]);
  if (!box_ && cells.hashed()) {
    // A sparse grid (fragments spread far apart): 27 probes per cell into a hash table larger
    // than the cache cost most of a build. The occupied keys are sorted, and for a fixed (dz, dy)
    // row offset the neighbour row's key grows with the cell's, so each of the 9 rows is found by
    // a pointer that only moves forward. The order of a cell's neighbour cells differs from the
    // probing's; each sphere's list is sorted below, so the list is the same.
    const std::vector<std::int64_t>& keys = cells.keys();
    const std::int64_t row = dim[0], plane = dim[0] * dim[1];
#pragma omp parallel if (n_occupied >= kMinParallelLoop)
    {
      const std::int64_t threads = omp_get_num_threads(), t = omp_get_thread_num();
      const std::int64_t c0 = n_occupied * t / threads, c1 = n_occupied * (t + 1) / threads;
      std::int64_t next[9];  // per row offset: the first key not below the row's x - 1
      for (int r = 0; r < 9 && c0 < c1; ++r) {
        const std::int64_t offset = (r / 3 - 1) * plane + (r % 3 - 1) * row;
        next[r] = std::lower_bound(keys.begin(), keys.end(), keys[c0] + offset - 1) - keys.begin();
      }
      for (std::int64_t c = c0; c < c1; ++c) {
        const std::int64_t key = keys[c];
        const std::int64_t x = key % dim[0], y = (key / dim[0]) % dim[1], z = key / plane;
        std::int64_t count = 0;
        for (int r = 0; r < 9; ++r) {
          const std::int64_t dz = r / 3 - 1, dy = r % 3 - 1;
          const std::int64_t centre = key + dz * plane + dy * row;
          std::int64_t& q = next[r];
          while (q < n_occupied && keys[q] < centre - 1) ++q;  // before the bounds test: keeps q current
          if (z + dz < 0 || z + dz >= dim[2] || y + dy < 0 || y + dy >= dim[1]) continue;
          for (std::int64_t k = q; k < n_occupied && keys[k] <= centre + 1; ++k) {
            const std::int64_t dx = keys[k] - centre;  // -1, 0, 1; x + dx outside the grid: another row
            if (x + dx < 0 || x + dx >= dim[0]) continue;
            near[27 * c + count++] = NeighborCell{static_cast<std::int32_t>(k), {0, 0, 0}};
          }
        }
        near_count[c] = static_cast<std::int32_t>(count);
      }
    }
  } else {
#pragma omp parallel for schedule(static) if (n_occupied >= kMinParallelLoop)
    for (std::int64_t c = 0; c < n_occupied; ++c) {
      const std::int64_t key = cells.key(static_cast<std::size_t>(c));
      const std::int64_t coord[3] = {key % dim[0], (key / dim[0]) % dim[1], key / (dim[0] * dim[1])};
      std::int64_t zs[3], ys[3], xs[3];
      double sz[3], sy[3], sx[3];
      const int nz = stencil(coord[2], 2, zs, sz), ny = stencil(coord[1], 1, ys, sy),
                nx = stencil(coord[0], 0, xs, sx);
      std::int64_t count = 0;
      for (int a = 0; a < nz; ++a)
        for (int bb = 0; bb < ny; ++bb)
          for (int cc = 0; cc < nx; ++cc) {
            const std::int32_t other = cells.find((zs[a] * dim[1] + ys[bb]) * dim[0] + xs[cc]);
            if (other < 0) continue;
            near[27 * c + count++] = NeighborCell{
                other, {static_cast<std::int8_t>(sx[cc]), static_cast<std::int8_t>(sy[bb]), static_cast<std::int8_t>(sz[a])}};
          }
      near_count[c] = static_cast<std::int32_t>(count);
    }
  }
  std::vector<std::int32_t> occupied_of(n);
  for (std::int64_t c = 0; c < n_occupied; ++c)
    for (std::int64_t k = cells.begin(c); k < cells.end(c); ++k) occupied_of[cells.member(k)] = static_cast<std::int32_t>(c);

  // Positions inside the box when periodic (computed once per build).
  std::vector<Vec3> wrapped;
  if (box_) {
    wrapped.resize(n);
    for (std::size_t i = 0; i < n; ++i) wrapped[i] = box_->wrap(p.position_m[i]);
  }
  const std::vector<Vec3>& x_cell = box_ ? wrapped : p.position_m;
  // Axes with a single periodic cell still need the minimum image per candidate.
  const bool single_cell_axis = box_ && (!wraps[0] || !wraps[1] || !wraps[2]);

  // Appends sphere i's neighbours to `out` (any order), branch-free on the distance test.
  auto visit = [&](std::size_t i, std::vector<std::int32_t>& out) {
    const Vec3& xi = x_cell[i];
    const std::int64_t c = occupied_of[i];
    const NeighborCell* first = near.get() + 27 * c;
    const NeighborCell* last = first + near_count[c];
    std::int64_t candidates = 0;
    for (const NeighborCell* nc = first; nc != last; ++nc) candidates += cells.end(nc->cell) - cells.begin(nc->cell);
    std::size_t fill = out.size();
    out.resize(fill + static_cast<std::size_t>(candidates));
    for (const NeighborCell* nc = first; nc != last; ++nc) {
      Vec3 shift = Vec3::Zero();
      if (box_) shift = Vec3(nc->shift[0], nc->shift[1], nc->shift[2]).cwiseProduct(box_->length_m);
      for (std::int64_t k = cells.begin(nc->cell); k < cells.end(nc->cell); ++k) {
        const std::int32_t j = cells.member(k);
        const double cut = p.radius_m[i] + p.radius_m[j] + skin_m_;
        Vec3 r = x_cell[j] + shift - xi;
        if (single_cell_axis) r = box_->minimum_image(r);
        out[fill] = j;
        fill += static_cast<std::size_t>((r.squaredNorm() < cut * cut) & (static_cast<std::size_t>(j) != i));
      }
    }
    out.resize(fill);
  };
  // One pass: each thread lists its static share of the spheres into its own buffer, then the
  // buffers are concatenated in sphere order (the same list for any thread count).
  const std::int64_t ni = static_cast<std::int64_t>(n);
  std::vector<std::vector<std::int32_t>> found;
#pragma omp parallel if (ni >= kMinParallelLoop)
  {
#pragma omp single
    found.resize(static_cast<std::size_t>(omp_get_num_threads()));
    std::vector<std::int32_t>& mine = found[static_cast<std::size_t>(omp_get_thread_num())];
#pragma omp for schedule(static)
    for (std::int64_t i = 0; i < ni; ++i) {
      const std::size_t first = mine.size();
      visit(static_cast<std::size_t>(i), mine);
      std::sort(mine.begin() + static_cast<std::ptrdiff_t>(first), mine.end());
      offsets_[i + 1] = static_cast<std::int64_t>(mine.size() - first);
    }
  }
  for (std::size_t i = 0; i < n; ++i) offsets_[i + 1] += offsets_[i];
  list_.clear();
  list_.reserve(static_cast<std::size_t>(offsets_[n]));
  for (const auto& part : found) list_.insert(list_.end(), part.begin(), part.end());
}

void NeighborList::retain(const std::vector<std::uint8_t>& keep_entry) {
  std::size_t kept = 0;
  std::int64_t start = 0;
  for (std::size_t i = 0; i + 1 < offsets_.size(); ++i) {
    const std::int64_t end = offsets_[i + 1];
    for (std::int64_t e = start; e < end; ++e)
      if (keep_entry[static_cast<std::size_t>(e)]) list_[kept++] = list_[static_cast<std::size_t>(e)];
    start = end;
    offsets_[i + 1] = static_cast<std::int64_t>(kept);
  }
  list_.resize(kept);
}

}  // namespace fragsim
