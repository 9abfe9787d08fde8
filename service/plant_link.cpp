#include "service/plant_link.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "wbe/sim/simulation.hpp"

namespace wbe::service::dds {

namespace {

using SteadyClock = std::chrono::steady_clock;

QosSpec PlantOutputQos(const DdsConfig& dds) {
  QosSpec q;  // reliable, keep-last: matches reliable and best-effort readers
  q.depth = std::max(dds.history_depth, 16);
  return q;
}

std::vector<std::string> JointNames(const core::Model& model) {
  std::vector<std::string> names;
  for (const core::Joint& j : model.joints()) {
    names.push_back(j.name);
  }
  return names;
}

}  // namespace

PlantLink::PlantLink(const Config& config, const core::Model& model,
                     const std::string& imu_frame, bool imu_is_base)
    : model_(model),
      imu_is_base_(imu_is_base),
      topics_(config.dds, model),
      participant_(config.dds.domain_id, config.dds.security_dir),
      joint_writer_(participant_, topics_.joint_states, PlantOutputQos(config.dds)),
      imu_writer_(participant_, topics_.imu, PlantOutputQos(config.dds)),
      accel_writer_(participant_, topics_.joint_accelerations, PlantOutputQos(config.dds)),
      imu_accel_writer_(participant_, topics_.imu_acceleration, PlantOutputQos(config.dds)),
      joints_(std::make_unique<JointStateBuilder>(JointNames(model), true, true, false)),
      accelerations_(std::make_unique<DynamicJointStateBuilder>(
          JointNames(model), std::vector<std::string>{"acceleration"})),
      imu_frame_id_(imu_frame),
      done_reader_(participant_, topics_.setpoints_done, OutputQos(config.dds)),
      u_joint_(core::VecX::Zero(model.nq())) {
  fed_inputs_ = {"joint_states", "imu", "joint_accelerations"};
  if (imu_is_base_) {
    fed_inputs_.push_back("imu_acceleration");  // the plant simulates the base's only
  }
  const auto& used = config.robot.sensors;
  for (std::size_t s = 0; s < model.sensors().size(); ++s) {
    const std::string& name = model.sensors()[s].name;
    ft_writers_.emplace_back(participant_, topics_.ft[s], PlantOutputQos(config.dds));
    ft_messages_.push_back(std::make_unique<WrenchStampedBuilder>(name));
    // The plant publishes every sensor of its model, as a robot bridge would; the service
    // reads those in robot.sensors (all when not given).
    const bool fed = !used || std::find(used->begin(), used->end(), name) != used->end();
    ft_fed_.push_back(fed);
    if (fed) {
      fed_inputs_.push_back(name);
    }
  }
  imu_.header.frame_id = imu_frame_id_.data();
  imu_accel_.header.frame_id = imu_frame_id_.data();
  imu_.orientation.w = 1.0;
  imu_.orientation_covariance[0] = -1.0;  // ROS: orientation not provided
  for (const LimbConfig& limb : config.limbs) {
    setpoint_readers_.emplace_back(participant_, topics_.Setpoints(limb.name),
                                   OutputQos(config.dds));
    std::vector<int> indices;
    for (const std::string& j : limb.joints) {
      indices.push_back(static_cast<int>(model.JointIndexOf(j)));
    }
    limb_joints_.push_back(indices);
    limb_buffer_.reserve(std::max(limb_buffer_.capacity(), indices.size()));
  }
}

PlantLink::~PlantLink() = default;

void PlantLink::WaitForService(double timeout, int min_readers) {
  // Our view: every writer has its readers, every reader a writer.
  const int wanted = std::max(min_readers, 1);
  auto ours = [&] {
    bool ok = joint_writer_.matched() >= wanted && imu_writer_.matched() >= wanted &&
              done_reader_.matched() > 0;
    for (std::size_t i = 0; i < ft_writers_.size(); ++i) {
      ok = ok && (!ft_fed_[i] || ft_writers_[i].matched() >= wanted);
    }
    for (const auto& r : setpoint_readers_) {
      ok = ok && r.matched() > 0;
    }
    return ok;
  };
  const auto start = SteadyClock::now();
  if (!PollUntil(ours, timeout)) {
    if (wanted > 1 && joint_writer_.matched() > 0) {
      throw std::runtime_error(
          std::to_string(joint_writer_.matched()) + " of the " + std::to_string(wanted) +
          " readers asked for (--min-readers) matched " + topics_.joint_states + " on domain " +
          std::to_string(participant_.domain_id()) + " within " + std::to_string(timeout) +
          " s");
    }
    throw std::runtime_error("no wbe serve on domain " + std::to_string(participant_.domain_id()) +
                             " within " + std::to_string(timeout) + " s (topics " +
                             topics_.joint_states + ", " + topics_.setpoints_done + ")");
  }
  // The service's view, from its status (published at dds.status_rate_hz).
  Reader<msg::EstimatorStatus> status_reader(participant_, topics_.status, StatusQos());
  Sample<msg::EstimatorStatus> status;
  std::vector<std::string> missing = fed_inputs_;
  bool busy = false;
  auto theirs = [&] {
    dds_sample_info_t info{};
    while (status_reader.Take(&status, &info) == 1) {
      missing.clear();
      busy = !status->inputs_stale;
      for (const std::string& name : fed_inputs_) {
        bool matched = false;
        for (std::uint32_t i = 0; i < status->inputs._length; ++i) {
          const msg::InputStatus& in = status->inputs._buffer[i];
          if (in.name != nullptr && name == in.name) {
            matched = in.writers > 0;
          }
        }
        if (!matched) {
          missing.push_back(name);
        }
      }
    }
    return missing.empty() && !busy;
  };
  const double left =
      timeout - std::chrono::duration<double>(SteadyClock::now() - start).count();
  if (!PollUntil(theirs, std::max(left, 0.0))) {
    if (missing.empty() && busy) {
      throw std::runtime_error("wbe serve on domain " +
                               std::to_string(participant_.domain_id()) +
                               " is still receiving joint states (another plant or robot on " +
                               topics_.joint_states + "?) after " + std::to_string(timeout) +
                               " s; a run starts on an idle service");
    }
    std::string names;
    for (const std::string& m : missing) {
      names += (names.empty() ? "" : ", ") + m;
    }
    throw std::runtime_error("wbe serve on domain " + std::to_string(participant_.domain_id()) +
                             " has not matched this plant's writers for " + names + " within " +
                             std::to_string(timeout) + " s (its status on " + topics_.status +
                             ")");
  }
}

void PlantLink::Publish(const sim::SimSample& s, bool publish_ft) {
  const StampParts stamp = ToStamp(s.t);
  imu_.header.stamp = {stamp.sec, stamp.nanosec};
  const core::Vec3& acc = imu_is_base_ ? s.base_proper_acceleration : s.imu_proper_acceleration;
  const core::Vec3& gyro = imu_is_base_ ? s.base_angular_velocity : s.imu_angular_velocity;
  if (imu_is_base_) {
    // The base's angular acceleration (a sensor_msgs/Imu has none), before the IMU sample.
    imu_accel_.header.stamp = imu_.header.stamp;
    const core::Vec3& dw = s.base_angular_acceleration;
    imu_accel_.accel.angular = {dw.x(), dw.y(), dw.z()};
    (void)imu_accel_writer_.Write(imu_accel_);
  }
  imu_.linear_acceleration = {acc.x(), acc.y(), acc.z()};
  imu_.angular_velocity = {gyro.x(), gyro.y(), gyro.z()};
  (void)imu_writer_.Write(imu_);
  for (std::size_t i = 0; i < ft_writers_.size() && publish_ft; ++i) {
    ft_messages_[i]->Set(stamp, s.ft[i]);
    (void)ft_writers_[i].Write(ft_messages_[i]->message());
  }
  // The plant's accelerations (a ROS JointState has none), before the joint state that
  // triggers the service's estimate.
  for (int j = 0; j < model_.nq(); ++j) {
    accelerations_->value(static_cast<std::size_t>(j), 0) = s.ddq[j];
  }
  accelerations_->SetStamp(stamp);
  (void)accel_writer_.Write(accelerations_->message());
  for (int j = 0; j < model_.nq(); ++j) {
    joints_->position()[j] = s.q[j];
    joints_->velocity()[j] = s.dq[j];
  }
  joints_->SetStamp(stamp);
  if (joint_writer_.Write(joints_->message()) < 0) {
    throw std::runtime_error("cannot publish on " + topics_.joint_states);
  }
}

bool PlantLink::WaitAnswer(StampParts stamp, double timeout) {
  dds_sample_info_t info{};
  bool answered = false;
  return PollUntil(
      [&] {
        while (done_reader_.Take(&done_sample_, &info) == 1) {
          answered = answered || (done_sample_->stamp.sec == stamp.sec &&
                                  done_sample_->stamp.nanosec == stamp.nanosec);
        }
        return answered;
      },
      timeout);
}

void PlantLink::DrainSetpoints() {
  dds_sample_info_t info{};
  for (std::size_t l = 0; l < setpoint_readers_.size(); ++l) {
    while (setpoint_readers_[l].Take(&setpoint_sample_, &info) == 1) {
      limb_buffer_.assign(limb_joints_[l].size(), 0.0);  // within the reserved capacity
      if (!ParseFloat64Array(*setpoint_sample_, limb_buffer_)) {
        ++bad_setpoints_;
        continue;
      }
      for (std::size_t i = 0; i < limb_buffer_.size(); ++i) {
        u_joint_[limb_joints_[l][i]] = limb_buffer_[i];
      }
    }
  }
}

}  // namespace wbe::service::dds
