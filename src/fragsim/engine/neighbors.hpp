// Verlet neighbour list built on a cell grid: O(N) for any density the scenes reach.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "fragsim/engine/particles.hpp"

namespace fragsim {

/// Full (both directions) neighbour list: j is a neighbour of i when |x_i - x_j| < R_i + R_j + skin.
/// Each sphere's list is in ascending slot order, so per-sphere sums are deterministic.
/// The list is rebuilt when any sphere has moved more than skin/2 since the last build.
class NeighborList {
 public:
  explicit NeighborList(double skin_m, std::optional<PeriodicBox> box = std::nullopt)
      : skin_m_(skin_m), box_(box) {}

  [[nodiscard]] bool needs_rebuild(const ParticleStore& p) const;
  void build(const ParticleStore& p);

  [[nodiscard]] std::span<const std::int32_t> neighbors(std::size_t i) const {
    return {list_.data() + offsets_[i], list_.data() + offsets_[i + 1]};
  }
  [[nodiscard]] double skin_m() const { return skin_m_; }
  [[nodiscard]] const std::optional<PeriodicBox>& box() const { return box_; }
  /// x_j - x_i, through the minimum image when the box is periodic.
  [[nodiscard]] Vec3 displacement(const Vec3& x_i, const Vec3& x_j) const {
    return box_ ? box_->minimum_image(x_j - x_i) : Vec3(x_j - x_i);
  }
  [[nodiscard]] std::size_t builds() const { return builds_; }
  /// Keeps the entries whose flag is set (one per entry, in list order) and drops the rest; the
  /// kept ones stay in ascending order. For pairs another phase handles (ForceField's beams).
  void retain(const std::vector<std::uint8_t>& keep_entry);
  /// Entry index of sphere i's first neighbour (entries are sphere by sphere).
  [[nodiscard]] std::size_t first_entry(std::size_t i) const { return static_cast<std::size_t>(offsets_[i]); }
  [[nodiscard]] std::size_t total_entries() const { return list_.size(); }

 private:
  double skin_m_;
  std::optional<PeriodicBox> box_;
  std::vector<std::int64_t> offsets_;
  std::vector<std::int32_t> list_;
  std::vector<Vec3> position_at_build_;
  std::size_t builds_ = 0;
};

}  // namespace fragsim
