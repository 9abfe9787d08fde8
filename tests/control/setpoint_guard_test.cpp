// Hold, then ramp, then zero (core/include/wbe/core/setpoint_guard.hpp) on a fake clock: the
// guard's timeline, and core::ControlCycle's setpoints under it (kept, held, scaled, resumed),
// without allocating.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/heap_counter.hpp"
#include "wbe/core/control_cycle.hpp"
#include "wbe/core/setpoint_guard.hpp"
#include "wbe/resolver/resolver.hpp"

namespace wbe::core {
namespace {

constexpr double kP = 0.001;  // [s]

SetpointGuardOptions Options() {
  SetpointGuardOptions o;
  o.period = kP;
  o.grace_periods = 2.0;
  o.ramp_time = 0.010;
  o.resume_samples = 3;
  return o;
}

/// Fresh samples at t = 0, P, ..., (n - 1) P; returns the last time.
double FreshSamples(SetpointGuard* g, int n, double t0 = 0.0) {
  double t = t0;
  for (int i = 0; i < n; ++i) {
    t = t0 + i * kP;
    g->Sample(t, true);
  }
  return t;
}

TEST(SetpointGuard, ItsTimelineIsControlHoldRampZero) {
  SetpointGuard g(Options());
  const double t = FreshSamples(&g, 5);
  // Up to 1.5 P: control (jitter).
  EXPECT_FALSE(g.Tick(t + 1.4 * kP));
  EXPECT_EQ(g.state(), SetpointState::kControl);
  // Then hold until (1 + grace) P after the last fresh sample: the setpoints unchanged.
  EXPECT_FALSE(g.Tick(t + 1.6 * kP));
  EXPECT_EQ(g.state(), SetpointState::kHold);
  EXPECT_FALSE(g.Tick(t + 3.0 * kP - 1e-9));
  EXPECT_EQ(g.state(), SetpointState::kHold);
  EXPECT_EQ(g.scale(), 1.0);
  // Linear ramp over ramp_time.
  EXPECT_TRUE(g.Tick(t + 3.0 * kP + 0.0025));
  EXPECT_EQ(g.state(), SetpointState::kRamp);
  EXPECT_NEAR(g.scale(), 0.75, 1e-9);
  EXPECT_TRUE(g.Tick(t + 3.0 * kP + 0.0075));
  EXPECT_NEAR(g.scale(), 0.25, 1e-9);
  // Zero at the deadline, and it stays zero.
  EXPECT_DOUBLE_EQ(g.zero_time(), t + 3.0 * kP + 0.010);
  EXPECT_TRUE(g.Tick(g.zero_time()));
  EXPECT_EQ(g.state(), SetpointState::kZero);
  EXPECT_EQ(g.scale(), 0.0);
  EXPECT_FALSE(g.Tick(t + 1.0));
  EXPECT_EQ(g.counts().holds, 1u);
  EXPECT_EQ(g.counts().ramps, 1u);
  EXPECT_EQ(g.counts().late_samples, 0u);
}

TEST(SetpointGuard, OneLateSampleIsHeldNotZeroed) {
  SetpointGuard g(Options());
  double t = FreshSamples(&g, 5);
  (void)g.Tick(t + 2.0 * kP);
  EXPECT_EQ(g.state(), SetpointState::kHold);
  EXPECT_EQ(g.scale(), 1.0);
  // The late sample comes 2.5 P after the previous one: control at once.
  t += 2.5 * kP;
  g.Sample(t, true);
  EXPECT_EQ(g.state(), SetpointState::kControl);
  EXPECT_EQ(g.scale(), 1.0);
  (void)FreshSamples(&g, 5, t + kP);
  EXPECT_EQ(g.state(), SetpointState::kControl);
  EXPECT_EQ(g.counts().late_samples, 1u);
  EXPECT_EQ(g.counts().holds, 1u);
  EXPECT_EQ(g.counts().ramps, 0u);
  EXPECT_EQ(g.counts().resumes, 0u);
}

TEST(SetpointGuard, JitterWithinHalfAPeriodIsNeitherLateNorHeld) {
  SetpointGuard g(Options());
  double t = 0.0;
  for (int i = 0; i < 100; ++i) {
    t += (i % 2 == 0 ? 1.45 : 0.55) * kP;
    (void)g.Tick(t - 0.01 * kP);
    g.Sample(t, true);
  }
  EXPECT_EQ(g.state(), SetpointState::kControl);
  EXPECT_EQ(g.counts().late_samples, 0u);
  EXPECT_EQ(g.counts().holds, 0u);
}

TEST(SetpointGuard, ZeroIsReachedByTheDeadlineHoweverRarelyItIsTicked) {
  SetpointGuard g(Options());
  const double t = FreshSamples(&g, 3);
  // The first look after the fault comes long after the deadline: zero, and the hold and
  // the ramp are both counted.
  EXPECT_TRUE(g.Tick(t + 0.5));
  EXPECT_EQ(g.state(), SetpointState::kZero);
  EXPECT_EQ(g.counts().holds, 1u);
  EXPECT_EQ(g.counts().ramps, 1u);
}

TEST(SetpointGuard, AnUnusableEstimateCountsAsNoSample) {
  SetpointGuard g(Options());
  double t = FreshSamples(&g, 3);
  for (int i = 1; i <= 10; ++i) {
    g.Sample(t + i * kP, false);  // on time, but the estimate is invalid
  }
  EXPECT_EQ(g.state(), SetpointState::kRamp);
  EXPECT_NEAR(g.scale(), 1.0 - (10.0 - 3.0) * kP / 0.010, 1e-9);
  EXPECT_EQ(g.counts().late_samples, 0u);
  t += 10 * kP;
  g.Sample(t + kP, true);  // one fresh sample does not end a ramp
  EXPECT_EQ(g.state(), SetpointState::kRamp);
}

TEST(SetpointGuard, ResumesAfterResumeSamplesFreshSamplesInARow) {
  SetpointGuard g(Options());
  double t = FreshSamples(&g, 3);
  t += 0.1;
  (void)g.Tick(t);
  ASSERT_EQ(g.state(), SetpointState::kZero);
  g.Sample(t, true);  // late: the first of the run
  g.Sample(t + kP, true);
  EXPECT_EQ(g.state(), SetpointState::kZero);
  g.Sample(t + 2 * kP, false);  // an invalid one starts the count again
  g.Sample(t + 3 * kP, true);
  g.Sample(t + 4 * kP, true);
  EXPECT_EQ(g.state(), SetpointState::kZero);
  g.Sample(t + 6 * kP, true);  // 2 P after the previous: late, the count starts again
  g.Sample(t + 7 * kP, true);
  EXPECT_EQ(g.state(), SetpointState::kZero);
  g.Sample(t + 8 * kP, true);
  EXPECT_EQ(g.state(), SetpointState::kControl);
  EXPECT_EQ(g.scale(), 1.0);
  EXPECT_EQ(g.counts().resumes, 1u);
  EXPECT_EQ(g.counts().late_samples, 2u);
  // A new fault starts a new hold from the new fresh sample.
  EXPECT_FALSE(g.Tick(t + 8 * kP + 2.0 * kP));
  EXPECT_EQ(g.state(), SetpointState::kHold);
  EXPECT_EQ(g.counts().holds, 2u);
}

TEST(SetpointGuard, ZeroAtOnceNeedsResumeSamplesCountedFromThere) {
  SetpointGuard g(Options());
  g.Zero();  // before any fresh sample: nothing to guard
  EXPECT_EQ(g.state(), SetpointState::kControl);
  double t = FreshSamples(&g, 3);
  // Mid-ramp with one fresh sample already counted: Zero starts the count again.
  (void)g.Tick(t + 3.0 * kP + 0.005);
  ASSERT_EQ(g.state(), SetpointState::kRamp);
  g.Sample(t + 3.0 * kP + 0.006, true);
  const std::uint64_t ramps = g.counts().ramps;
  g.Zero();
  EXPECT_EQ(g.state(), SetpointState::kZero);
  EXPECT_EQ(g.scale(), 0.0);
  EXPECT_EQ(g.counts().ramps, ramps) << "already ramping: not a new ramp";
  t = 0.5;  // the caller's clock restarted earlier or later: only the run counts
  g.Sample(t, true);
  g.Sample(t + kP, true);
  EXPECT_EQ(g.state(), SetpointState::kZero);
  g.Sample(t + 2 * kP, true);
  EXPECT_EQ(g.state(), SetpointState::kControl);
  // From control: zero at once, counted as a ramp.
  g.Zero();
  EXPECT_EQ(g.state(), SetpointState::kZero);
  EXPECT_EQ(g.counts().ramps, ramps + 1);
}

TEST(SetpointGuard, NoSampleYetMeansNothingToGuard) {
  SetpointGuard g(Options());
  EXPECT_FALSE(g.Tick(100.0));
  EXPECT_EQ(g.state(), SetpointState::kControl);
  EXPECT_EQ(g.counts().holds, 0u);
}

TEST(SetpointGuard, ZeroRampTimeStepsToZeroAtTheHoldsEnd) {
  SetpointGuardOptions o = Options();
  o.ramp_time = 0.0;
  SetpointGuard g(o);
  const double t = FreshSamples(&g, 2);
  EXPECT_FALSE(g.Tick(t + 3.0 * kP));
  EXPECT_TRUE(g.Tick(t + 3.0 * kP + 1e-9));
  EXPECT_EQ(g.state(), SetpointState::kZero);
}

TEST(SetpointGuard, OptionsOutOfRangeAreNamed) {
  const auto message = [](SetpointGuardOptions o) {
    try {
      SetpointGuard g(o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  SetpointGuardOptions o = Options();
  o.period = 0.0;
  EXPECT_NE(message(o).find("period"), std::string::npos);
  o = Options();
  o.grace_periods = -1.0;
  EXPECT_NE(message(o).find("grace_periods"), std::string::npos);
  o = Options();
  o.ramp_time = std::nan("");
  EXPECT_NE(message(o).find("ramp_time"), std::string::npos);
  o = Options();
  o.resume_samples = 0;
  EXPECT_NE(message(o).find("resume_samples"), std::string::npos);
}

// ControlCycle under the guard: the kept setpoints times the scale.

const Model& Icub() {
  static const std::unique_ptr<Model> model =
      std::make_unique<Model>(Model::FromUrdfFile(resolver::ResolveRobotModel("iCubGenova04")));
  return *model;
}

const std::vector<std::string> kArm = {"r_shoulder_pitch", "r_shoulder_roll", "r_shoulder_yaw",
                                       "r_elbow"};

ControlCycle MakeCycle() {
  ControlCycle c(Icub(), {{"right_arm", kArm}},
                 [](std::size_t, double kd_ref) {
                   LimbControlParams p;
                   p.name = "right_arm";
                   p.joints = kArm;
                   p.T = MatX::Identity(4, 4);
                   p.kp = kd_ref * MatX::Identity(4, 4);
                   p.volts_per_newton_metre = VecX::Constant(4, 0.5);
                   p.voltage_limit = VecX::Constant(4, 12.0);
                   p.max_stiffness = 5.0;
                   return p;
                 },
                 ControllerGains{});
  c.SetGuard(Options());
  const std::vector<double> stiff = {0.6, 0.2, 0.4, 0.5}, qd = {0.0, 0.3, 0.0, 0.5};
  EXPECT_TRUE(c.SetImpedance(0, stiff, qd).accepted);
  return c;
}

struct Inputs {
  VecX q = VecX::Zero(Icub().nq()), tau_ext = VecX::Zero(Icub().nq());
  Vec3 g{0.0, 0.0, -9.81};
  Inputs() {
    for (std::size_t i = 0; i < kArm.size(); ++i) {
      q[Icub().JointIndexOf(kArm[i])] = 0.2 + 0.1 * static_cast<double>(i);
    }
  }
};

TEST(ControlCycleGuard, SetpointsAreKeptHeldScaledAndResumed) {
  ControlCycle c = MakeCycle();
  const Inputs in;
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(c.Sample(i * kP, true, in.q, in.tau_ext, in.g).status, Status::kOk);
  }
  const VecX kept = c.joint_voltages(0), kept_motor = c.motor_voltages(0);
  ASSERT_GT(kept.norm(), 0.0);
  const double t = 2 * kP;
  // An invalid estimate on time: the last setpoints, not this estimate's (nor zero).
  Inputs moved;
  moved.q *= 2.0;
  (void)c.Sample(t + kP, false, moved.q, moved.tau_ext, moved.g);
  EXPECT_EQ(c.joint_voltages(0), kept);
  // Half way down the ramp: half of them, motor and joint side.
  ASSERT_TRUE(c.Tick(t + 3.0 * kP + 0.005));
  EXPECT_TRUE(c.joint_voltages(0).isApprox(0.5 * kept, 1e-9));
  EXPECT_TRUE(c.motor_voltages(0).isApprox(0.5 * kept_motor, 1e-9));
  ASSERT_TRUE(c.Tick(t + 3.0 * kP + 0.010));
  EXPECT_EQ(c.joint_voltages(0).norm(), 0.0);
  // Three fresh samples: the law's setpoints for them.
  for (int i = 0; i < 3; ++i) {
    (void)c.Sample(1.0 + i * kP, true, moved.q, moved.tau_ext, moved.g);
    EXPECT_EQ(c.joint_voltages(0).norm() > 0.0, i == 2) << i;
  }
  EXPECT_FALSE(c.joint_voltages(0).isApprox(kept, 1e-6));
}

TEST(ControlCycleGuard, ALimbSwitchedOffDuringAHoldIsZeroAtOnce) {
  ControlCycle c = MakeCycle();
  const Inputs in;
  (void)c.Sample(0.0, true, in.q, in.tau_ext, in.g);
  (void)c.Tick(2.0 * kP);
  ASSERT_EQ(c.guard().state(), SetpointState::kHold);
  (void)c.SetOff(0);
  EXPECT_EQ(c.joint_voltages(0).norm(), 0.0);
  (void)c.Tick(3.0 * kP + 0.001);
  EXPECT_EQ(c.joint_voltages(0).norm(), 0.0);
}

TEST(ControlCycleGuard, ZeroOutputsLeavesTheGuardAndTheNextSampleComputes) {
  ControlCycle c = MakeCycle();
  const Inputs in;
  (void)c.Sample(0.0, true, in.q, in.tau_ext, in.g);
  const VecX kept = c.joint_voltages(0);
  ASSERT_GT(kept.norm(), 0.0);
  c.ZeroOutputs();
  EXPECT_TRUE(c.outputs_zeroed());
  EXPECT_EQ(c.output_state(), SetpointState::kZero);
  EXPECT_EQ(c.guard().state(), SetpointState::kControl);
  EXPECT_EQ(c.joint_voltages(0).norm(), 0.0);
  EXPECT_EQ(c.motor_voltages(0).norm(), 0.0);
  EXPECT_FALSE(c.Tick(0.5 * kP)) << "nothing changed in the guard's time: still zero";
  EXPECT_EQ(c.joint_voltages(0).norm(), 0.0);
  (void)c.Sample(kP, true, in.q, in.tau_ext, in.g);
  EXPECT_FALSE(c.outputs_zeroed());
  EXPECT_EQ(c.output_state(), SetpointState::kControl);
  EXPECT_TRUE(c.joint_voltages(0).isApprox(kept, 1e-12));
  // ZeroGuard: zero in the guard too, resume_samples needed.
  c.ZeroGuard();
  EXPECT_EQ(c.guard().state(), SetpointState::kZero);
  EXPECT_EQ(c.joint_voltages(0).norm(), 0.0);
  for (int i = 0; i < 3; ++i) {
    (void)c.Sample(2 * kP + i * kP, true, in.q, in.tau_ext, in.g);
    EXPECT_EQ(c.joint_voltages(0).norm() > 0.0, i == 2) << i;
  }
}

TEST(ControlCycleGuard, SampleAndTickDoNotAllocate) {
  ControlCycle c = MakeCycle();
  const Inputs in;
  wbe::test::HeapCounter counter;
  counter.Arm();
  for (int i = 0; i < 3; ++i) {
    (void)c.Sample(i * kP, true, in.q, in.tau_ext, in.g);
  }
  (void)c.Sample(3 * kP, false, in.q, in.tau_ext, in.g);
  for (int i = 0; i < 20; ++i) {
    (void)c.Tick(4 * kP + i * 0.001);
  }
  for (int i = 0; i < 3; ++i) {
    (void)c.Sample(1.0 + i * kP, true, in.q, in.tau_ext, in.g);
  }
  counter.Disarm();
  EXPECT_EQ(c.guard().counts().resumes, 1u);
  EXPECT_EQ(counter.allocations(), 0);
}

}  // namespace
}  // namespace wbe::core
