// Small vector and quaternion helpers on top of Eigen. SI units throughout.
// Quaternions are Eigen::Quaterniond (Hamilton product, stored x,y,z,w), mapping body -> space.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace fragsim {

using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;  // quaternion coefficients in Eigen order (x, y, z, w)
using Quat = Eigen::Quaterniond;

/// Unit quaternion of the rotation by the rotation vector `phi` (angle |phi| about phi/|phi|).
inline Quat quat_from_rotation_vector(const Vec3& phi) {
  const double angle = phi.norm();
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

}  // namespace fragsim
