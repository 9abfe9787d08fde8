/// Identities on the official iCub models (icub-models, found by resolver::ResolveRobotModel), with
/// seeded random q, dq, ddq and base motion:
///  * every robot in the package loads, with the joint, sensor and mass counts of its URDF;
///  * iCubGenova04's counts (issue 2);
///  * every frame's pose against an independent URDF forward kinematics;
///  * Rnea = M a + h (dynamics.hpp convention), M symmetric positive definite, and the
///    kinetic energy 1/2 nu^T M nu against the bodies' twists;
///  * Jacobians against finite differences of the frame poses, J^T F against Rnea's response to
///    an external wrench and against the finite-difference virtual work;
///  * frame velocities and proper accelerations against finite differences;
///  * the result does not depend on the base link;
///  * a resting limb's F/T reading, rotated to the world, is minus the weight below it.

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <map>
#include <set>
#include <vector>

#include "test_util.hpp"
#include "urdf_reference.hpp"
#include "wbe/core/dynamics.hpp"

namespace wbe::core {
namespace {

using test::AllNear;
using test::CachedRobot;
using test::RandomBaseMotion;
using test::RandomVector;

constexpr double kG = 9.81;
constexpr double kIdentityTol = 1e-9;  // relative, see AllNear

/// [base wrench; tau] from Rnea.
VecX GeneralisedForces(const Model& model, Data* data, const VecX& q, const VecX& dq,
                       const VecX& ddq, const BaseMotion& base,
                       std::span<const ExternalWrench> external = {}) {
  VecX tau = VecX::Zero(model.nq());
  const Status s = Rnea(model, data, q, dq, ddq, base, external, tau);
  EXPECT_EQ(s, Status::kOk) << ToString(s);
  VecX out(6 + model.nq());
  out << data->base_wrench, tau;
  return out;
}

// ---------------------------------------------------------------------------------------------
// Loading and counts
// ---------------------------------------------------------------------------------------------

TEST(IcubModels, EveryRobotInThePackageLoads) {
  const std::filesystem::path robots = test::RobotsDirectory();
  int loaded = 0;
  std::vector<std::string> failures;
  for (const auto& entry : std::filesystem::directory_iterator(robots)) {
    const std::filesystem::path urdf = entry.path() / "model.urdf";
    if (!std::filesystem::is_regular_file(urdf)) {
      continue;
    }
    const std::string robot = entry.path().filename().string();
    SCOPED_TRACE(robot);
    try {
      const Model model = Model::FromUrdfFile(urdf);
      ++loaded;
      // Counts from the URDF text itself.
      const test::RefUrdf ref = test::ReadUrdf(urdf);
      int moving = 0;
      double mass = 0.0;
      for (const auto& [name, j] : ref.joints) {
        moving += j.moving();
      }
      for (const auto& [name, l] : ref.links) {
        mass += l.mass;
      }
      EXPECT_EQ(model.nq(), moving);
      EXPECT_NEAR(model.total_mass(), mass, 1e-9 * mass);
      EXPECT_EQ(model.sensors().size(), ref.sensors.size());
      EXPECT_EQ(model.all_sensor_names().size(), ref.sensors.size());
      // A tree cut at k edges falls into k + 1 pieces.
      EXPECT_EQ(model.submodels().size(), ref.sensors.size() + 1);
      EXPECT_EQ(model.nbodies(), 1 + moving + static_cast<int>(ref.sensors.size()));
      const auto sensor_frames = std::count_if(
          ref.sensors.begin(), ref.sensors.end(),
          [](const test::RefSensor& s) { return s.frame == "sensor"; });
      EXPECT_EQ(model.frames().size(), ref.links.size() + static_cast<size_t>(sensor_frames));
      // Every cycle function runs on it.
      Data data(model);
      const VecX q = RandomVector(model.nq(), 1.0);
      VecX tau(model.nq());
      EXPECT_EQ(Rnea(model, &data, q, q, q, RandomBaseMotion(), {}, tau), Status::kOk);
      EXPECT_TRUE(tau.allFinite());
    } catch (const std::exception& e) {
      failures.push_back(robot + ": " + e.what());
    }
  }
  EXPECT_GE(loaded + static_cast<int>(failures.size()), 16) << "robots dir: " << robots;
  for (const std::string& f : failures) {
    ADD_FAILURE() << "does not load: " << f;
  }
}

TEST(IcubGenova04, CountsAndMass) {
  const Model& model = CachedRobot("iCubGenova04");
  EXPECT_EQ(model.robot_name(), "iCub");
  EXPECT_EQ(model.base_link(), "root_link");
  EXPECT_EQ(model.nq(), 32);
  EXPECT_EQ(model.sensors().size(), 6u);
  EXPECT_EQ(model.submodels().size(), 7u);
  EXPECT_EQ(model.nbodies(), 33 + 6);
  EXPECT_NEAR(model.total_mass(), 33.06, 0.001 * 33.06);
  EXPECT_EQ(model.all_sensor_names(),
            (std::vector<std::string>{"l_arm_ft", "l_foot_ft", "l_leg_ft", "r_arm_ft",
                                      "r_foot_ft", "r_leg_ft"}));
  for (const SubModel& s : model.submodels()) {
    EXPECT_FALSE(s.sensors.empty()) << s.name;
    EXPECT_FALSE(s.frames.empty()) << s.name;
  }

  const Model& proximal = CachedRobot("iCubGenova04", "", "l_arm_ft,r_arm_ft,l_leg_ft,r_leg_ft");
  EXPECT_EQ(proximal.sensors().size(), 4u);
  EXPECT_EQ(proximal.submodels().size(), 5u);
  EXPECT_NEAR(proximal.total_mass(), model.total_mass(), 1e-12);
  // Without the foot sensors, the foot is in the lower-leg sub-model.
  EXPECT_EQ(proximal.SubModelOfFrame(proximal.FrameIndexOf("l_sole")),
            proximal.SubModelOfFrame(proximal.FrameIndexOf("l_lower_leg")));

  const Model& none = CachedRobot("iCubGenova04", "", "");
  EXPECT_EQ(none.nbodies(), 33);
  EXPECT_EQ(none.submodels().size(), 1u);
  EXPECT_TRUE(none.sensors().empty());
}

TEST(IcubGenova04, JointsByNameInAlphabeticalOrder) {
  const Model& model = CachedRobot("iCubGenova04");
  std::vector<std::string> names;
  for (const Joint& j : model.joints()) {
    names.push_back(j.name);
  }
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
  EXPECT_EQ(names.front(), "l_ankle_pitch");
  EXPECT_EQ(names.back(), "torso_yaw");
  for (int i = 0; i < model.nq(); ++i) {
    EXPECT_EQ(model.JointIndexOf(names[i]), i);
  }
  const Joint& knee = model.joints()[model.JointIndexOf("l_knee")];
  EXPECT_EQ(knee.type, JointType::kRevolute);
  EXPECT_TRUE(knee.has_position_limits);
  EXPECT_LT(knee.lower, knee.upper);
  EXPECT_GT(knee.effort_limit, 0.0);
  EXPECT_FALSE(model.FindJoint("l_leg_ft_sensor").has_value()) << "a fixed joint";
  // The same order whatever the base.
  const Model& from_sole = CachedRobot("iCubGenova04", "l_sole");
  for (int i = 0; i < model.nq(); ++i) {
    EXPECT_EQ(from_sole.joints()[i].name, names[i]);
  }
}

TEST(IcubGenova04, SensorFramesAndSides) {
  const Model& model = CachedRobot("iCubGenova04");
  for (const FtSensor& s : model.sensors()) {
    SCOPED_TRACE(s.name);
    EXPECT_EQ(s.direction, FtDirection::kChildToParent);
    EXPECT_TRUE(s.child_is_tree_child);
    EXPECT_NE(s.parent_side, s.child_side);
    EXPECT_EQ(model.SubModelOfFrame(model.FrameIndexOf(s.child_link)), s.child_side);
    EXPECT_EQ(model.SubModelOfFrame(model.FrameIndexOf(s.parent_link)), s.parent_side);
  }
  // Arms: <frame>child</frame> (origin ignored); legs and feet: <frame>sensor</frame>.
  EXPECT_EQ(model.sensors()[model.SensorIndexOf("l_arm_ft")].frame_kind, FtFrameKind::kChild);
  EXPECT_EQ(model.frames()[model.sensors()[model.SensorIndexOf("l_arm_ft")].frame].name,
            "l_upper_arm");
  EXPECT_EQ(model.sensors()[model.SensorIndexOf("r_foot_ft")].frame_kind, FtFrameKind::kSensor);
}

TEST(IcubGenova04, FramePosesMatchTheUrdf) {
  const std::filesystem::path urdf = test::RobotUrdf("iCubGenova04");
  test::ExpectFramePosesMatchUrdf(CachedRobot("iCubGenova04"), urdf, 2, 1e-12);
  test::ExpectFramePosesMatchUrdf(CachedRobot("iCubGenova04", "l_sole"), urdf, 2, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Rnea = M a + h, M, kinetic energy
// ---------------------------------------------------------------------------------------------

struct RobotCase {
  std::string robot;
  std::string base;     ///< "" = URDF root
  std::string sensors;  ///< "*" all, "" none, else comma-separated
};
void PrintTo(const RobotCase& c, std::ostream* os) {
  *os << c.robot << " base=" << (c.base.empty() ? "root" : c.base) << " sensors=" << c.sensors;
}

class IcubIdentities : public ::testing::TestWithParam<RobotCase> {
 protected:
  const Model& model() const {
    return CachedRobot(GetParam().robot, GetParam().base, GetParam().sensors);
  }
};

TEST_P(IcubIdentities, RneaIsMassMatrixTimesAccelerationPlusBias) {
  const Model& m = model();
  Data data(m);
  const int n = m.nq();
  for (int trial = 0; trial < 3; ++trial) {
    const VecX q = RandomVector(n, 1.5), dq = RandomVector(n, 2.0), ddq = RandomVector(n, 5.0);
    const BaseMotion base = RandomBaseMotion();
    const VecX lhs = GeneralisedForces(m, &data, q, dq, ddq, base);
    MatX M = MatX::Zero(6 + n, 6 + n);
    ASSERT_EQ(Crba(m, &data, q, M), Status::kOk);
    VecX h = VecX::Zero(6 + n);
    ASSERT_EQ(Bias(m, &data, q, dq, base.angular_velocity, h), Status::kOk);
    VecX a(6 + n);
    a << base.proper_acceleration, base.angular_acceleration, ddq;
    EXPECT_TRUE(AllNear(lhs, VecX(M * a + h), kIdentityTol)) << "trial " << trial;
    // Bias is Rnea with every acceleration (and gravity) zero.
    const BaseMotion coast{Vec3::Zero(), base.angular_velocity, Vec3::Zero()};
    const VecX h_rnea = GeneralisedForces(m, &data, q, dq, VecX::Zero(n), coast);
    EXPECT_TRUE(AllNear(h, h_rnea, kIdentityTol));
  }
}

TEST_P(IcubIdentities, MassMatrixIsSymmetricPositiveDefinite) {
  const Model& m = model();
  Data data(m);
  const int n = m.nq();
  const VecX q = RandomVector(n, 1.5);
  MatX M = MatX::Zero(6 + n, 6 + n);
  ASSERT_EQ(Crba(m, &data, q, M), Status::kOk);
  EXPECT_LE((M - M.transpose()).cwiseAbs().maxCoeff(), 1e-12 * M.cwiseAbs().maxCoeff());
  const Eigen::LLT<MatX> llt(M);
  EXPECT_EQ(llt.info(), Eigen::Success);
  const Eigen::SelfAdjointEigenSolver<MatX> eig(M);
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
  // The base block is the whole robot's inertia: mass times identity, first moment m c.
  EXPECT_TRUE(AllNear(Mat3(M.topLeftCorner<3, 3>()), Mat3(m.total_mass() * Mat3::Identity()),
                      1e-12));
}

// 1/2 nu^T M nu with nu = [v0; w; dq] against the sum over bodies of 1/2 V^T I V, where V is
// Data::V (base angular velocity w, base linear velocity zero by convention) plus the base
// linear velocity v0 carried to each body.
TEST_P(IcubIdentities, KineticEnergy) {
  const Model& m = model();
  Data data(m);
  const int n = m.nq();
  const VecX q = RandomVector(n, 1.5), dq = RandomVector(n, 2.0);
  const Vec3 v0 = test::RandomVec3(1.0), w = test::RandomVec3(1.0);
  const BaseMotion turning{Vec3::Zero(), w, Vec3::Zero()};
  ASSERT_EQ(ForwardKinematics(m, &data, q, dq, VecX::Zero(n), turning), Status::kOk);
  double T_bodies = 0.0;
  for (BodyIndex b = 0; b < m.nbodies(); ++b) {
    Vec6 base_linear;
    base_linear << v0, Vec3::Zero();
    const Vec6 V = data.V[b] + data.X_base_body[b].MotionToChild(base_linear);
    T_bodies += 0.5 * V.dot(m.bodies()[b].inertia * V);
  }
  MatX M = MatX::Zero(6 + n, 6 + n);
  ASSERT_EQ(Crba(m, &data, q, M), Status::kOk);
  VecX nu(6 + n);
  nu << v0, w, dq;
  EXPECT_NEAR(0.5 * nu.dot(M * nu), T_bodies, 1e-10 * T_bodies);
  EXPECT_GT(T_bodies, 0.0);
}

// ---------------------------------------------------------------------------------------------
// Jacobians and virtual work
// ---------------------------------------------------------------------------------------------

std::vector<FrameIndex> TestFrames(const Model& m) {
  std::vector<FrameIndex> frames;
  for (const char* name : {"r_hand", "l_sole", "head", "r_foot_dh_frame", "chest", "root_link"}) {
    if (auto f = m.FindFrame(name)) {
      frames.push_back(*f);
    }
  }
  for (const FtSensor& s : m.sensors()) {
    frames.push_back(s.frame);
  }
  return frames;
}

// For a frame with pose (R, p) in the base, a small joint change moves its origin by dp and
// turns it by dtheta (both base axes): J_aligned column = [dp; dtheta] / dq_j, J_local =
// [R^T dp; R^T dtheta] / dq_j. A wrench F (frame axes, about the frame origin) does the virtual
// work dW = F . [R^T dp; R^T dtheta], so (J_local^T F)_j = dW / dq_j.
TEST_P(IcubIdentities, JacobianIsTheDerivativeOfThePoseAndJtFIsVirtualWork) {
  const Model& m = model();
  Data data(m);
  const int n = m.nq();
  const VecX q0 = RandomVector(n, 1.5);
  const double eps = 1e-6;
  for (FrameIndex f : TestFrames(m)) {
    SCOPED_TRACE(m.frames()[f].name);
    ASSERT_EQ(ForwardKinematics(m, &data, q0), Status::kOk);
    const Transform X0 = FramePose(m, data, f);
    Mat6X J_local(6, n), J_aligned(6, n);
    ASSERT_EQ(FrameJacobian(m, data, f, JacobianFrame::kLocal, J_local), Status::kOk);
    ASSERT_EQ(FrameJacobian(m, data, f, JacobianFrame::kBaseAligned, J_aligned), Status::kOk);
    const Vec6 F = RandomVector(6, 10.0);
    Mat6X J_fd(6, n);
    VecX work_fd(n);
    for (int j = 0; j < n; ++j) {
      VecX q = q0;
      q[j] += eps;
      ASSERT_EQ(ForwardKinematics(m, &data, q), Status::kOk);
      const Transform Xp = FramePose(m, data, f);
      q[j] -= 2 * eps;
      ASSERT_EQ(ForwardKinematics(m, &data, q), Status::kOk);
      const Transform Xm = FramePose(m, data, f);
      const Vec3 dp = (Xp.p - Xm.p) / (2 * eps);
      const Vec3 dtheta = test::LogRotation(Xp.R * Xm.R.transpose()) / (2 * eps);
      J_fd.col(j) << dp, dtheta;
      Vec6 local;
      local << X0.R.transpose() * dp, X0.R.transpose() * dtheta;
      work_fd[j] = F.dot(local);
    }
    EXPECT_TRUE(AllNear(J_aligned, J_fd, 1e-7));
    Mat6X J_fd_local(6, n);
    J_fd_local << X0.R.transpose() * J_fd.topRows<3>(), X0.R.transpose() * J_fd.bottomRows<3>();
    EXPECT_TRUE(AllNear(J_local, J_fd_local, 1e-7));
    EXPECT_TRUE(AllNear(VecX(J_local.transpose() * F), work_fd, 1e-6));
  }
}

// Rnea is linear in the external wrenches: a wrench F the environment exerts at a frame changes
// the torques by -J_local^T F and the wrench the world must exert on the base by -F carried to
// the base origin, whatever the motion.
TEST_P(IcubIdentities, ExternalWrenchEntersThroughTheJacobianTranspose) {
  const Model& m = model();
  Data data(m);
  const int n = m.nq();
  const VecX q = RandomVector(n, 1.5), dq = RandomVector(n, 2.0), ddq = RandomVector(n, 5.0);
  const BaseMotion base = RandomBaseMotion();
  const VecX without = GeneralisedForces(m, &data, q, dq, ddq, base);
  for (FrameIndex f : TestFrames(m)) {
    SCOPED_TRACE(m.frames()[f].name);
    const std::array<ExternalWrench, 1> external{ExternalWrench{f, RandomVector(6, 20.0)}};
    const VecX with = GeneralisedForces(m, &data, q, dq, ddq, base, external);
    const Transform X = FramePose(m, data, f);
    Mat6X J(6, n);
    ASSERT_EQ(FrameJacobian(m, data, f, JacobianFrame::kLocal, J), Status::kOk);
    VecX expected(6 + n);
    expected << -X.ForceToParent(external[0].F_frame), -J.transpose() * external[0].F_frame;
    EXPECT_TRUE(AllNear(VecX(with - without), expected, kIdentityTol));
  }
}

// FrameVelocity and FrameProperAcceleration against finite differences of FramePose along
// q(t) = q0 + dq t + ddq t^2 / 2 on a fixed base (relative motion), then composed by hand with
// a moving base (Coriolis theorem, base origin at rest now):
//   v     = R^T (w x p + p')                       angular: R^T (w + w_rel)
//   a - g = R^T (a_b + dw x p + w x (w x p) + 2 w x p' + p'')
//   dw    = R^T (dw_b + w_rel' + w x w_rel)
TEST_P(IcubIdentities, FrameVelocityAndProperAccelerationMatchFiniteDifferences) {
  const Model& m = model();
  Data data(m);
  const int n = m.nq();
  const VecX q0 = RandomVector(n, 1.5), dq = RandomVector(n, 1.0), ddq = RandomVector(n, 2.0);
  const double h = 1e-4;
  for (FrameIndex f : TestFrames(m)) {
    SCOPED_TRACE(m.frames()[f].name);
    std::array<Transform, 3> X;
    std::array<Vec3, 3> w_rel;  // base axes
    for (int k = 0; k < 3; ++k) {
      const double t = (k - 1) * h;
      const VecX q = q0 + dq * t + 0.5 * ddq * t * t;
      const VecX v = dq + ddq * t;
      const BaseMotion still{Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
      ASSERT_EQ(ForwardKinematics(m, &data, q, v, ddq, still), Status::kOk);
      X[k] = FramePose(m, data, f);
      w_rel[k] = X[k].R * FrameVelocity(m, data, f).tail<3>();
    }
    const Mat3& R = X[1].R;
    const Vec3& p = X[1].p;
    const Vec3 p_dot = (X[2].p - X[0].p) / (2 * h);
    const Vec3 p_ddot = (X[2].p - 2 * X[1].p + X[0].p) / (h * h);
    const Vec3 w_rel_fd = test::LogRotation(X[2].R * X[0].R.transpose()) / (2 * h);
    const Vec3 w_rel_dot = (w_rel[2] - w_rel[0]) / (2 * h);
    EXPECT_TRUE(AllNear(w_rel[1], w_rel_fd, 1e-6));

    const BaseMotion base = RandomBaseMotion();
    const Vec3& w = base.angular_velocity;
    const Vec3& dw = base.angular_acceleration;
    ASSERT_EQ(ForwardKinematics(m, &data, q0, dq, ddq, base), Status::kOk);
    Vec6 expected_V;
    expected_V << R.transpose() * (w.cross(p) + p_dot), R.transpose() * (w + w_rel[1]);
    EXPECT_TRUE(AllNear(FrameVelocity(m, data, f), expected_V, 1e-6));
    Vec6 expected_A;
    expected_A << R.transpose() * (base.proper_acceleration + dw.cross(p) + w.cross(w.cross(p)) +
                                   2 * w.cross(p_dot) + p_ddot),
        R.transpose() * (dw + w_rel_dot + w.cross(w_rel[1]));
    EXPECT_TRUE(AllNear(FrameProperAcceleration(m, data, f), expected_A, 1e-5));
  }
}

INSTANTIATE_TEST_SUITE_P(
    Robots, IcubIdentities,
    ::testing::Values(RobotCase{"iCubGenova04", "", "*"}, RobotCase{"iCubGenova04", "l_sole", "*"},
                      RobotCase{"iCubGenova04", "", ""},
                      RobotCase{"iCubGazeboV2_7", "", "*"},
                      RobotCase{"iCubErzelli02", "r_hand", "*"}),
    [](const ::testing::TestParamInfo<RobotCase>& param_info) {
      const RobotCase& c = param_info.param;
      return c.robot + "_" + (c.base.empty() ? "root" : c.base) + "_" +
             (c.sensors == "*" ? "allsensors" : (c.sensors.empty() ? "nosensors" : "some"));
    });

// ---------------------------------------------------------------------------------------------
// Independence from the base link
// ---------------------------------------------------------------------------------------------

// Model A has its base at root_link, model B at another link L. Take any motion of A (q, dq,
// ddq, root's proper acceleration and rotation) with external wrenches at two frames; Rnea(A)
// gives tau and the wrench W the world must exert on root_link. The same physical motion seen
// from B: L's proper acceleration, angular velocity and angular acceleration are A's
// FrameProperAcceleration / FrameVelocity of L (classical accelerations do not depend on which
// point is taken at rest: Galilean invariance). B gets the same external wrenches plus W at
// root_link, so the world need exert nothing more on L: B's base wrench is zero, and the joint
// torques, the sensor readings, the frames' accelerations and relative poses agree.
class BaseIndependence : public ::testing::TestWithParam<std::string> {};

TEST_P(BaseIndependence, SamePhysicalMotionSameTorquesAndReadings) {
  const std::string other = GetParam();
  const Model& A = CachedRobot("iCubGenova04");
  const Model& B = CachedRobot("iCubGenova04", other);
  ASSERT_EQ(B.base_link(), other);
  ASSERT_EQ(A.nq(), B.nq());
  for (int i = 0; i < A.nq(); ++i) {
    ASSERT_EQ(A.joints()[i].name, B.joints()[i].name);
  }
  Data da(A), db(B);
  const int n = A.nq();
  const FrameIndex L_in_A = A.FrameIndexOf(other);
  for (int trial = 0; trial < 3; ++trial) {
    const VecX q = RandomVector(n, 1.5), dq = RandomVector(n, 2.0), ddq = RandomVector(n, 5.0);
    const BaseMotion base_a = RandomBaseMotion();
    const std::array<std::string, 2> pushed{"r_sole", "l_hand"};
    const std::array<Vec6, 2> F{RandomVector(6, 30.0), RandomVector(6, 5.0)};
    const std::array<ExternalWrench, 2> ext_a{ExternalWrench{A.FrameIndexOf(pushed[0]), F[0]},
                                              ExternalWrench{A.FrameIndexOf(pushed[1]), F[1]}};
    const VecX ga = GeneralisedForces(A, &da, q, dq, ddq, base_a, ext_a);
    const Vec6 W_root = ga.head<6>();

    const Vec6 acc_L = FrameProperAcceleration(A, da, L_in_A);
    const Vec6 vel_L = FrameVelocity(A, da, L_in_A);
    const BaseMotion base_b{acc_L.head<3>(), vel_L.tail<3>(), acc_L.tail<3>()};
    const std::array<ExternalWrench, 3> ext_b{ExternalWrench{B.FrameIndexOf(pushed[0]), F[0]},
                                              ExternalWrench{B.FrameIndexOf(pushed[1]), F[1]},
                                              ExternalWrench{B.FrameIndexOf("root_link"), W_root}};
    const VecX gb = GeneralisedForces(B, &db, q, dq, ddq, base_b, ext_b);

    EXPECT_TRUE(AllNear(VecX(gb.tail(n)), VecX(ga.tail(n)), kIdentityTol))
        << "tau, trial " << trial;
    EXPECT_LE(gb.head<6>().norm(), kIdentityTol * (1.0 + W_root.norm()))
        << "B's base residual should vanish: " << gb.head<6>().transpose();
    for (size_t s = 0; s < A.sensors().size(); ++s) {
      const std::string& name = A.sensors()[s].name;
      Vec6 ra, rb;
      ASSERT_EQ(SensorWrench(A, da, static_cast<SensorIndex>(s), &ra), Status::kOk);
      ASSERT_EQ(SensorWrench(B, db, B.SensorIndexOf(name), &rb), Status::kOk);
      EXPECT_TRUE(AllNear(rb, ra, kIdentityTol)) << name;
    }
    const Transform X_B_root = FramePose(B, db, B.FrameIndexOf("root_link"));
    for (const char* name : {"r_hand", "l_sole", "head", "r_foot_dh_frame", "neck_2"}) {
      const FrameIndex fa = A.FrameIndexOf(name), fb = B.FrameIndexOf(name);
      EXPECT_TRUE(AllNear(FrameProperAcceleration(B, db, fb), FrameProperAcceleration(A, da, fa),
                          kIdentityTol))
          << name;
      // Angular velocities agree; linear ones differ by the boost (which point is at rest).
      EXPECT_TRUE(AllNear(Vec3(FrameVelocity(B, db, fb).tail<3>()),
                          Vec3(FrameVelocity(A, da, fa).tail<3>()), kIdentityTol))
          << name;
      const Transform Xa = FramePose(A, da, fa);
      const Transform Xb = X_B_root.Inverse() * FramePose(B, db, fb);
      EXPECT_TRUE(AllNear(Xb.R, Xa.R, 1e-12)) << name;
      EXPECT_TRUE(AllNear(Xb.p, Xa.p, 1e-12)) << name;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Links, BaseIndependence,
                         ::testing::Values("l_sole", "r_hand", "r_lower_leg", "head"));

// ---------------------------------------------------------------------------------------------
// A resting limb's F/T reading
// ---------------------------------------------------------------------------------------------

// Base root_link fixed upright (gravity (0, 0, -g) in root_link, whose z is up), q = 0, no
// motion. For each sensor, from the URDF text alone: the mass m and COM c (root axes) of every
// link below the sensor joint's child, and the measurement frame (child link, parent link, or
// <origin> on the child). child_to_parent is the wrench the child exerts on the parent: the
// hanging limb pulls the parent down with its weight, so in world (root) axes
//   f = m g = (0, 0, -m g)     ("minus the weight": the reading points down)
//   n = (c - o) x m g          (about the measurement frame's origin o)
// and parent_to_child flips both.
TEST(IcubGenova04, RestingLimbReadsMinusTheWeightBelowTheSensor) {
  const Model& model = CachedRobot("iCubGenova04");
  const std::filesystem::path urdf = test::RobotUrdf("iCubGenova04");
  const test::RefUrdf ref = test::ReadUrdf(urdf);
  const auto poses = test::LinkPosesInRoot(ref, {});
  Data data(model);
  const int n = model.nq();
  const Vec3 g(0, 0, -kG);
  VecX tau(n);
  ASSERT_EQ(Rnea(model, &data, VecX::Zero(n), VecX::Zero(n), VecX::Zero(n), BaseMotion::Fixed(g),
                 {}, tau),
            Status::kOk);
  ASSERT_EQ(ref.sensors.size(), model.sensors().size());
  std::map<std::string, double> distal_mass;
  for (const test::RefSensor& rs : ref.sensors) {
    SCOPED_TRACE(rs.name);
    const test::RefJoint& joint = ref.joints.at(rs.joint);
    double m = 0.0;
    Vec3 mc = Vec3::Zero();
    for (const std::string& link : test::Subtree(ref, joint.child)) {
      const test::RefLink& l = ref.links.at(link);
      m += l.mass;
      mc += l.mass * (poses.at(link) * l.com);
    }
    const Vec3 c = mc / m;
    distal_mass[rs.name] = m;
    const test::Pose X_meas = rs.frame == "parent" ? poses.at(joint.parent)
                              : rs.frame == "child" ? poses.at(joint.child)
                                                    : poses.at(joint.child) * rs.origin;
    const SensorIndex s = model.SensorIndexOf(rs.name);
    const Transform X = FramePose(model, data, model.sensors()[s].frame);
    EXPECT_TRUE(AllNear(X.R, Mat3(X_meas.linear()), 1e-12));
    EXPECT_TRUE(AllNear(X.p, Vec3(X_meas.translation()), 1e-12));

    Vec6 reading;
    ASSERT_EQ(SensorWrench(model, data, s, &reading), Status::kOk);
    const double sign = rs.direction == "parent_to_child" ? -1.0 : 1.0;
    const Vec3 f_world = X.R * reading.head<3>();
    const Vec3 n_world = X.R * reading.tail<3>();
    EXPECT_TRUE(AllNear(f_world, Vec3(sign * m * g), 1e-9));
    EXPECT_TRUE(AllNear(n_world, Vec3(sign * (c - X_meas.translation()).cross(m * g)), 1e-9));
    if (sign > 0) {
      EXPECT_NEAR(f_world.z(), -m * kG, 1e-9 * m * kG) << "points down: minus the weight";
    }
  }
  // The distal masses measured once by hand on this model (docs: /work/shared/notes.md):
  // thigh sensor 4.735 kg, arm 1.935 kg, foot 0.383 kg.
  EXPECT_NEAR(distal_mass.at("l_leg_ft"), 4.735, 0.001 * 4.735);
  EXPECT_NEAR(distal_mass.at("l_arm_ft"), 1.935, 0.001 * 1.935);
  EXPECT_NEAR(distal_mass.at("l_foot_ft"), 0.383, 0.001 * 0.383);
}

// The base wrench at rest holds the whole robot: f = -m g in root axes, n = c x (-m g).
TEST(IcubGenova04, RestingBaseWrenchHoldsTheWholeRobot) {
  const Model& model = CachedRobot("iCubGenova04");
  const test::RefUrdf ref = test::ReadUrdf(test::RobotUrdf("iCubGenova04"));
  const auto poses = test::LinkPosesInRoot(ref, {});
  double m = 0.0;
  Vec3 mc = Vec3::Zero();
  for (const auto& [name, l] : ref.links) {
    m += l.mass;
    mc += l.mass * (poses.at(name) * l.com);
  }
  Data data(model);
  const int n = model.nq();
  const Vec3 g(0, 0, -kG);
  VecX tau(n);
  ASSERT_EQ(Rnea(model, &data, VecX::Zero(n), VecX::Zero(n), VecX::Zero(n), BaseMotion::Fixed(g),
                 {}, tau),
            Status::kOk);
  Vec6 expected;
  expected << -m * g, (mc / m).cross(Vec3(-m * g));
  EXPECT_TRUE(AllNear(data.base_wrench, expected, 1e-9));
  EXPECT_TRUE(AllNear(data.f[0], expected, 1e-9));
}

}  // namespace
}  // namespace wbe::core
