/// Kinematics and dynamics (dynamics.hpp) on small robots with closed-form answers:
/// a pendulum, a two-link planar arm, a cart-pole and a tilted slider, each on a fixed and on an
/// accelerating, rotating base; the F/T sensor reading's frame and sign; and the Status codes of
/// the cycle functions for bad input.
///
/// Expected values come from textbook formulas, or from the single-body Newton-Euler in
/// closed_form.hpp (Coriolis theorem in an inertial frame), never from the core itself.

#include "wbe/core/dynamics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <span>
#include <tuple>
#include <vector>

#include "closed_form.hpp"
#include "test_util.hpp"

namespace wbe::core {
namespace {

using test::AllNear;
using test::FrameLinkXml;
using test::InertiaTensor;
using test::JointXml;
using test::LinkXml;
using test::OnBase;
using test::RelativeMotion;
using test::RequiredWrench;
using test::RobotXml;
using test::RpyRotation;
using test::TurningAbout;

constexpr double kG = 9.81;
constexpr double kTol = 1e-12;  // relative, see AllNear
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

struct RneaResult {
  VecX tau;
  Vec6 base_wrench;
};

RneaResult RunRnea(const Model& model, Data& data, const VecX& q, const VecX& dq, const VecX& ddq,
                   const BaseMotion& base, std::span<const ExternalWrench> external = {}) {
  RneaResult r{VecX::Zero(model.nq()), Vec6::Zero()};
  const Status s = Rnea(model, &data, q, dq, ddq, base, external, r.tau);
  EXPECT_EQ(s, Status::kOk) << ToString(s);
  r.base_wrench = data.base_wrench;
  return r;
}

MatX RunCrba(const Model& model, Data& data, const VecX& q) {
  MatX M = MatX::Zero(6 + model.nq(), 6 + model.nq());
  const Status s = Crba(model, &data, q, M);
  EXPECT_EQ(s, Status::kOk) << ToString(s);
  return M;
}

VecX RunBias(const Model& model, Data& data, const VecX& q, const VecX& dq, const Vec3& w) {
  VecX h = VecX::Zero(6 + model.nq());
  const Status s = Bias(model, &data, q, dq, w, h);
  EXPECT_EQ(s, Status::kOk) << ToString(s);
  return h;
}

VecX Scalar(double v) { return VecX::Constant(1, v); }

/// Wrench [f; n about P] in base coordinates from one given at a frame (R, p in the base).
Vec6 WrenchAbout(const Mat3& R, const Vec3& p, const Vec6& F_frame, const Vec3& P) {
  Vec6 out;
  out.head<3>() = R * F_frame.head<3>();
  out.tail<3>() = R * F_frame.tail<3>() + (p - P).cross(Vec3(out.head<3>()));
  return out;
}

// ---------------------------------------------------------------------------------------------
// Single pendulum. The base link "base" (its own mass, irrelevant for tau) holds the hinge at its
// origin, axis +y. The rod's COM is l below the hinge at q = 0 and the rod has a full rotational
// inertia I_c about its COM. The rod frame is Ry(q), so the COM is at c = (-l sin q, 0, -l cos q).
// With gravity (0, 0, -g): potential V = -m g l cos q, and
//   tau = (m l^2 + I_yy) ddq + m g l sin q.
// ---------------------------------------------------------------------------------------------
struct Pendulum {
  double m = 1.3;
  double l = 0.45;
  Mat3 I_c = InertiaTensor(0.02, 0.021, 0.005, 0.0, 0.002, 0.0);  // y is a principal axis
  double m0 = 2.0;
  Vec3 c0 = Vec3(0.1, -0.05, 0.2);
  Mat3 I0 = InertiaTensor(0.03, 0.04, 0.05, 0.001);

  std::string Xml() const {
    return RobotXml("pendulum",
                    LinkXml("base", m0, c0, I0) + LinkXml("rod", m, Vec3(0, 0, -l), I_c) +
                        FrameLinkXml("tip") +
                        JointXml("hinge", "continuous", "base", "rod", Vec3::Zero(), Vec3::Zero(),
                                 Vec3::UnitY()) +
                        JointXml("tip_joint", "fixed", "rod", "tip", Vec3(0, 0, -2 * l),
                                 Vec3::Zero()));
  }
  /// Relative motion of the rod (hinge at the base origin, axis y).
  RelativeMotion Rod(double q, double dq, double ddq) const {
    const Mat3 R = Eigen::AngleAxisd(q, Vec3::UnitY()).toRotationMatrix();
    return TurningAbout(m, Vec3::Zero(), Vec3::UnitY(), R * Vec3(0, 0, -l), R * I_c * R.transpose(),
                        dq, ddq);
  }
};

TEST(PendulumClosedForm, FixedBase) {
  const Pendulum p;
  const Model model = Model::FromUrdfString(p.Xml(), {}, "pendulum.urdf");
  ASSERT_EQ(model.nq(), 1);
  Data data(model);
  const BaseMotion fixed = BaseMotion::Fixed(Vec3(0, 0, -kG));
  for (const auto& [q, dq, ddq] : {std::tuple{0.0, 0.0, 0.0}, std::tuple{0.7, -1.2, 2.5},
                                   std::tuple{-2.4, 3.0, -0.8}, std::tuple{M_PI / 2, 0.0, 0.0}}) {
    const RneaResult r = RunRnea(model, data, Scalar(q), Scalar(dq), Scalar(ddq), fixed);
    const double expected = (p.m * p.l * p.l + p.I_c(1, 1)) * ddq + p.m * kG * p.l * std::sin(q);
    EXPECT_TRUE(AllNear(r.tau, Scalar(expected), kTol)) << "q " << q;
    // The world holds the base: the total wrench the base and the rod need, about the base origin.
    const Vec6 expected_base = RequiredWrench(OnBase(p.m0, p.c0, p.I0), fixed, Vec3::Zero()) +
                               RequiredWrench(p.Rod(q, dq, ddq), fixed, Vec3::Zero());
    EXPECT_TRUE(AllNear(r.base_wrench, expected_base, kTol)) << "q " << q;
  }
}

// The base's origin (the hinge) has proper acceleration a = (a_x, a_y, a_z) and the base turns
// about y at rate W with rate change dW. In an inertial frame the rod's absolute angle is
// (base angle + q), so its angular acceleration is (dW + ddq) y. Moments about the hinge, y part:
//   c x m(a + (dW + ddq) y x c - (W + dq)^2 c) . y = m l (a_z sin q - a_x cos q) + m l^2 (dW + ddq)
// and I_c (dW + ddq) y . y = I_yy (dW + ddq) (w x I w = 0: y is principal), so
//   tau = (m l^2 + I_yy)(ddq + dW) + m l (a_z sin q - a_x cos q);   a_y and W do not enter.
// With a = (0, 0, g) this is the fixed-base formula.
TEST(PendulumClosedForm, AcceleratingRotatingBase) {
  const Pendulum p;
  const Model model = Model::FromUrdfString(p.Xml(), {}, "pendulum.urdf");
  Data data(model);
  const double W = 0.8;
  const double dW = -2.1;
  const BaseMotion base{Vec3(1.7, 0.6, 12.3), Vec3(0, W, 0), Vec3(0, dW, 0)};
  for (const auto& [q, dq, ddq] :
       {std::tuple{0.3, 0.0, 0.0}, std::tuple{0.7, -1.2, 2.5}, std::tuple{-2.4, 3.0, -0.8}}) {
    const RneaResult r = RunRnea(model, data, Scalar(q), Scalar(dq), Scalar(ddq), base);
    const Vec3& a = base.proper_acceleration;
    const double expected = (p.m * p.l * p.l + p.I_c(1, 1)) * (ddq + dW) +
                            p.m * p.l * (a.z() * std::sin(q) - a.x() * std::cos(q));
    EXPECT_TRUE(AllNear(r.tau, Scalar(expected), kTol)) << "q " << q;
  }
}

// A pendulum in general position: the hinge is offset and tilted (origin xyz/rpy, axis u), the
// rod's inertial frame is rotated, and the base moves in 3D. Expected: the rod's Newton-Euler
// (closed_form.hpp) about the hinge, projected on the axis; the base wrench is the sum of what
// the base body and the rod need, about the base origin. An external wrench at the tip (the
// environment pushing the robot) lowers what the joint and the world must supply.
TEST(PendulumClosedForm, GeneralGeometryAndExternalWrench) {
  const double m = 0.9;
  const Vec3 com_rod(0.1, 0.05, -0.4);
  const Vec3 rpy_inertial(0.2, 0.5, -0.7);
  const Mat3 I_c = InertiaTensor(0.03, 0.025, 0.012, 0.001, -0.002, 0.0015);
  const double m0 = 1.5;
  const Vec3 c0(-0.02, 0.03, 0.05);
  const Mat3 I0 = InertiaTensor(0.01, 0.012, 0.015);
  const Vec3 p_j(0.05, -0.1, 0.3);
  const Vec3 rpy_j(0.3, -0.4, 1.1);
  const Vec3 u = Vec3(0.2, 0.9, -0.3).normalized();
  const Vec3 p_tip(0.02, -0.01, -0.6);
  const Vec3 rpy_tip(0.5, 0.1, -0.3);
  const std::string xml = RobotXml(
      "pendulum3d", LinkXml("base", m0, c0, I0) + LinkXml("rod", m, com_rod, I_c, rpy_inertial) +
                        FrameLinkXml("tip") +
                        JointXml("hinge", "revolute", "base", "rod", p_j, rpy_j, u) +
                        JointXml("tip_joint", "fixed", "rod", "tip", p_tip, rpy_tip));
  const Model model = Model::FromUrdfString(xml, {}, "pendulum3d.urdf");
  Data data(model);
  const FrameIndex tip = model.FrameIndexOf("tip");

  const double q = 0.9;
  const double dq = -1.7;
  const double ddq = 3.2;
  const BaseMotion base{Vec3(0.8, -1.1, 10.2), Vec3(0.4, -0.9, 1.3), Vec3(-1.5, 2.2, 0.7)};

  const Mat3 R_j = RpyRotation(rpy_j.x(), rpy_j.y(), rpy_j.z());
  const Vec3 u_b = R_j * u;
  const Mat3 R_rod = R_j * Eigen::AngleAxisd(q, u).toRotationMatrix();
  const Mat3 R_in = RpyRotation(rpy_inertial.x(), rpy_inertial.y(), rpy_inertial.z());
  const Mat3 I_c_base = R_rod * R_in * I_c * R_in.transpose() * R_rod.transpose();
  const RelativeMotion rod = TurningAbout(m, p_j, u_b, R_rod * com_rod, I_c_base, dq, ddq);
  const RelativeMotion base_body = OnBase(m0, c0, I0);

  const RneaResult r = RunRnea(model, data, Scalar(q), Scalar(dq), Scalar(ddq), base);
  const double expected_tau = u_b.dot(RequiredWrench(rod, base, p_j).tail<3>());
  EXPECT_TRUE(AllNear(r.tau, Scalar(expected_tau), kTol));
  const Vec6 expected_base =
      RequiredWrench(base_body, base, Vec3::Zero()) + RequiredWrench(rod, base, Vec3::Zero());
  EXPECT_TRUE(AllNear(r.base_wrench, expected_base, kTol));

  // The tip frame's pose, from the URDF numbers.
  const Mat3 R_tip = R_rod * RpyRotation(rpy_tip.x(), rpy_tip.y(), rpy_tip.z());
  const Vec3 o_tip = p_j + R_rod * p_tip;
  const Transform X_tip = FramePose(model, data, tip);
  EXPECT_TRUE(AllNear(X_tip.R, R_tip, kTol));
  EXPECT_TRUE(AllNear(X_tip.p, o_tip, kTol));

  Vec6 F_tip;
  F_tip << 3.0, -2.0, 5.0, 0.4, -0.7, 0.2;
  const std::vector<ExternalWrench> external{{tip, F_tip}};
  const RneaResult re = RunRnea(model, data, Scalar(q), Scalar(dq), Scalar(ddq), base, external);
  const double expected_tau_e =
      expected_tau - u_b.dot(WrenchAbout(R_tip, o_tip, F_tip, p_j).tail<3>());
  EXPECT_TRUE(AllNear(re.tau, Scalar(expected_tau_e), kTol));
  EXPECT_TRUE(AllNear(re.base_wrench,
                      Vec6(expected_base - WrenchAbout(R_tip, o_tip, F_tip, Vec3::Zero())), kTol));
}

// ---------------------------------------------------------------------------------------------
// Two-link planar arm (Spong, "Robot Modeling and Control", ch. 7): joints about z, "shoulder"
// at p in the base, "elbow" l1 along the upper link's x. COMs at (lc_i, 0, dz_i) in the link
// frames (dz does not enter planar motion), rotational inertias I_i about the COMs (only I_zz
// enters). q1 = shoulder, q2 = elbow; in the model's alphabetical order elbow comes first.
//   M11 = m1 lc1^2 + I1 + m2 (l1^2 + lc2^2 + 2 l1 lc2 cos q2) + I2
//   M12 = m2 (lc2^2 + l1 lc2 cos q2) + I2,   M22 = m2 lc2^2 + I2
//   C dq = [ -m2 l1 lc2 sin q2 (2 dq1 dq2 + dq2^2);  m2 l1 lc2 sin q2 dq1^2 ]
// and with the shoulder's proper acceleration a (a - g; (0, g) for gravity along -y):
//   G1 = m1 lc1 (-s1 a_x + c1 a_y) + m2 (l1 (-s1 a_x + c1 a_y) + lc2 (-s12 a_x + c12 a_y))
//   G2 = m2 lc2 (-s12 a_x + c12 a_y)
// On a base turning about z (rate W, rate change dW) the absolute shoulder angle is q1 + base
// angle: use (dq1 + W, dq2) in C, (ddq1 + dW, ddq2) with M, and the shoulder's acceleration
// a = a_base + dW z x p - W^2 p.
// ---------------------------------------------------------------------------------------------
struct TwoLink {
  Vec3 p = Vec3(0.07, -0.03, 0.0);
  double l1 = 0.5;
  double lc1 = 0.22;
  double lc2 = 0.31;
  double dz1 = 0.02;
  double dz2 = -0.015;
  double m1 = 2.1;
  double m2 = 1.4;
  Mat3 I1 = InertiaTensor(0.01, 0.045, 0.05, 0.001, 0.0005, -0.0007);
  Mat3 I2 = InertiaTensor(0.005, 0.028, 0.03, -0.0004, 0.0003, 0.0002);
  double m0 = 3.0;
  Vec3 c0 = Vec3(0.01, 0.02, -0.05);
  Mat3 I0 = InertiaTensor(0.02, 0.03, 0.04);

  std::string Xml() const {
    return RobotXml(
        "two_link",
        LinkXml("base", m0, c0, I0) + LinkXml("upper", m1, Vec3(lc1, 0, dz1), I1) +
            LinkXml("fore", m2, Vec3(lc2, 0, dz2), I2) + FrameLinkXml("hand") +
            JointXml("shoulder", "revolute", "base", "upper", p, Vec3::Zero(), Vec3::UnitZ()) +
            JointXml("elbow", "revolute", "upper", "fore", Vec3(l1, 0, 0), Vec3::Zero(),
                     Vec3::UnitZ()) +
            JointXml("hand_joint", "fixed", "fore", "hand", Vec3(0.4, 0, 0), Vec3::Zero()));
  }
  Eigen::Matrix2d M(double q2) const {
    const double c2 = std::cos(q2);
    Eigen::Matrix2d out;
    out(0, 0) =
        m1 * lc1 * lc1 + I1(2, 2) + m2 * (l1 * l1 + lc2 * lc2 + 2 * l1 * lc2 * c2) + I2(2, 2);
    out(0, 1) = out(1, 0) = m2 * (lc2 * lc2 + l1 * lc2 * c2) + I2(2, 2);
    out(1, 1) = m2 * lc2 * lc2 + I2(2, 2);
    return out;
  }
  Eigen::Vector2d Cdq(double q2, const Eigen::Vector2d& th) const {
    const double h = -m2 * l1 * lc2 * std::sin(q2);
    return {h * (2 * th[0] * th[1] + th[1] * th[1]), -h * th[0] * th[0]};
  }
  Eigen::Vector2d G(double q1, double q2, const Vec3& a) const {
    const double s1 = std::sin(q1), c1 = std::cos(q1);
    const double s12 = std::sin(q1 + q2), c12 = std::cos(q1 + q2);
    const double g1 = -s1 * a.x() + c1 * a.y();
    const double g12 = -s12 * a.x() + c12 * a.y();
    return {m1 * lc1 * g1 + m2 * (l1 * g1 + lc2 * g12), m2 * lc2 * g12};
  }

  // Newton-Euler pieces (closed_form.hpp) for a general base motion.
  RelativeMotion Upper(double q1, double dq1, double ddq1) const {
    const Mat3 R1 = Eigen::AngleAxisd(q1, Vec3::UnitZ()).toRotationMatrix();
    return TurningAbout(m1, p, Vec3::UnitZ(), R1 * Vec3(lc1, 0, dz1), R1 * I1 * R1.transpose(),
                        dq1, ddq1);
  }
  Vec3 Elbow(double q1) const {
    return p + Eigen::AngleAxisd(q1, Vec3::UnitZ()).toRotationMatrix() * Vec3(l1, 0, 0);
  }
  RelativeMotion Fore(double q1, double q2, double dq1, double dq2, double ddq1,
                      double ddq2) const {
    const Vec3 z = Vec3::UnitZ();
    const Vec3 d1 = Elbow(q1) - p;
    const Mat3 R12 = Eigen::AngleAxisd(q1 + q2, z).toRotationMatrix();
    const Vec3 r2 = R12 * Vec3(lc2, 0, dz2);
    RelativeMotion b;
    b.mass = m2;
    b.com = Elbow(q1) + r2;
    b.I_com = R12 * I2 * R12.transpose();
    b.w_rel = (dq1 + dq2) * z;
    b.dw_rel = (ddq1 + ddq2) * z;
    b.com_vel = dq1 * z.cross(d1) + (dq1 + dq2) * z.cross(r2);
    b.com_acc = ddq1 * z.cross(d1) + dq1 * dq1 * z.cross(z.cross(d1)) +
                (ddq1 + ddq2) * z.cross(r2) + (dq1 + dq2) * (dq1 + dq2) * z.cross(z.cross(r2));
    return b;
  }
};

struct TwoLinkFixture : ::testing::Test {
  TwoLink arm;
  Model model = Model::FromUrdfString(arm.Xml(), {}, "two_link.urdf");
  Data data{model};
  int i1 = model.JointIndexOf("shoulder");
  int i2 = model.JointIndexOf("elbow");
  VecX Pack(double v1, double v2) const {
    VecX v(2);
    v[i1] = v1;
    v[i2] = v2;
    return v;
  }
  Eigen::Vector2d Unpack(const VecX& v) const { return {v[i1], v[i2]}; }
};

TEST_F(TwoLinkFixture, JointsAreInAlphabeticalOrder) {
  ASSERT_EQ(model.nq(), 2);
  EXPECT_EQ(i2, 0);
  EXPECT_EQ(i1, 1);
  EXPECT_EQ(model.joints()[0].name, "elbow");
}

TEST_F(TwoLinkFixture, FixedBaseTorquesMassMatrixAndBias) {
  const BaseMotion fixed = BaseMotion::Fixed(Vec3(0, -kG, 0));
  for (const auto& [q1, q2, dq1, dq2, ddq1, ddq2] :
       {std::tuple{0.0, 0.0, 0.0, 0.0, 0.0, 0.0}, std::tuple{0.4, -1.1, 1.3, -0.6, 2.0, -3.0},
        std::tuple{-2.0, 2.5, -2.2, 1.9, -0.5, 1.1}}) {
    const Eigen::Vector2d dq(dq1, dq2);
    const Eigen::Vector2d ddq(ddq1, ddq2);
    const RneaResult r =
        RunRnea(model, data, Pack(q1, q2), Pack(dq1, dq2), Pack(ddq1, ddq2), fixed);
    const Eigen::Vector2d expected =
        arm.M(q2) * ddq + arm.Cdq(q2, dq) + arm.G(q1, q2, Vec3(0, kG, 0));
    EXPECT_TRUE(AllNear(Unpack(r.tau), expected, kTol)) << "q " << q1 << ", " << q2;

    const MatX M = RunCrba(model, data, Pack(q1, q2));
    Eigen::Matrix2d Mjj;
    Mjj << M(6 + i1, 6 + i1), M(6 + i1, 6 + i2), M(6 + i2, 6 + i1), M(6 + i2, 6 + i2);
    EXPECT_TRUE(AllNear(Mjj, arm.M(q2), kTol));

    const VecX h = RunBias(model, data, Pack(q1, q2), Pack(dq1, dq2), Vec3::Zero());
    EXPECT_TRUE(AllNear(Eigen::Vector2d(h[6 + i1], h[6 + i2]), arm.Cdq(q2, dq), kTol));
  }
}

TEST_F(TwoLinkFixture, PlanarAcceleratingRotatingBase) {
  const double W = -0.7;
  const double dW = 1.9;
  // a_z pushes along the joint axes and changes no torque.
  const BaseMotion base{Vec3(0.9, 10.4, 0.5), Vec3(0, 0, W), Vec3(0, 0, dW)};
  const Vec3 z = Vec3::UnitZ();
  const Vec3 a_shoulder = base.proper_acceleration + dW * z.cross(arm.p) - W * W * arm.p;
  for (const auto& [q1, q2, dq1, dq2, ddq1, ddq2] :
       {std::tuple{0.4, -1.1, 1.3, -0.6, 2.0, -3.0}, std::tuple{-2.0, 2.5, -2.2, 1.9, -0.5, 1.1}}) {
    const RneaResult r =
        RunRnea(model, data, Pack(q1, q2), Pack(dq1, dq2), Pack(ddq1, ddq2), base);
    const Eigen::Vector2d th_dot(dq1 + W, dq2);
    const Eigen::Vector2d th_ddot(ddq1 + dW, ddq2);
    const Eigen::Vector2d expected =
        arm.M(q2) * th_ddot + arm.Cdq(q2, th_dot) + arm.G(q1, q2, a_shoulder);
    EXPECT_TRUE(AllNear(Unpack(r.tau), expected, kTol)) << "q " << q1 << ", " << q2;

    // Bias: the same with zero accelerations and zero proper acceleration.
    const VecX h = RunBias(model, data, Pack(q1, q2), Pack(dq1, dq2), base.angular_velocity);
    const Eigen::Vector2d expected_h =
        arm.Cdq(q2, th_dot) + arm.G(q1, q2, Vec3(-W * W * arm.p));
    EXPECT_TRUE(AllNear(Eigen::Vector2d(h[6 + i1], h[6 + i2]), expected_h, kTol));
  }
}

// Out-of-plane base motion: the textbook formula no longer applies; each joint's torque is the
// axis component of what its subtree needs (Newton-Euler per link), about the joint.
TEST_F(TwoLinkFixture, GeneralAcceleratingBaseAndBias) {
  const BaseMotion base{Vec3(-1.2, 0.7, 9.3), Vec3(0.6, -1.1, 0.5), Vec3(2.0, 0.3, -1.4)};
  const double q1 = 0.8, q2 = -0.5, dq1 = -1.4, dq2 = 2.1, ddq1 = 0.9, ddq2 = -2.6;
  const RelativeMotion base_body = OnBase(arm.m0, arm.c0, arm.I0);
  const RelativeMotion upper = arm.Upper(q1, dq1, ddq1);
  const RelativeMotion fore = arm.Fore(q1, q2, dq1, dq2, ddq1, ddq2);
  const Vec3 z = Vec3::UnitZ();
  const Vec3 elbow = arm.Elbow(q1);

  const RneaResult r = RunRnea(model, data, Pack(q1, q2), Pack(dq1, dq2), Pack(ddq1, ddq2), base);
  const Eigen::Vector2d expected(
      z.dot((RequiredWrench(upper, base, arm.p) + RequiredWrench(fore, base, arm.p)).tail<3>()),
      z.dot(RequiredWrench(fore, base, elbow).tail<3>()));
  EXPECT_TRUE(AllNear(Unpack(r.tau), expected, kTol));
  const Vec6 expected_base = RequiredWrench(base_body, base, Vec3::Zero()) +
                             RequiredWrench(upper, base, Vec3::Zero()) +
                             RequiredWrench(fore, base, Vec3::Zero());
  EXPECT_TRUE(AllNear(r.base_wrench, expected_base, kTol));

  // Bias(q, dq, w) = the same motion with zero proper acceleration, dw = 0 and ddq = 0.
  const BaseMotion coast{Vec3::Zero(), base.angular_velocity, Vec3::Zero()};
  const RelativeMotion upper0 = arm.Upper(q1, dq1, 0.0);
  const RelativeMotion fore0 = arm.Fore(q1, q2, dq1, dq2, 0.0, 0.0);
  VecX expected_h(8);
  expected_h.head<6>() = RequiredWrench(base_body, coast, Vec3::Zero()) +
                         RequiredWrench(upper0, coast, Vec3::Zero()) +
                         RequiredWrench(fore0, coast, Vec3::Zero());
  expected_h[6 + i1] =
      z.dot((RequiredWrench(upper0, coast, arm.p) + RequiredWrench(fore0, coast, arm.p)).tail<3>());
  expected_h[6 + i2] = z.dot(RequiredWrench(fore0, coast, elbow).tail<3>());
  const VecX h = RunBias(model, data, Pack(q1, q2), Pack(dq1, dq2), base.angular_velocity);
  EXPECT_TRUE(AllNear(h, expected_h, kTol));
}

// The full floating-base mass matrix for nu = [v; w; dq] (base twist in base coordinates).
//   base block: sum over links of [[m 1, -m [c]x], [m [c]x, I_c - m [c]x^2]]
//   column of joint j: the momentum (about the base origin) of the links beyond j when only
//   joint j turns at unit rate: their twist about the base origin is [o_j x z; z].
TEST_F(TwoLinkFixture, FloatingBaseMassMatrix) {
  const double q1 = -0.6, q2 = 1.3;
  const Mat3 R1 = Eigen::AngleAxisd(q1, Vec3::UnitZ()).toRotationMatrix();
  const Mat3 R12 = Eigen::AngleAxisd(q1 + q2, Vec3::UnitZ()).toRotationMatrix();
  struct Link {
    double m;
    Vec3 c;
    Mat3 I;
  };
  const Link base{arm.m0, arm.c0, arm.I0};
  const Link upper{arm.m1, arm.p + R1 * Vec3(arm.lc1, 0, arm.dz1), R1 * arm.I1 * R1.transpose()};
  const Link fore{arm.m2, arm.Elbow(q1) + R12 * Vec3(arm.lc2, 0, arm.dz2),
                  R12 * arm.I2 * R12.transpose()};
  auto block = [](const Link& k) {
    const Mat3 C = test::Hat(k.c);
    Mat6 out;
    out << k.m * Mat3::Identity(), -k.m * C, k.m * C, k.I - k.m * C * C;
    return out;
  };
  auto unit_turn = [](const Vec3& o) {
    Vec6 V;
    V << o.cross(Vec3::UnitZ()), Vec3::UnitZ();
    return V;
  };
  MatX expected = MatX::Zero(8, 8);
  expected.topLeftCorner<6, 6>() = block(base) + block(upper) + block(fore);
  const Vec6 col1 = (block(upper) + block(fore)) * unit_turn(arm.p);
  const Vec6 col2 = block(fore) * unit_turn(arm.Elbow(q1));
  expected.block<6, 1>(0, 6 + i1) = col1;
  expected.block<6, 1>(0, 6 + i2) = col2;
  expected.block<1, 6>(6 + i1, 0) = col1.transpose();
  expected.block<1, 6>(6 + i2, 0) = col2.transpose();
  const Eigen::Matrix2d Mjj = arm.M(q2);
  expected(6 + i1, 6 + i1) = Mjj(0, 0);
  expected(6 + i1, 6 + i2) = expected(6 + i2, 6 + i1) = Mjj(0, 1);
  expected(6 + i2, 6 + i2) = Mjj(1, 1);

  const MatX M = RunCrba(model, data, Pack(q1, q2));
  EXPECT_TRUE(AllNear(M, expected, kTol));
}

// ---------------------------------------------------------------------------------------------
// Cart-pole: "slide" is prismatic along the base x axis, the cart (mass Mc) carries the hinge
// "pole_hinge" (axis y, at the cart's origin); the pole's COM is l above the hinge at q = 0, so
// it sits at (x + l sin t, 0, l cos t). Lagrange with gravity (0, 0, -g):
//   F   = (Mc + m) ddx + m l cos t ddt - m l sin t dt^2
//   tau = m l cos t ddx + (m l^2 + I_yy) ddt - m g l sin t
// ---------------------------------------------------------------------------------------------
TEST(PrismaticClosedForm, CartPoleFixedBase) {
  const double Mc = 3.0, m = 0.7, l = 0.6;
  const Mat3 I_cart = InertiaTensor(0.1, 0.12, 0.14, 0.01);
  const Mat3 I_pole = InertiaTensor(0.03, 0.032, 0.004, 0.0, 0.001, 0.0);
  const std::string xml = RobotXml(
      "cart_pole",
      LinkXml("base", 5.0, Vec3(0, 0, -0.1), InertiaTensor(1, 1, 1)) +
          LinkXml("cart", Mc, Vec3(0.05, 0.02, -0.03), I_cart) +
          LinkXml("pole", m, Vec3(0, 0, l), I_pole) +
          JointXml("slide", "prismatic", "base", "cart", Vec3::Zero(), Vec3::Zero(),
                   Vec3::UnitX()) +
          JointXml("pole_hinge", "continuous", "cart", "pole", Vec3::Zero(), Vec3::Zero(),
                   Vec3::UnitY()));
  const Model model = Model::FromUrdfString(xml, {}, "cart_pole.urdf");
  ASSERT_EQ(model.nq(), 2);
  const int ix = model.JointIndexOf("slide");
  const int it = model.JointIndexOf("pole_hinge");
  EXPECT_EQ(model.joints()[ix].type, JointType::kPrismatic);
  EXPECT_EQ(model.joints()[it].type, JointType::kContinuous);
  Data data(model);
  const double x = 0.3, t = 0.5, dx = -0.8, dt = 1.7, ddx = 1.2, ddt = -2.3;
  VecX q(2), dq(2), ddq(2);
  q[ix] = x, q[it] = t, dq[ix] = dx, dq[it] = dt, ddq[ix] = ddx, ddq[it] = ddt;
  const RneaResult r = RunRnea(model, data, q, dq, ddq, BaseMotion::Fixed(Vec3(0, 0, -kG)));
  const double s = std::sin(t), c = std::cos(t);
  EXPECT_NEAR(r.tau[ix], (Mc + m) * ddx + m * l * c * ddt - m * l * s * dt * dt,
              kTol * (1 + std::abs(r.tau[ix])));
  EXPECT_NEAR(r.tau[it], m * l * c * ddx + (m * l * l + I_pole(1, 1)) * ddt - m * kG * l * s,
              kTol * (1 + std::abs(r.tau[it])));

  const MatX M = RunCrba(model, data, q);
  EXPECT_NEAR(M(6 + ix, 6 + ix), Mc + m, kTol * 10);
  EXPECT_NEAR(M(6 + ix, 6 + it), m * l * c, kTol);
  EXPECT_NEAR(M(6 + it, 6 + ix), m * l * c, kTol);
  EXPECT_NEAR(M(6 + it, 6 + it), m * l * l + I_pole(1, 1), kTol);
  const VecX h = RunBias(model, data, q, dq, Vec3::Zero());
  EXPECT_NEAR(h[6 + ix], -m * l * s * dt * dt, kTol * 10);
  EXPECT_NEAR(h[6 + it], 0.0, kTol * 10);
}

// A slider on a tilted axis (origin xyz/rpy, axis u) on a base in 3D motion. The slider does
// not turn relative to the base; its COM is at p_j + R_j (q u + r), moving at dq R_j u. The
// joint force is the axis component of what the body needs: F = (R_j u) . m (a_com - g).
TEST(PrismaticClosedForm, TiltedSliderOnAcceleratingBase) {
  const double m = 1.8;
  const Vec3 r(0.03, -0.02, 0.05);
  const Mat3 I = InertiaTensor(0.02, 0.03, 0.025, 0.002);
  const Vec3 p_j(0.1, 0.2, -0.05);
  const Vec3 rpy_j(-0.4, 0.9, 0.2);
  const Vec3 u = Vec3(0.5, -0.3, 0.8).normalized();
  const std::string xml = RobotXml(
      "slider", LinkXml("base", 2.0, Vec3::Zero(), InertiaTensor(0.1, 0.1, 0.1)) +
                    LinkXml("carriage", m, r, I) +
                    JointXml("rail", "prismatic", "base", "carriage", p_j, rpy_j, u));
  const Model model = Model::FromUrdfString(xml, {}, "slider.urdf");
  Data data(model);
  const double q = 0.25, dq = -0.9, ddq = 1.6;
  const BaseMotion base{Vec3(1.1, -2.0, 8.7), Vec3(-0.5, 0.8, 1.2), Vec3(1.0, -0.6, 0.4)};
  const Mat3 R_j = RpyRotation(rpy_j.x(), rpy_j.y(), rpy_j.z());
  const Vec3 u_b = R_j * u;
  RelativeMotion carriage;
  carriage.mass = m;
  carriage.com = p_j + R_j * (q * u + r);
  carriage.com_vel = dq * u_b;
  carriage.com_acc = ddq * u_b;
  carriage.I_com = R_j * I * R_j.transpose();
  const RneaResult res = RunRnea(model, data, Scalar(q), Scalar(dq), Scalar(ddq), base);
  const double expected_force = u_b.dot(RequiredWrench(carriage, base, Vec3::Zero()).head<3>());
  EXPECT_TRUE(AllNear(res.tau, Scalar(expected_force), kTol));
  const Vec6 expected_base =
      RequiredWrench(OnBase(2.0, Vec3::Zero(), InertiaTensor(0.1, 0.1, 0.1)), base, Vec3::Zero()) +
      RequiredWrench(carriage, base, Vec3::Zero());
  EXPECT_TRUE(AllNear(res.base_wrench, expected_base, kTol));
  // A prismatic joint's own inertia is the moved mass.
  const MatX M = RunCrba(model, data, Scalar(q));
  EXPECT_NEAR(M(6, 6), m, kTol);
}

// ---------------------------------------------------------------------------------------------
// F/T sensor reading: frame (child, parent, sensor) and direction (child_to_parent,
// parent_to_child), with the base on either side of the sensor. An arm hangs from the base by
// "shoulder" (axis y); the sensor joint "ft_joint" (fixed, offset and rotated) joins "upper"
// (parent) to "lower" (child); "tip" is a massless frame on "lower".
// child_to_parent means: the wrench the child link exerts on the parent link.
// ---------------------------------------------------------------------------------------------
struct SensorArm {
  double m0 = 1.0, m1 = 0.8, m2 = 0.6;
  Vec3 c0 = Vec3(0.01, 0.0, 0.02), c1 = Vec3(0.0, 0.0, -0.15), c2 = Vec3(0.03, -0.01, -0.12);
  Mat3 I0 = InertiaTensor(0.01, 0.01, 0.01);
  Mat3 I1 = InertiaTensor(0.006, 0.0055, 0.002, 0.0001);
  Mat3 I2 = InertiaTensor(0.004, 0.0035, 0.0015, 0.0, -0.0002);
  Vec3 p_ft = Vec3(0.01, 0.02, -0.3), rpy_ft = Vec3(0.2, -0.3, 0.5);
  Vec3 p_sensor = Vec3(0.004, -0.003, 0.01), rpy_sensor = Vec3(0.1, 0.7, -0.4);
  Vec3 p_tip = Vec3(0.0, 0.0, -0.25);

  std::string Xml(const std::string& frame, const std::string& direction) const {
    const std::string sensor =
        "  <sensor name=\"ft\" type=\"force_torque\">\n"
        "    <parent joint=\"ft_joint\"/>\n"
        "    <force_torque>\n"
        "      <frame>" + frame + "</frame>\n"
        "      <measure_direction>" + direction + "</measure_direction>\n"
        "    </force_torque>\n"
        "    <origin xyz=\"" + test::Xyz(p_sensor) + "\" rpy=\"" + test::Xyz(rpy_sensor) + "\"/>\n"
        "  </sensor>\n";
    return RobotXml("sensor_arm",
                    LinkXml("base", m0, c0, I0) + LinkXml("upper", m1, c1, I1) +
                        LinkXml("lower", m2, c2, I2) + FrameLinkXml("tip") +
                        JointXml("shoulder", "revolute", "base", "upper", Vec3::Zero(),
                                 Vec3::Zero(), Vec3::UnitY()) +
                        JointXml("ft_joint", "fixed", "upper", "lower", p_ft, rpy_ft) +
                        JointXml("tip_joint", "fixed", "lower", "tip", p_tip, Vec3::Zero()) +
                        sensor);
  }
  // Poses in the URDF root ("base") at shoulder angle q.
  Mat3 RUpper(double q) const { return Eigen::AngleAxisd(q, Vec3::UnitY()).toRotationMatrix(); }
  Mat3 RLower(double q) const {
    return RUpper(q) * RpyRotation(rpy_ft.x(), rpy_ft.y(), rpy_ft.z());
  }
  Vec3 OLower(double q) const { return RUpper(q) * p_ft; }
  /// Measurement frame (R, origin) in "base" for frame kind child | parent | sensor.
  std::pair<Mat3, Vec3> Measurement(const std::string& frame, double q) const {
    if (frame == "parent") {
      return {RUpper(q), Vec3::Zero()};
    }
    if (frame == "child") {
      return {RLower(q), OLower(q)};
    }
    return {RLower(q) * RpyRotation(rpy_sensor.x(), rpy_sensor.y(), rpy_sensor.z()),
            OLower(q) + RLower(q) * p_sensor};
  }
  RelativeMotion Lower(double q, double dq, double ddq) const {
    return TurningAbout(m2, Vec3::Zero(), Vec3::UnitY(), OLower(q) + RLower(q) * c2,
                        RLower(q) * I2 * RLower(q).transpose(), dq, ddq);
  }
};

/// Express a wrench [f; n about the frame origin] given in base coordinates in the frame.
Vec6 InFrame(const std::pair<Mat3, Vec3>& X, const Vec6& W_about_origin) {
  Vec6 out;
  out << X.first.transpose() * W_about_origin.head<3>(),
      X.first.transpose() * W_about_origin.tail<3>();
  return out;
}

class SensorConvention
    : public ::testing::TestWithParam<std::tuple<std::string, std::string>> {};

TEST_P(SensorConvention, ReadingMatchesNewtonEuler) {
  const auto& [frame, direction] = GetParam();
  const SensorArm arm;
  const double sign = direction == "child_to_parent" ? 1.0 : -1.0;
  const Model model = Model::FromUrdfString(arm.Xml(frame, direction), {}, "sensor_arm.urdf");
  ASSERT_EQ(model.sensors().size(), 1u);
  const FtSensor& s = model.sensors()[0];
  EXPECT_EQ(s.name, "ft");
  EXPECT_EQ(s.joint_name, "ft_joint");
  EXPECT_EQ(s.parent_link, "upper");
  EXPECT_EQ(s.child_link, "lower");
  EXPECT_EQ(ToString(s.frame_kind), frame);
  EXPECT_EQ(ToString(s.direction), direction);
  EXPECT_TRUE(s.child_is_tree_child);
  // The measurement frame: the child link, the parent link, or a frame named after the sensor.
  // model.hpp says "<sensor name>"; the code says "<sensor name>_ft_frame", which cannot clash
  // with a link (the iCub URDFs have links named "l_leg_ft" etc.). Pinned to the code.
  EXPECT_EQ(model.frames()[s.frame].name,
            frame == "child" ? "lower" : (frame == "parent" ? "upper" : "ft_ft_frame"));
  Data data(model);

  // Static: the child side ("lower") hangs from the parent; the child pulls the parent down
  // with its weight: f = m2 g, moment about the frame origin (c2 - o) x m2 g.
  {
    const double q = 0.4;
    const Vec3 g(0, 0, -kG);
    RunRnea(model, data, Scalar(q), Scalar(0.0), Scalar(0.0), BaseMotion::Fixed(g));
    const auto X = arm.Measurement(frame, q);
    const Transform X_frame = FramePose(model, data, s.frame);
    EXPECT_TRUE(AllNear(X_frame.R, X.first, kTol));
    EXPECT_TRUE(AllNear(X_frame.p, X.second, kTol));
    const Vec3 c2 = arm.OLower(q) + arm.RLower(q) * arm.c2;
    Vec6 W;
    W << arm.m2 * g, (c2 - X.second).cross(arm.m2 * g);
    Vec6 reading;
    ASSERT_EQ(SensorWrench(model, data, 0, &reading), Status::kOk);
    EXPECT_TRUE(AllNear(reading, Vec6(sign * InFrame(X, W)), kTol));
  }
  // In motion on an accelerating base: the parent exerts on the child what the child needs.
  {
    const double q = -0.7, dq = 1.9, ddq = -2.4;
    const BaseMotion base{Vec3(0.6, -0.9, 11.0), Vec3(0.3, 0.8, -0.5), Vec3(-1.2, 0.4, 2.0)};
    RunRnea(model, data, Scalar(q), Scalar(dq), Scalar(ddq), base);
    const auto X = arm.Measurement(frame, q);
    const Vec6 W = -RequiredWrench(arm.Lower(q, dq, ddq), base, X.second);
    Vec6 reading;
    ASSERT_EQ(SensorWrench(model, data, 0, &reading), Status::kOk);
    EXPECT_TRUE(AllNear(reading, Vec6(sign * InFrame(X, W)), kTol));
  }
}

// With the base on the child side ("tip" fixed in the world), the parent side ("upper" and the
// URDF root "base") hangs from the child: the child holds it up.
TEST_P(SensorConvention, BaseOnTheChildSide) {
  const auto& [frame, direction] = GetParam();
  const SensorArm arm;
  const double sign = direction == "child_to_parent" ? 1.0 : -1.0;
  ModelOptions options;
  options.base_link = "tip";
  const Model model =
      Model::FromUrdfString(arm.Xml(frame, direction), options, "sensor_arm.urdf");
  EXPECT_EQ(model.base_link(), "tip");
  const FtSensor& s = model.sensors()[0];
  EXPECT_FALSE(s.child_is_tree_child);
  Data data(model);
  const double q = 0.4;
  // World axes = the URDF root's axes at this q; gravity expressed in the tip frame.
  const Mat3 R_tip = arm.RLower(q);
  const Vec3 o_tip = arm.OLower(q) + arm.RLower(q) * arm.p_tip;
  const Vec3 g(0, 0, -kG);
  const RneaResult r = RunRnea(model, data, Scalar(q), Scalar(0.0), Scalar(0.0),
                               BaseMotion::Fixed(R_tip.transpose() * g));
  const auto X = arm.Measurement(frame, q);
  const Vec3 c1 = arm.RUpper(q) * arm.c1;
  const Vec3 c0 = arm.c0;
  Vec6 W;  // what the child exerts on the parent side, about the frame origin (root axes)
  W << -(arm.m0 + arm.m1) * g,
      (c1 - X.second).cross(Vec3(-arm.m1 * g)) + (c0 - X.second).cross(Vec3(-arm.m0 * g));
  Vec6 reading;
  ASSERT_EQ(SensorWrench(model, data, 0, &reading), Status::kOk);
  EXPECT_TRUE(AllNear(reading, Vec6(sign * InFrame(X, W)), kTol));
  // Frame poses are relative to the new base.
  const Transform X_frame = FramePose(model, data, s.frame);
  EXPECT_TRUE(AllNear(X_frame.R, Mat3(R_tip.transpose() * X.first), kTol));
  EXPECT_TRUE(AllNear(X_frame.p, Vec3(R_tip.transpose() * (X.second - o_tip)), kTol));
  // The shoulder is now reversed in the tree but q and tau keep the URDF's sign: tau is the
  // axis moment that "base" (URDF parent) exerts on "upper" (URDF child). "upper" holds the
  // hanging "base" link up, so "base" exerts on "upper" its weight's moment about the hinge:
  //   tau = y . (c0 x m0 g).
  EXPECT_TRUE(model.joints()[0].reversed);
  EXPECT_TRUE(AllNear(r.tau, Scalar(Vec3::UnitY().dot(c0.cross(arm.m0 * g))), kTol));
}

INSTANTIATE_TEST_SUITE_P(
    AllConventions, SensorConvention,
    ::testing::Combine(::testing::Values("child", "parent", "sensor"),
                       ::testing::Values("child_to_parent", "parent_to_child")),
    [](const ::testing::TestParamInfo<SensorConvention::ParamType>& param_info) {
      return std::get<0>(param_info.param) + "_" + std::get<1>(param_info.param);
    });

// ---------------------------------------------------------------------------------------------
// Frame velocity and proper acceleration: FrameVelocity = J dq plus the base's rotation;
// FrameProperAcceleration = [a_origin - g; dw/dt] (classical), checked on the pendulum.
// ---------------------------------------------------------------------------------------------
TEST(FrameMotion, PendulumTipVelocityAndProperAcceleration) {
  const Pendulum p;
  const Model model = Model::FromUrdfString(p.Xml(), {}, "pendulum.urdf");
  Data data(model);
  const FrameIndex tip = model.FrameIndexOf("tip");
  const double q = 0.6, dq = -1.3, ddq = 2.2;
  const BaseMotion base{Vec3(0.4, 0.2, 9.9), Vec3(0.5, -0.3, 0.8), Vec3(-0.7, 1.1, 0.2)};
  ASSERT_EQ(ForwardKinematics(model, &data, Scalar(q), Scalar(dq), Scalar(ddq), base), Status::kOk);
  // The tip is 2l from the hinge along the rod's -z; the rod turns about y.
  const Mat3 R = Eigen::AngleAxisd(q, Vec3::UnitY()).toRotationMatrix();
  const Vec3 r = R * Vec3(0, 0, -2 * p.l);
  const Vec3 y = Vec3::UnitY();
  const Vec3& w = base.angular_velocity;
  const Vec3& dw = base.angular_acceleration;
  // Velocity of the tip relative to a world in which the base origin is at rest now.
  const Vec3 v = w.cross(r) + dq * y.cross(r);
  const Vec3 w_tip = w + dq * y;
  Vec6 expected_V;
  expected_V << R.transpose() * v, R.transpose() * w_tip;
  EXPECT_TRUE(AllNear(FrameVelocity(model, data, tip), expected_V, kTol));
  // Classical acceleration of the tip minus g (Coriolis theorem), and dw/dt, in tip axes.
  const Vec3 a = base.proper_acceleration + dw.cross(r) + w.cross(w.cross(r)) +
                 2 * w.cross(dq * y.cross(r)) + ddq * y.cross(r) + dq * dq * y.cross(y.cross(r));
  const Vec3 alpha = dw + ddq * y + w.cross(dq * y);
  Vec6 expected_A;
  expected_A << R.transpose() * a, R.transpose() * alpha;
  EXPECT_TRUE(AllNear(FrameProperAcceleration(model, data, tip), expected_A, kTol));

  // Jacobians: only the hinge column, twist = J dq.
  Mat6X J(6, 1);
  ASSERT_EQ(FrameJacobian(model, data, tip, JacobianFrame::kLocal, J), Status::kOk);
  Vec6 expected_J;
  expected_J << R.transpose() * y.cross(r), R.transpose() * y;
  EXPECT_TRUE(AllNear(Vec6(J.col(0)), expected_J, kTol));
  ASSERT_EQ(FrameJacobian(model, data, tip, JacobianFrame::kBaseAligned, J), Status::kOk);
  expected_J << y.cross(r), y;
  EXPECT_TRUE(AllNear(Vec6(J.col(0)), expected_J, kTol));
}

// ---------------------------------------------------------------------------------------------
// Bad input to the cycle functions: a Status, never a crash. Assumption (not in the header):
// a call that fails leaves the results marked invalid, so a later SensorWrench says
// kNotComputed instead of returning a stale reading.
// ---------------------------------------------------------------------------------------------
class BadInput : public ::testing::Test {
 protected:
  SensorArm arm;
  Model model = Model::FromUrdfString(arm.Xml("child", "child_to_parent"), {}, "sensor_arm.urdf");
  Data data{model};
  VecX q = Scalar(0.3), dq = Scalar(0.1), ddq = Scalar(-0.2);
  VecX tau = VecX::Zero(1);
  BaseMotion base = BaseMotion::Fixed(Vec3(0, 0, -kG));
  VecX empty = VecX(0);
  VecX two = VecX::Zero(2);
  VecX nan = Scalar(kNan);
  VecX inf = Scalar(std::numeric_limits<double>::infinity());
};

TEST_F(BadInput, ForwardKinematicsSizesAndNonFinite) {
  EXPECT_EQ(ForwardKinematics(model, &data, empty), Status::kBadSize);
  EXPECT_EQ(ForwardKinematics(model, &data, two), Status::kBadSize);
  EXPECT_EQ(ForwardKinematics(model, &data, nan), Status::kNonFinite);
  EXPECT_EQ(ForwardKinematics(model, &data, q, empty, ddq, base), Status::kBadSize);
  EXPECT_EQ(ForwardKinematics(model, &data, q, dq, two, base), Status::kBadSize);
  EXPECT_EQ(ForwardKinematics(model, &data, q, inf, ddq, base), Status::kNonFinite);
  EXPECT_EQ(ForwardKinematics(model, &data, q, dq, nan, base), Status::kNonFinite);
  BaseMotion bad = base;
  bad.angular_velocity.y() = kNan;
  EXPECT_EQ(ForwardKinematics(model, &data, q, dq, ddq, bad), Status::kNonFinite);
  EXPECT_EQ(ForwardKinematics(model, &data, q, dq, ddq, base), Status::kOk);
}

TEST_F(BadInput, RneaSizesNonFiniteAndIndices) {
  const std::span<const ExternalWrench> none;
  EXPECT_EQ(Rnea(model, &data, empty, dq, ddq, base, none, tau), Status::kBadSize);
  EXPECT_EQ(Rnea(model, &data, q, two, ddq, base, none, tau), Status::kBadSize);
  EXPECT_EQ(Rnea(model, &data, q, dq, empty, base, none, tau), Status::kBadSize);
  VecX tau_long = VecX::Zero(2);
  EXPECT_EQ(Rnea(model, &data, q, dq, ddq, base, none, tau_long), Status::kBadSize);
  EXPECT_EQ(Rnea(model, &data, nan, dq, ddq, base, none, tau), Status::kNonFinite);
  BaseMotion bad = base;
  bad.proper_acceleration.x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(Rnea(model, &data, q, dq, ddq, bad, none, tau), Status::kNonFinite);
  std::vector<ExternalWrench> ext{{model.FrameIndexOf("tip"), Vec6::Zero()}};
  ext[0].F_frame[4] = kNan;
  EXPECT_EQ(Rnea(model, &data, q, dq, ddq, base, ext, tau), Status::kNonFinite);
  ext[0].F_frame.setZero();
  for (FrameIndex bad_frame : {-1, static_cast<int>(model.frames().size())}) {
    ext[0].frame = bad_frame;
    EXPECT_EQ(Rnea(model, &data, q, dq, ddq, base, ext, tau), Status::kBadIndex);
  }
  ext[0].frame = model.FrameIndexOf("tip");
  EXPECT_EQ(Rnea(model, &data, q, dq, ddq, base, ext, tau), Status::kOk);
  EXPECT_TRUE(tau.allFinite());
}

TEST_F(BadInput, SensorWrenchNeedsRneaAndAValidIndex) {
  Vec6 reading;
  EXPECT_EQ(SensorWrench(model, data, 0, &reading), Status::kNotComputed);
  ForwardKinematics(model, &data, q, dq, ddq, base);
  EXPECT_EQ(SensorWrench(model, data, 0, &reading), Status::kNotComputed);
  ASSERT_EQ(Rnea(model, &data, q, dq, ddq, base, {}, tau), Status::kOk);
  EXPECT_EQ(SensorWrench(model, data, 0, &reading), Status::kOk);
  EXPECT_EQ(SensorWrench(model, data, -1, &reading), Status::kBadIndex);
  EXPECT_EQ(SensorWrench(model, data, 1, &reading), Status::kBadIndex);
  // A rejected Rnea must not leave the previous results looking valid.
  EXPECT_EQ(Rnea(model, &data, nan, dq, ddq, base, {}, tau), Status::kNonFinite);
  EXPECT_EQ(SensorWrench(model, data, 0, &reading), Status::kNotComputed);
}

TEST_F(BadInput, JacobianSizesAndIndices) {
  ASSERT_EQ(ForwardKinematics(model, &data, q), Status::kOk);
  const FrameIndex tip = model.FrameIndexOf("tip");
  Mat6X J(6, 1);
  Mat6X J_wide(6, 2);
  EXPECT_EQ(FrameJacobian(model, data, tip, JacobianFrame::kLocal, J_wide), Status::kBadSize);
  EXPECT_EQ(FrameJacobian(model, data, -1, JacobianFrame::kLocal, J), Status::kBadIndex);
  EXPECT_EQ(FrameJacobian(model, data, static_cast<int>(model.frames().size()),
                          JacobianFrame::kBaseAligned, J),
            Status::kBadIndex);
  EXPECT_EQ(FrameJacobian(model, data, tip, JacobianFrame::kLocal, J), Status::kOk);
  Data fresh(model);
  EXPECT_EQ(FrameJacobian(model, fresh, tip, JacobianFrame::kLocal, J), Status::kNotComputed);
}

TEST_F(BadInput, CrbaAndBiasSizesAndNonFinite) {
  MatX M = MatX::Zero(7, 7);
  MatX M_small = MatX::Zero(6, 7);
  EXPECT_EQ(Crba(model, &data, empty, M), Status::kBadSize);
  EXPECT_EQ(Crba(model, &data, q, M_small), Status::kBadSize);
  EXPECT_EQ(Crba(model, &data, nan, M), Status::kNonFinite);
  EXPECT_EQ(Crba(model, &data, q, M), Status::kOk);
  VecX h = VecX::Zero(7);
  VecX h_short = VecX::Zero(1);
  EXPECT_EQ(Bias(model, &data, q, empty, Vec3::Zero(), h), Status::kBadSize);
  EXPECT_EQ(Bias(model, &data, q, dq, Vec3::Zero(), h_short), Status::kBadSize);
  EXPECT_EQ(Bias(model, &data, q, dq, Vec3(0, kNan, 0), h), Status::kNonFinite);
  EXPECT_EQ(Bias(model, &data, inf, dq, Vec3::Zero(), h), Status::kNonFinite);
  EXPECT_EQ(Bias(model, &data, q, dq, Vec3::Zero(), h), Status::kOk);
}

TEST(StatusNames, EveryStatusHasAName) {
  for (Status s : {Status::kOk, Status::kBadSize, Status::kNonFinite, Status::kBadIndex,
                   Status::kNotComputed, Status::kIllPosed}) {
    EXPECT_FALSE(ToString(s).empty());
  }
  EXPECT_NE(ToString(Status::kBadSize), ToString(Status::kNonFinite));
}

}  // namespace
}  // namespace wbe::core
