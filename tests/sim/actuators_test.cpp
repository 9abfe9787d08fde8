// Actuators: the couplings (eq. 1-3), the motor model's static behaviour, the shipped
// config/actuators.yaml, and a single shoulder motor moving the joints per T_mj^-1.

#include "wbe/sim/actuators.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "sim_test_util.hpp"
#include "wbe/sim/plant.hpp"
#include "wbe/yaml/motors.hpp"

namespace wbe::sim {
namespace {

using core::MatX;
using test::Icub;
using test::Near;

ActuatorConfig ShippedConfig() {
  return LoadActuatorConfig(test::SourcePath("config/actuators.yaml"), Icub());
}

// The plant's couplings are core's (wbe/core/actuation.hpp), the paper's matrices.
TEST(Actuators, CouplingsAreThePapersMatrices) {
  const double r = 0.6;
  const MatX T = core::ShoulderCouplingMatrix(r);
  // Eq. (1): motor 2 = -r pitch + r roll; motor 3 = -2r pitch + r roll + r yaw.
  EXPECT_TRUE(Near(Vec3(T * Vec3(1, 0, 0)), Vec3(1, -r, -2 * r), 0.0));
  EXPECT_TRUE(Near(Vec3(T * Vec3(0, 1, 0)), Vec3(0, r, r), 0.0));
  EXPECT_TRUE(Near(Vec3(T * Vec3(0, 0, 1)), Vec3(0, 0, r), 0.0));
  const MatX W = core::WaistCouplingMatrix(r);
  EXPECT_DOUBLE_EQ(W(0, 0), r);
  EXPECT_DOUBLE_EQ(W(0, 1), r);
  EXPECT_DOUBLE_EQ(W(1, 0), -r);
  EXPECT_DOUBLE_EQ(W(1, 1), r);
}

TEST(Actuators, ShippedConfigurationDrivesEveryJointOnce) {
  const core::Model& model = Icub();
  const ActuatorConfig config = ShippedConfig();
  const Actuators actuators(model, config);
  EXPECT_EQ(actuators.nmotors(), model.nq());
  EXPECT_GE(actuators.FindMotor("l_shoulder_m2"), 0);
  EXPECT_GE(actuators.FindMotor("torso_m1"), 0);
  EXPECT_GE(actuators.FindMotor("l_elbow"), 0);
  EXPECT_EQ(actuators.FindMotor("l_shoulder_pitch"), -1) << "coupled joints have group motors";
  for (const ActuatorGroup& group : config.groups) {
    for (const MotorParams& m : group.motors) {
      EXPECT_EQ(m.gear_ratio, 100.0) << group.name;
    }
  }
  EXPECT_NEAR(config.transmission[model.JointIndexOf("l_elbow")].stiffness, 22.0, 1e-12);
}

TEST(Actuators, JointToMotorIsTheTransposedInverse) {
  // Eq. (2): tau_m = T^-T tau, so that power is the same on both sides: tau . theta_dot =
  // tau_m . psi_dot with psi_dot = T theta_dot.
  const core::Model& model = Icub();
  const Actuators actuators(model, ShippedConfig());
  const VecX tau = VecX::LinSpaced(model.nq(), -3.0, 2.0);
  const VecX theta_dot = VecX::LinSpaced(model.nq(), 1.0, -1.5);
  VecX tau_m(actuators.nmotors());
  actuators.JointToMotor(tau, tau_m);
  VecX psi_dot(actuators.nmotors());
  int k = 0;
  for (const ActuatorGroup& group : actuators.config().groups) {
    const auto n = static_cast<Eigen::Index>(group.joints.size());
    VecX td(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      td[i] = theta_dot[group.joints[i]];
    }
    psi_dot.segment(k, n) = group.T * td;
    k += static_cast<int>(n);
  }
  EXPECT_NEAR(tau.dot(theta_dot), tau_m.dot(psi_dot), 1e-12);
}

TEST(Actuators, ConstantVoltageAgainstAHeldLinkStallsAtNKtVOverR) {
  // Link held still: the rotor winds the spring up until the motor torque balances the load;
  // then w = 0, i = V / R and the spring carries N K_t V / R less the Coulomb friction N c.
  const core::Model& model = Icub();
  const ActuatorConfig config = ShippedConfig();
  Actuators actuators(model, config);
  const VecX q = VecX::Zero(model.nq());
  actuators.Initialize(q, VecX::Zero(model.nq()));
  const int k = actuators.FindMotor("l_elbow");
  ASSERT_GE(k, 0);
  VecX u = VecX::Zero(actuators.nmotors());
  u[k] = 3.0;
  for (int n = 0; n < 3000; ++n) {
    ASSERT_EQ(actuators.Advance(0.001, q, q, q, q, u), core::Status::kOk);
  }
  VecX tau(model.nq());
  actuators.SpringTorques(q, q, tau);
  MotorParams m;
  for (const ActuatorGroup& group : config.groups) {
    if (group.name == "l_elbow") {
      m = group.motors[0];
    }
  }
  const double stall = m.gear_ratio * m.torque_constant * u[k] / m.resistance;
  const double friction = m.gear_ratio * m.coulomb_friction;
  const double spring = tau[model.JointIndexOf("l_elbow")];
  EXPECT_LE(spring, stall + 1e-9);
  // It creeps towards stall - friction from above (10 slow time constants here).
  EXPECT_GE(spring, stall - friction - 1e-3);
  EXPECT_GT(spring, 0.9 * stall);
  EXPECT_NEAR(actuators.rotor_velocity()[k], 0.0, 1e-2);
  EXPECT_NEAR(actuators.current()[k], u[k] / m.resistance, 1e-4);
  // Every other joint is untouched.
  tau[model.JointIndexOf("l_elbow")] = 0.0;
  EXPECT_LT(tau.cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Actuators, ASingleShoulderMotorMovesTheJointsPerTheInverseCoupling) {
  // Zero gravity, fixed base: drive only l_shoulder_m2 (m1 and m3 held by their friction,
  // raised so they cannot slip). The links follow the transmission through the springs, so
  // the joints move by T_mj^-1 [0, d_psi2, 0].
  const core::Model& model = Icub();
  ActuatorConfig config = ShippedConfig();
  int group_index = -1;
  for (std::size_t g = 0; g < config.groups.size(); ++g) {
    if (config.groups[g].name == "l_shoulder") {
      group_index = static_cast<int>(g);
    }
  }
  ASSERT_GE(group_index, 0);
  ActuatorGroup& group = config.groups[group_index];
  group.motors[0].coulomb_friction = 10.0;
  group.motors[2].coulomb_friction = 10.0;
  PlantOptions options;
  options.gravity_world = Vec3::Zero();
  options.joint_limits = false;
  Plant plant(model, options);
  VecX q = VecX::Zero(model.nq());
  q[model.JointIndexOf("l_shoulder_roll")] = 0.5;
  q[model.JointIndexOf("l_elbow")] = 0.9;
  plant.SetState(q, VecX::Zero(model.nq()), Transform::Identity());
  Actuators actuators(model, config);
  actuators.Initialize(q, VecX::Zero(model.nq()));
  const VecX phi0 = actuators.rotor_angle();
  const int m2 = actuators.FindMotor("l_shoulder_m2");
  VecX u = VecX::Zero(actuators.nmotors());
  VecX q0 = q, dq0 = VecX::Zero(model.nq()), q1 = q, dq1 = dq0, tau(model.nq());
  for (int n = 0; n < 1500; ++n) {
    u[m2] = n < 300 ? 2.0 : 0.0;  // a pulse, then let the links settle on the springs
    plant.JointState(q0, dq0);
    actuators.SpringTorques(q0, dq0, tau);
    ASSERT_EQ(plant.SetJointTorques(tau), core::Status::kOk);
    ASSERT_EQ(plant.Step(), core::Status::kOk);
    plant.JointState(q1, dq1);
    ASSERT_EQ(actuators.Advance(0.001, q0, dq0, q1, dq1, u), core::Status::kOk);
  }
  const VecX dphi = actuators.rotor_angle() - phi0;
  EXPECT_GT(std::abs(dphi[m2]), 1.0) << "motor 2 should have turned";
  EXPECT_EQ(dphi[actuators.FindMotor("l_shoulder_m1")], 0.0);
  EXPECT_EQ(dphi[actuators.FindMotor("l_shoulder_m3")], 0.0);
  const Vec3 d_psi(0.0, dphi[m2] / group.motors[1].gear_ratio, 0.0);
  const Vec3 expected = group.T.inverse() * d_psi;
  plant.JointState(q1, dq1);
  Vec3 moved;
  for (int i = 0; i < 3; ++i) {
    moved[i] = q1[group.joints[i]] - q[group.joints[i]];
  }
  // pitch does not move; roll and yaw move as T^-1 says (springs relaxed to 0.5 %).
  EXPECT_NEAR(expected[0], 0.0, 1e-12);
  EXPECT_GT(expected.norm(), 0.01);
  EXPECT_TRUE(Near(moved, expected, 0.005 * expected.norm())) << "T^-1 d_psi";
  EXPECT_LT(dq1.cwiseAbs().maxCoeff(), 0.05) << "settled";
}

TEST(Actuators, ConfigErrorsNameTheFileLineAndKey) {
  const core::Model& model = Icub();
  auto error = [&](const std::string& yaml) {
    try {
      (void)ParseActuatorConfig(yaml, model, "bad.yaml");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error("substeps: 4\njoints:\n  l_elbow: {stifness: 3}\n"),
            "bad.yaml:3:13: joints.l_elbow.stifness: unknown key 'stifness' in joints.l_elbow "
            "(allowed: stiffness, damping)");
  EXPECT_NE(error("joints:\n  l_elbw: {stiffness: 3}\n").find("bad.yaml:2:"), std::string::npos);
  EXPECT_NE(error("joints:\n  l_elbw: {stiffness: 3}\n").find("joint 'l_elbw'"), std::string::npos);
  EXPECT_NE(error("joints:\n  l_elbow: {stiffness: -3}\n").find("expected a number > 0"),
            std::string::npos);
  EXPECT_NE(error("motor_classes:\n  huge: {rotor_inertia: 1.0e-5}\n")
                .find("bad.yaml:2:3: motor_classes.huge: unknown motor class 'huge'"),
            std::string::npos);
  EXPECT_NE(error("joints: [1, 2\n").find("YAML syntax error"), std::string::npos);
}

// The shared motor description (wbe/yaml/motors.hpp) that the plant's file names.
TEST(Actuators, MotorDescriptionErrorsNameTheFileLineAndKey) {
  auto error = [&](const std::string& yaml) {
    try {
      (void)yaml::ParseMotors(yaml, "motors.yaml");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("groups:\n  a: {coupling: shoulder, pulley_ratio: 0.5, joints: [l_elbow]}\n")
                .find("needs 3 joints"),
            std::string::npos);
  EXPECT_NE(error("groups:\n  a: {joints: [l_elbow]}\n  b: {joints: [l_elbow]}\n")
                .find("already in group 'a'"),
            std::string::npos);
  EXPECT_NE(error("default_class: huge\n").find("unknown motor class 'huge'"), std::string::npos);
  EXPECT_NE(error("motor_classes:\n  m: {resistance: -1}\n")
                .find("motors.yaml:2:19: motor_classes.m.resistance: expected a number > 0"),
            std::string::npos);
  EXPECT_NE(error("joints: [1, 2\n").find("YAML syntax error"), std::string::npos);
  // A joint of the description that the model lacks is named with its line by the plant.
  const core::Model& model = Icub();
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("wbe_motors_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "m.yaml") << "groups:\n  a: {joints: [l_elbw]}\n";
  std::ofstream(dir / "a.yaml") << "motors: m.yaml\n";
  std::string message = "no error";
  try {
    (void)LoadActuatorConfig(dir / "a.yaml", model);
  } catch (const ConfigError& e) {
    message = e.what();
  }
  std::filesystem::remove_all(dir);
  EXPECT_NE(message.find("m.yaml:2:15: groups.a.joints: joint 'l_elbw' is not a moving joint"),
            std::string::npos)
      << message;
}

// The plant's motors are the shared description's: same couplings (core's matrices), same
// electrical numbers.
TEST(Actuators, PlantUsesTheSharedMotorDescription) {
  const core::Model& model = Icub();
  const ActuatorConfig config = ShippedConfig();
  const core::ActuationSpec motors =
      yaml::LoadMotors(test::SourcePath("config/motors.yaml"));
  ASSERT_EQ(config.motors.groups.size(), motors.groups.size());
  int coupled = 0;
  for (const ActuatorGroup& group : config.groups) {
    for (const core::MotorGroupSpec& spec : motors.groups) {
      if (spec.name != group.name) {
        continue;
      }
      ++coupled;
      const MatX expected = spec.coupling == core::CouplingKind::kShoulder
                                ? core::ShoulderCouplingMatrix(spec.pulley_ratio)
                                : core::WaistCouplingMatrix(spec.pulley_ratio);
      EXPECT_EQ(group.T, expected) << group.name << ": core's matrix, bit for bit";
      for (std::size_t i = 0; i < group.motors.size(); ++i) {
        EXPECT_EQ(group.motors[i].resistance, spec.motors[i].resistance) << group.name;
        EXPECT_EQ(group.motors[i].torque_constant, spec.motors[i].torque_constant);
        EXPECT_EQ(group.motors[i].gear_ratio, spec.motors[i].gear_ratio);
      }
    }
  }
  EXPECT_EQ(coupled, 3);  // l_shoulder, r_shoulder, torso
  (void)model;
}

}  // namespace
}  // namespace wbe::sim
