/// `wbe serve`'s control modes (service/dds/serve.hpp, docs/dds.md "Control modes"): off, torque
/// and impedance per limb over the command topic, the setpoints the control law predicts,
/// rejected commands keeping the previous mode, stale inputs zeroing the setpoints, and the
/// modes in the status. The service runs in-process with a fake clock (as serve_test.cpp);
/// DDS waits only have a generous upper bound. Domains 120..139.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "service/config.hpp"
#include "service/dds/messages.hpp"
#include "service/dds/serve.hpp"
#include "service/dds/types.hpp"
#include "service/experiment.hpp"
#include "common/heap_counter.hpp"
#include "tests/dds/dds_test_util.hpp"
#include "tests/dds/service_fixture.hpp"
#include "wbe/core/control.hpp"
#include "wbe/sim/actuators.hpp"

namespace wbe::service::dds {
namespace {

using testing::kPatience;
using testing::WaitFor;

constexpr double kDeg = std::numbers::pi / 180.0;

/// The default robot's actuator description (config/actuators.yaml), loaded once.
const sim::ActuatorConfig& TheActuators() {
  static const sim::ActuatorConfig actuators =
      sim::LoadActuatorConfig(DefaultActuatorFile(), testing::TheDefaultRobot().model);
  return actuators;
}

/// The gear ratio N and back-EMF constant K_e [V s/rad] of the motor that drives `joint`
/// alone (a single-joint actuator group), read from the actuator description.
void DirectMotor(const std::string& joint, double* gear_ratio, double* back_emf) {
  const core::JointIndex j = testing::TheDefaultRobot().model.JointIndexOf(joint);
  for (const sim::ActuatorGroup& group : TheActuators().groups) {
    if (group.joints.size() == 1 && group.joints[0] == j) {
      *gear_ratio = group.motors[0].gear_ratio;
      *back_emf = group.motors[0].back_emf_constant;
      return;
    }
  }
  FAIL() << joint << " is not driven by a motor of its own";
}

/// The shared in-process fixture with a reader of the right arm's setpoints; the right arm at
/// the paper's stiffness pose, every other joint mid-range.
class ControlModesTest : public testing::ServiceFixture {
 protected:
  void Start(int domain) {
    StartService(domain, "right_arm", OutputQos(testing::TheDefaultRobot().config.dds).depth);
    if (HasFatalFailure()) {
      return;
    }
    const core::Model& model = testing::TheDefaultRobot().model;
    // Inside every joint's limits: the paper's stiffness pose on the right arm, mid-range
    // elsewhere.
    for (std::size_t j = 0; j < names_.size(); ++j) {
      const core::Joint& joint = model.joints()[j];
      if (joint.has_position_limits) {
        q_[j] = 0.5 * (joint.lower + joint.upper);
      }
    }
    const std::vector<std::string> arm = {"r_shoulder_pitch", "r_shoulder_roll",
                                          "r_shoulder_yaw", "r_elbow"};
    const std::vector<double> pose_deg = {-30.0, 37.0, 6.0, 73.0};
    for (std::size_t i = 0; i < arm.size(); ++i) {
      q_[model.JointIndexOf(arm[i])] = pose_deg[i] * kDeg;
    }
  }

  /// Steps k = *k + 1 .. *k + count.
  void Steps(int* k, int count) {
    for (int i = 0; i < count && !HasFatalFailure(); ++i) {
      GoodStep(++*k);
    }
  }

  /// calibrate_offsets over 5 samples at the current pose, so that the fake bridge's constant
  /// F/T readings become those of the robot at rest (tau_ext ~ 0): the arms' voltages then
  /// stay in the linear range.
  void Calibrate(int* k) {
    std::string command = "calibrate_offsets", empty;
    msg::Command c{};
    c.request_id = ++request_;
    c.command = command.data();
    c.limb = empty.data();
    c.mode = empty.data();
    c.samples = 5;
    ASSERT_EQ(commands_->Write(c), DDS_RETCODE_OK);
    Sample<msg::CommandReply> reply;
    dds_sample_info_t info{};
    for (int i = 0; i < 20; ++i) {
      GoodStep(++*k);
      if (WaitFor([&] { return replies_->matched() == 1; }) &&
          replies_->Take(&reply, &info) == 1) {
        ASSERT_EQ(reply->request_id, request_);
        ASSERT_TRUE(reply->success) << reply->reason;
        return;
      }
    }
    FAIL() << "no reply to calibrate_offsets";
  }

  struct Reply {
    bool success = false;
    std::string reason;
    std::string result;
  };
  /// set_mode and its reply.
  /// Sends set_mode as request `resend_id` when given (a resend), else as a new request.
  Reply SetMode(const std::string& limb, const std::string& mode, std::vector<double> gains,
                std::uint64_t resend_id = 0) {
    std::string command = "set_mode", l = limb, m = mode;
    msg::Command c{};
    const std::uint64_t id = resend_id > 0 ? resend_id : ++request_;
    c.request_id = id;
    c.command = command.data();
    c.limb = l.data();
    c.mode = m.data();
    c.gains = {static_cast<std::uint32_t>(gains.size()), static_cast<std::uint32_t>(gains.size()),
               gains.data(), false};
    Sample<msg::CommandReply> reply;
    EXPECT_EQ(commands_->Write(c), DDS_RETCODE_OK);
    dds_sample_info_t info{};
    if (!SpinUntil([&] { return replies_->Take(&reply, &info) == 1; })) {
      ADD_FAILURE() << "no reply to set_mode " << limb << " " << mode;
      return {false, "<no reply>", ""};
    }
    EXPECT_EQ(reply->request_id, id);
    EXPECT_STREQ(reply->command, "set_mode");
    return {reply->success, reply->reason != nullptr ? reply->reason : "",
            reply->result != nullptr ? reply->result : ""};
  }

  std::size_t Limb(const std::string& name) const {
    for (std::size_t l = 0; l < config_.limbs.size(); ++l) {
      if (config_.limbs[l].name == name) {
        return l;
      }
    }
    ADD_FAILURE() << "no limb " << name;
    return 0;
  }
  std::size_t JointOf(const std::string& limb, const std::string& joint) const {
    const std::vector<std::string>& joints = config_.limbs[Limb(limb)].joints;
    return static_cast<std::size_t>(std::find(joints.begin(), joints.end(), joint) -
                                    joints.begin());
  }
  std::vector<double> Setpoints(const std::string& limb) const {
    const std::span<const double> s = service_->setpoints(Limb(limb));
    return {s.begin(), s.end()};
  }
  static double MaxAbs(const std::vector<double>& v) {
    double m = 0.0;
    for (const double x : v) {
      m = std::max(m, std::abs(x));
    }
    return m;
  }
  /// Steps 2, then `limb` in impedance mode (K_d 0.3) with the elbow's q_d 0.05 rad off the
  /// pose (non-zero setpoints), then 5 more steps.
  void ImpedanceOffItsRestPose(int* k, const std::string& limb) {
    Steps(k, 2);
    const std::size_t nj = config_.limbs[Limb(limb)].joints.size();
    std::vector<double> gains = HoldHere(limb, 0.3);
    gains[nj + JointOf(limb, "r_elbow")] -= 0.05;
    const Reply reply = SetMode(limb, "impedance", gains);
    ASSERT_TRUE(reply.success) << reply.reason;
    Steps(k, 5);
  }
  /// Impedance gains for `limb` at its current pose: K_d = kd on every joint, q_d = q_.
  std::vector<double> HoldHere(const std::string& limb, double kd) const {
    const std::vector<std::string>& joints = config_.limbs[Limb(limb)].joints;
    std::vector<double> gains(joints.size(), kd);
    for (const std::string& j : joints) {
      gains.push_back(q_[testing::TheDefaultRobot().model.JointIndexOf(j)]);
    }
    return gains;
  }

  std::uint64_t request_ = 0;
};

/// The elbow is driven by its own motor (T = 1), and the decoupling gain of
/// LimbImpedanceParams is k_p = (a / k_ref) B with B = N^2 K_t K_e / R and S = R / (N K_t), so
/// a change of q_d by -delta changes the elbow's voltage by -F_n S k_p K_d delta =
/// -F_n a N K_e (K_d / k_ref) delta: the back-EMF voltage of the velocity -a delta that
/// returns the joint to q_d at the loop rate a = 8/s. F_n is the 2 Hz low-pass's step
/// response after the n updates since the command (both runs start from a reset filter). Every
/// other term (the feed-forward g(q) - tau_ext, the error tau_ext) is the same in both runs.
TEST_F(ControlModesTest, ImpedanceOnTheRightArmGivesTheSetpointsTheLawPredicts) {
  Start(120);
  int k = 0;
  Calibrate(&k);
  for (const double v : Setpoints("right_arm")) {
    EXPECT_EQ(v, 0.0) << "mode off commands zero voltage";
  }
  const std::string limb = "right_arm";
  const std::size_t elbow = JointOf(limb, "r_elbow");
  const int n = 50;
  const double kd = 0.3;  // >= the service's minimum reference stiffness: k_ref = K_d
  // Run 1: q_d = q (no displacement).
  Reply reply = SetMode(limb, "impedance", HoldHere(limb, kd));
  ASSERT_TRUE(reply.success) << reply.reason;
  EXPECT_EQ(service_->mode(Limb(limb)), "impedance");
  Steps(&k, n);
  const std::vector<double> u0 = Setpoints(limb);
  // Run 2: q_d of the elbow delta below q, so q - q_d = +delta.
  const double delta = 0.05;  // [rad]
  std::vector<double> gains = HoldHere(limb, kd);
  const std::size_t nj = config_.limbs[Limb(limb)].joints.size();
  gains[nj + elbow] -= delta;
  reply = SetMode(limb, "impedance", gains);
  ASSERT_TRUE(reply.success) << reply.reason;
  Steps(&k, n);
  const std::vector<double> u1 = Setpoints(limb);

  double gear_ratio = 0.0, back_emf = 0.0;
  DirectMotor("r_elbow", &gear_ratio, &back_emf);
  core::FirstOrderLowPass filter(2.0, 1.0, config_.estimator.sample_period);
  double step_response = 0.0;
  for (int i = 0; i < n; ++i) {
    step_response = filter.Step(1.0);
  }
  const double rate = 8.0;  // [1/s], the loop rate a of LimbImpedanceParams
  const double expected = -step_response * rate * gear_ratio * back_emf * delta;
  ASSERT_GT(std::abs(expected), 0.05) << "the test's displacement is too small to see";
  // Neither run saturated (the prediction assumes the linear law).
  const double limit = 12.0;  // [V], config/actuators.yaml's voltage_limit
  EXPECT_LT(MaxAbs(u0), limit);
  EXPECT_LT(MaxAbs(u1), limit);
  // Pure arithmetic on the same inputs: agreement to rounding.
  EXPECT_NEAR(u1[elbow] - u0[elbow], expected, 1e-9 * (1.0 + std::abs(u1[elbow])))
      << "u0 = " << u0[elbow] << " V, u1 = " << u1[elbow] << " V";
  EXPECT_LT(u1[elbow] - u0[elbow], 0.0) << "q above q_d drives the joint back down";
  for (std::size_t i = 0; i < nj; ++i) {
    if (i != elbow) {
      EXPECT_NEAR(u1[i], u0[i], 1e-9 * (1.0 + std::abs(u0[i])))
          << config_.limbs[Limb(limb)].joints[i] << " is decoupled from the elbow";
    }
  }
  EXPECT_GT(MaxAbs(u1), 0.0);
  // Other limbs stay off.
  for (const double v : Setpoints("left_arm")) {
    EXPECT_EQ(v, 0.0);
  }
  // The published message carries the same values, one per limb joint, labelled by the limb.
  Sample<msg::Float64MultiArray> published;
  dds_sample_info_t info{};
  bool got = false;
  ASSERT_TRUE(WaitFor([&] {
    while (setpoints_->Take(&published, &info) == 1) {
      got = true;
      if (published->data._length == nj &&
          published->data._buffer[elbow] == u1[elbow]) {
        return true;
      }
    }
    return false;
  })) << (got ? "setpoints received, none with the latest values" : "no setpoints received");
  ASSERT_GE(published->layout.dim._length, 1u);
  EXPECT_STREQ(published->layout.dim._buffer[0].label, "right_arm");
  for (std::size_t i = 0; i < nj; ++i) {
    EXPECT_EQ(published->data._buffer[i], u1[i]);
  }

  // Torque mode: tau_d on the elbow by +dtau changes its voltage by -F_n S k_p dtau
  // = -F_n (a / k_ref) N K_e dtau with the torque-mode reference k_ref = 0.3 N m/rad.
  std::vector<double> tau(nj, 0.0);
  reply = SetMode(limb, "torque", tau);
  ASSERT_TRUE(reply.success) << reply.reason;
  EXPECT_EQ(service_->mode(Limb(limb)), "torque");
  Steps(&k, n);
  const std::vector<double> t0 = Setpoints(limb);
  const double dtau = 0.2;  // [N m]
  tau[elbow] = dtau;
  reply = SetMode(limb, "torque", tau);
  ASSERT_TRUE(reply.success) << reply.reason;
  Steps(&k, n);
  const std::vector<double> t1 = Setpoints(limb);
  const double expected_torque = -step_response * (rate / 0.3) * gear_ratio * back_emf * dtau;
  EXPECT_LT(MaxAbs(t0), limit);
  EXPECT_LT(MaxAbs(t1), limit);
  EXPECT_NEAR(t1[elbow] - t0[elbow], expected_torque, 1e-9 * (1.0 + std::abs(t1[elbow])));

  // Off again: zero.
  reply = SetMode(limb, "off", {});
  ASSERT_TRUE(reply.success) << reply.reason;
  GoodStep(++k);
  for (const double v : Setpoints(limb)) {
    EXPECT_EQ(v, 0.0);
  }
}

TEST_F(ControlModesTest, BadCommandsAreRejectedAndThePreviousModeStays) {
  Start(121);
  int k = 0;
  Calibrate(&k);
  const std::string limb = "right_arm";
  const std::size_t nj = config_.limbs[Limb(limb)].joints.size();
  const std::size_t elbow = JointOf(limb, "r_elbow");
  std::vector<double> good = HoldHere(limb, 0.3);
  good[nj + elbow] -= 0.05;
  Reply reply = SetMode(limb, "impedance", good);
  ASSERT_TRUE(reply.success) << reply.reason;
  // With constant inputs the elbow's voltage after n updates is c0 + F_n c1 (F_n: the 2 Hz
  // low-pass's step response; c0 the unfiltered feed-forward, c1 the filtered law). Record it
  // per update: a rejected command that restarted or replaced the controller would break it.
  core::FirstOrderLowPass filter(2.0, 1.0, config_.estimator.sample_period);
  std::vector<double> F, u;
  auto record = [&] {
    F.push_back(filter.Step(1.0));
    u.push_back(Setpoints(limb)[elbow]);
  };
  for (int i = 0; i < 3; ++i) {
    GoodStep(++k);
    record();
  }
  ASSERT_GT(MaxAbs(Setpoints(limb)), 0.0);

  struct Bad {
    std::string what, limb, mode;
    std::vector<double> gains;
    std::vector<std::string> reason_has;
  };
  std::vector<double> nan_gain = good;
  nan_gain[elbow] = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> nan_qd = good;
  nan_qd[nj + elbow] = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> negative = good;
  negative[elbow] = -0.1;
  std::vector<double> huge = good;
  huge[elbow] = 1e6;
  std::vector<double> outside = good;
  outside[nj + elbow] = 3.0;  // r_elbow's URDF upper limit is 1.85 rad
  std::vector<double> inf_torque(nj, 0.0);
  inf_torque[0] = std::numeric_limits<double>::infinity();
  const std::vector<Bad> bad = {
      {"NaN stiffness", limb, "impedance", nan_gain, {"right_arm", "r_elbow"}},
      {"NaN q_d", limb, "impedance", nan_qd, {"right_arm", "r_elbow"}},
      {"negative stiffness", limb, "impedance", negative, {"right_arm", "r_elbow"}},
      {"too large stiffness", limb, "impedance", huge, {"right_arm", "r_elbow"}},
      {"q_d outside the limits", limb, "impedance", outside, {"right_arm", "r_elbow"}},
      {"wrong length", limb, "impedance", std::vector<double>(nj, 0.3),
       {"right_arm", "'impedance'", std::to_string(2 * nj), "got " + std::to_string(nj)}},
      {"torque without gains", limb, "torque", {}, {"right_arm", "'torque'", "got 0"}},
      {"infinite torque", limb, "torque", inf_torque, {"right_arm", "r_shoulder_pitch"}},
      {"off with gains", limb, "off", {1.0}, {"right_arm", "'off'"}},
      {"unknown mode", limb, "admittance", good, {"right_arm", "'admittance'", "'impedance'"}},
      {"unknown limb", "tail", "impedance", good, {"unknown limb 'tail'", "right_arm"}},
  };
  for (const Bad& b : bad) {
    SCOPED_TRACE(b.what);
    reply = SetMode(b.limb, b.mode, b.gains);
    EXPECT_FALSE(reply.success);
    const std::string reason = reply.reason;
    for (const std::string& part : b.reason_has) {
      EXPECT_NE(reason.find(part), std::string::npos) << "'" << part << "' not in: " << reason;
    }
    if (b.limb == limb) {
      EXPECT_NE(reason.find("mode stays 'impedance'"), std::string::npos) << reason;
    }
    EXPECT_EQ(service_->mode(Limb(limb)), "impedance");
    GoodStep(++k);
    record();
  }
  // c0, c1 from the first two updates; every later one must follow (to rounding).
  const double c1 = (u[1] - u[0]) / (F[1] - F[0]);
  const double c0 = u[0] - F[0] * c1;
  ASSERT_GT(std::abs(c1), 0.0);
  for (std::size_t i = 2; i < u.size(); ++i) {
    EXPECT_NEAR(u[i], c0 + F[i] * c1, 1e-9 * (1.0 + std::abs(u[i])))
        << "update " << i + 1 << " after the command: the controller was disturbed";
  }
}

/// A client that got no reply resends the same request (docs/dds.md, "Resending"): the service
/// answers with the stored reply and does not run it again.
TEST_F(ControlModesTest, AResentRequestGetsTheStoredReplyAndDoesNotRunAgain) {
  Start(126);
  int k = 0;
  Steps(&k, 2);
  const Reply first = SetMode("right_arm", "impedance", HoldHere("right_arm", 0.3));
  ASSERT_TRUE(first.success) << first.reason;
  const std::uint64_t impedance_id = request_;
  const Reply refused = SetMode("right_arm", "impedance", {1.0});
  ASSERT_FALSE(refused.success);
  const std::uint64_t refused_id = request_;
  ASSERT_TRUE(SetMode("right_arm", "off", {}).success);
  ASSERT_EQ(service_->mode(Limb("right_arm")), "off");

  const Reply again = SetMode("right_arm", "impedance", HoldHere("right_arm", 0.3), impedance_id);
  EXPECT_TRUE(again.success);
  EXPECT_EQ(again.result, first.result);
  EXPECT_EQ(service_->mode(Limb("right_arm")), "off") << "the resend ran the request again";
  const Reply refused_again = SetMode("right_arm", "impedance", {1.0}, refused_id);
  EXPECT_FALSE(refused_again.success);
  EXPECT_EQ(refused_again.reason, refused.reason);
  // A new request id runs.
  EXPECT_TRUE(SetMode("right_arm", "impedance", HoldHere("right_arm", 0.3)).success);
  EXPECT_EQ(service_->mode(Limb("right_arm")), "impedance");
}

TEST_F(ControlModesTest, LateInputsHoldThenRampThenZeroAndFreshSamplesResume) {
  Start(122);
  int k = 0;
  const std::string limb = "right_arm";
  ASSERT_NO_FATAL_FAILURE(ImpedanceOffItsRestPose(&k, limb));
  const std::vector<double> before = Setpoints(limb);
  ASSERT_GT(MaxAbs(before), 0.0);
  ASSERT_FALSE(service_->counters().inputs_stale);

  // By the fake clock, from the last sample's arrival: past the stale limit (2 periods) the
  // estimates are invalid but the setpoints are held (the ramp starts after 1 + 2 periods).
  const double period = config_.estimator.sample_period;
  const double grace = config_.controller.late_samples.grace_periods;
  const double ramp = config_.controller.late_samples.ramp_time;
  const Time arrival = now_;
  const auto at = [&](double seconds) {
    return arrival + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                         std::chrono::duration<double>(seconds));
  };
  now_ = at(config_.dds.stale_periods * period + 1e-6);
  service_->Spin(std::chrono::milliseconds(0));
  EXPECT_TRUE(service_->counters().inputs_stale);
  EXPECT_FALSE(service_->counters().estimates_valid);
  EXPECT_EQ(Setpoints(limb), before) << "held";
  // Half way down the ramp: half the setpoints.
  now_ = at((1.0 + grace) * period + 0.5 * ramp);
  service_->Spin(std::chrono::milliseconds(0));
  const std::vector<double> half = Setpoints(limb);
  for (std::size_t i = 0; i < before.size(); ++i) {
    EXPECT_NEAR(half[i], 0.5 * before[i], 1e-6 * std::abs(before[i]) + 1e-12) << i;
  }
  // At the deadline: zero, the mode kept.
  const std::uint64_t zeros = service_->counters().zero_setpoints_published;
  now_ = at((1.0 + grace) * period + ramp + 1e-6);
  service_->Spin(std::chrono::milliseconds(0));
  EXPECT_GT(service_->counters().zero_setpoints_published, zeros);
  for (const double v : Setpoints(limb)) {
    EXPECT_EQ(v, 0.0);
  }
  EXPECT_EQ(service_->mode(Limb(limb)), "impedance");

  // Fresh samples: zero until resume_samples of them, then the impedance law's setpoints.
  const int resume = config_.controller.late_samples.resume_samples;
  for (int i = 1; i < resume; ++i) {
    GoodStep(++k);
    EXPECT_TRUE(service_->counters().estimates_valid);
    EXPECT_EQ(MaxAbs(Setpoints(limb)), 0.0) << "fresh sample " << i;
  }
  GoodStep(++k);
  EXPECT_FALSE(service_->counters().inputs_stale);
  EXPECT_GT(MaxAbs(Setpoints(limb)), 0.0);
}

/// On the stamp clock (a lock-step plant: controller.late_samples.clock: stamp), a wall-clock
/// stale spell sends zero at once, but the guard runs on the plant's time, which did not move:
/// the next sample, one period on, is controlled at once (before, each spell needed
/// resume_samples fresh samples, and a plant slow between most steps under the sanitizers was
/// hardly controlled: experiment_over_dds). A sample late in the plant's time counts as late,
/// and a restart of the plant's time starts from zero.
TEST_F(ControlModesTest, OnTheStampClockAWallStaleSpellZeroesAndTheNextStepIsControlled) {
  configure_ = [](Config* c) { c->controller.late_samples_stamp_clock = true; };
  Start(127);
  int k = 0;
  const std::string limb = "right_arm";
  ASSERT_NO_FATAL_FAILURE(ImpedanceOffItsRestPose(&k, limb));
  const std::vector<double> before = Setpoints(limb);
  ASSERT_GT(MaxAbs(before), 0.0);

  // Wall time far past the stale limit and any ramp: zero out, the guard untouched.
  const std::uint64_t zeros = service_->counters().zero_setpoints_published;
  now_ += std::chrono::milliseconds(500);
  service_->Spin(std::chrono::milliseconds(0));
  EXPECT_TRUE(service_->counters().inputs_stale);
  EXPECT_GT(service_->counters().zero_setpoints_published, zeros);
  EXPECT_EQ(MaxAbs(Setpoints(limb)), 0.0);
  EXPECT_EQ(service_->control().output_state(), core::SetpointState::kZero);
  EXPECT_EQ(service_->control().guard().state(), core::SetpointState::kControl);

  // The plant's next step, one period on in its time: the law's setpoints at once.
  GoodStep(++k);
  EXPECT_FALSE(service_->counters().inputs_stale);
  EXPECT_GT(MaxAbs(Setpoints(limb)), 0.0);
  EXPECT_EQ(service_->control().output_state(), core::SetpointState::kControl);
  const std::vector<double> resumed = Setpoints(limb);

  // A step late in the plant's time (its stamp 2 periods on): counted late; being fresh, it
  // ends the hold at once and is controlled (nothing holds between samples on this clock).
  const std::uint64_t late = service_->control().guard().counts().late_samples;
  k += 1;
  GoodStep(++k);
  EXPECT_EQ(service_->control().guard().counts().late_samples, late + 1);
  EXPECT_EQ(service_->control().guard().state(), core::SetpointState::kControl);
  EXPECT_NE(Setpoints(limb), resumed);

  // A stale spell, then the plant's time restarts: zero until resume_samples fresh samples.
  now_ += std::chrono::milliseconds(500);
  service_->Spin(std::chrono::milliseconds(0));
  ASSERT_TRUE(service_->counters().inputs_stale);
  k = 0;
  const int resume = config_.controller.late_samples.resume_samples;
  for (int i = 1; i < resume; ++i) {
    GoodStep(++k);
    EXPECT_EQ(MaxAbs(Setpoints(limb)), 0.0) << "fresh sample " << i << " after the restart";
  }
  GoodStep(++k);
  EXPECT_GT(MaxAbs(Setpoints(limb)), 0.0);
}

TEST_F(ControlModesTest, StatusReportsEachLimbsMode) {
  Start(123);
  int k = 0;
  Steps(&k, 2);
  Reply reply = SetMode("right_arm", "impedance", HoldHere("right_arm", 0.3));
  ASSERT_TRUE(reply.success) << reply.reason;
  reply = SetMode("left_arm", "torque",
                  std::vector<double>(config_.limbs[Limb("left_arm")].joints.size(), 0.0));
  ASSERT_TRUE(reply.success) << reply.reason;
  GoodStep(++k);
  // Drain the statuses so far, then let the next one come due.
  Sample<msg::EstimatorStatus> status;
  dds_sample_info_t info{};
  while (status_->Take(&status, &info) == 1) {
  }
  const std::uint64_t published = service_->counters().status_published;
  now_ += std::chrono::milliseconds(200);
  GoodStep(++k);  // well within the stale limit of its own arrival time
  ASSERT_TRUE(SpinUntil([&] { return service_->counters().status_published > published; }));
  ASSERT_TRUE(WaitFor([&] { return status_->Take(&status, &info) == 1; }));
  // The fixture's participant writes every required input: the service's readers have matched
  // it. The optional joint and IMU accelerations come last; the fixture does not publish them.
  const std::size_t ninputs = 4 + testing::TheDefaultRobot().model.sensors().size();
  ASSERT_EQ(status->inputs._length, ninputs);
  for (std::uint32_t i = 0; i + 2 < status->inputs._length; ++i) {
    EXPECT_GE(status->inputs._buffer[i].writers, 1) << status->inputs._buffer[i].name;
  }
  EXPECT_STREQ(status->inputs._buffer[ninputs - 2].name, "joint_accelerations");
  EXPECT_STREQ(status->inputs._buffer[ninputs - 1].name, "imu_acceleration");
  for (std::size_t i = ninputs - 2; i < ninputs; ++i) {
    EXPECT_EQ(status->inputs._buffer[i].writers, 0);
    EXPECT_STREQ(status->inputs._buffer[i].health, "never_received");
  }
  ASSERT_EQ(status->limbs._length, config_.limbs.size());
  for (std::uint32_t l = 0; l < status->limbs._length; ++l) {
    const std::string name = status->limbs._buffer[l].name;
    const std::string mode = status->limbs._buffer[l].mode;
    EXPECT_EQ(name, config_.limbs[l].name);
    const std::string expected =
        name == "right_arm" ? "impedance" : (name == "left_arm" ? "torque" : "off");
    EXPECT_EQ(mode, expected) << name;
    EXPECT_EQ(service_->mode(l), expected) << name;
  }
}

/// The cycle with two limbs under control (estimate, g(q), Update, T^T u, publish) allocates
/// nothing in wbe's code (Cyclone's own allocations are not counted: it is a shared library).
TEST_F(ControlModesTest, TheControlledCycleDoesNotAllocate) {
  Start(125);
  int k = 0;
  Calibrate(&k);
  Reply reply = SetMode("right_arm", "impedance", HoldHere("right_arm", 0.3));
  ASSERT_TRUE(reply.success) << reply.reason;
  reply = SetMode("left_arm", "torque",
                  std::vector<double>(config_.limbs[Limb("left_arm")].joints.size(), 0.1));
  ASSERT_TRUE(reply.success) << reply.reason;
  Steps(&k, 3);
  for (int i = 0; i < 5; ++i) {
    const std::uint64_t before = service_->counters().estimates;
    PublishStep(++k);
    test::HeapCounter counter;
    counter.Arm();
    const bool done =
        SpinUntil([&] { return service_->counters().estimates == before + 1; });
    counter.Disarm();
    ASSERT_TRUE(done);
    EXPECT_EQ(counter.allocations(), 0) << "step " << k;
  }
  EXPECT_GT(MaxAbs(Setpoints("right_arm")), 0.0);
  EXPECT_GT(MaxAbs(Setpoints("left_arm")), 0.0);
}

TEST_F(ControlModesTest, EveryIcubLimbHasAController) {
  Start(124);
  for (std::size_t l = 0; l < config_.limbs.size(); ++l) {
    EXPECT_EQ(service_->controller_unavailable(l), "") << config_.limbs[l].name;
  }
}

}  // namespace
}  // namespace wbe::service::dds
