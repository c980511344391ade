// Small vector and quaternion helpers on top of Eigen. SI units throughout.
// Quaternions are Eigen::Quaterniond (Hamilton product, stored x,y,z,w), mapping body -> space.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>

namespace fragsim {

/// Loops shorter than this run on one thread: below it, OpenMP's fork/join costs more than the
/// loop (and an oversubscribed machine makes spinning threads worse). Results do not depend on it.
inline constexpr std::int64_t kMinParallelLoop = 2048;

using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;  // quaternion coefficients in Eigen order (x, y, z, w)
using Quat = Eigen::Quaterniond;

/// Unit quaternion of the rotation by the rotation vector `phi` (angle |phi| about phi/|phi|).
inline Quat quat_from_rotation_vector(const Vec3& phi) {
  const double angle2 = phi.squaredNorm();
  if (angle2 < 2.5e-3) {
    // |phi| < 0.05 (every integrator step): Taylor series of cos(|phi|/2) and sin(|phi|/2)/|phi|
    // to |phi|^8; the next terms are below 1e-22, i.e. far below rounding. No sqrt, sin or cos.
    const double a = angle2;
    const double c = 1.0 - a * (1.0 / 8 - a * (1.0 / 384 - a * (1.0 / 46080 - a / 10321920)));
    const double s = 0.5 - a * (1.0 / 48 - a * (1.0 / 3840 - a * (1.0 / 645120 - a / 185794560)));
    return Quat(c, s * phi.x(), s * phi.y(), s * phi.z());
  }
  const double angle = std::sqrt(angle2);
  if (angle < 1e-300) return Quat::Identity();
  const double half = 0.5 * angle;
  const double s = std::sin(half) / angle;
  return Quat(std::cos(half), s * phi.x(), s * phi.y(), s * phi.z());
}

/// First column of the rotation matrix of q: the image of the body x axis, without building R.
inline Vec3 rotated_x_axis(const Quat& q) {
  const double x = q.x(), y = q.y(), z = q.z(), w = q.w();
  return {1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + w * z), 2.0 * (x * z - w * y)};
}

inline bool all_finite(const Vec3& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

/// A box periodic in all three directions, [lo, lo + length). Positions are stored unwrapped;
/// every pair displacement goes through the minimum image.
struct PeriodicBox {
  Vec3 lo_m = Vec3::Zero();
  Vec3 length_m = Vec3::Ones();
  [[nodiscard]] Vec3 minimum_image(Vec3 r) const {
    for (int d = 0; d < 3; ++d) r[d] -= length_m[d] * round_to_integer(r[d] / length_m[d]);
    return r;
  }
  /// The position mapped into [lo, lo + length).
  [[nodiscard]] Vec3 wrap(Vec3 x) const {
    for (int d = 0; d < 3; ++d) {
      const double u = (x[d] - lo_m[d]) / length_m[d];
      double k = static_cast<double>(static_cast<long long>(u));
      if (k > u) k -= 1.0;  // floor by truncation (libm's floor is a call without SSE4.1)
      x[d] -= length_m[d] * k;
      if (x[d] >= lo_m[d] + length_m[d]) x[d] = lo_m[d];  // rounding at the upper face
    }
    return x;
  }

 private:
  /// Nearest integer, halves away from zero, by truncation (hot loops: no libm call).
  static double round_to_integer(double u) {
    return static_cast<double>(static_cast<long long>(u >= 0.0 ? u + 0.5 : u - 0.5));
  }
};

}  // namespace fragsim
