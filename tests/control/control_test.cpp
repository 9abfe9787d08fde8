// The controllers of core/control.hpp: the discrete low-pass against the continuous C_w, the
// T^-T mapping against eq. (2) by the power balance and against the plant's actuators, the
// regulator's law and saturation, command validation, and no allocation in Update.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "common/heap_counter.hpp"
#include "wbe/core/control.hpp"
#include "wbe/resolver/resolver.hpp"
#include "wbe/sim/actuators.hpp"

namespace wbe::core {
namespace {

constexpr double kPi = std::numbers::pi;

const Model& Icub() {
  static const std::unique_ptr<Model> model =
      std::make_unique<Model>(Model::FromUrdfFile(resolver::ResolveRobotModel("iCubGenova04")));
  return *model;
}

// --- C_w -------------------------------------------------------------------------------------

// Step response: Tustin's y[n] against k (1 - e^{-w t}) at t = nT. The bilinear map turns the
// continuous step into a discrete one whose error is bounded by the first-sample jump
// k w T / (2 + w T) (the trapezoidal rule's half-sample smear) -- so the tolerance is k w T / 2.
TEST(LowPass, StepResponseMatchesContinuous) {
  for (const double f_c : {1.0, 2.0, 3.0, 20.0}) {
    const double T = 0.001, k = 2.5;
    FirstOrderLowPass filter(f_c, k, T);
    const double w = 2.0 * kPi * f_c;
    double worst = 0.0;
    for (int n = 0; n < 5000; ++n) {
      const double y = filter.Step(1.0);
      worst = std::max(worst, std::abs(y - k * (1.0 - std::exp(-w * n * T))));
    }
    EXPECT_LE(worst, k * w * T / 2.0) << "cutoff " << f_c << " Hz";
    // and the final value is the DC gain
    EXPECT_NEAR(filter.Step(1.0), k, 1e-9 * k);
  }
}

// Frequency response: with pre-warping, H_d(e^{jWT}) = C(j W'), W' = (2/T) tan(WT/2) * w / K
// exactly; so |H_d - C(jW)| / |C(jW)| = |W' - W| / |w + j W'| <= (W T)^2 / 12 (+ higher order),
// under 1 % up to 50 Hz at 1 kHz. The test checks the identity to rounding, the relative error
// against that bound, and the bound itself below 1 % up to 50 Hz.
TEST(LowPass, FrequencyResponseMatchesContinuous) {
  const double T = 0.001;
  for (const double f_c : {1.0, 2.0, 3.0}) {
    FirstOrderLowPass filter(f_c, 1.0, T);
    const double w = 2.0 * kPi * f_c;
    const double K = w / std::tan(w * T / 2.0);
    for (double f = 0.1; f <= 50.0; f += 0.1) {
      const double W = 2.0 * kPi * f;
      const double W_mapped = K * std::tan(W * T / 2.0);
      const std::complex<double> exact = w / std::complex<double>(w, W_mapped);
      EXPECT_LT(std::abs(filter.Response(f) - exact), 1e-12) << f;
      const std::complex<double> c = filter.ContinuousResponse(f);
      const double bound = std::abs(W_mapped - W) / std::hypot(w, W_mapped) + 1e-12;
      EXPECT_LE(std::abs(filter.Response(f) - c) / std::abs(c), bound) << f;
      EXPECT_LE(bound, 0.01) << "bound itself small below 50 Hz";
    }
    // The corner is exact: -3 dB and -45 deg at f_c.
    EXPECT_NEAR(std::abs(filter.Response(f_c)), 1.0 / std::sqrt(2.0), 1e-12);
    EXPECT_NEAR(std::arg(filter.Response(f_c)), -kPi / 4.0, 1e-12);
  }
}

// The simulated response to a sinusoid equals Response(f) (the coefficients are what runs).
TEST(LowPass, SimulatedSinusoidMatchesResponse) {
  const double T = 0.001, f = 5.0;
  FirstOrderLowPass filter(2.0, 1.0, T);
  const std::complex<double> H = filter.Response(f);
  double worst = 0.0;
  for (int n = 0; n < 6000; ++n) {
    const double y = filter.Step(std::sin(2.0 * kPi * f * n * T));
    if (n > 3000) {  // transient e^{-w t} < 1e-16 by then
      const double expected = std::abs(H) * std::sin(2.0 * kPi * f * n * T + std::arg(H));
      worst = std::max(worst, std::abs(y - expected));
    }
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(LowPass, RejectsBadParameters) {
  EXPECT_THROW(FirstOrderLowPass(0.0, 1.0, 0.001), ControlError);
  EXPECT_THROW(FirstOrderLowPass(-1.0, 1.0, 0.001), ControlError);
  EXPECT_THROW(FirstOrderLowPass(600.0, 1.0, 0.001), ControlError);  // above Nyquist
  EXPECT_THROW(FirstOrderLowPass(NAN, 1.0, 0.001), ControlError);
  EXPECT_THROW(FirstOrderLowPass(2.0, INFINITY, 0.001), ControlError);
  EXPECT_THROW(FirstOrderLowPass(2.0, 1.0, 0.0), ControlError);
}

// --- T ---------------------------------------------------------------------------------------

// Eq. (2) is the power balance: with theta_m_dot = T theta_dot and tau_m = T^-T tau, the motors'
// power tau_m . theta_m_dot equals the joints' tau . theta_dot for every motion and torque.
TEST(Coupling, PowerBalanceOfEquationTwo) {
  for (const MatX& T : {ShoulderCouplingMatrix(0.6154), WaistCouplingMatrix(0.5),
                        ShoulderCouplingMatrix(1.3), WaistCouplingMatrix(2.0)}) {
    const MatX T_inv_t = T.inverse().transpose();
    for (int trial = 0; trial < 20; ++trial) {
      const VecX tau = VecX::Random(T.rows());
      const VecX dq = VecX::Random(T.rows());
      const double joint_power = tau.dot(dq);
      const double motor_power = (T_inv_t * tau).dot(T * dq);
      EXPECT_NEAR(motor_power, joint_power, 1e-12 * (1.0 + std::abs(joint_power)));
    }
  }
}

TEST(Coupling, MatchesThePaper) {
  const double r = 0.7;
  const MatX S = ShoulderCouplingMatrix(r);
  // eq. (1): motor 2 turns with r (roll - pitch), motor 3 with r (yaw + roll - 2 pitch)
  const Eigen::Vector3d dq(0.3, -0.2, 0.5);
  const VecX m = S * dq;
  EXPECT_DOUBLE_EQ(m[0], 0.3);
  EXPECT_DOUBLE_EQ(m[1], r * (-0.2 - 0.3));
  EXPECT_DOUBLE_EQ(m[2], r * (0.5 - 0.2 - 0.6));
  const MatX W = WaistCouplingMatrix(r);
  const Eigen::Vector2d dw(0.4, 0.1);
  EXPECT_DOUBLE_EQ((W * dw)[0], r * 0.5);
  EXPECT_DOUBLE_EQ((W * dw)[1], r * -0.3);
}

// The controller's T must be the plant's: the plant's groups use core's matrices (one
// definition, wbe/core/actuation.hpp; tests/sim checks the plant builds them from
// config/motors.yaml), and the controller's T^-T equals the plant's JointToMotor on every group.
TEST(Coupling, AgreesWithThePlant) {
  const Model& model = Icub();
  const sim::ActuatorConfig config = sim::LoadActuatorConfig(
      std::filesystem::path(WBE_SOURCE_DIR) / "config/actuators.yaml", model);
  const sim::Actuators actuators(model, config);
  int checked = 0;
  for (const sim::ActuatorGroup& group : config.groups) {
    if (group.joints.size() < 2) {
      continue;
    }
    LimbControlParams p;
    p.name = group.name;
    const int n = static_cast<int>(group.joints.size());
    for (JointIndex j : group.joints) {
      p.joints.push_back(model.joints()[j].name);
    }
    p.T = group.T;
    p.kp = MatX::Identity(n, n);
    p.volts_per_newton_metre = VecX::Ones(n);
    p.voltage_limit = VecX::Constant(n, 1e9);
    const LimbController controller(model, p);
    // Plant side: a joint-torque vector on this group only, mapped to the motors.
    VecX tau = VecX::Zero(model.nq());
    VecX tau_group = VecX::Random(n);
    for (int i = 0; i < n; ++i) {
      tau[group.joints[i]] = tau_group[i];
    }
    VecX motor = VecX::Zero(actuators.nmotors());
    actuators.JointToMotor(tau, motor);
    const VecX mine = controller.joint_to_motor() * tau_group;
    for (int i = 0; i < n; ++i) {
      const int k = actuators.FindMotor(group.motor_names[i]);
      ASSERT_GE(k, 0);
      EXPECT_NEAR(mine[i], motor[k], 1e-12) << group.name << " motor " << group.motor_names[i];
    }
    // and the groups named after the paper's mechanisms use its matrices
    if (group.name.find("shoulder") != std::string::npos) {
      EXPECT_TRUE(group.T.isApprox(ShoulderCouplingMatrix(group.T(1, 1)), 1e-15)) << group.name;
    }
    if (group.name == "torso") {
      EXPECT_TRUE(group.T.isApprox(WaistCouplingMatrix(group.T(0, 0)), 1e-15));
    }
    ++checked;
  }
  EXPECT_EQ(checked, 3);  // l_shoulder, r_shoulder, torso
}

// --- the regulator ---------------------------------------------------------------------------

LimbControlParams RightArm(double lowpass_hz = 0.0) {
  LimbControlParams p;
  p.name = "right_arm";
  p.joints = {"r_shoulder_pitch", "r_shoulder_roll", "r_shoulder_yaw", "r_elbow"};
  p.T = MatX::Identity(4, 4);
  p.T.topLeftCorner(3, 3) = ShoulderCouplingMatrix(0.6154);
  p.kp = (VecX(4) << 2.0, 3.0, 4.0, 5.0).finished().asDiagonal();
  p.volts_per_newton_metre = (VecX(4) << 0.3, 0.6, 0.6, 0.6).finished();
  p.voltage_limit = VecX::Constant(4, 12.0);
  p.lowpass_hz = lowpass_hz;
  p.max_stiffness = 5.0;
  return p;
}

struct Signals {
  VecX q, tau_ext, tau_ff;
  std::vector<JointIndex> j;
};

Signals MakeSignals(const Model& model, const LimbController& c) {
  Signals s{VecX::Zero(model.nq()), VecX::Zero(model.nq()), VecX::Zero(model.nq()),
            c.joint_indices()};
  for (int i = 0; i < 4; ++i) {
    s.q[s.j[i]] = 0.1 * (i + 1);
    s.tau_ext[s.j[i]] = 0.05 * (i - 1.5);
    s.tau_ff[s.j[i]] = 0.2 * (2 - i);
  }
  return s;
}

// u = S (k_p T^-T (tau_ext - tau_d) + T^-T tau_ff), the wbe-sign form of eq. (10)-(11).
TEST(Regulator, ImpedanceLawWithoutFilter) {
  const Model& model = Icub();
  LimbController c(model, RightArm());
  const Signals s = MakeSignals(model, c);
  const std::vector<double> kd = {0.6, 0.3, 0.1, 0.6};
  const std::vector<double> qd = {-0.5, 0.6, 0.1, 1.2};
  ASSERT_TRUE(c.SetImpedance(kd, qd).accepted);
  VecX u(4);
  ASSERT_EQ(c.Update(s.q, s.tau_ext, s.tau_ff, u), Status::kOk);
  VecX e(4), ff(4), tau_d(4);
  for (int i = 0; i < 4; ++i) {
    tau_d[i] = kd[i] * (s.q[s.j[i]] - qd[i]);
    e[i] = s.tau_ext[s.j[i]] - tau_d[i];
    ff[i] = s.tau_ff[s.j[i]];
  }
  const LimbControlParams p = RightArm();
  const MatX Tit = p.T.inverse().transpose();
  const VecX expected = p.volts_per_newton_metre.cwiseProduct(
      p.kp * (Tit * e) + Tit * ff);
  EXPECT_TRUE(u.isApprox(expected, 1e-12)) << u.transpose() << "\n" << expected.transpose();
  EXPECT_TRUE(c.tau_desired().isApprox(tau_d, 1e-15));
  // At stall the motors' torques T^T (u / S) are the joint torques tau_ff + k_p-weighted error:
  // with equal k_p this is exactly tau_ff + k_p e (eq. 2 inverted).
}

TEST(Regulator, TorqueModeAndStallTorqueIdentity) {
  const Model& model = Icub();
  LimbControlParams p = RightArm();
  p.kp = 7.0 * MatX::Identity(4, 4);
  LimbController c(model, p);
  const Signals s = MakeSignals(model, c);
  const std::vector<double> tau_d = {0.1, -0.2, 0.05, 0.3};
  ASSERT_TRUE(c.SetTorque(tau_d).accepted);
  VecX u(4);
  ASSERT_EQ(c.Update(s.q, s.tau_ext, s.tau_ff, u), Status::kOk);
  // Joint torque the motors produce at stall: T^T (u / S).
  const VecX joint = p.T.transpose() * u.cwiseQuotient(p.volts_per_newton_metre);
  for (int i = 0; i < 4; ++i) {
    const double expected = s.tau_ff[s.j[i]] + 7.0 * (s.tau_ext[s.j[i]] - tau_d[i]);
    EXPECT_NEAR(joint[i], expected, 1e-12) << i;
  }
}

// With the low-pass, a constant error gives the DC output after the filter's settling, and the
// first output is the filter's first sample b0 * x.
TEST(Regulator, LowPassFilterInTheLoop) {
  const Model& model = Icub();
  LimbController c(model, RightArm(2.0));
  LimbController plain(model, RightArm(0.0));
  const Signals s = MakeSignals(model, c);
  const std::vector<double> tau_d = {0.0, 0.0, 0.0, 0.0};
  ASSERT_TRUE(c.SetTorque(tau_d).accepted);
  ASSERT_TRUE(plain.SetTorque(tau_d).accepted);
  VecX zero_ff = VecX::Zero(model.nq());
  VecX u(4), u_plain(4);
  ASSERT_EQ(plain.Update(s.q, s.tau_ext, zero_ff, u_plain), Status::kOk);
  ASSERT_EQ(c.Update(s.q, s.tau_ext, zero_ff, u), Status::kOk);
  const FirstOrderLowPass f(2.0, 1.0, 0.001);
  EXPECT_TRUE(u.isApprox(f.b0() * u_plain, 1e-12));
  for (int n = 0; n < 4000; ++n) {
    ASSERT_EQ(c.Update(s.q, s.tau_ext, zero_ff, u), Status::kOk);
  }
  EXPECT_TRUE(u.isApprox(u_plain, 1e-9));
}

TEST(Regulator, SaturatesAndFlagsIt) {
  const Model& model = Icub();
  LimbControlParams p = RightArm();
  p.voltage_limit = VecX::Constant(4, 0.5);
  LimbController c(model, p);
  Signals s = MakeSignals(model, c);
  for (JointIndex j : s.j) {
    s.tau_ext[j] = 100.0;
  }
  ASSERT_TRUE(c.SetTorque(std::vector<double>(4, 0.0)).accepted);
  VecX u(4);
  ASSERT_EQ(c.Update(s.q, s.tau_ext, VecX(), u), Status::kOk);
  EXPECT_TRUE(c.saturated());
  EXPECT_LE(u.cwiseAbs().maxCoeff(), 0.5);
  EXPECT_EQ(u.cwiseAbs().maxCoeff(), 0.5);
}

TEST(Regulator, OffGivesZeroAndBadInputIsReported) {
  const Model& model = Icub();
  LimbController c(model, RightArm());
  Signals s = MakeSignals(model, c);
  VecX u = VecX::Constant(4, 3.0);
  ASSERT_EQ(c.Update(s.q, s.tau_ext, s.tau_ff, u), Status::kOk);
  EXPECT_EQ(c.mode(), ControlMode::kOff);
  EXPECT_TRUE(u.isZero(0.0));
  VecX wrong(3);
  EXPECT_EQ(c.Update(s.q, s.tau_ext, s.tau_ff, wrong), Status::kBadSize);
  EXPECT_EQ(c.Update(s.q.head(5), s.tau_ext, s.tau_ff, u), Status::kBadSize);
  ASSERT_TRUE(c.SetTorque(std::vector<double>(4, 0.0)).accepted);
  s.tau_ext[s.j[2]] = NAN;
  EXPECT_EQ(c.Update(s.q, s.tau_ext, s.tau_ff, u), Status::kNonFinite);
  EXPECT_TRUE(u.isZero(0.0));
}

// --- commands --------------------------------------------------------------------------------

TEST(Commands, BadGainsAreRejectedAndThePreviousModeStays) {
  const Model& model = Icub();
  LimbController c(model, RightArm());
  const std::vector<double> qd = {-0.5, 0.6, 0.1, 1.2};
  ASSERT_TRUE(c.SetImpedance(std::vector<double>{0.6, 0.6, 0.6, 0.6}, qd).accepted);
  const VecX kd_before = c.stiffness();

  auto rejected = [&](const CommandReply& reply, const std::string& must_contain) {
    EXPECT_FALSE(reply.accepted);
    EXPECT_NE(reply.message.find(must_contain), std::string::npos) << reply.message;
    EXPECT_NE(reply.message.find("mode stays impedance"), std::string::npos) << reply.message;
    EXPECT_EQ(c.mode(), ControlMode::kImpedance);
    EXPECT_TRUE(c.stiffness().isApprox(kd_before));
  };
  rejected(c.SetImpedance(std::vector<double>{0.6, NAN, 0.6, 0.6}, qd), "r_shoulder_roll");
  rejected(c.SetImpedance(std::vector<double>{0.6, 0.6, -0.1, 0.6}, qd), "r_shoulder_yaw");
  rejected(c.SetImpedance(std::vector<double>{0.6, 0.6, 0.6, 50.0}, qd), "r_elbow");
  rejected(c.SetImpedance(std::vector<double>{0.6, 0.6, 0.6}, qd), "3 stiffnesses");
  rejected(c.SetImpedance(std::vector<double>{0.6, 0.6, 0.6, 0.6},
                          std::vector<double>{-0.5, 0.6, 0.1, 9.0}),
           "outside the joint's limits");
  const std::vector<std::string> unknown = {"r_shoulder_pitch", "r_knee"};
  rejected(c.SetImpedance(std::vector<double>{0.6, 0.6}, std::vector<double>{0.0, 0.5}, unknown),
           "unknown joint 'r_knee'");
  const std::vector<std::string> twice = {"r_elbow", "r_elbow"};
  rejected(c.SetImpedance(std::vector<double>{0.6, 0.6}, std::vector<double>{1.0, 1.0}, twice),
           "given twice");
  rejected(c.SetTorque(std::vector<double>{0.0, INFINITY, 0.0, 0.0}), "r_shoulder_roll");
  rejected(c.SetTorque(std::vector<double>{0.0, 0.0, 0.0, 1e3}), "r_elbow");

  // A partial command by name: the joints not named get zero.
  const std::vector<std::string> elbow = {"r_elbow"};
  ASSERT_TRUE(c.SetImpedance(std::vector<double>{0.3}, std::vector<double>{1.0}, elbow).accepted);
  EXPECT_DOUBLE_EQ(c.stiffness()[3], 0.3);
  EXPECT_DOUBLE_EQ(c.stiffness()[0], 0.0);
}

TEST(Commands, SetupErrorsNameTheField) {
  const Model& model = Icub();
  auto expect_error = [&](LimbControlParams p, const std::string& what) {
    try {
      LimbController c(model, std::move(p));
      ADD_FAILURE() << "no error for " << what;
    } catch (const ControlError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("right_arm"), std::string::npos) << e.what();
    }
  };
  LimbControlParams p = RightArm();
  p.joints[1] = "r_nothing";
  expect_error(p, "r_nothing");
  p = RightArm();
  p.kp(2, 1) = NAN;
  expect_error(p, "kp");
  p = RightArm();
  p.volts_per_newton_metre.resize(3);
  expect_error(p, "volts_per_newton_metre");
  p = RightArm();
  p.T(3, 3) = 0.0;
  expect_error(p, "singular");
  p = RightArm();
  p.lowpass_hz = 900.0;
  expect_error(p, "lowpass_hz");
}

// --- gravity compensation following the IMU -----------------------------------------------

/// g(q) for a per-sample gravity: the constructor's gravity gives the same torques; a tilted
/// gravity gives what a compensator built for it gives; g(q) is linear in the gravity vector;
/// a non-finite gravity is refused and leaves tau untouched.
TEST(Gravity, PerSampleGravityMatchesTheSetupGravityAndIsLinear) {
  const Model& model = Icub();
  VecX q = VecX::Zero(model.nq());
  for (int j = 0; j < model.nq(); ++j) {
    q[j] = 0.1 + 0.05 * j;  // every joint away from zero, so every joint carries a load
  }
  const Vec3 upright(0, 0, -9.81);
  const Vec3 tilted = Eigen::AngleAxisd(0.3, Vec3(1, 0, 0).normalized()) *
                      Eigen::AngleAxisd(-0.2, Vec3(0, 1, 0)) * upright;
  GravityCompensation fixed_upright(model, upright), fixed_tilted(model, tilted);
  GravityCompensation per_sample(model, upright);
  VecX a(model.nq()), b(model.nq()), c(model.nq()), d(model.nq());
  ASSERT_EQ(fixed_upright.Compute(q, a), Status::kOk);
  ASSERT_EQ(per_sample.Compute(q, upright, b), Status::kOk);
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-12);
  ASSERT_EQ(fixed_tilted.Compute(q, a), Status::kOk);
  ASSERT_EQ(per_sample.Compute(q, tilted, b), Status::kOk);
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-12);
  ASSERT_EQ(per_sample.Compute(q, upright, c), Status::kOk);
  EXPECT_GT((b - c).cwiseAbs().maxCoeff(), 1e-3) << "a tilted gravity gives other torques";
  // Linear in gravity: g(q; x) + g(q; y) = g(q; x + y).
  const Vec3 x(1.5, -2.0, 0.5), y(-0.5, 3.0, -8.0);
  ASSERT_EQ(per_sample.Compute(q, x, a), Status::kOk);
  ASSERT_EQ(per_sample.Compute(q, y, b), Status::kOk);
  ASSERT_EQ(per_sample.Compute(q, x + y, c), Status::kOk);
  EXPECT_LT((a + b - c).cwiseAbs().maxCoeff(), 1e-9);
  // The setup's gravity is unchanged by per-sample calls.
  ASSERT_EQ(per_sample.Compute(q, d), Status::kOk);
  ASSERT_EQ(fixed_upright.Compute(q, a), Status::kOk);
  EXPECT_LT((a - d).cwiseAbs().maxCoeff(), 1e-12);
  // Non-finite gravity.
  d.setConstant(7.0);
  EXPECT_EQ(per_sample.Compute(q, Vec3(0, NAN, -9.81), d), Status::kNonFinite);
  EXPECT_EQ(d, VecX::Constant(model.nq(), 7.0));
}

// --- real-time safety: Update allocates nothing ----------------------------------------------

TEST(Regulator, UpdateDoesNotAllocate) {
  const Model& model = Icub();
  LimbController c(model, RightArm(2.0));
  const Signals s = MakeSignals(model, c);
  ASSERT_TRUE(c.SetImpedance(std::vector<double>{0.6, 0.6, 0.6, 0.6},
                             std::vector<double>{-0.5, 0.6, 0.1, 1.2})
                  .accepted);
  VecX u(4);
  GravityCompensation gravity(model, Vec3(0, 0, -9.81));
  VecX g(model.nq());
  Status a = Status::kOk, b = Status::kOk;
  const long allocations = ::wbe::test::Allocations([&] {
    for (int n = 0; n < 10; ++n) {
      a = c.Update(s.q, s.tau_ext, s.tau_ff, u);
      b = gravity.Compute(s.q, g);
      b = b == Status::kOk ? gravity.Compute(s.q, Vec3(0.5, 0, -9.8), g) : b;
    }
  });
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(a, Status::kOk);
  EXPECT_EQ(b, Status::kOk);
}

}  // namespace
}  // namespace wbe::core
