#pragma once
/// Conversions between the IDL messages (types.hpp) and wbe's core types, with validation.
///
/// Inbound (parsers): each checks one received message and, when it is good, writes it into
/// preallocated core storage; a bad message is reported as an InputFault and leaves the
/// storage untouched. Outbound (builders): each owns a message whose sequences and strings
/// point into buffers sized at setup, so filling and writing it never allocates.
///
/// Setup: constructors (may allocate, may throw std::invalid_argument naming the problem).
/// Cycle: Parse*, Fill*, Set* never allocate or throw.

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "service/dds/types.hpp"
#include "wbe/core/estimator.hpp"
#include "wbe/core/model.hpp"

namespace wbe::service::dds {

/// Why an input message was dropped.
enum class InputFault {
  kNone = 0,
  kWrongNames,     ///< a joint name the model does not have, or one listed twice
  kWrongCount,     ///< not one entry per model joint
  kNonFinite,      ///< NaN or infinity in a value or the stamp
  kWrongLength,    ///< a value vector whose length differs from the name count
  kTimeBackwards,  ///< stamp not after the previous accepted sample's
  kUnknownFrame,   ///< a frame_id that is not the expected one
};
inline constexpr int kInputFaultCount = 7;
std::string_view ToString(InputFault fault);

/// Cycle: the header stamp as raw parts and as seconds.
inline StampParts PartsOf(const msg::Header& header) {
  return {header.stamp.sec, header.stamp.nanosec};
}
inline double SecondsOf(const msg::Header& header) {
  return FromStamp(header.stamp.sec, header.stamp.nanosec);
}
/// "No previous stamp": any stamp is after it.
inline constexpr StampParts kNoStamp{std::numeric_limits<std::int32_t>::min(), 0};
inline bool After(StampParts a, StampParts b) {  ///< a strictly later than b
  return a.sec != b.sec ? a.sec > b.sec : a.nanosec > b.nanosec;
}

/// Message joint names -> model joints, for messages whose names may come in any order. The
/// last order seen is cached, so a steady publisher costs one string compare per joint.
class JointNameMap {
 public:
  /// Setup: the model's moving joints.
  explicit JointNameMap(const core::Model& model);
  /// Cycle: maps `names` (exactly one entry per model joint, each once); kWrongCount or
  /// kWrongNames otherwise, kNone on success (then model_index(i) is name i's joint).
  InputFault Map(const dds_sequence_string& names);
  [[nodiscard]] int model_index(std::uint32_t i) const { return order_[i]; }

 private:
  std::vector<std::string> names_;  ///< model order
  std::vector<int> order_;          ///< message index i -> model joint (cached)
  std::vector<int> seen_;           ///< scratch: model joint -> message index or -1
};

/// sensor_msgs/JointState -> q, dq in model joint order. Names may come in any order.
class JointStateParser {
 public:
  /// Setup. `need_velocity`: velocity must have one entry per joint; otherwise it may also be
  /// empty (then dq is left alone). effort is ignored.
  JointStateParser(const core::Model& model, bool need_velocity);
  /// Cycle: validates `m` (count, names, lengths, finiteness, stamp after `previous`) and on
  /// success writes q (and dq when present) in model order; returns kNone. `has_velocity`
  /// tells whether velocity was given.
  InputFault Parse(const msg::JointState& m, StampParts previous, core::VecX* q, core::VecX* dq,
                   bool* has_velocity);

 private:
  JointNameMap names_;
  bool need_velocity_;
};

/// control_msgs/DynamicJointState -> ddq in model joint order: each joint's "acceleration"
/// interface (other interfaces are ignored). Names may come in any order.
class JointAccelerationParser {
 public:
  explicit JointAccelerationParser(const core::Model& model);
  /// Cycle: validates `m` (one entry per joint, one value per interface name, an
  /// "acceleration" interface for every joint, finite, stamp after `previous`) and on success
  /// writes ddq in model order; returns kNone (kWrongLength: an interface list whose values
  /// and names differ in length, or a joint without "acceleration").
  InputFault Parse(const msg::DynamicJointState& m, StampParts previous, core::VecX* ddq);

 private:
  JointNameMap names_;
};

/// Owns a control_msgs/DynamicJointState with fixed joint names and one fixed interface list
/// per joint (the same for all), values preallocated.
class DynamicJointStateBuilder {
 public:
  DynamicJointStateBuilder(std::vector<std::string> joints, std::vector<std::string> interfaces);
  DynamicJointStateBuilder(const DynamicJointStateBuilder&) = delete;
  DynamicJointStateBuilder& operator=(const DynamicJointStateBuilder&) = delete;
  void SetStamp(StampParts stamp) { message_.header.stamp = {stamp.sec, stamp.nanosec}; }
  /// Joint j's value of interface k.
  double& value(std::size_t j, std::size_t k) { return values_[j * interfaces_.size() + k]; }
  [[nodiscard]] const msg::DynamicJointState& message() const { return message_; }

 private:
  std::vector<std::string> joints_, interfaces_;
  std::vector<char*> joint_ptrs_, interface_ptrs_;
  std::vector<double> values_;
  std::vector<msg::InterfaceValue> per_joint_;
  char empty_[1] = "";
  msg::DynamicJointState message_{};
};

/// geometry_msgs/WrenchStamped -> one F/T reading [f; n]. frame_id may be empty, the sensor's
/// name or its measurement frame's name.
class WrenchParser {
 public:
  /// Setup: for sensor `sensor` of `model`.
  WrenchParser(const core::Model& model, core::SensorIndex sensor);
  /// Cycle.
  InputFault Parse(const msg::WrenchStamped& m, StampParts previous, core::Vec6* wrench) const;
  [[nodiscard]] const std::string& sensor_name() const { return sensor_name_; }

 private:
  std::string sensor_name_, frame_name_;
};

/// sensor_msgs/Imu -> proper acceleration and angular velocity of the IMU frame (its
/// coordinates). frame_id may be empty or `frame`. Orientation and covariances are not used.
InputFault ParseImu(const msg::Imu& m, StampParts previous, std::string_view frame,
                    core::Vec3* proper_acceleration, core::Vec3* angular_velocity);

/// geometry_msgs/AccelStamped -> the angular acceleration of the IMU frame [rad/s^2] (its
/// coordinates; `linear` is not used). frame_id may be empty or `frame`.
InputFault ParseImuAcceleration(const msg::AccelStamped& m, StampParts previous,
                                std::string_view frame, core::Vec3* angular_acceleration);

/// Owns a sensor_msgs/JointState with fixed names and preallocated value vectors.
class JointStateBuilder {
 public:
  /// Setup: `fields` chooses which of position/velocity/effort are sized (the others empty).
  JointStateBuilder(std::vector<std::string> names, bool position, bool velocity, bool effort,
                    std::string frame_id = {});
  JointStateBuilder(const JointStateBuilder&) = delete;
  JointStateBuilder& operator=(const JointStateBuilder&) = delete;
  void SetStamp(StampParts stamp) { message_.header.stamp = {stamp.sec, stamp.nanosec}; }
  std::span<double> position() { return position_; }
  std::span<double> velocity() { return velocity_; }
  std::span<double> effort() { return effort_; }
  [[nodiscard]] const msg::JointState& message() const { return message_; }
  [[nodiscard]] const std::vector<std::string>& names() const { return names_; }

 private:
  std::vector<std::string> names_;
  std::vector<char*> name_ptrs_;
  std::vector<double> position_, velocity_, effort_;
  std::string frame_id_;
  msg::JointState message_{};
};

/// Owns a geometry_msgs/WrenchStamped with a fixed frame_id.
class WrenchStampedBuilder {
 public:
  explicit WrenchStampedBuilder(std::string frame_id);
  WrenchStampedBuilder(const WrenchStampedBuilder&) = delete;
  WrenchStampedBuilder& operator=(const WrenchStampedBuilder&) = delete;
  /// Cycle: stamp and wrench [f; n].
  void Set(StampParts stamp, const core::Vec6& wrench);
  [[nodiscard]] const msg::WrenchStamped& message() const { return message_; }
  [[nodiscard]] const std::string& frame_id() const { return frame_id_; }

 private:
  std::string frame_id_;
  msg::WrenchStamped message_{};
};

/// Owns a std_msgs/Float64MultiArray of fixed length with one dimension labelled `label`.
class Float64ArrayBuilder {
 public:
  Float64ArrayBuilder(std::string label, int size);
  Float64ArrayBuilder(const Float64ArrayBuilder&) = delete;
  Float64ArrayBuilder& operator=(const Float64ArrayBuilder&) = delete;
  std::span<double> data() { return data_; }
  [[nodiscard]] const msg::Float64MultiArray& message() const { return message_; }

 private:
  std::string label_;
  std::vector<double> data_;
  msg::MultiArrayDimension dimension_{};
  msg::Float64MultiArray message_{};
};

/// Cycle: copies a Float64MultiArray's data; false (nothing written) when its length is not
/// out.size() or a value is not finite.
bool ParseFloat64Array(const msg::Float64MultiArray& m, std::span<double> out);

/// Setup-time helpers for messages with strings (commands, replies, status): a string that
/// the message points at, owned by the caller.
inline char* CStr(std::string& s) { return s.data(); }

}  // namespace wbe::service::dds
