// Online offset tracking (core/include/wbe/core/offset_tracking.hpp) on synthetic data: the
// iCub hanging on its pole, its limbs moving through sinusoids, readings from the core model's
// RNEA with known offsets, drift and white noise added; pushes on the hands as known wrenches.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/heap_counter.hpp"
#include "estimator_test_util.hpp"
#include "wbe/core/cycle.hpp"
#include "wbe/core/offset_tracking.hpp"

namespace wbe::core::test {
namespace {

using ::wbe::test::Allocations;

constexpr double kPeriod = 0.001;
constexpr double kTwoPi = 6.283185307179586;

/// The synthetic robot: limb sinusoids, offsets o0 + drift * t, noise, and an optional push.
class OffsetWorld {
 public:
  explicit OffsetWorld(const Model& model) : model_(model), data_(model) {
    const int n = model.nq();
    q0_ = VecX::Zero(n);
    amp_ = VecX::Zero(n);
    omega_ = VecX::Zero(n);
    phase_ = VecX::Zero(n);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int j = 0; j < n; ++j) {
      const Joint& joint = model.joints()[j];
      const double lo = joint.has_position_limits ? joint.lower : -1.0;
      const double hi = joint.has_position_limits ? joint.upper : 1.0;
      q0_[j] = 0.5 * (lo + hi);
      amp_[j] = 0.3 * (hi - lo);
      omega_[j] = kTwoPi / (5.0 + 15.0 * u(rng_));  // 5-20 s periods
      phase_[j] = kTwoPi * u(rng_);
    }
    const int ns = static_cast<int>(model.sensors().size());
    offset0_.resize(ns);
    drift_.resize(ns);
    for (int s = 0; s < ns; ++s) {
      for (int a = 0; a < 6; ++a) {
        const double sign = u(rng_) < 0.5 ? -1.0 : 1.0;
        offset0_[s][a] = sign * (a < 3 ? 20.0 + 80.0 * u(rng_) : 1.0 + 4.0 * u(rng_));
        drift_[s][a] = sign * (a < 3 ? 1.0 / 60.0 : 0.1 / 60.0);  // 1 N/min, 0.1 N m/min
      }
    }
  }

  /// True offset of sensor s at t [s].
  [[nodiscard]] Vec6 Offset(int s, double t) const { return offset0_[s] + drift_[s] * t; }

  /// The state at t and the raw readings (true + offset + noise), with `push` applied at
  /// `push_frame` (contact frame coordinates) when push_frame != kNone.
  void Sample(double t, FrameIndex push_frame, const Vec6& push, EstimationCycle* cycle) {
    const int n = model_.nq();
    VecX q(n), dq(n), ddq(n);
    for (int j = 0; j < n; ++j) {
      const double a = omega_[j] * t + phase_[j];
      q[j] = q0_[j] + amp_[j] * std::sin(a);
      dq[j] = amp_[j] * omega_[j] * std::cos(a);
      ddq[j] = -amp_[j] * omega_[j] * omega_[j] * std::sin(a);
    }
    const BaseMotion base = BaseMotion::Fixed(Vec3(0.0, 0.0, -9.81));
    std::vector<ExternalWrench> external;
    if (push_frame != kNone) {
      external.push_back({push_frame, push});
    }
    VecX tau(n);
    EXPECT_EQ(Rnea(model_, &data_, q, dq, ddq, base, external, tau), Status::kOk);
    std::normal_distribution<double> noise(0.0, 1.0);
    cycle->inputs().PushImu(t, base.proper_acceleration, base.angular_velocity,
                            &base.angular_acceleration);
    for (std::size_t s = 0; s < model_.sensors().size(); ++s) {
      Vec6 y;
      EXPECT_EQ(SensorWrench(model_, data_, static_cast<SensorIndex>(s), &y), Status::kOk);
      for (int a = 0; a < 6; ++a) {
        y[a] += (a < 3 ? noise_force_ : noise_torque_) * noise(rng_);
      }
      cycle->inputs().PushFt(static_cast<SensorIndex>(s), t, y + Offset(static_cast<int>(s), t));
    }
    cycle->joint_input().q = q;
    cycle->joint_input().dq = dq;
    cycle->joint_input().ddq = ddq;
    if (push_frame != kNone) {
      Mat6X J(6, n);
      EXPECT_EQ(FrameJacobian(model_, data_, push_frame, JacobianFrame::kLocal, J), Status::kOk);
      tau_e_ = J.transpose() * push;
    } else {
      tau_e_ = VecX::Zero(n);
    }
  }
  [[nodiscard]] const VecX& tau_e() const { return tau_e_; }

  double noise_force_ = 0.3;    ///< [N]
  double noise_torque_ = 0.03;  ///< [N m]

 private:
  const Model& model_;
  Data data_;
  std::mt19937 rng_{2026};
  VecX q0_, amp_, omega_, phase_;
  std::vector<Vec6> offset0_, drift_;
  VecX tau_e_;
};

class OffsetTrackingTest : public ::testing::Test {
 protected:
  const Model& model_ = Icub(4);
  OffsetWorld world_{model_};

  [[nodiscard]] static OffsetTrackingOptions Tracking() {
    OffsetTrackingOptions o;
    o.enabled = true;
    o.time_constant = 2.0;
    o.noise_force = 0.3;
    o.noise_torque = 0.03;
    return o;
  }
  /// Runs samples [k0, k1) at kPeriod, the push on `frame` during [push_t0, push_t1).
  void Run(EstimationCycle* cycle, int k0, int k1, FrameIndex frame = kNone,
           const Vec6& push = Vec6::Zero(), double push_t0 = 0.0, double push_t1 = 0.0,
           double* worst_tau_e_error = nullptr) {
    for (int k = k0; k < k1; ++k) {
      const double t = k * kPeriod;
      const bool pushing = frame != kNone && t >= push_t0 && t < push_t1;
      world_.Sample(t, pushing ? frame : kNone, push, cycle);
      ASSERT_EQ(cycle->Run(t, true), Status::kOk);
      if (worst_tau_e_error != nullptr) {
        const double e =
            (cycle->output().external_joint_torques - world_.tau_e()).cwiseAbs().maxCoeff();
        *worst_tau_e_error = std::max(*worst_tau_e_error, e);
      }
    }
  }
  /// Max over force axes and over torque axes of |tracked - true| for sensor s at t.
  [[nodiscard]] std::pair<double, double> Error(const EstimationCycle& cycle, int s,
                                                double t) const {
    const Vec6 e = cycle.offset_tracker()->sensors()[s].offset - world_.Offset(s, t);
    return {e.head<3>().cwiseAbs().maxCoeff(), e.tail<3>().cwiseAbs().maxCoeff()};
  }
};

TEST_F(OffsetTrackingTest, ConvergesToAKnownOffsetAndDrift) {
  EstimationCycle cycle(model_, OptionsWithFrames(kFiveContacts));
  cycle.EnableOffsetTracking(Tracking(), /*trusted=*/false);
  const int n = 20000;  // 20 s = 10 time constants
  Run(&cycle, 0, n);
  const double t = (n - 1) * kPeriod;
  for (int s = 0; s < 4; ++s) {
    SCOPED_TRACE(model_.sensors()[s].name);
    const SensorOffset& so = cycle.offset_tracker()->sensors()[s];
    EXPECT_EQ(so.status, OffsetStatus::kTracking);
    const auto [ef, et] = Error(cycle, s, t);
    EXPECT_LT(ef, 0.1);   // goal: 1 N
    EXPECT_LT(et, 0.01);  // goal: 0.1 N m
    // The drift: 1 N/min on each force axis, 0.1 N m/min on each torque axis.
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(std::abs(so.drift[a]), 1.0 / 60.0, 0.3 / 60.0) << "axis " << a;
    }
    // The estimator subtracts the tracked offsets.
    EXPECT_EQ(cycle.estimator().options().ft[s].offset, so.offset);
  }
  // No false contact: with the sensor noise off (it is white, 0.3 N, and reaches tau_e on
  // every sample whatever the offsets), what is left of tau_e is the offset error's.
  world_.noise_force_ = world_.noise_torque_ = 0.0;
  Run(&cycle, n, n + 10);
  EXPECT_LT(cycle.output().external_joint_torques.cwiseAbs().maxCoeff(), 0.02);
}

TEST_F(OffsetTrackingTest, WithoutTrackingTheDriftShowsUpAsFalseTauE) {
  // The reference: offsets calibrated exactly at t = 0, then the drift runs for 20 s.
  EstimatorOptions options = OptionsWithFrames(kFiveContacts);
  options.ft.assign(4, FtPreprocessing{});
  for (int s = 0; s < 4; ++s) {
    options.ft[s].offset = world_.Offset(s, 0.0);
  }
  EstimationCycle cycle(model_, options);
  Run(&cycle, 19000, 20000);
  EXPECT_GT(cycle.output().external_joint_torques.cwiseAbs().maxCoeff(), 0.1);
}

TEST_F(OffsetTrackingTest, AStepPushDoesNotMoveTheOffsets) {
  EstimationCycle cycle(model_, OptionsWithFrames(kFiveContacts));
  cycle.EnableOffsetTracking(Tracking(), false);
  Run(&cycle, 0, 15000);
  std::vector<Vec6> before;
  for (const SensorOffset& s : cycle.offset_tracker()->sensors()) {
    before.push_back(s.offset);
  }
  const std::vector<Vec6> drift_before = [&] {
    std::vector<Vec6> d;
    for (const SensorOffset& s : cycle.offset_tracker()->sensors()) {
      d.push_back(s.drift);
    }
    return d;
  }();
  // A 2 s step push of 8 N (and 0.2 N m) on the left hand, then 2 s free again.
  Vec6 push;
  push << 5.0, -4.0, 4.5, 0.2, 0.0, -0.1;
  // tau_e against truth during the push (goal: 0.1 N m), the white noise off for the
  // comparison (as above); the tracker sees the push alone.
  double worst = 0.0;
  world_.noise_force_ = world_.noise_torque_ = 0.0;
  Run(&cycle, 15000, 17000, model_.FrameIndexOf("l_hand"), push, 15.0, 17.0, &worst);
  EXPECT_LT(worst, 0.05);
  world_.noise_force_ = 0.3;
  world_.noise_torque_ = 0.03;
  const SensorIndex l_arm = *model_.FindSensor("l_arm_ft");
  EXPECT_TRUE(cycle.offset_tracker()->sensors()[l_arm].contact);
  Run(&cycle, 17000, 19000);
  EXPECT_FALSE(cycle.offset_tracker()->sensors()[l_arm].contact);
  for (int s = 0; s < 4; ++s) {
    SCOPED_TRACE(model_.sensors()[s].name);
    // Moved by no more than the drift (4 s of it) and the noise: less than 0.2 N.
    const Vec6 expected = before[s] + 4.0 * drift_before[s];
    const Vec6 moved = cycle.offset_tracker()->sensors()[s].offset - expected;
    EXPECT_LT(moved.head<3>().cwiseAbs().maxCoeff(), 0.2);
    EXPECT_LT(moved.tail<3>().cwiseAbs().maxCoeff(), 0.02);
  }
}

TEST_F(OffsetTrackingTest, ARampedPushSoonAfterAStartIsNotLearnt) {
  // An untrusted start, then 0.4 s later an 8 N push ramped up over 0.1 s on the left hand, held
  // 1 s. Its rising edge stays below the contact test for a few samples; early on the line
  // fit's gains are large (0.01 for the offset, 0.04 /s per N for the drift at 400 samples), so
  // a tracker that learnt those samples would carry a false drift through the push. Queued
  // for discard_before_contact (0.1 s) and dropped at the rejection, they are never learnt.
  // White noise off: what is left is the edge's effect alone (the offsets are exact otherwise).
  world_.noise_force_ = world_.noise_torque_ = 0.0;
  Vec6 push;
  push << 0.0, 0.0, -8.0, 0.0, 0.0, 0.0;
  const FrameIndex hand = model_.FrameIndexOf("l_hand");
  const int l_arm = static_cast<int>(*model_.FindSensor("l_arm_ft"));
  auto run = [&](double discard) {
    EstimationCycle cycle(model_, OptionsWithFrames(kFiveContacts));
    OffsetTrackingOptions options = Tracking();
    options.discard_before_contact = discard;
    cycle.EnableOffsetTracking(options, /*trusted=*/false);
    double worst = 0.0;
    for (int k = 0; k < 1600; ++k) {
      const double t = k * kPeriod;
      const double scale = t < 0.4 ? 0.0 : std::min(1.0, (t - 0.4) / 0.1);
      world_.Sample(t, scale > 0.0 ? hand : kNone, scale * push, &cycle);
      EXPECT_EQ(cycle.Run(t, true), Status::kOk);
      if (t >= 0.01) {  // the first samples set the offsets (an untrusted start)
        worst = std::max(worst, Error(cycle, l_arm, t).first);
      }
    }
    EXPECT_TRUE(cycle.offset_tracker()->sensors()[l_arm].contact) << "the push is seen";
    return worst;
  };
  const double discarded = run(0.1);
  const double learnt = run(0.0);
  EXPECT_LT(discarded, 0.01) << "the edge is dropped";
  EXPECT_GT(learnt, 0.1) << "learning the edge moves the offset (the reason for the queue)";
}

TEST_F(OffsetTrackingTest, ASupportedSensorIsReportedUnobservableAndKeepsItsOffset) {
  EstimatorOptions options = OptionsWithFrames(kFiveContacts);
  options.ft.assign(4, FtPreprocessing{});
  options.ft[2].offset = Vec6::Constant(3.0);
  EstimationCycle cycle(model_, options);
  OffsetTrackingOptions tracking = Tracking();
  tracking.supports = {"l_sole", "r_sole"};
  cycle.EnableOffsetTracking(tracking, false);
  Run(&cycle, 0, 2000);
  for (int s = 0; s < 4; ++s) {
    const std::string& name = model_.sensors()[s].name;
    const bool leg = name == "l_leg_ft" || name == "r_leg_ft";
    EXPECT_EQ(cycle.offset_tracker()->sensors()[s].status,
              leg ? OffsetStatus::kUnobservable : OffsetStatus::kTracking)
        << name;
    if (leg) {
      EXPECT_EQ(cycle.offset_tracker()->sensors()[s].offset, options.ft[s].offset) << name;
    }
  }
}

TEST_F(OffsetTrackingTest, ASustainedLoadMakesASensorUnobservableNotAGuess) {
  // Converged, then the left sole carries 150 N for 8 s (standing on it): after
  // unobservable_after (5 s) the sensor says so; its offset never absorbs the load.
  EstimationCycle cycle(model_, OptionsWithFrames(kFiveContacts));
  cycle.EnableOffsetTracking(Tracking(), false);
  Run(&cycle, 0, 10000);
  const SensorIndex l_leg = *model_.FindSensor("l_leg_ft");
  const Vec6 before = cycle.offset_tracker()->sensors()[l_leg].offset;
  const Vec6 drift = cycle.offset_tracker()->sensors()[l_leg].drift;
  Vec6 load = Vec6::Zero();
  load[2] = 150.0;
  Run(&cycle, 10000, 14000, model_.FrameIndexOf("l_sole"), load, 10.0, 18.0);
  EXPECT_EQ(cycle.offset_tracker()->sensors()[l_leg].status, OffsetStatus::kTracking);
  Run(&cycle, 14000, 18000, model_.FrameIndexOf("l_sole"), load, 10.0, 18.0);
  EXPECT_EQ(cycle.offset_tracker()->sensors()[l_leg].status, OffsetStatus::kUnobservable);
  const Vec6 moved = cycle.offset_tracker()->sensors()[l_leg].offset - (before + 8.0 * drift);
  EXPECT_LT(moved.head<3>().cwiseAbs().maxCoeff(), 0.2);
  // Free again: tracking resumes after hold_after_contact.
  Run(&cycle, 18000, 19000);
  EXPECT_EQ(cycle.offset_tracker()->sensors()[l_leg].status, OffsetStatus::kTracking);
}

TEST_F(OffsetTrackingTest, FreezeHoldsAndResetStartsOver) {
  EstimationCycle cycle(model_, OptionsWithFrames(kFiveContacts));
  cycle.EnableOffsetTracking(Tracking(), false);
  Run(&cycle, 0, 1000);
  cycle.offset_tracker()->Freeze(true);
  const Vec6 held = cycle.offset_tracker()->sensors()[0].offset;
  Run(&cycle, 1000, 1500);
  EXPECT_EQ(cycle.offset_tracker()->sensors()[0].status, OffsetStatus::kFrozen);
  EXPECT_EQ(cycle.offset_tracker()->sensors()[0].offset, held);
  const std::vector<Vec6> zeros(4, Vec6::Zero());
  cycle.offset_tracker()->Reset(zeros, false);
  EXPECT_FALSE(cycle.offset_tracker()->frozen());
  EXPECT_EQ(cycle.offset_tracker()->sensors()[0].status, OffsetStatus::kTracking);
  EXPECT_EQ(cycle.offset_tracker()->sensors()[0].offset, Vec6::Zero());
  const std::vector<Vec6> bad(4, Vec6::Constant(std::nan("")));
  EXPECT_THROW(cycle.offset_tracker()->Reset(bad, false), EstimatorError);
  EXPECT_THROW(cycle.offset_tracker()->Reset(std::vector<Vec6>(3), false), EstimatorError);
}

TEST_F(OffsetTrackingTest, BadOptionsAreSetupErrorsNamingTheOption) {
  auto error = [&](const OffsetTrackingOptions& o) -> std::string {
    try {
      OffsetTracker tracker(model_, o, kPeriod, {}, false);
    } catch (const EstimatorError& e) {
      return e.what();
    }
    return "";
  };
  OffsetTrackingOptions o = Tracking();
  EXPECT_EQ(error(o), "");
  o.time_constant = -1.0;
  EXPECT_NE(error(o).find("time_constant"), std::string::npos);
  o = Tracking();
  o.noise_force = std::nan("");
  EXPECT_NE(error(o).find("noise_force"), std::string::npos);
  o = Tracking();
  o.supports = {"l_sol"};
  EXPECT_NE(error(o).find("support 'l_sol'"), std::string::npos);
  o = Tracking();
  o.discard_before_contact = -0.1;
  EXPECT_NE(error(o).find("discard_before_contact must be a finite number >= 0"),
            std::string::npos);
  o.discard_before_contact = 20.0;  // 20000 periods
  EXPECT_NE(error(o).find("at most 10000 sample periods"), std::string::npos);
  o.discard_before_contact = 0.0;
  EXPECT_EQ(error(o), "");
}

TEST_F(OffsetTrackingTest, TheCycleWithTrackingNeverAllocates) {
  EstimationCycle cycle(model_, OptionsWithFrames(kFiveContacts));
  cycle.EnableOffsetTracking(Tracking(), false);
  Run(&cycle, 0, 10);
  world_.Sample(0.010, kNone, Vec6::Zero(), &cycle);  // inputs pushed outside the counter
  Status s = Status::kOk;
  const long n = Allocations([&] {
    for (int k = 0; k < 3; ++k) {
      s = cycle.Run(0.010 + k * kPeriod, true);
    }
    cycle.offset_tracker()->Freeze(true);
    (void)cycle.Run(0.014, true);
    cycle.offset_tracker()->Freeze(false);
  });
  EXPECT_EQ(n, 0);
  EXPECT_EQ(s, Status::kOk);
}

}  // namespace
}  // namespace wbe::core::test
