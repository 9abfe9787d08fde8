// The Bullet plant: structure, F/T truth at rest (distal weight, sign and frame) and in motion
// (finite differences of Bullet's own subtree momentum), contact truth, energy.

#include "wbe/sim/plant.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "sim_test_util.hpp"
#include "wbe/core/dynamics.hpp"

namespace wbe::sim {
namespace {

using test::Icub;
using test::Near;

/// A pose inside every joint limit, arms bent and forward.
VecX TestPose(const core::Model& model) {
  VecX q = VecX::Zero(model.nq());
  auto set = [&](const char* name, double value) { q[model.JointIndexOf(name)] = value; };
  for (const char* side : {"l_", "r_"}) {
    const std::string s = side;
    set((s + "shoulder_pitch").c_str(), -0.5);
    set((s + "shoulder_roll").c_str(), 0.4);
    set((s + "shoulder_yaw").c_str(), 0.2);
    set((s + "elbow").c_str(), 0.9);
    set((s + "knee").c_str(), -0.3);
    set((s + "hip_pitch").c_str(), 0.3);
  }
  set("torso_pitch", 0.1);
  return q;
}

/// Bodies in the tree-child subtree of `root` (root included).
std::vector<BodyIndex> Subtree(const core::Model& model, BodyIndex root) {
  std::vector<BodyIndex> out;
  for (BodyIndex b = 0; b < model.nbodies(); ++b) {
    BodyIndex a = b;
    while (a != core::kNone && a != root) {
      a = model.bodies()[a].parent;
    }
    if (a == root) {
      out.push_back(b);
    }
  }
  return out;
}

TEST(Plant, LinkFramesSitAtTheComWithPrincipalAxes) {
  const core::Model& model = Icub();
  PlantOptions options;
  Plant plant(model, options);
  // One Bullet link per core body: the base, one per moving joint, one per F/T cut; the 174
  // massless URDF links are frames.
  EXPECT_EQ(model.nbodies(), 1 + model.nq() + static_cast<int>(model.sensors().size()));
  for (BodyIndex b = 0; b < model.nbodies(); ++b) {
    const core::SpatialInertia& I = model.bodies()[b].inertia;
    const Transform& X = plant.X_body_link(b);
    EXPECT_TRUE(Near(X.p, I.com(), 1e-12)) << model.bodies()[b].name;
    EXPECT_NEAR(X.R.determinant(), 1.0, 1e-12);
    const Mat3 D = X.R.transpose() * I.InertiaAboutCom() * X.R;
    EXPECT_LT((D - Mat3(D.diagonal().asDiagonal())).cwiseAbs().maxCoeff(),
              1e-12 + 1e-9 * D.diagonal().maxCoeff())
        << model.bodies()[b].name;
  }
  // The root link's inertial frame is rotated in the iCub models: the link frame is not the
  // base frame, and the base pose must survive the round trip.
  const Transform X_world_base = Transform::FromXyzRpy(Vec3(0.1, -0.2, 0.6), Vec3(0.1, 0.2, 0.3));
  plant.SetState(TestPose(model), VecX::Zero(model.nq()), X_world_base);
  const Transform X = plant.FramePoseWorld(0);
  EXPECT_TRUE(Near(X.p, X_world_base.p, 1e-12));
  EXPECT_TRUE(Near(X.R, X_world_base.R, 1e-12));
}

TEST(Plant, FrameKinematicsAgreeWithTheCoreModel) {
  // Bullet's forward kinematics (built from the core bodies) must place every frame where the
  // core model does: checks the joint setup (axes, offsets, rotations, signs).
  const core::Model& model = Icub();
  Plant plant(model, PlantOptions{});
  const VecX q = TestPose(model);
  VecX dq = VecX::LinSpaced(model.nq(), -1.0, 1.0);
  plant.SetState(q, dq, Transform::Identity());
  core::Data data(model);
  ASSERT_EQ(core::ForwardKinematics(model, &data, q, dq, VecX::Zero(model.nq()),
                                    core::BaseMotion::Fixed(Vec3(0, 0, -9.81))),
            core::Status::kOk);
  for (const char* name : {"l_hand", "r_sole", "head", "l_upper_arm", "r_forearm", "imu_frame"}) {
    const FrameIndex f = model.FrameIndexOf(name);
    const Transform a = plant.FramePoseWorld(f);
    const Transform b = core::FramePose(model, data, f);
    EXPECT_TRUE(Near(a.p, b.p, 1e-12)) << name;
    EXPECT_TRUE(Near(a.R, b.R, 1e-12)) << name;
    EXPECT_TRUE(Near(plant.FrameVelocity(f), core::FrameVelocity(model, data, f), 1e-12)) << name;
  }
}

/// Joint torques that hold `q` still under gravity (from the core model: only the input that
/// makes the test static; the reading under test comes from Bullet).
VecX HoldingTorques(const core::Model& model, const VecX& q, const Mat3& R_world_base) {
  core::Data data(model);
  VecX tau(model.nq());
  const VecX zero = VecX::Zero(model.nq());
  const auto status =
      core::Rnea(model, &data, q, zero, zero,
                 core::BaseMotion::Fixed(R_world_base.transpose() * Vec3(0, 0, -9.81)), {}, tau);
  EXPECT_EQ(status, core::Status::kOk);
  return tau;
}

TEST(Plant, FtAtRestReadsMinusTheDistalWeightInTheSensorFrame) {
  const core::Model& model = Icub();
  PlantOptions options;
  options.joint_limits = false;
  Plant plant(model, options);
  const VecX q = TestPose(model);
  plant.SetState(q, VecX::Zero(model.nq()), Transform::Identity());
  ASSERT_EQ(plant.SetJointTorques(HoldingTorques(model, q, Mat3::Identity())), core::Status::kOk);
  ASSERT_EQ(plant.Step(), core::Status::kOk);
  const PlantTruth& truth = plant.truth();
  EXPECT_LT(truth.ddq.cwiseAbs().maxCoeff(), 1e-6) << "the holding torques should hold";
  ASSERT_EQ(truth.ft.size(), model.sensors().size());
  for (size_t s = 0; s < model.sensors().size(); ++s) {
    const core::FtSensor& sensor = model.sensors()[s];
    ASSERT_TRUE(sensor.child_is_tree_child);
    double mass = 0.0;
    Vec3 mc = Vec3::Zero();
    for (BodyIndex b : Subtree(model, sensor.body)) {
      mass += model.bodies()[b].inertia.mass;
      mc += model.bodies()[b].inertia.mass * plant.BodyComWorld(b);
    }
    const Transform X = plant.FramePoseWorld(sensor.frame);
    const Vec3 weight(0.0, 0.0, -9.81 * mass);
    // The child pulls the parent down by its weight: force = -m g z, in the sensor frame.
    EXPECT_TRUE(Near(Vec3(X.R * truth.ft[s].head<3>()), weight, 1e-7)) << sensor.name;
    const Vec3 moment = (mc / mass - X.p).cross(weight);
    EXPECT_TRUE(Near(Vec3(X.R * truth.ft[s].tail<3>()), moment, 1e-7)) << sensor.name;
  }
  // The values the notes measured on the official model.
  const Vec3 f_leg =
      plant.FramePoseWorld(model.sensors()[model.SensorIndexOf("l_leg_ft")].frame).R *
      truth.ft[model.SensorIndexOf("l_leg_ft")].head<3>();
  EXPECT_NEAR(f_leg.z(), -46.45, 0.01);
  const Vec3 f_larm =
      plant.FramePoseWorld(model.sensors()[model.SensorIndexOf("l_arm_ft")].frame).R *
      truth.ft[model.SensorIndexOf("l_arm_ft")].head<3>();
  EXPECT_NEAR(f_larm.z(), -18.98, 0.01);
  // Joint torque truth equals the applied torques when no limit acts.
  EXPECT_TRUE(Near(truth.tau, HoldingTorques(model, q, Mat3::Identity()), 1e-7));
}

/// Largest |reading-implied wrench - FD of Bullet's subtree momentum| per sensor, and the
/// largest dynamic part |dH/dt|, over `duration` of motion at step `dt`.
struct FdResult {
  std::vector<double> error, dynamic;
  double max_dq = 0.0;
};

FdResult MomentumCheck(double dt, double duration) {
  const core::Model& model = Icub();
  PlantOptions options;
  options.joint_limits = false;
  options.time_step = dt;
  Plant plant(model, options);
  const VecX q0 = TestPose(model);
  plant.SetState(q0, VecX::Zero(model.nq()), Transform::Identity());
  const VecX hold = HoldingTorques(model, q0, Mat3::Identity());
  // Torque amplitudes that give accelerations of ~20 rad/s^2 on every joint: scaled by the
  // joint-space inertia (core's CRBA, used only to size the input).
  core::Data data(model);
  core::MatX M(6 + model.nq(), 6 + model.nq());
  EXPECT_EQ(core::Crba(model, &data, q0, M), core::Status::kOk);
  const int steps = static_cast<int>(std::lround(duration / dt));
  const auto& sensors = model.sensors();
  std::vector<std::vector<BodyIndex>> subtrees;
  for (const auto& sensor : sensors) {
    subtrees.push_back(Subtree(model, sensor.body));
  }
  // Bullet's momentum of each subtree (about the world origin) and its gravity wrench, per state.
  auto momentum = [&](size_t s) {
    Vec6 h = Vec6::Zero();
    for (BodyIndex b : subtrees[s]) {
      h += plant.BodyMomentumWorld(b);
    }
    return h;
  };
  auto gravity_wrench = [&](size_t s) {
    Vec6 w = Vec6::Zero();
    for (BodyIndex b : subtrees[s]) {
      const Vec3 f = model.bodies()[b].inertia.mass * Vec3(0, 0, -9.81);
      w.head<3>() += f;
      w.tail<3>() += plant.BodyComWorld(b).cross(f);
    }
    return w;
  };
  std::vector<std::vector<Vec6>> H(sensors.size()), G(sensors.size()), W(sensors.size());
  for (size_t s = 0; s < sensors.size(); ++s) {
    H[s].push_back(momentum(s));
    G[s].push_back(gravity_wrench(s));
  }
  FdResult result;
  for (int n = 0; n < steps; ++n) {
    const double t = n * dt;
    VecX tau = hold;
    for (int j = 0; j < model.nq(); ++j) {
      tau[j] += 20.0 * M(6 + j, 6 + j) * std::sin(2.0 * M_PI * (0.5 + 0.08 * j) * t + j);
    }
    EXPECT_EQ(plant.SetJointTorques(tau), core::Status::kOk);
    EXPECT_EQ(plant.Step(), core::Status::kOk);
    for (size_t s = 0; s < sensors.size(); ++s) {
      // The reading (child on parent) in the world about the origin; minus it is what the
      // parent exerts on the distal subtree.
      const Transform X = plant.FramePoseWorld(sensors[s].frame);
      Vec6 w;
      w.head<3>() = X.R * plant.truth().ft[s].head<3>();
      w.tail<3>() = X.R * plant.truth().ft[s].tail<3>() + X.p.cross(w.head<3>());
      W[s].push_back(-w);
      H[s].push_back(momentum(s));
      G[s].push_back(gravity_wrench(s));
    }
  }
  result.max_dq = plant.truth().dq.cwiseAbs().maxCoeff();
  for (size_t s = 0; s < sensors.size(); ++s) {
    double max_dynamic = 0.0;
    double max_error = 0.0;
    for (int n = 1; n + 1 <= steps; ++n) {
      const Vec6 dH = (H[s][n + 1] - H[s][n - 1]) / (2.0 * dt);
      const Vec6 expected = dH - G[s][n];  // what the parent exerts = dH/dt - gravity
      max_dynamic = std::max(max_dynamic, dH.cwiseAbs().maxCoeff());
      max_error = std::max(max_error, (W[s][n] - expected).cwiseAbs().maxCoeff());
    }
    result.error.push_back(max_error);
    result.dynamic.push_back(max_dynamic);
  }
  return result;
}

TEST(Plant, FtInMotionMatchesFiniteDifferencesOfTheDistalMomentum) {
  // Bullet's semi-implicit Euler step makes the central difference of its discrete momentum
  // differ from the continuous-time rate by O(dt): the reading is right if that difference is
  // small and halves with the step (a wrong sign, frame or term would not vanish).
  const FdResult coarse = MomentumCheck(0.0005, 0.1);
  const FdResult fine = MomentumCheck(0.00025, 0.1);
  EXPECT_GT(fine.max_dq, 0.5) << "the robot should be moving";
  const auto& sensors = Icub().sensors();
  for (size_t s = 0; s < sensors.size(); ++s) {
    EXPECT_GT(fine.dynamic[s], 2.0) << sensors[s].name << ": not enough motion to test";
    EXPECT_LT(fine.error[s], 0.04 * fine.dynamic[s])
        << sensors[s].name << ": dynamic part " << fine.dynamic[s];
    EXPECT_LT(fine.error[s], 0.65 * coarse.error[s])
        << sensors[s].name << ": the mismatch should shrink like dt (" << coarse.error[s]
        << " at 0.5 ms, " << fine.error[s] << " at 0.25 ms)";
  }
}

TEST(Plant, TruthAgreesWithTheCoreDynamicsAtBulletsAccelerations) {
  // An identity check between two independent implementations: the truth's Newton-Euler pass
  // over Bullet's links, with Bullet's own per-step accelerations, against wbe's RNEA on the
  // core model at the same (q, dq, ddq). Also: the truth joint torque is the applied torque.
  const core::Model& model = Icub();
  PlantOptions options;
  options.joint_limits = false;
  Plant plant(model, options);
  const VecX q0 = TestPose(model);
  plant.SetState(q0, VecX::LinSpaced(model.nq(), -0.5, 0.5), Transform::Identity());
  core::Data data(model);
  VecX tau_core(model.nq());
  for (int n = 0; n < 50; ++n) {
    VecX tau(model.nq());
    for (int j = 0; j < model.nq(); ++j) {
      tau[j] = 0.5 * std::sin(0.1 * n + j);
    }
    ASSERT_EQ(plant.SetJointTorques(tau), core::Status::kOk);
    ASSERT_EQ(plant.Step(), core::Status::kOk);
    const PlantTruth& truth = plant.truth();
    ASSERT_EQ(core::Rnea(model, &data, truth.q, truth.dq, truth.ddq,
                         core::BaseMotion::Fixed(Vec3(0, 0, -9.81)), {}, tau_core),
              core::Status::kOk);
    ASSERT_TRUE(Near(truth.tau, tau, 1e-9)) << "step " << n;
    ASSERT_TRUE(Near(tau_core, tau, 1e-9)) << "step " << n;
    for (size_t s = 0; s < model.sensors().size(); ++s) {
      Vec6 reading;
      ASSERT_EQ(core::SensorWrench(model, data, static_cast<int>(s), &reading), core::Status::kOk);
      ASSERT_TRUE(Near(truth.ft[s], reading, 1e-9)) << model.sensors()[s].name << " step " << n;
    }
  }
}

TEST(Plant, JointLimitsStopTheJointAndTheirTorqueIsInTheTruth) {
  // Zero gravity; the elbow driven against its lower limit (0.26 rad) comes to rest on it. The
  // truth's joint torque is the total across the joint: the applied torque plus the limit's,
  // which cancel at rest.
  const core::Model& model = Icub();
  PlantOptions options;
  options.gravity_world = Vec3::Zero();
  Plant plant(model, options);
  const core::JointIndex elbow = model.JointIndexOf("l_elbow");
  const core::Joint& joint = model.joints()[elbow];
  ASSERT_TRUE(joint.has_position_limits);
  VecX q = TestPose(model);
  q[elbow] = joint.lower + 0.2;
  plant.SetState(q, VecX::Zero(model.nq()), Transform::Identity());
  VecX tau = VecX::Zero(model.nq());
  tau[elbow] = -0.5;
  for (int n = 0; n < 800; ++n) {
    ASSERT_EQ(plant.SetJointTorques(tau), core::Status::kOk);
    ASSERT_EQ(plant.Step(), core::Status::kOk);
  }
  const PlantTruth& truth = plant.truth();
  EXPECT_NEAR(truth.q[elbow], joint.lower, 0.01);
  EXPECT_NEAR(truth.dq[elbow], 0.0, 0.01);
  EXPECT_NEAR(truth.tau[elbow], 0.0, 0.02) << "limit torque = -applied at rest";
}

/// Largest |E - E0| and largest kinetic energy over `duration`, torques off, no damping.
std::pair<double, double> EnergyDrift(double dt, double duration) {
  const core::Model& model = Icub();
  PlantOptions options;
  options.joint_limits = false;
  options.time_step = dt;
  Plant plant(model, options);
  VecX dq = VecX::Zero(model.nq());
  dq[model.JointIndexOf("l_elbow")] = 2.0;
  dq[model.JointIndexOf("r_shoulder_pitch")] = -1.5;
  dq[model.JointIndexOf("l_knee")] = 1.0;
  dq[model.JointIndexOf("torso_yaw")] = 0.5;
  plant.SetState(TestPose(model), dq, Transform::Identity());
  const double e0 = plant.MechanicalEnergy();
  double drift = 0.0;
  double kinetic = 0.0;
  const int steps = static_cast<int>(std::lround(duration / dt));
  for (int n = 0; n < steps; ++n) {
    EXPECT_EQ(plant.Step(), core::Status::kOk);
    drift = std::max(drift, std::abs(plant.MechanicalEnergy() - e0));
    kinetic = std::max(kinetic, plant.KineticEnergy());
  }
  return {drift, kinetic};
}

TEST(Plant, EnergyIsConservedWithTorquesOffAndNoDamping) {
  // Semi-implicit Euler has no secular drift: the energy error stays a small O(dt) oscillation.
  const auto [drift, kinetic] = EnergyDrift(0.001, 0.5);
  const auto [drift_fine, kinetic_fine] = EnergyDrift(0.0005, 0.5);
  EXPECT_GT(kinetic, 0.05);
  EXPECT_LT(drift, 0.05 * kinetic) << "kinetic energy up to " << kinetic << " J";
  EXPECT_LT(drift_fine, 0.65 * drift) << "the error should shrink with the step";
  (void)kinetic_fine;
}

}  // namespace
}  // namespace wbe::sim
