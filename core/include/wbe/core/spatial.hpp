#pragma once
/// Spatial algebra used throughout wbe. Notation (see docs/notation.md):
///   X_AB     pose of frame B in frame A: p_A = X_AB.R * p_B + X_AB.p.
///   V_B      twist of frame B in B coordinates, [v (origin velocity); w].
///   F_B      wrench about B's origin in B coordinates, [f (force); n (moment)].
/// Both 6-vectors put the linear part first, as the replay format does.
/// Everything here is cycle-safe: fixed-size Eigen, no allocation, no throw.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace wbe::core {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;
using Mat6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;

/// Skew-symmetric matrix: Skew(a) * b == a.cross(b).
inline Mat3 Skew(const Vec3& a) {
  Mat3 s;
  s << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return s;
}

/// A rigid transform X_AB (rotation R = R_AB, translation p = position of B's origin in A).
struct Transform {
  Mat3 R = Mat3::Identity();
  Vec3 p = Vec3::Zero();

  static Transform Identity() { return {}; }
  /// URDF convention: fixed-axis roll, pitch, yaw (R = Rz(yaw) * Ry(pitch) * Rx(roll)).
  static Transform FromXyzRpy(const Vec3& xyz, const Vec3& rpy);

  /// X_AC = X_AB * X_BC.
  Transform operator*(const Transform& X_BC) const { return {R * X_BC.R, R * X_BC.p + p}; }
  /// X_BA from X_AB.
  [[nodiscard]] Transform Inverse() const { return {R.transpose(), -(R.transpose() * p)}; }
  /// A point given in B, expressed in A.
  [[nodiscard]] Vec3 Apply(const Vec3& p_B) const { return R * p_B + p; }

  /// Twist V_B (B coordinates) re-expressed in A about A's origin.
  [[nodiscard]] Vec6 MotionToParent(const Vec6& V_B) const;
  /// Twist V_A (A coordinates) re-expressed in B about B's origin (inverse of MotionToParent).
  [[nodiscard]] Vec6 MotionToChild(const Vec6& V_A) const;
  /// Wrench F_B (about B's origin, B coordinates) re-expressed in A about A's origin.
  [[nodiscard]] Vec6 ForceToParent(const Vec6& F_B) const;
  /// Wrench F_A re-expressed in B about B's origin (inverse of ForceToParent).
  [[nodiscard]] Vec6 ForceToChild(const Vec6& F_A) const;
  /// 6x6 matrix of MotionToParent (the adjoint Ad_X).
  [[nodiscard]] Mat6 MotionMatrix() const;
  /// 6x6 matrix of ForceToParent (= MotionToChild matrix transposed).
  [[nodiscard]] Mat6 ForceMatrix() const;
};

/// Motion cross product: (V x M), V and M twists in the same coordinates.
inline Vec6 CrossMotion(const Vec6& V, const Vec6& M) {
  Vec6 out;
  const auto v = V.head<3>();
  const auto w = V.tail<3>();
  out.head<3>() = w.cross(M.head<3>()) + v.cross(M.tail<3>());
  out.tail<3>() = w.cross(M.tail<3>());
  return out;
}

/// Force cross product: (V x* F), V a twist and F a wrench in the same coordinates.
inline Vec6 CrossForce(const Vec6& V, const Vec6& F) {
  Vec6 out;
  const auto v = V.head<3>();
  const auto w = V.tail<3>();
  out.head<3>() = w.cross(F.head<3>());
  out.tail<3>() = w.cross(F.tail<3>()) + v.cross(F.head<3>());
  return out;
}

/// Rigid-body inertia about a frame's origin, in that frame's coordinates.
/// mass [kg], h = mass * com [kg m], I = rotational inertia about the origin [kg m^2].
struct SpatialInertia {
  double mass = 0.0;
  Vec3 h = Vec3::Zero();
  Mat3 I = Mat3::Zero();

  /// From mass, COM position and rotational inertia about the COM (all in the same frame).
  static SpatialInertia FromComInertia(double mass, const Vec3& com, const Mat3& I_com);
  [[nodiscard]] Vec3 com() const { return mass > 0.0 ? Vec3(h / mass) : Vec3::Zero(); }
  /// Rotational inertia about the COM.
  [[nodiscard]] Mat3 InertiaAboutCom() const;
  /// Momentum (wrench-like, [linear; angular about origin]) of a body moving with twist V.
  [[nodiscard]] Vec6 operator*(const Vec6& V) const {
    Vec6 out;
    const auto v = V.head<3>();
    const auto w = V.tail<3>();
    out.head<3>() = mass * v - h.cross(w);
    out.tail<3>() = I * w + h.cross(v);
    return out;
  }
  /// This inertia (given in B) expressed in A, given X_AB.
  [[nodiscard]] SpatialInertia ToParent(const Transform& X_AB) const;
  SpatialInertia& operator+=(const SpatialInertia& o) {
    mass += o.mass;
    h += o.h;
    I += o.I;
    return *this;
  }
  /// 6x6 matrix form.
  [[nodiscard]] Mat6 Matrix() const;
};

/// Rotation about a unit axis by angle (Rodrigues).
Mat3 AxisAngle(const Vec3& unit_axis, double angle);

}  // namespace wbe::core
