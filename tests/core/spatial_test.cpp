/// Spatial algebra (spatial.hpp): each operation against a formula written out here, and the
/// duality identities (power and kinetic energy do not depend on the coordinates).

#include "wbe/core/spatial.hpp"

#include <gtest/gtest.h>

#include "test_util.hpp"

namespace wbe::core {
namespace {

using test::AllNear;
using test::Hat;
using test::RandomVec3;
using test::RandomVector;

Transform RandomTransform() {
  const Vec3 rpy = RandomVec3(3.0);
  return Transform::FromXyzRpy(RandomVec3(1.0), rpy);
}

Vec6 RandomVec6(double scale) { return RandomVector(6, scale); }

/// A physically valid inertia about the COM: principal moments satisfying the triangle
/// inequality, rotated.
Mat3 RandomComInertia() {
  const Vec3 d = Vec3(0.4, 0.5, 0.7) + 0.2 * RandomVec3(1.0).cwiseAbs();
  const Mat3 R = test::RpyRotation(0.3, -1.1, 2.0);
  return R * d.asDiagonal() * R.transpose();
}

TEST(Spatial, SkewIsTheCrossProduct) {
  const Vec3 a = RandomVec3(2.0);
  const Vec3 b = RandomVec3(2.0);
  EXPECT_TRUE(AllNear(Skew(a) * b, a.cross(b), 1e-15));
  EXPECT_TRUE(AllNear(Skew(a), Hat(a), 0.0));
}

TEST(Spatial, FromXyzRpyIsFixedAxisRollPitchYaw) {
  const Vec3 xyz(0.1, -0.2, 0.3);
  const Vec3 rpy(0.4, -0.5, 2.6);
  const Transform X = Transform::FromXyzRpy(xyz, rpy);
  EXPECT_TRUE(AllNear(X.R, test::RpyRotation(rpy.x(), rpy.y(), rpy.z()), 1e-15));
  EXPECT_TRUE(AllNear(X.p, xyz, 0.0));
  // A quarter turn of yaw maps x to y.
  const Transform Y = Transform::FromXyzRpy(Vec3::Zero(), Vec3(0.0, 0.0, M_PI / 2));
  EXPECT_TRUE(AllNear(Y.Apply(Vec3::UnitX()), Vec3::UnitY(), 1e-15));
}

TEST(Spatial, ComposeApplyAndInverse) {
  const Transform X_AB = RandomTransform();
  const Transform X_BC = RandomTransform();
  const Vec3 p_C = RandomVec3(1.0);
  EXPECT_TRUE(AllNear((X_AB * X_BC).Apply(p_C), X_AB.Apply(X_BC.Apply(p_C)), 1e-14));
  const Transform I = X_AB * X_AB.Inverse();
  EXPECT_TRUE(AllNear(I.R, Mat3::Identity(), 1e-14));
  EXPECT_TRUE(AllNear(I.p, Vec3::Zero(), 1e-14));
  EXPECT_TRUE(AllNear(X_AB.Inverse().Apply(X_AB.Apply(p_C)), p_C, 1e-14));
}

TEST(Spatial, MotionToParentMovesTheReferencePoint) {
  // B's origin moves at v_B with angular velocity w_B (B axes). In A, about A's origin:
  // w_A = R w_B; the velocity of the body point at A's origin is R v_B + w_A x (0 - p).
  const Transform X = RandomTransform();
  const Vec6 V_B = RandomVec6(2.0);
  const Vec3 w_A = X.R * V_B.tail<3>();
  Vec6 expected;
  expected << X.R * V_B.head<3>() + w_A.cross(-X.p), w_A;
  EXPECT_TRUE(AllNear(X.MotionToParent(V_B), expected, 1e-14));
  EXPECT_TRUE(AllNear(X.MotionToChild(X.MotionToParent(V_B)), V_B, 1e-14));
  EXPECT_TRUE(AllNear(X.MotionMatrix() * V_B, X.MotionToParent(V_B), 1e-14));
}

TEST(Spatial, ForceToParentMovesTheMomentPoint) {
  // f_A = R f_B; the moment about A's origin adds p x f_A.
  const Transform X = RandomTransform();
  const Vec6 F_B = RandomVec6(5.0);
  const Vec3 f_A = X.R * F_B.head<3>();
  Vec6 expected;
  expected << f_A, X.R * F_B.tail<3>() + X.p.cross(f_A);
  EXPECT_TRUE(AllNear(X.ForceToParent(F_B), expected, 1e-14));
  EXPECT_TRUE(AllNear(X.ForceToChild(X.ForceToParent(F_B)), F_B, 1e-14));
  EXPECT_TRUE(AllNear(X.ForceMatrix() * F_B, X.ForceToParent(F_B), 1e-14));
  // Header: ForceMatrix == (matrix of MotionToChild)^T == (Inverse().MotionMatrix())^T.
  EXPECT_TRUE(AllNear(X.ForceMatrix(), X.Inverse().MotionMatrix().transpose(), 1e-14));
}

TEST(Spatial, PowerIsCoordinateFree) {
  const Transform X = RandomTransform();
  const Vec6 V_B = RandomVec6(2.0);
  const Vec6 F_B = RandomVec6(5.0);
  EXPECT_NEAR(X.ForceToParent(F_B).dot(X.MotionToParent(V_B)), F_B.dot(V_B), 1e-13);
}

TEST(Spatial, CrossProductsAreDual) {
  // (V x* F) . M == -F . (V x M), and V x V == 0.
  const Vec6 V = RandomVec6(2.0);
  const Vec6 M = RandomVec6(2.0);
  const Vec6 F = RandomVec6(2.0);
  EXPECT_NEAR(CrossForce(V, F).dot(M), -F.dot(CrossMotion(V, M)), 1e-13);
  EXPECT_TRUE(AllNear(CrossMotion(V, V), Vec6::Zero(), 1e-15));
  // Componentwise, from the definitions [w x v' + v x w'; w x w'].
  Vec6 expected;
  expected << V.tail<3>().cross(M.head<3>()) + V.head<3>().cross(M.tail<3>()),
      V.tail<3>().cross(M.tail<3>());
  EXPECT_TRUE(AllNear(CrossMotion(V, M), expected, 1e-15));
  // Cross products commute with a change of coordinates.
  const Transform X = RandomTransform();
  EXPECT_TRUE(AllNear(X.MotionToParent(CrossMotion(V, M)),
                      CrossMotion(X.MotionToParent(V), X.MotionToParent(M)), 1e-13));
  EXPECT_TRUE(AllNear(X.ForceToParent(CrossForce(V, F)),
                      CrossForce(X.MotionToParent(V), X.ForceToParent(F)), 1e-13));
}

TEST(Spatial, InertiaFromComAndBack) {
  const double m = 2.5;
  const Vec3 c(0.1, -0.3, 0.2);
  const Mat3 Ic = RandomComInertia();
  const SpatialInertia I = SpatialInertia::FromComInertia(m, c, Ic);
  EXPECT_DOUBLE_EQ(I.mass, m);
  EXPECT_TRUE(AllNear(I.h, m * c, 1e-15));
  // Parallel axis theorem: I_o = I_c + m (|c|^2 1 - c c^T).
  EXPECT_TRUE(AllNear(I.I, Mat3(Ic + m * (c.squaredNorm() * Mat3::Identity() - c * c.transpose())),
                      1e-14));
  EXPECT_TRUE(AllNear(I.com(), c, 1e-15));
  EXPECT_TRUE(AllNear(I.InertiaAboutCom(), Ic, 1e-14));
  EXPECT_TRUE(AllNear(SpatialInertia{}.com(), Vec3::Zero(), 0.0));
}

TEST(Spatial, InertiaTimesTwistIsMomentum) {
  // A body whose origin moves at v with angular velocity w: p = m (v + w x c),
  // L_o = I_c w + c x p (angular momentum about the origin).
  const double m = 1.7;
  const Vec3 c(0.2, 0.1, -0.4);
  const Mat3 Ic = RandomComInertia();
  const SpatialInertia I = SpatialInertia::FromComInertia(m, c, Ic);
  const Vec6 V = RandomVec6(2.0);
  const Vec3 p = m * (V.head<3>() + V.tail<3>().cross(c));
  Vec6 expected;
  expected << p, Ic * V.tail<3>() + c.cross(p);
  EXPECT_TRUE(AllNear(I * V, expected, 1e-14));
  EXPECT_TRUE(AllNear(I.Matrix() * V, expected, 1e-14));
  EXPECT_TRUE(AllNear(I.Matrix(), I.Matrix().transpose(), 1e-15));
  // Kinetic energy: 1/2 m |v_c|^2 + 1/2 w^T Ic w.
  const Vec3 w = V.tail<3>();
  EXPECT_NEAR(0.5 * V.dot(I * V), 0.5 * p.squaredNorm() / m + 0.5 * w.dot(Ic * w), 1e-13);
}

TEST(Spatial, InertiaToParentKeepsEnergyAndMomentum) {
  const SpatialInertia I_B = SpatialInertia::FromComInertia(3.0, Vec3(0.0, 0.2, 0.1),
                                                            RandomComInertia());
  const Transform X_AB = RandomTransform();
  const SpatialInertia I_A = I_B.ToParent(X_AB);
  const Vec6 V_B = RandomVec6(2.0);
  const Vec6 V_A = X_AB.MotionToParent(V_B);
  EXPECT_NEAR(V_A.dot(I_A * V_A), V_B.dot(I_B * V_B), 1e-12);
  EXPECT_TRUE(AllNear(I_A * V_A, X_AB.ForceToParent(I_B * V_B), 1e-13));
  EXPECT_NEAR(I_A.mass, I_B.mass, 0.0);
  EXPECT_TRUE(AllNear(I_A.com(), X_AB.Apply(I_B.com()), 1e-14));
  // The rotational inertia about the COM only rotates.
  EXPECT_TRUE(AllNear(I_A.InertiaAboutCom(),
                      Mat3(X_AB.R * I_B.InertiaAboutCom() * X_AB.R.transpose()), 1e-13));
}

TEST(Spatial, InertiasAdd) {
  SpatialInertia a = SpatialInertia::FromComInertia(1.0, Vec3(0.1, 0, 0), RandomComInertia());
  const SpatialInertia b = SpatialInertia::FromComInertia(2.0, Vec3(0, 0.3, 0), RandomComInertia());
  const Vec6 V = RandomVec6(1.0);
  const Vec6 expected = a * V + b * V;
  a += b;
  EXPECT_TRUE(AllNear(a * V, expected, 1e-14));
  EXPECT_TRUE(AllNear(a.com(), Vec3(Vec3(0.1, 0.6, 0) / 3.0), 1e-15));
}

TEST(Spatial, AxisAngleIsRodrigues) {
  const Vec3 axis = Vec3(0.3, -0.5, 0.8).normalized();
  for (double angle : {0.0, 0.3, -2.0, M_PI}) {
    EXPECT_TRUE(AllNear(AxisAngle(axis, angle), Eigen::AngleAxisd(angle, axis).toRotationMatrix(),
                        1e-15))
        << "angle " << angle;
  }
}

}  // namespace
}  // namespace wbe::core
