#pragma once
/// The ROS 2 messages wbe reads from and writes to MCAP: their ros2msg schema text (each
/// definition with its dependencies after a line of 80 '=' and `MSG: pkg/msg/Type`, as rosbag2
/// stores them), and XCDR1 encoders and decoders between CDR bytes and the IDL structs of
/// service/dds/types.hpp, so that the DDS input checks (service/dds/messages.hpp) apply
/// unchanged to a bag's messages.
///
/// Setup: the decoders' constructors. Cycle: Decode and Encode reuse their buffers (they grow
/// only when a message is longer than any before).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "service/dds/types.hpp"

namespace wbe::service::mcap {

/// The full ros2msg text of a ROS 2 type ("sensor_msgs/msg/JointState", ...): its definition
/// followed by each dependency's. Empty for a type wbe does not know.
std::string_view Ros2MessageDefinition(std::string_view type);
/// rosbag2's `offered_qos_profiles` channel metadata (YAML) for one writer of the given
/// reliability and history depth, durability volatile, no deadline or lifespan.
std::string OfferedQosProfiles(bool reliable, int depth);

/// DDS topic name ("rt/wbe/x") -> ROS topic name ("/wbe/x"); other names get a leading '/'.
std::string RosTopicOf(std::string_view dds_topic);

/// sensor_msgs/msg/JointState from CDR into a msg::JointState whose strings and sequences
/// point into this decoder (valid until the next Decode).
class JointStateDecoder {
 public:
  /// Cycle: false on malformed CDR (message() is then unchanged).
  bool Decode(const std::uint8_t* data, std::size_t size);
  [[nodiscard]] const dds::msg::JointState& message() const { return message_; }

 private:
  std::string frame_id_;
  std::vector<std::string> names_;
  std::vector<char*> name_ptrs_;
  std::vector<double> position_, velocity_, effort_;
  dds::msg::JointState message_{};
};

/// sensor_msgs/msg/Imu from CDR (frame_id points into the decoder).
class ImuDecoder {
 public:
  bool Decode(const std::uint8_t* data, std::size_t size);
  [[nodiscard]] const dds::msg::Imu& message() const { return message_; }

 private:
  std::string frame_id_;
  dds::msg::Imu message_{};
};

/// geometry_msgs/msg/WrenchStamped from CDR (frame_id points into the decoder).
class WrenchStampedDecoder {
 public:
  bool Decode(const std::uint8_t* data, std::size_t size);
  [[nodiscard]] const dds::msg::WrenchStamped& message() const { return message_; }

 private:
  std::string frame_id_;
  dds::msg::WrenchStamped message_{};
};

/// Cycle: the CDR bytes of a message into `out` (cleared first).
void EncodeCdr(const dds::msg::JointState& m, std::vector<std::uint8_t>* out);
void EncodeCdr(const dds::msg::Imu& m, std::vector<std::uint8_t>* out);
void EncodeCdr(const dds::msg::WrenchStamped& m, std::vector<std::uint8_t>* out);

}  // namespace wbe::service::mcap
