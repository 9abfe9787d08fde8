/// ROS 2 messages in CDR (XCDR1) and their ros2msg schemas (service/mcap/ros2_messages.hpp).

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "service/config.hpp"
#include "service/mcap/recorder.hpp"
#include "service/mcap/ros2_messages.hpp"

namespace wbe::service::mcap {
namespace {

TEST(Ros2Cdr, JointStateRoundTripsWithTheWireLayout) {
  std::vector<std::string> names = {"a", "bcd"};
  std::vector<char*> ptrs = {names[0].data(), names[1].data()};
  std::vector<double> position = {1.5, -2.25}, velocity = {0.5, 3.0};
  char frame[] = "base";
  dds::msg::JointState m{};
  m.header.stamp = {12, 345};
  m.header.frame_id = frame;
  m.name = {2, 2, ptrs.data(), false};
  m.position = {2, 2, position.data(), false};
  m.velocity = {2, 2, velocity.data(), false};
  m.effort = {0, 0, nullptr, false};
  std::vector<std::uint8_t> bytes;
  EncodeCdr(m, &bytes);
  // Header 4 + sec 4 + nanosec 4 + "base" 4+5 -> 21, names count at 24 (aligned 4 from the
  // byte after the encapsulation), "a" 4+2 -> 34, pad to 36, "bcd" 4+4 -> 44, count 48,
  // doubles aligned 8 (offset 48 from the body start is 8-aligned: 44 + 4 = 48 -> body 44).
  ASSERT_GE(bytes.size(), 4U);
  EXPECT_EQ(bytes[0], 0x00);
  EXPECT_EQ(bytes[1], 0x01);
  EXPECT_EQ(bytes[4], 12);  // sec, little-endian
  EXPECT_EQ(bytes[8], 345 & 0xFF);
  EXPECT_EQ(bytes[12], 5);  // "base" + NUL
  EXPECT_EQ(bytes.size() % 1, 0U);
  JointStateDecoder decoder;
  ASSERT_TRUE(decoder.Decode(bytes.data(), bytes.size()));
  const dds::msg::JointState& d = decoder.message();
  EXPECT_EQ(d.header.stamp.sec, 12);
  EXPECT_EQ(d.header.stamp.nanosec, 345U);
  EXPECT_STREQ(d.header.frame_id, "base");
  ASSERT_EQ(d.name._length, 2U);
  EXPECT_STREQ(d.name._buffer[1], "bcd");
  ASSERT_EQ(d.position._length, 2U);
  EXPECT_EQ(d.position._buffer[1], -2.25);
  EXPECT_EQ(d.velocity._buffer[0], 0.5);
  EXPECT_EQ(d.effort._length, 0U);
  // Every cut of the message is rejected, never read past its end.
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    EXPECT_FALSE(decoder.Decode(bytes.data(), n)) << n;
  }
}

TEST(Ros2Cdr, ImuAndWrenchRoundTrip) {
  char frame[] = "imu";
  dds::msg::Imu imu{};
  imu.header.stamp = {-3, 999999999};
  imu.header.frame_id = frame;
  imu.orientation = {0.1, 0.2, 0.3, 0.9};
  imu.angular_velocity = {1, 2, 3};
  imu.linear_acceleration = {4, 5, 9.81};
  imu.linear_acceleration_covariance[8] = 7.0;
  std::vector<std::uint8_t> bytes;
  EncodeCdr(imu, &bytes);
  // 4 + 4 + 4 + (4 + 4) -> body 16, then 4 + 9 + 3 + 9 + 3 + 9 doubles at body 16 (8-aligned).
  EXPECT_EQ(bytes.size(), 4U + 16U + 37U * 8U);
  ImuDecoder decoder;
  ASSERT_TRUE(decoder.Decode(bytes.data(), bytes.size()));
  EXPECT_EQ(decoder.message().header.stamp.sec, -3);
  EXPECT_EQ(decoder.message().orientation.w, 0.9);
  EXPECT_EQ(decoder.message().linear_acceleration.z, 9.81);
  EXPECT_EQ(decoder.message().linear_acceleration_covariance[8], 7.0);
  EXPECT_FALSE(decoder.Decode(bytes.data(), bytes.size() - 1));

  char ft_frame[] = "l_arm_ft";
  dds::msg::WrenchStamped w{};
  w.header.stamp = {1, 2};
  w.header.frame_id = ft_frame;
  w.wrench.force = {1, -2, 3};
  w.wrench.torque = {-0.1, 0.2, -0.3};
  EncodeCdr(w, &bytes);
  WrenchStampedDecoder wd;
  ASSERT_TRUE(wd.Decode(bytes.data(), bytes.size()));
  EXPECT_STREQ(wd.message().header.frame_id, "l_arm_ft");
  EXPECT_EQ(wd.message().wrench.torque.z, -0.3);
  bytes[1] = 0x00;  // big-endian CDR: not accepted
  EXPECT_FALSE(wd.Decode(bytes.data(), bytes.size()));
}

TEST(Ros2Schemas, DefinitionsCarryTheirDependenciesInRosbag2Form) {
  const std::string js(Ros2MessageDefinition("sensor_msgs/msg/JointState"));
  EXPECT_EQ(js.rfind("std_msgs/Header header\n", 0), 0U);
  EXPECT_NE(js.find(std::string(80, '=') + "\nMSG: std_msgs/msg/Header\n"), std::string::npos);
  EXPECT_NE(js.find("MSG: builtin_interfaces/msg/Time\nint32 sec\nuint32 nanosec\n"),
            std::string::npos);
  EXPECT_NE(std::string(Ros2MessageDefinition("sensor_msgs/msg/Imu"))
                .find("MSG: geometry_msgs/msg/Quaternion"),
            std::string::npos);
  EXPECT_NE(std::string(Ros2MessageDefinition("geometry_msgs/msg/WrenchStamped"))
                .find("MSG: geometry_msgs/msg/Wrench\nVector3 force"),
            std::string::npos);
  EXPECT_EQ(std::string(Ros2MessageDefinition("geometry_msgs/msg/PointStamped")),
            "std_msgs/Header header\nPoint point\n" + std::string(80, '=') +
                "\nMSG: std_msgs/msg/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n" +
                std::string(80, '=') + "\nMSG: builtin_interfaces/msg/Time\nint32 sec\n"
                "uint32 nanosec\n" + std::string(80, '=') +
                "\nMSG: geometry_msgs/msg/Point\nfloat64 x\nfloat64 y\nfloat64 z\n");
  EXPECT_TRUE(Ros2MessageDefinition("pkg/msg/Unknown").empty());
  EXPECT_EQ(RosTopicOf("rt/wbe/left_arm/external_torques"), "/wbe/left_arm/external_torques");
  EXPECT_EQ(RosTopicOf("/already"), "/already");
  const std::string qos = OfferedQosProfiles(true, 1);
  EXPECT_NE(qos.find("reliability: 1"), std::string::npos);
  EXPECT_NE(qos.find("depth: 1"), std::string::npos);
}

/// With estimator.localisation on, the recorder takes the located wrench and point of each
/// localised sub-model, as `wbe serve` names and types them (docs/localisation.md); off, none.
TEST(Ros2Schemas, TheRecorderTakesTheLocatedTopicsOfEachLocalisedSubModel) {
  Config config = LoadConfigFromString(EmbeddedDefaultConfigText(), "<embedded>",
                                       std::string(WBE_SOURCE_DIR) + "/config");
  const core::Model model =
      core::Model::FromUrdfFile(ResolveModelPath(config), MakeModelOptions(config));
  const auto located = [](const std::vector<RecordTopic>& topics) {
    std::vector<std::string> found;
    for (const RecordTopic& t : topics) {
      if (t.dds_name.find("/located/") != std::string::npos) {
        found.push_back(t.dds_name + " " + t.ros_type);
        EXPECT_FALSE(Ros2MessageDefinition(t.ros_type).empty()) << t.ros_type;
      }
    }
    return found;
  };
  EXPECT_TRUE(located(WbeTopics(config, model)).empty());
  config.estimator.localisation.enabled = true;
  config.estimator.localisation.sub_models = {"r_upper_arm", "l_upper_arm"};
  const std::string p = config.dds.topic_prefix + "located/";
  // In the model's sub-model order, whatever the configured order.
  std::vector<std::string> expected;
  for (const core::SubModel& s : model.submodels()) {
    if (s.name == "l_upper_arm" || s.name == "r_upper_arm") {
      expected.push_back(p + s.name + " geometry_msgs/msg/WrenchStamped");
      expected.push_back(p + s.name + "/point geometry_msgs/msg/PointStamped");
    }
  }
  ASSERT_EQ(expected.size(), 4u);
  EXPECT_EQ(located(WbeTopics(config, model)), expected);
}

}  // namespace
}  // namespace wbe::service::mcap
