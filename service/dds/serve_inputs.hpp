#pragma once
/// `wbe serve`'s inputs: the readers of the joint states, the IMU and each F/T sensor, their
/// parsers, and the per-input counts of the status. Good samples go to the estimation cycle's
/// input stage (core::CycleInputs); bad ones are dropped, counted and logged (rate-limited).
///
/// Setup: the constructor (throws DdsError). Cycle: the rest.

#include <cstdint>
#include <string>
#include <vector>

#include "service/config.hpp"
#include "service/dds/dds.hpp"
#include "service/dds/messages.hpp"
#include "service/dds/serve_log.hpp"
#include "service/dds/types.hpp"
#include "wbe/core/cycle.hpp"

namespace wbe::service::dds {

struct Topics;
struct ServiceCounters;

class ServeInputs {
 public:
  /// Index of an input in the per-input counts: 0 joint states, 1 IMU, 2 + s sensor s, then the
  /// optional joint accelerations (acceleration_index()) and IMU angular acceleration
  /// (imu_acceleration_index()).
  static constexpr std::size_t kJoint = 0;
  static constexpr std::size_t kImu = 1;
  static constexpr std::size_t kFirstFt = 2;
  [[nodiscard]] std::size_t acceleration_index() const { return kFirstFt + ft_readers_.size(); }
  [[nodiscard]] std::size_t imu_acceleration_index() const { return acceleration_index() + 1; }
  [[nodiscard]] bool imu_acceleration_received() const { return imu_accel_received_; }
  [[nodiscard]] double imu_acceleration_time() const { return imu_accel_t_; }

  ServeInputs(const Participant& participant, const Topics& topics, const Config& config,
              const core::Model& model, WaitSet* waitset);

  /// Cycle: takes every waiting IMU and F/T sample into `cycle`. `restart`: the inputs are
  /// stale, so any stamp is accepted (a source that restarted its clock starts over).
  void DrainSensors(bool restart, core::CycleInputs* cycle, ServiceCounters* counters,
                    ServeLog* log);

  /// Cycle: the joint accelerations stamped `stamp` into *ddq, when they arrived (true: the
  /// transport carried them for this joint state; false: ddq untouched).
  bool AccelerationsFor(StampParts stamp, core::VecX* ddq) const;
  [[nodiscard]] bool accelerations_received() const { return accel_received_; }
  [[nodiscard]] double accelerations_time() const { return accel_t_; }

  /// Cycle: takes the next joint state; false when none is waiting.
  bool TakeJointState();
  /// Cycle: parses the joint state just taken into q, dq against `previous` (kNoStamp: any
  /// stamp); on a fault it is dropped, counted and logged and false is returned.
  bool ParseJointState(StampParts previous, core::VecX* q, core::VecX* dq,
                       ServiceCounters* counters, ServeLog* log);
  [[nodiscard]] const msg::JointState& joint_state() const { return *joint_sample_; }

  /// Setup/status: per input (kJoint, kImu, kFirstFt + s) name, counts and matched writers.
  [[nodiscard]] std::size_t size() const { return names_.size(); }
  [[nodiscard]] const std::string& name(std::size_t i) const { return names_[i]; }
  [[nodiscard]] std::uint64_t received(std::size_t i) const { return received_[i]; }
  [[nodiscard]] std::uint64_t dropped(std::size_t i) const { return dropped_[i]; }
  [[nodiscard]] int matched(std::size_t i) const;
  [[nodiscard]] const std::string& joint_topic() const { return joint_reader_.topic_name(); }
  [[nodiscard]] dds_entity_t joint_reader_handle() const { return joint_reader_.handle(); }
  /// Whether sensor s has a reading that counts (since the start, or since the restart).
  [[nodiscard]] bool ft_received(std::size_t s) const { return ft_received_[s]; }
  [[nodiscard]] bool imu_received() const { return imu_received_; }
  [[nodiscard]] double imu_time() const { return imu_t_; }

  /// Cycle: the source restarted at `stamp`: readings stamped after it no longer count.
  void Restart(StampParts stamp);

 private:
  void Drop(std::size_t input, InputFault fault, const char* topic, ServiceCounters* counters,
            ServeLog* log);

  std::string imu_frame_;
  Reader<msg::JointState> joint_reader_;
  Reader<msg::Imu> imu_reader_;
  Reader<msg::DynamicJointState> accel_reader_;
  Reader<msg::AccelStamped> imu_accel_reader_;
  std::vector<Reader<msg::WrenchStamped>> ft_readers_;
  Sample<msg::JointState> joint_sample_;
  Sample<msg::Imu> imu_sample_;
  Sample<msg::DynamicJointState> accel_sample_;
  Sample<msg::AccelStamped> imu_accel_sample_;
  Sample<msg::WrenchStamped> ft_sample_;
  JointStateParser joint_parser_;
  std::vector<WrenchParser> ft_parsers_;
  JointAccelerationParser accel_parser_;

  StampParts imu_stamp_{};
  bool imu_received_ = false;
  double imu_t_ = 0.0;
  StampParts imu_accel_stamp_ = kNoStamp;
  bool imu_accel_received_ = false;
  double imu_accel_t_ = 0.0;
  core::Vec3 imu_accel_ = core::Vec3::Zero(), imu_accel_scratch_ = core::Vec3::Zero();
  StampParts accel_stamp_ = kNoStamp;
  bool accel_received_ = false;
  double accel_t_ = 0.0;
  core::VecX accel_, accel_scratch_;
  std::vector<StampParts> ft_stamp_;
  std::vector<bool> ft_received_;
  core::Vec3 acc_ = core::Vec3::Zero(), gyro_ = core::Vec3::Zero();
  core::Vec6 wrench_ = core::Vec6::Zero();

  std::vector<std::string> names_;
  std::vector<std::uint64_t> received_, dropped_;
};

}  // namespace wbe::service::dds
