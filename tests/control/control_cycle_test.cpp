// The controller step (core/include/wbe/core/control_cycle.hpp) that `wbe serve` and the
// experiment rig share: modes, the reference stiffness of the decoupling gain, the gravity
// feed-forward, the joint-space voltages T^T u, and commands that leave the mode in force
// when refused.

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "common/heap_counter.hpp"
#include "wbe/core/control_cycle.hpp"
#include "wbe/resolver/resolver.hpp"

namespace wbe::core {
namespace {

const Model& Icub() {
  static const std::unique_ptr<Model> model =
      std::make_unique<Model>(Model::FromUrdfFile(resolver::ResolveRobotModel("iCubGenova04")));
  return *model;
}

const std::vector<std::string> kArm = {"r_shoulder_pitch", "r_shoulder_roll", "r_shoulder_yaw",
                                       "r_elbow"};

/// A regulator whose k_p records the reference stiffness it was built for: k_p = kd_ref I.
LimbControlParams Params(double kd_ref) {
  LimbControlParams p;
  p.name = "right_arm";
  p.joints = kArm;
  p.T = MatX::Identity(4, 4);
  p.T.topLeftCorner(3, 3) = ShoulderCouplingMatrix(0.6154);
  p.kp = kd_ref * MatX::Identity(4, 4);
  p.volts_per_newton_metre = VecX::Constant(4, 0.5);
  p.voltage_limit = VecX::Constant(4, 12.0);
  p.max_stiffness = 5.0;
  return p;
}

ControlCycle MakeCycle() {
  return ControlCycle(Icub(), {{"right_arm", kArm}, {"head", {"neck_pitch"}}},
                      [](std::size_t limb, double kd_ref) {
                        if (limb == 1) {
                          throw ControlError("no motors for the head");
                        }
                        return Params(kd_ref);
                      },
                      [] {
                        ControllerGains g;
                        g.torque_reference_stiffness = 0.3;
                        g.min_reference_stiffness = 0.1;
                        return g;
                      }());
}

TEST(ControlCycle, ALimbWhoseFactoryThrowsHasModeOffOnly) {
  ControlCycle c = MakeCycle();
  EXPECT_EQ(c.unavailable(0), "");
  EXPECT_EQ(c.unavailable(1), "no motors for the head");
  const std::vector<double> tau = {0.1};
  const CommandReply r = c.SetTorque(1, tau);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.message.find("limb 'head'"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("no motors for the head"), std::string::npos) << r.message;
  EXPECT_EQ(c.mode(1), ControlMode::kOff);
  EXPECT_TRUE(c.SetOff(1).accepted);
}

TEST(ControlCycle, TheReferenceStiffnessFollowsTheMode) {
  ControlCycle c = MakeCycle();
  const std::vector<double> tau = {0.1, 0.0, 0.0, 0.2};
  ASSERT_TRUE(c.SetTorque(0, tau).accepted);
  EXPECT_EQ(c.mode(0), ControlMode::kTorque);
  EXPECT_DOUBLE_EQ(c.controller(0)->params().kp(0, 0), 0.3);
  const std::vector<double> stiff = {0.6, 0.2, 0.4, 0.5}, qd = {0.0, 0.3, 0.0, 0.5};
  ASSERT_TRUE(c.SetImpedance(0, stiff, qd).accepted);
  EXPECT_DOUBLE_EQ(c.controller(0)->params().kp(0, 0), 0.6);  // max K_d
  const std::vector<double> soft = {0.01, 0.02, 0.0, 0.05};
  ASSERT_TRUE(c.SetImpedance(0, soft, qd).accepted);
  EXPECT_DOUBLE_EQ(c.controller(0)->params().kp(0, 0), 0.1);  // the lower bound
}

TEST(ControlCycle, ARefusedCommandLeavesTheModeAndItsController) {
  ControlCycle c = MakeCycle();
  const std::vector<double> stiff = {0.6, 0.2, 0.4, 0.5}, qd = {0.0, 0.3, 0.0, 0.5};
  ASSERT_TRUE(c.SetImpedance(0, stiff, qd).accepted);
  const LimbController* before = c.controller(0);
  const std::vector<double> too_stiff = {9.0, 0.2, 0.4, 0.5};
  const CommandReply r = c.SetImpedance(0, too_stiff, qd);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.message.find("right_arm"), std::string::npos) << r.message;
  EXPECT_EQ(r.message.find("mode stays"), std::string::npos) << r.message;  // the caller's
  EXPECT_EQ(c.mode(0), ControlMode::kImpedance);
  EXPECT_EQ(c.controller(0), before);
}

TEST(ControlCycle, SetpointsAreTheRegulatorsVoltagesMappedToTheJoints) {
  const Model& model = Icub();
  ControlCycle c = MakeCycle();
  VecX q = VecX::Zero(model.nq()), tau_ext = VecX::Zero(model.nq());
  for (std::size_t i = 0; i < kArm.size(); ++i) {
    q[model.JointIndexOf(kArm[i])] = 0.2 + 0.1 * static_cast<double>(i);
    tau_ext[model.JointIndexOf(kArm[i])] = 0.05 * static_cast<double>(i);
  }
  const Vec3 g(0.0, 0.0, -9.81);
  // Off: zero.
  EXPECT_EQ(c.Compute(q, tau_ext, g, false).status, Status::kOk);
  EXPECT_EQ(c.joint_voltages(0).norm(), 0.0);
  const std::vector<double> stiff = {0.6, 0.2, 0.4, 0.5}, qd = {0.0, 0.3, 0.0, 0.5};
  ASSERT_TRUE(c.SetImpedance(0, stiff, qd).accepted);
  ASSERT_EQ(c.Compute(q, tau_ext, g, false).status, Status::kOk);
  // The same regulator by hand: u = Update(q, tau_ext, g(q) - tau_ext), setpoints T^T u.
  LimbController reference(model, Params(0.6));
  ASSERT_TRUE(reference.SetImpedance(stiff, qd).accepted);
  GravityCompensation gravity(model, g);
  VecX gq(model.nq());
  ASSERT_EQ(gravity.Compute(q, gq), Status::kOk);
  VecX u(4);
  ASSERT_EQ(reference.Update(q, tau_ext, gq - tau_ext, u), Status::kOk);
  EXPECT_EQ(c.motor_voltages(0), u);
  EXPECT_TRUE(c.joint_voltages(0).isApprox(Params(0.6).T.transpose() * u, 1e-15));
  EXPECT_GT(u.norm(), 0.0);
  // `zero` (an invalid estimate) zeroes the setpoints whatever the mode; a non-finite gravity
  // is a fault that zeroes them too.
  EXPECT_EQ(c.Compute(q, tau_ext, g, true).status, Status::kOk);
  EXPECT_EQ(c.joint_voltages(0).norm(), 0.0);
  const ControlCycle::Fault fault =
      c.Compute(q, tau_ext, Vec3(0.0, std::nan(""), -9.81), false);
  EXPECT_EQ(fault.limb, -1);
  EXPECT_EQ(fault.status, Status::kNonFinite);
  EXPECT_EQ(c.joint_voltages(0).norm(), 0.0);
}

TEST(ControlCycle, ComputeDoesNotAllocate) {
  const Model& model = Icub();
  ControlCycle c = MakeCycle();
  const std::vector<double> stiff = {0.6, 0.2, 0.4, 0.5}, qd = {0.0, 0.3, 0.0, 0.5};
  ASSERT_TRUE(c.SetImpedance(0, stiff, qd).accepted);
  const VecX q = VecX::Constant(model.nq(), 0.1), tau_ext = VecX::Zero(model.nq());
  wbe::test::HeapCounter counter;
  counter.Arm();
  const ControlCycle::Fault fault = c.Compute(q, tau_ext, Vec3(0.0, 0.0, -9.81), false);
  counter.Disarm();
  EXPECT_EQ(fault.status, Status::kOk);
  EXPECT_EQ(counter.allocations(), 0);
}

}  // namespace
}  // namespace wbe::core
