#pragma once
/// `wbe replay --input bag.mcap` (or a rosbag2 directory with metadata.yaml): the estimator
/// over the ROS 2 messages of a bag (shared/spec/replay-format.md, "Optional outputs and
/// inputs"; docs/recording.md). The topics of the configured input prefix in ROS form:
/// <prefix>joint_states (sensor_msgs/msg/JointState), <prefix>imu (sensor_msgs/msg/Imu) and
/// <prefix>ft/<sensor> (geometry_msgs/msg/WrenchStamped). Each message is checked as `wbe serve`
/// checks a DDS sample (service/dds/messages.hpp) and pushed into the one estimation cycle
/// (core::EstimationCycle) by its header stamp: the IMU and F/T readings at or before a joint
/// state's stamp are held, then the joint state is estimated. ddq is the backward difference of
/// dq and the IMU's angular acceleration that of its rate, as in `wbe serve` without the
/// optional acceleration topics. One output line per joint-state message.
///
/// Output: JSONL as the JSONL replay writes it, or, when --output ends in ".mcap", an MCAP of
/// the estimate topics `wbe serve` publishes (per-limb external torques, joint torques,
/// contact wrenches) stamped with the joint state's stamp.

#include <iosfwd>
#include <string>

#include "service/replay.hpp"

namespace wbe::service {

/// Whether `input` names a bag: a ".mcap" file, a file starting with the MCAP magic, or a
/// directory holding metadata.yaml.
bool IsMcapInput(const std::string& input);

struct McapReplaySummary {
  ReplaySummary replay;
  /// The bag was cut or corrupted (reported on `err`): what was valid was estimated.
  bool bag_problems = false;
};

/// Setup + run. Line-level problems (a message that fails serve's checks) go to `err`, counted
/// as rejected; a bag whose topics, types or encodings do not match throws ReplayError naming
/// the topic; a cut or corrupted bag is read as far as it is valid and the rest reported.
McapReplaySummary RunMcapReplay(const ReplayOptions& options, std::ostream& err);

/// The command: as RunReplayCommand (exit 0, 1 also when the bag had problems, 2).
int RunMcapReplayCommand(const ReplayOptions& options, std::ostream& err);

}  // namespace wbe::service
