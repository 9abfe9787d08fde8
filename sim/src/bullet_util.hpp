#pragma once
/// Conversions between Eigen (wbe::core) and Bullet types. Internal to wbe_sim.

#include <LinearMath/btMatrix3x3.h>
#include <LinearMath/btQuaternion.h>
#include <LinearMath/btTransform.h>
#include <LinearMath/btVector3.h>

#include "wbe/core/spatial.hpp"

namespace wbe::sim {

inline btVector3 ToBt(const core::Vec3& v) { return {v.x(), v.y(), v.z()}; }
inline core::Vec3 ToEigen(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

inline btMatrix3x3 ToBt(const core::Mat3& R) {
  return {R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)};
}
inline core::Mat3 ToEigen(const btMatrix3x3& M) {
  core::Mat3 R;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      R(r, c) = M[r][c];
    }
  }
  return R;
}

/// The quaternion q with quatRotate(q, v) == R * v.
inline btQuaternion ToBtQuat(const core::Mat3& R) {
  btQuaternion q;
  ToBt(R).getRotation(q);
  return q;
}

inline btTransform ToBt(const core::Transform& X) { return btTransform(ToBt(X.R), ToBt(X.p)); }

}  // namespace wbe::sim
