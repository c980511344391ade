// Physical range checks of what a stage reads from an input artifact: each failure is
// an io::ArtifactError whose message starts with the file and names the dataset (or attribute)
// and the first bad row. The reader's own checks (type, shape, units, finiteness) come first;
// the stage verifies the content hash after these (ArtifactReader::verify_content_hash).
#pragma once

#include <algorithm>

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "fragsim/engine/vec.hpp"
#include "fragsim/io/artifact.hpp"
#include "fragsim/util/number_text.hpp"

namespace fragsim::stagelib {

/// | |q| - 1 | allowed for a stored unit quaternion. A quaternion normalized once is unit to a few
/// ulp (2e-16); the bond stage's rest frames, products of a few normalized rotations, are within
/// 5e-14 in every specimen measured. 1e-10 leaves three orders of magnitude above that and still
/// refuses anything that is not a rotation (a zero, a flipped exponent or sign bit of a large
/// component, an unnormalized row).
inline constexpr double kUnitQuaternionTolerance = 1e-10;

[[noreturn]] inline void refuse_row(const io::ArtifactReader& r, const std::string& dataset, std::size_t row,
                                    const std::string& what) {
  throw io::ArtifactError(r.path().string() + ": dataset '/" + dataset + "' row " + std::to_string(row) + ": " +
                          what);
}

[[noreturn]] inline void refuse_attribute(const io::ArtifactReader& r, const std::string& object,
                                          const std::string& name, const std::string& what) {
  throw io::ArtifactError(r.path().string() + ": attribute '" + name + "' of '" +
                          (object.empty() || object[0] != '/' ? "/" + object : object) + "': " + what);
}

inline void check_unit_quaternions(const io::ArtifactReader& r, const std::string& dataset,
                                   const std::vector<Quat>& q) {
  for (std::size_t i = 0; i < q.size(); ++i) {
    const double norm = q[i].norm();
    if (!(std::abs(norm - 1.0) <= kUnitQuaternionTolerance))
      refuse_row(r, dataset, i,
                 "quaternion of norm " + number_text(norm, kRoundTripDigits) + ", expected a unit quaternion (| |q| - 1 | <= " +
                     number_text(kUnitQuaternionTolerance, kRoundTripDigits) + ")");
  }
}

inline void check_positive(const io::ArtifactReader& r, const std::string& dataset, const std::vector<double>& v,
                           const std::string& unit) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!(v[i] > 0.0)) refuse_row(r, dataset, i, number_text(v[i], kRoundTripDigits) + " " + unit + ", expected > 0");
}

/// Particle ids (a specimen's, carried by every later artifact): each >= 0 and none twice, so that
/// a row stays the sphere it names (a damaged id is refused naming its row).
inline void check_particle_ids(const io::ArtifactReader& r, const std::string& dataset, const std::vector<std::int64_t>& id) {
  std::vector<std::size_t> order(id.size());
  for (std::size_t i = 0; i < id.size(); ++i) {
    if (id[i] < 0) refuse_row(r, dataset, i, std::to_string(id[i]) + ", expected a particle id >= 0");
    order[i] = i;
  }
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return id[a] < id[b]; });
  for (std::size_t k = 1; k < order.size(); ++k)
    if (id[order[k]] == id[order[k - 1]])
      refuse_row(r, dataset, std::max(order[k], order[k - 1]),
                 std::to_string(id[order[k]]) + ", the id of row " + std::to_string(std::min(order[k], order[k - 1])) +
                     " too: expected distinct ids");
}

/// A scalar attribute, finite (the reader checks that), within (lower, upper) or [lower, upper].
inline double checked_attribute(const io::ArtifactReader& r, const std::string& object, const std::string& name,
                                double lower, double upper, bool open_lower, const std::string& expected) {
  const double v = r.double_attribute(object, name);
  const bool ok = (open_lower ? v > lower : v >= lower) && v < upper;
  if (!ok) refuse_attribute(r, object, name, number_text(v, kRoundTripDigits) + ", expected " + expected);
  return v;
}

}  // namespace fragsim::stagelib
