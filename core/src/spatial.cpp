#include "wbe/core/spatial.hpp"

namespace wbe::core {

Transform Transform::FromXyzRpy(const Vec3& xyz, const Vec3& rpy) {
  const Mat3 R = (Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) *
                  Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
                  Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()))
                     .toRotationMatrix();
  return {R, xyz};
}

Vec6 Transform::MotionToParent(const Vec6& V_B) const {
  Vec6 out;
  out.tail<3>() = R * V_B.tail<3>();
  out.head<3>() = R * V_B.head<3>() + p.cross(out.tail<3>());
  return out;
}

Vec6 Transform::MotionToChild(const Vec6& V_A) const {
  Vec6 out;
  const Vec3 w = V_A.tail<3>();
  out.tail<3>() = R.transpose() * w;
  out.head<3>() = R.transpose() * (V_A.head<3>() + w.cross(p));
  return out;
}

Vec6 Transform::ForceToParent(const Vec6& F_B) const {
  Vec6 out;
  out.head<3>() = R * F_B.head<3>();
  out.tail<3>() = R * F_B.tail<3>() + p.cross(out.head<3>());
  return out;
}

Vec6 Transform::ForceToChild(const Vec6& F_A) const {
  Vec6 out;
  const Vec3 f = F_A.head<3>();
  out.head<3>() = R.transpose() * f;
  out.tail<3>() = R.transpose() * (F_A.tail<3>() - p.cross(f));
  return out;
}

Mat6 Transform::MotionMatrix() const {
  Mat6 X = Mat6::Zero();
  X.topLeftCorner<3, 3>() = R;
  X.topRightCorner<3, 3>() = Skew(p) * R;
  X.bottomRightCorner<3, 3>() = R;
  return X;
}

Mat6 Transform::ForceMatrix() const {
  Mat6 X = Mat6::Zero();
  X.topLeftCorner<3, 3>() = R;
  X.bottomLeftCorner<3, 3>() = Skew(p) * R;
  X.bottomRightCorner<3, 3>() = R;
  return X;
}

SpatialInertia SpatialInertia::FromComInertia(double mass, const Vec3& com, const Mat3& I_com) {
  SpatialInertia out;
  out.mass = mass;
  out.h = mass * com;
  const Mat3 S = Skew(com);
  out.I = I_com - mass * S * S;
  return out;
}

Mat3 SpatialInertia::InertiaAboutCom() const {
  if (mass <= 0.0) {
    return I;
  }
  const Mat3 S = Skew(h);
  return I + S * S / mass;
}

SpatialInertia SpatialInertia::ToParent(const Transform& X_AB) const {
  SpatialInertia out;
  out.mass = mass;
  const Vec3 Rh = X_AB.R * h;
  out.h = Rh + mass * X_AB.p;
  const Mat3 Sp = Skew(X_AB.p);
  const Mat3 Sh = Skew(Rh);
  out.I = X_AB.R * I * X_AB.R.transpose() - Sh * Sp - Sp * Sh - mass * Sp * Sp;
  return out;
}

Mat6 SpatialInertia::Matrix() const {
  Mat6 M;
  M.topLeftCorner<3, 3>() = mass * Mat3::Identity();
  M.topRightCorner<3, 3>() = -Skew(h);
  M.bottomLeftCorner<3, 3>() = Skew(h);
  M.bottomRightCorner<3, 3>() = I;
  return M;
}

Mat3 AxisAngle(const Vec3& unit_axis, double angle) {
  return Eigen::AngleAxisd(angle, unit_axis).toRotationMatrix();
}

}  // namespace wbe::core
