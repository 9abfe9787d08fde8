#pragma once
/// Records DDS topics into an MCAP file as rosbag2 does (docs/recording.md): each sample's
/// serialized CDR exactly as received (dds_takecdr, with its encapsulation header), on a
/// channel with the ROS topic name, the ROS type's ros2msg schema and offered_qos_profiles.
/// log_time is the reception time (CLOCK_REALTIME, ns), publish_time the writer's source
/// timestamp. One thread takes and writes; chunks are compressed on it, and the readers keep
/// enough history (depth 1000) that a chunk's compression loses nothing at 1 kHz.
///
/// Setup: the constructor and Stop may throw (DdsError, McapError).

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "service/config.hpp"
#include "service/dds/dds.hpp"
#include "wbe/core/model.hpp"

namespace wbe::service::mcap {

/// One topic to record: its DDS name, IDL type and ROS type name.
struct RecordTopic {
  std::string dds_name;
  const dds_topic_descriptor_t* descriptor = nullptr;
  std::string ros_type;  ///< e.g. "sensor_msgs/msg/JointState"
};

/// Every topic `wbe serve` reads or publishes under `config` for `model`: the inputs
/// (joint states, IMU, F/T, optional accelerations), the estimates, setpoints, status,
/// commands and replies.
std::vector<RecordTopic> WbeTopics(const Config& config, const core::Model& model);

/// Keeps the topics whose ROS name matches one of the shell-style `patterns` (fnmatch: `*`,
/// `?`, `[...]`; "/wbe/*" matches "/wbe/left_arm/external_torques"); all when none given.
std::vector<RecordTopic> FilterTopics(std::vector<RecordTopic> topics,
                                      const std::vector<std::string>& patterns);

struct RecordCounts {
  std::uint64_t messages = 0;
  std::uint64_t bytes = 0;  ///< CDR bytes recorded
  std::uint64_t file_bytes = 0;
  /// Samples the readers reported lost (DDS sample-lost status) or rejected.
  std::uint64_t lost = 0;
};

class Recorder {
 public:
  /// Setup: readers on `participant` for `topics`, the MCAP file created, the thread started.
  Recorder(const dds::Participant& participant, std::vector<RecordTopic> topics,
           const std::string& path);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// Setup: stops the thread after taking what is pending, writes the summary and closes.
  /// Throws McapError when the file could not be written.
  RecordCounts Stop();
  /// Messages written so far (any thread).
  [[nodiscard]] std::uint64_t messages() const { return messages_.load(); }

 private:
  struct Impl;
  void Loop();
  std::unique_ptr<Impl> impl_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> messages_{0};
  std::thread thread_;
  bool stopped_ = false;
};

}  // namespace wbe::service::mcap
