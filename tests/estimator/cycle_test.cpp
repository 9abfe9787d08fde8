// The estimation cycle (core/include/wbe/core/cycle.hpp): the input rules every front end
// shares — hold, staleness, derivatives, the IMU rule, restart — and that a cycle's estimate
// is the estimator's on the input the rules give.

#include <gtest/gtest.h>

#include <random>

#include "estimator_test_util.hpp"
#include "common/heap_counter.hpp"
#include "wbe/core/cycle.hpp"

namespace wbe::core::test {
namespace {

class CycleTest : public ::testing::Test {
 protected:
  const Model& model_ = Icub(4);
  EstimatorOptions options_ = OptionsWithFrames(kFiveContacts);
  std::mt19937 rng_{11};

  /// A consistent sample: truth for a random state with random contact wrenches.
  Truth Sample(double motion = 1.0) {
    return MakeTruth(model_, RandomState(model_, rng_, motion),
                     WrenchContacts(model_, kFiveContacts), rng_);
  }

  static void PushAll(const Truth& truth, double t, CycleInputs* inputs, bool carry = true) {
    inputs->PushImu(t, truth.state.base.proper_acceleration, truth.state.base.angular_velocity,
                    carry ? &truth.state.base.angular_acceleration : nullptr);
    for (std::size_t s = 0; s < truth.readings.size(); ++s) {
      inputs->PushFt(static_cast<SensorIndex>(s), t, truth.readings[s]);
    }
  }

  static void SetJoints(const Truth& truth, EstimationCycle* cycle) {
    cycle->joint_input().q = truth.state.q;
    cycle->joint_input().dq = truth.state.dq;
    cycle->joint_input().ddq = truth.state.ddq;
  }
};

TEST_F(CycleTest, ItsEstimateIsTheEstimatorsOnTheSameInput) {
  EstimationCycle cycle(model_, options_);
  Estimator estimator(model_, options_);
  EstimatorInput in = estimator.MakeInput();
  EstimatorOutput out = estimator.MakeOutput();
  for (int k = 0; k < 3; ++k) {
    const Truth truth = Sample();
    const double t = 0.001 * k;
    PushAll(truth, t, &cycle.inputs());
    SetJoints(truth, &cycle);
    ASSERT_EQ(cycle.Run(t, true), Status::kOk);
    EXPECT_TRUE(cycle.valid());
    FillInput(truth.state, truth.readings, &in);
    in.t = t;
    ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
    EXPECT_EQ(cycle.output().joint_torques, out.joint_torques);  // bit for bit
    EXPECT_EQ(cycle.output().external_joint_torques, out.external_joint_torques);
    EXPECT_TRUE((cycle.output().external_joint_torques - truth.tau_e).norm() < 1e-9);
  }
}

TEST_F(CycleTest, AHeldReadingGoesStaleAfterStaleAfter) {
  options_.stale_after = 0.005;
  EstimationCycle cycle(model_, options_);
  const Truth truth = Sample(0.0);
  PushAll(truth, 0.0, &cycle.inputs());
  SetJoints(truth, &cycle);
  // The IMU keeps coming; the F/T sensors stop after t = 0.
  for (int k = 1; k <= 7; ++k) {
    const double t = 0.001 * k;
    cycle.inputs().PushImu(t, truth.state.base.proper_acceleration,
                           truth.state.base.angular_velocity,
                           &truth.state.base.angular_acceleration);
    ASSERT_EQ(cycle.Run(t, true), Status::kOk);
    const bool stale = t > 0.005 + 1e-12;
    for (const SensorHealth h : cycle.output().sensor_health) {
      EXPECT_EQ(h, stale ? SensorHealth::kStale : SensorHealth::kOk) << "t = " << t;
    }
    EXPECT_EQ(cycle.input().ft_time[0], 0.0);  // the held reading's stamp
    EXPECT_EQ(cycle.valid(), !stale);
  }
}

TEST_F(CycleTest, ASensorNeverReceivedIsStale) {
  EstimationCycle cycle(model_, options_);
  const Truth truth = Sample();
  cycle.inputs().PushImu(0.0, truth.state.base.proper_acceleration,
                         truth.state.base.angular_velocity, nullptr);
  SetJoints(truth, &cycle);
  ASSERT_EQ(cycle.Run(0.0, true), Status::kOk);
  EXPECT_EQ(cycle.input().ft_time[0], kNeverReceived);
  for (const SensorHealth h : cycle.output().sensor_health) {
    EXPECT_EQ(h, SensorHealth::kStale);
  }
  EXPECT_FALSE(cycle.valid());
}

TEST_F(CycleTest, WithoutAFreshImuEveryEstimateIsWithheld) {
  options_.stale_after = 0.005;
  EstimationCycle cycle(model_, options_);
  const Truth truth = Sample();
  for (std::size_t s = 0; s < truth.readings.size(); ++s) {
    cycle.inputs().PushFt(static_cast<SensorIndex>(s), 0.0, truth.readings[s]);
  }
  SetJoints(truth, &cycle);
  ASSERT_EQ(cycle.Run(0.0, true), Status::kOk);  // no IMU yet
  EXPECT_FALSE(cycle.assembled().imu_fresh);
  EXPECT_FALSE(cycle.valid());
  EXPECT_EQ(cycle.output().joint_torques.norm(), 0.0);
  EXPECT_EQ(cycle.output().external_joint_torques.norm(), 0.0);
  for (const Vec6& w : cycle.output().contact_wrenches) {
    EXPECT_EQ(w.norm(), 0.0);
  }
  for (const bool v : cycle.output().joint_valid) {
    EXPECT_FALSE(v);
  }
  // With the IMU: valid. Then the IMU stops: withheld again once it is older than stale_after.
  PushAll(truth, 0.001, &cycle.inputs());
  ASSERT_EQ(cycle.Run(0.001, true), Status::kOk);
  EXPECT_TRUE(cycle.valid());
  EXPECT_GT(cycle.output().joint_torques.norm(), 0.0);
  for (std::size_t s = 0; s < truth.readings.size(); ++s) {
    cycle.inputs().PushFt(static_cast<SensorIndex>(s), 0.0065, truth.readings[s]);
  }
  ASSERT_EQ(cycle.Run(0.0065, true), Status::kOk);
  EXPECT_NEAR(cycle.assembled().imu_age, 0.0055, 1e-12);
  EXPECT_FALSE(cycle.valid());
  EXPECT_EQ(cycle.output().joint_torques.norm(), 0.0);
}

TEST_F(CycleTest, UncarriedAccelerationsAreBackwardDifferences) {
  EstimationCycle cycle(model_, options_);
  const Truth a = Sample(), b = Sample();
  PushAll(a, 0.0, &cycle.inputs(), false);
  SetJoints(a, &cycle);
  cycle.joint_input().ddq.setConstant(7.0);  // not carried: must be ignored
  ASSERT_EQ(cycle.Run(0.0, false), Status::kOk);
  EXPECT_EQ(cycle.input().ddq.norm(), 0.0);  // the first sample has no difference
  EXPECT_EQ(cycle.input().imu.angular_acceleration.norm(), 0.0);
  PushAll(b, 0.002, &cycle.inputs(), false);
  SetJoints(b, &cycle);
  ASSERT_EQ(cycle.Run(0.002, false), Status::kOk);
  const VecX expected = (b.state.dq - a.state.dq) / 0.002;
  EXPECT_EQ(cycle.input().ddq, expected);
  const Vec3 expected_dw = (b.state.base.angular_velocity - a.state.base.angular_velocity) / 0.002;
  EXPECT_EQ(cycle.input().imu.angular_acceleration, expected_dw);
  // Carried: taken as given.
  SetJoints(a, &cycle);
  ASSERT_EQ(cycle.Run(0.003, true), Status::kOk);
  EXPECT_EQ(cycle.input().ddq, a.state.ddq);
}

TEST_F(CycleTest, ARestartForgetsDifferencesAndReadingsFromAfterIt) {
  EstimationCycle cycle(model_, options_);
  const Truth a = Sample(), b = Sample();
  PushAll(a, 5.0, &cycle.inputs(), false);
  SetJoints(a, &cycle);
  ASSERT_EQ(cycle.Run(5.0, false), Status::kOk);
  // The source starts again at t = 0: the readings stamped 5 s are from "the future".
  cycle.Restart(0.0);
  EXPECT_EQ(cycle.inputs().ft_time()[0], kNeverReceived);
  cycle.inputs().PushImu(0.0, b.state.base.proper_acceleration, b.state.base.angular_velocity,
                         nullptr);
  SetJoints(b, &cycle);
  ASSERT_EQ(cycle.Run(0.0, false), Status::kOk);
  EXPECT_EQ(cycle.input().ddq.norm(), 0.0);
  EXPECT_EQ(cycle.input().imu.angular_acceleration.norm(), 0.0);
  for (const SensorHealth h : cycle.output().sensor_health) {
    EXPECT_EQ(h, SensorHealth::kStale);
  }
}

TEST_F(CycleTest, TheCalibrationCompletesOnceAfterItsSamples) {
  EstimationCycle cycle(model_, options_);
  const Truth truth = Sample(0.0);
  cycle.BeginOffsetCalibration(3);
  EXPECT_TRUE(cycle.calibrating());
  int completions = 0;
  for (int k = 0; k < 5; ++k) {
    PushAll(truth, 0.001 * k, &cycle.inputs());
    SetJoints(truth, &cycle);
    ASSERT_EQ(cycle.Run(0.001 * k, true), Status::kOk);
    if (cycle.calibration_complete()) {
      ++completions;
      EXPECT_EQ(k, 2);
      EXPECT_EQ(cycle.FinishOffsetCalibration().size(), model_.sensors().size());
    }
  }
  EXPECT_EQ(completions, 1);
  EXPECT_FALSE(cycle.calibrating());
}

TEST_F(CycleTest, PushAndRunNeverAllocate) {
  EstimationCycle cycle(model_, options_);
  const Truth a = Sample(), b = Sample();
  PushAll(a, 0.0, &cycle.inputs(), false);
  SetJoints(a, &cycle);
  ASSERT_EQ(cycle.Run(0.0, false), Status::kOk);
  wbe::test::HeapCounter counter;
  counter.Arm();
  PushAll(b, 0.001, &cycle.inputs(), false);
  const Status status = cycle.Run(0.001, false);
  cycle.Restart(0.0);
  counter.Disarm();
  ASSERT_EQ(status, Status::kOk);
  EXPECT_EQ(counter.allocations(), 0);
}

}  // namespace
}  // namespace wbe::core::test
