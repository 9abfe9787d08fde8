/// `wbe serve` in-process (service/dds/serve.hpp): malformed inputs are dropped and counted,
/// stale inputs zero the setpoints within the stale limit and the service recovers, commands
/// get replies. The service's clock is a fake the test advances, so staleness is checked
/// without timing; DDS waits only have a generous upper bound. Domains 30..39.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "service/config.hpp"
#include "service/dds/messages.hpp"
#include "service/dds/serve.hpp"
#include "service/dds/types.hpp"
#include "tests/dds/dds_test_util.hpp"
#include "tests/dds/service_fixture.hpp"
#include "wbe/resolver/resolver.hpp"

namespace wbe::service::dds {
namespace {

using testing::kPatience;
using testing::TakeOne;
using testing::WaitFor;

/// The shared in-process fixture, plus a reader of the left arm's tau_e; every joint at 0.1 rad.
class ServeTest : public testing::ServiceFixture {
 protected:
  void Start(int domain) {
    // Deep enough to keep every sample these tests publish.
    StartService(domain, "left_arm", 1000);
    if (HasFatalFailure()) {
      return;
    }
    QosSpec keep_all = OutputQos(config_.dds);
    keep_all.depth = 1000;
    tau_e_ = std::make_unique<Reader<msg::JointState>>(
        *participant_, service_->topics().ExternalTorques("left_arm"), keep_all);
    ASSERT_TRUE(WaitFor([&] { return tau_e_->matched() == 1; }));
    q_.assign(names_.size(), 0.1);
  }

  std::uint64_t Dropped(InputFault fault) const {
    return service_->counters().dropped[static_cast<std::size_t>(fault)];
  }
  std::uint64_t TotalDropped() const {
    std::uint64_t n = 0;
    for (const std::uint64_t d : service_->counters().dropped) {
      n += d;
    }
    return n;
  }

  /// Sends a command and waits for its reply.
  bool Command(msg::Command command, Sample<msg::CommandReply>* reply) {
    if (commands_->Write(command) != DDS_RETCODE_OK) {
      return false;
    }
    dds_sample_info_t info{};
    return SpinUntil([&] { return replies_->Take(reply, &info) == 1; });
  }

  std::unique_ptr<Reader<msg::JointState>> tau_e_;
};

TEST_F(ServeTest, GoodSamplesAreEstimatedAndPublishedWithTheInputStamp) {
  Start(30);
  GoodStep(1);
  GoodStep(2);
  EXPECT_FALSE(service_->counters().inputs_stale);
  EXPECT_EQ(TotalDropped(), 0u);
  // The left arm's tau_e carries the joint state's stamp and the limb's joints in order.
  Sample<msg::JointState> tau;
  ASSERT_TRUE(TakeOne(*tau_e_, &tau));
  const StampParts first = ToStamp(0.001);
  EXPECT_EQ(tau->header.stamp.sec, first.sec);
  EXPECT_EQ(tau->header.stamp.nanosec, first.nanosec);
  const LimbConfig& arm = config_.limbs[0];
  ASSERT_EQ(arm.name, "left_arm");
  ASSERT_EQ(tau->name._length, arm.joints.size());
  ASSERT_EQ(tau->effort._length, arm.joints.size());
  for (std::size_t i = 0; i < arm.joints.size(); ++i) {
    EXPECT_STREQ(tau->name._buffer[i], arm.joints[i].c_str());
    EXPECT_TRUE(std::isfinite(tau->effort._buffer[i]));
  }
}

TEST_F(ServeTest, EachMalformedInputKindIsDroppedAndCounted) {
  Start(31);
  GoodStep(1);
  int k = 2;
  auto expect_dropped = [&](InputFault fault, const char* what) {
    const std::uint64_t before = Dropped(fault);
    ASSERT_TRUE(SpinUntil([&] { return Dropped(fault) == before + 1; })) << what;
    // Still up: the next good sample is estimated.
    GoodStep(k++);
  };

  // Wrong joint count: one joint missing.
  PublishJoints(ToStamp(0.001 * k++), names_.size() - 1, names_.size() - 1);
  expect_dropped(InputFault::kWrongCount, "wrong count");

  // Wrong joint name.
  std::string saved = names_[3];
  names_[3] = "l_elbw";
  name_ptrs_[3] = names_[3].data();
  PublishJoints(ToStamp(0.001 * k++), names_.size(), names_.size());
  names_[3] = saved;  // written: the message was serialised by Write
  name_ptrs_[3] = names_[3].data();
  expect_dropped(InputFault::kWrongNames, "unknown name");

  // A name listed twice (count right, one joint missing).
  char* duplicate = name_ptrs_[5];
  name_ptrs_[5] = name_ptrs_[4];
  PublishJoints(ToStamp(0.001 * k++), names_.size(), names_.size());
  name_ptrs_[5] = duplicate;
  expect_dropped(InputFault::kWrongNames, "duplicate name");

  // NaN position.
  q_[7] = std::numeric_limits<double>::quiet_NaN();
  PublishJoints(ToStamp(0.001 * k++), names_.size(), names_.size());
  q_[7] = 0.1;
  expect_dropped(InputFault::kNonFinite, "NaN position");

  // Velocity vector of the wrong length.
  PublishJoints(ToStamp(0.001 * k++), names_.size(), names_.size() - 2);
  expect_dropped(InputFault::kWrongLength, "short velocity");

  // Time going backwards (before the last good sample).
  PublishJoints(ToStamp(0.001 * (k - 3)), names_.size(), names_.size());
  expect_dropped(InputFault::kTimeBackwards, "time backwards");

  // An F/T sample with another sensor's frame, and one with a NaN.
  {
    std::string frame = "not_a_sensor_frame";
    msg::WrenchStamped m{};
    const StampParts stamp = ToStamp(0.001 * k + 0.0005);
    m.header = {{stamp.sec, stamp.nanosec}, frame.data()};
    ASSERT_EQ(ft_[0].Write(m), DDS_RETCODE_OK);
    expect_dropped(InputFault::kUnknownFrame, "F/T frame");
  }
  {
    std::string frame;
    msg::Imu m{};
    const StampParts stamp = ToStamp(0.001 * k + 0.0005);
    m.header = {{stamp.sec, stamp.nanosec}, frame.data()};
    m.angular_velocity.y = std::numeric_limits<double>::infinity();
    ASSERT_EQ(imu_->Write(m), DDS_RETCODE_OK);
    expect_dropped(InputFault::kNonFinite, "IMU infinity");
  }
  EXPECT_EQ(Dropped(InputFault::kWrongNames), 2u);
  EXPECT_EQ(Dropped(InputFault::kNonFinite), 2u);
  EXPECT_EQ(TotalDropped(), 8u);

  // The status reports the counters.
  now_ += std::chrono::seconds(1);
  service_->Spin(std::chrono::milliseconds(0));
  Sample<msg::EstimatorStatus> status;
  dds_sample_info_t info{};
  bool found = false;
  ASSERT_TRUE(WaitFor([&] {
    while (status_->Take(&status, &info) == 1) {
      found = status->dropped_wrong_count == 1;
    }
    return found;
  }));
  EXPECT_EQ(status->dropped_wrong_names, 2u);
  EXPECT_EQ(status->dropped_non_finite, 2u);
  EXPECT_EQ(status->dropped_wrong_length, 1u);
  EXPECT_EQ(status->dropped_time_backwards, 1u);
  EXPECT_EQ(status->dropped_unknown_frame, 1u);
  ASSERT_GE(status->inputs._length, 2u);
  EXPECT_STREQ(status->inputs._buffer[0].name, "joint_states");
  EXPECT_EQ(status->inputs._buffer[0].dropped, 6u);
  // The log says what was dropped, rate-limited (one line per kind here).
  std::rewind(log_);
  std::string log;
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, log_) != nullptr) {
    log += buffer;
  }
  EXPECT_NE(log.find("wrong joint count"), std::string::npos) << log;
  EXPECT_NE(log.find("unexpected frame_id"), std::string::npos) << log;
}

TEST_F(ServeTest, StaleInputsZeroTheSetpointsAndTheServiceRecovers) {
  Start(32);
  GoodStep(1);
  const double period = config_.estimator.sample_period;
  const auto periods = [&](double n) {
    return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(n * period));
  };
  // Not stale at 2 periods minus a bit...
  const Time arrival = now_;
  now_ = arrival + periods(config_.dds.stale_periods) - std::chrono::microseconds(1);
  service_->Spin(std::chrono::milliseconds(0));
  EXPECT_FALSE(service_->counters().inputs_stale);
  EXPECT_EQ(service_->counters().stale_events, 0u);
  // ...stale just past it: estimates invalid; the setpoints zero once the hold and the ramp
  // are over (core::SetpointGuard; every limb is off here, so they were zero all along).
  const std::uint64_t zero_before = service_->counters().zero_setpoints_published;
  now_ = arrival + periods(config_.dds.stale_periods) + std::chrono::microseconds(1);
  service_->Spin(std::chrono::milliseconds(0));
  EXPECT_TRUE(service_->counters().inputs_stale);
  EXPECT_FALSE(service_->counters().estimates_valid);
  EXPECT_EQ(service_->counters().stale_events, 1u);
  now_ = arrival + periods(1.0 + config_.controller.late_samples.grace_periods) +
         std::chrono::duration_cast<std::chrono::steady_clock::duration>(
             std::chrono::duration<double>(config_.controller.late_samples.ramp_time)) +
         std::chrono::microseconds(1);
  service_->Spin(std::chrono::milliseconds(0));
  EXPECT_EQ(service_->counters().stale_events, 1u);
  EXPECT_EQ(service_->counters().zero_setpoints_published, zero_before + 1);
  for (std::size_t l = 0; l < config_.limbs.size(); ++l) {
    for (const double u : service_->setpoints(l)) {
      EXPECT_EQ(u, 0.0) << config_.limbs[l].name;
    }
  }
  // The zeros are on the wire (the last left-arm setpoints message).
  Sample<msg::Float64MultiArray> u;
  dds_sample_info_t info{};
  int taken = 0;
  ASSERT_TRUE(WaitFor([&] {
    while (setpoints_->Take(&u, &info) == 1) {
      ++taken;
    }
    return taken >= 2;  // one answering step 1, one on going stale
  }));
  ASSERT_EQ(u->data._length, config_.limbs[0].joints.size());
  for (std::uint32_t i = 0; i < u->data._length; ++i) {
    EXPECT_EQ(u->data._buffer[i], 0.0);
  }
  // Status says stale.
  now_ += std::chrono::seconds(1);
  service_->Spin(std::chrono::milliseconds(0));
  Sample<msg::EstimatorStatus> status;
  bool stale_reported = false;
  ASSERT_TRUE(WaitFor([&] {
    while (status_->Take(&status, &info) == 1) {
      stale_reported = status->inputs_stale && !status->estimates_valid &&
                       status->stale_events == 1;
    }
    return stale_reported;
  }));
  EXPECT_STREQ(status->inputs._buffer[0].health, "stale");
  // Recovery: the next sample is estimated and the inputs are fresh again.
  GoodStep(2);
  EXPECT_FALSE(service_->counters().inputs_stale);
  EXPECT_TRUE(service_->counters().estimates_valid);
  EXPECT_EQ(service_->counters().stale_events, 1u);
}

TEST_F(ServeTest, StaleFtSensorMarksTheEstimatesInvalid) {
  Start(33);
  GoodStep(1);
  EXPECT_TRUE(service_->counters().estimates_valid);
  // Joint states keep coming, the F/T and IMU do not: older than stale_after.
  const int k = 1 + static_cast<int>(std::ceil(config_.estimator.stale_after / 0.001)) + 1;
  const std::uint64_t before = service_->counters().estimates;
  PublishJoints(ToStamp(0.001 * k), names_.size(), names_.size());
  ASSERT_TRUE(SpinUntil([&] { return service_->counters().estimates == before + 1; }));
  EXPECT_FALSE(service_->counters().estimates_valid);
  EXPECT_FALSE(service_->counters().inputs_stale);
  GoodStep(k + 1);
  EXPECT_TRUE(service_->counters().estimates_valid);
}

/// No IMU yet: gravity's direction is unknown, so every estimate of the sample is withheld
/// (zeros) rather than computed for a robot in free fall; the next sample with the IMU is not.
TEST_F(ServeTest, WithoutTheImuEveryEstimateIsWithheld) {
  Start(35);
  const StampParts stamp = ToStamp(0.001);
  PublishFt(stamp);  // and no IMU
  PublishJoints(stamp, names_.size(), names_.size());
  ASSERT_TRUE(SpinUntil([&] { return service_->counters().estimates == 1; }));
  EXPECT_FALSE(service_->counters().estimates_valid);
  Sample<msg::JointState> tau;
  ASSERT_TRUE(TakeOne(*tau_e_, &tau));
  ASSERT_GT(tau->effort._length, 0u);
  for (std::uint32_t i = 0; i < tau->effort._length; ++i) {
    EXPECT_EQ(tau->effort._buffer[i], 0.0) << tau->name._buffer[i];
  }
  GoodStep(2);
  EXPECT_TRUE(service_->counters().estimates_valid);
  ASSERT_TRUE(TakeOne(*tau_e_, &tau));
  double norm = 0.0;
  for (std::uint32_t i = 0; i < tau->effort._length; ++i) {
    norm += std::abs(tau->effort._buffer[i]);
  }
  // 1 N along z on the arm's sensor against the arm's weight: not in balance.
  EXPECT_GT(norm, 1e-3);
}

TEST_F(ServeTest, CommandsGetReplies) {
  Start(34);
  GoodStep(1);
  Sample<msg::CommandReply> reply;
  std::string get_config = "get_config", set_mode = "set_mode", left_arm = "left_arm",
              off = "off", torque = "torque", empty, bogus = "levitate",
              set_contacts = "set_contacts", calibrate = "calibrate_offsets", nowhere = "nowhere";

  msg::Command c{};
  c.request_id = 1;
  c.command = get_config.data();
  c.limb = empty.data();
  c.mode = empty.data();
  ASSERT_TRUE(Command(c, &reply));
  EXPECT_EQ(reply->request_id, 1u);
  EXPECT_TRUE(reply->success) << reply->reason;
  EXPECT_NE(std::string(reply->result).find("left_arm"), std::string::npos) << reply->result;
  EXPECT_NE(std::string(reply->result).find("topic_prefix: rt/wbe/"), std::string::npos);

  c.request_id = 2;
  c.command = set_mode.data();
  c.limb = left_arm.data();
  c.mode = off.data();
  ASSERT_TRUE(Command(c, &reply));
  EXPECT_EQ(reply->request_id, 2u);
  EXPECT_TRUE(reply->success) << reply->reason;

  c.request_id = 3;
  c.mode = torque.data();
  ASSERT_TRUE(Command(c, &reply));
  EXPECT_EQ(reply->request_id, 3u);
  EXPECT_FALSE(reply->success);
  EXPECT_NE(std::string(reply->reason).find("'torque'"), std::string::npos) << reply->reason;
  EXPECT_NE(std::string(reply->reason).find("'off'"), std::string::npos) << reply->reason;

  c.request_id = 4;
  c.limb = nowhere.data();
  c.mode = off.data();
  ASSERT_TRUE(Command(c, &reply));
  EXPECT_FALSE(reply->success);
  EXPECT_NE(std::string(reply->reason).find("unknown limb 'nowhere'"), std::string::npos);

  c.request_id = 5;
  c.command = bogus.data();
  ASSERT_TRUE(Command(c, &reply));
  EXPECT_EQ(reply->request_id, 5u);
  EXPECT_FALSE(reply->success);
  EXPECT_NE(std::string(reply->reason).find("unknown command 'levitate'"), std::string::npos);
  EXPECT_STREQ(reply->command, "levitate");

  // set_contacts: an unknown frame is refused (the estimator says why), a good set is taken.
  std::vector<std::string> bad{"root_link", "l_hand", "r_hand", "l_sole", "no_such_frame"};
  std::vector<char*> bad_ptrs;
  for (auto& s : bad) {
    bad_ptrs.push_back(s.data());
  }
  c.request_id = 6;
  c.command = set_contacts.data();
  c.frames = {5, 5, bad_ptrs.data(), false};
  ASSERT_TRUE(Command(c, &reply));
  EXPECT_FALSE(reply->success);
  EXPECT_NE(std::string(reply->reason).find("no_such_frame"), std::string::npos) << reply->reason;
  std::vector<std::string> good{"root_link", "l_hand", "r_hand", "l_foot_ft_sensor", "r_sole"};
  // l_foot_ft_sensor may not exist in every model version; fall back to l_sole when absent.
  if (!testing::TheDefaultRobot().model.FindFrame(good[3])) {
    good[3] = "l_sole";
  }
  std::vector<char*> good_ptrs;
  for (auto& s : good) {
    good_ptrs.push_back(s.data());
  }
  c.request_id = 7;
  c.frames = {5, 5, good_ptrs.data(), false};
  ASSERT_TRUE(Command(c, &reply));
  EXPECT_TRUE(reply->success) << reply->reason;
  c.frames = {0, 0, nullptr, false};

  // calibrate_offsets: the reply comes once the requested samples are in.
  c.request_id = 8;
  c.command = calibrate.data();
  c.samples = 3;
  ASSERT_EQ(commands_->Write(c), DDS_RETCODE_OK);
  dds_sample_info_t info{};
  int steps = 0;
  bool replied = false;
  while (!replied && steps < 10) {
    GoodStep(2 + steps++);
    replied = WaitFor([&] { return replies_->matched() == 1; }) &&
              replies_->Take(&reply, &info) == 1;
  }
  ASSERT_TRUE(replied);
  // Three samples after the command was taken: the command may come in before or after the
  // first step's joint state.
  EXPECT_GE(steps, 3);
  EXPECT_LE(steps, 4);
  EXPECT_EQ(reply->request_id, 8u);
  EXPECT_TRUE(reply->success) << reply->reason;
  EXPECT_NE(std::string(reply->result).find("l_arm_ft"), std::string::npos) << reply->result;
}

}  // namespace
}  // namespace wbe::service::dds
