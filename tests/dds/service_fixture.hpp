#pragma once
/// The in-process service fixture of the DDS tests (serve_test.cpp, control_modes_test.cpp): a
/// fake robot bridge plus a `wbe serve` Service on one domain, with a fake clock the test
/// advances, so staleness is checked without timing. DDS waits only have kPatience as bound.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "service/config.hpp"
#include "service/dds/messages.hpp"
#include "service/dds/serve.hpp"
#include "service/dds/types.hpp"
#include "tests/dds/dds_test_util.hpp"

namespace wbe::service::dds::testing {

/// The embedded default configuration and its model, loaded once per test binary.
struct DefaultRobot {
  Config config;
  core::Model model;
  DefaultRobot()
      : config(LoadConfigFromString(EmbeddedDefaultConfigText(), "<embedded>",
                                    std::string(WBE_SOURCE_DIR) + "/config")),
        model(core::Model::FromUrdfFile(ResolveModelPath(config), MakeModelOptions(config))) {
    ValidateAgainstModel(config, model);
  }
};
inline const DefaultRobot& TheDefaultRobot() {
  static const DefaultRobot robot;
  return robot;
}

class ServiceFixture : public ::testing::Test {
 protected:
  using Time = std::chrono::steady_clock::time_point;

  /// Starts the service on `domain` and the bridge's endpoints: input writers, the command
  /// writer, the reply and status readers, and a reader of `setpoints_limb`'s setpoints of
  /// history `setpoints_depth`; waits until all of them match. names_ is the model's joints,
  /// q_ and dq_ zero.
  void StartService(int domain, const std::string& setpoints_limb, int setpoints_depth) {
    const DefaultRobot& robot = TheDefaultRobot();
    config_ = robot.config;
    config_.dds.domain_id = domain;
    if (configure_) {
      configure_(&config_);
    }
    log_ = std::tmpfile();
    ASSERT_NE(log_, nullptr);
    service_ = std::make_unique<Service>(config_, robot.model, log_, [this] { return now_; });
    participant_ = std::make_unique<Participant>(domain);
    const Topics& topics = service_->topics();
    QosSpec qos;
    qos.depth = 16;
    joints_ = std::make_unique<Writer<msg::JointState>>(*participant_, topics.joint_states, qos);
    imu_ = std::make_unique<Writer<msg::Imu>>(*participant_, topics.imu, qos);
    for (const std::string& t : topics.ft) {
      ft_.emplace_back(*participant_, t, qos);
    }
    commands_ = std::make_unique<Writer<msg::Command>>(*participant_, topics.command, CommandQos());
    replies_ = std::make_unique<Reader<msg::CommandReply>>(*participant_, topics.command_reply,
                                                           CommandQos());
    status_ =
        std::make_unique<Reader<msg::EstimatorStatus>>(*participant_, topics.status, StatusQos());
    QosSpec setpoint_qos = OutputQos(config_.dds);
    setpoint_qos.depth = setpoints_depth;
    setpoints_ = std::make_unique<Reader<msg::Float64MultiArray>>(
        *participant_, topics.Setpoints(setpoints_limb), setpoint_qos);
    ASSERT_TRUE(WaitFor([&] {
      bool ok = joints_->matched() == 1 && imu_->matched() == 1 && commands_->matched() == 1 &&
                replies_->matched() == 1 && status_->matched() == 1 &&
                setpoints_->matched() == 1;
      for (const auto& w : ft_) {
        ok = ok && w.matched() == 1;
      }
      return ok;
    }));
    for (const core::Joint& j : robot.model.joints()) {
      names_.push_back(j.name);
    }
    name_ptrs_.clear();
    for (std::string& n : names_) {
      name_ptrs_.push_back(n.data());
    }
    q_.assign(names_.size(), 0.0);
    dq_.assign(names_.size(), 0.0);
  }

  /// Stops the service; on a failure, prints what it logged.
  void TearDown() override {
    service_.reset();
    if (log_ != nullptr && HasFailure()) {
      std::rewind(log_);
      char line[512];
      while (std::fgets(line, sizeof line, log_) != nullptr) {
        std::fputs(line, stderr);
      }
    }
    if (log_ != nullptr) {
      std::fclose(log_);
    }
  }

  /// Spins the service until `ready` or the patience runs out.
  template <class F>
  bool SpinUntil(F ready) {
    const auto end = std::chrono::steady_clock::now() + kPatience;
    while (!ready()) {
      if (std::chrono::steady_clock::now() > end) {
        return false;
      }
      service_->Spin(std::chrono::milliseconds(1));
    }
    return true;
  }

  /// Publishes the IMU (at rest, upright) and every F/T sensor (the same small reading) at step
  /// k (t = k ms).
  void PublishSensors(int k) {
    const StampParts stamp = ToStamp(0.001 * k);
    msg::Imu imu{};
    std::string frame;
    imu.header = {{stamp.sec, stamp.nanosec}, frame.data()};
    imu.linear_acceleration = {0.0, 0.0, 9.81};
    imu.orientation.w = 1.0;
    ASSERT_EQ(imu_->Write(imu), DDS_RETCODE_OK);
    PublishFt(stamp);
  }

  /// Publishes every F/T sensor (the same small reading) at `stamp`.
  void PublishFt(StampParts stamp) {
    std::string frame;
    for (auto& w : ft_) {
      msg::WrenchStamped m{};
      m.header = {{stamp.sec, stamp.nanosec}, frame.data()};
      m.wrench = {{0.0, 0.0, 1.0}, {0.0, 0.0, 0.0}};
      ASSERT_EQ(w.Write(m), DDS_RETCODE_OK);
    }
  }

  /// Publishes a joint state at `stamp` from the first `count` of names_/q_ and the first
  /// `velocity_count` of dq_ (as edited by a test).
  void PublishJoints(StampParts stamp, std::size_t count, std::size_t velocity_count) {
    msg::JointState m{};
    std::string frame;
    m.header = {{stamp.sec, stamp.nanosec}, frame.data()};
    m.name = {static_cast<std::uint32_t>(count), static_cast<std::uint32_t>(count),
              name_ptrs_.data(), false};
    m.position = {static_cast<std::uint32_t>(count), static_cast<std::uint32_t>(count), q_.data(),
                  false};
    m.velocity = {static_cast<std::uint32_t>(velocity_count),
                  static_cast<std::uint32_t>(velocity_count), dq_.data(), false};
    ASSERT_EQ(joints_->Write(m), DDS_RETCODE_OK);
  }

  /// Step k's inputs, sensors first, then the full joint state; without spinning the service.
  void PublishStep(int k) {
    PublishSensors(k);
    PublishJoints(ToStamp(0.001 * k), names_.size(), names_.size());
  }

  /// One good step k; spins until the service has estimated it.
  void GoodStep(int k) {
    const std::uint64_t before = service_->counters().estimates;
    PublishStep(k);
    ASSERT_TRUE(SpinUntil([&] { return service_->counters().estimates == before + 1; }))
        << "step " << k << " was not estimated";
  }

  Config config_;
  std::function<void(Config*)> configure_;  ///< when set: edits the configuration at start
  std::FILE* log_ = nullptr;
  Time now_ = Time() + std::chrono::hours(1);
  std::unique_ptr<Service> service_;
  std::unique_ptr<Participant> participant_;
  std::unique_ptr<Writer<msg::JointState>> joints_;
  std::unique_ptr<Writer<msg::Imu>> imu_;
  std::vector<Writer<msg::WrenchStamped>> ft_;
  std::unique_ptr<Writer<msg::Command>> commands_;
  std::unique_ptr<Reader<msg::CommandReply>> replies_;
  std::unique_ptr<Reader<msg::EstimatorStatus>> status_;
  std::unique_ptr<Reader<msg::Float64MultiArray>> setpoints_;
  std::vector<std::string> names_;
  std::vector<char*> name_ptrs_;
  std::vector<double> q_, dq_;
};

}  // namespace wbe::service::dds::testing
