/// The conversions between IDL messages and core types (service/dds/messages.hpp) without DDS:
/// validation, joint reordering, and that the cycle functions never allocate. Also the dds
/// section's new configuration keys.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "common/heap_counter.hpp"
#include "service/config.hpp"
#include "service/dds/messages.hpp"
#include "wbe/core/model.hpp"

namespace wbe::service::dds {
namespace {

/// A three-joint chain with one F/T sensor (the URDF is written here, not copied).
const char* kUrdf = R"(<robot name="chain">
  <link name="base"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="a"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="b"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="c"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="d"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/><limit effort="10" velocity="1" lower="-1" upper="1"/></joint>
  <joint name="j2" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 0.1"/><axis xyz="0 1 0"/><limit effort="10" velocity="1" lower="-1" upper="1"/></joint>
  <joint name="ft_joint" type="fixed"><parent link="b"/><child link="c"/><origin xyz="0 0 0.1"/></joint>
  <joint name="j3" type="revolute"><parent link="c"/><child link="d"/><origin xyz="0 0 0.1"/><axis xyz="1 0 0"/><limit effort="10" velocity="1" lower="-1" upper="1"/></joint>
  <sensor name="ft" type="force_torque"><parent joint="ft_joint"/><force_torque><frame>child</frame><measure_direction>child_to_parent</measure_direction></force_torque></sensor>
</robot>)";

const core::Model& Chain() {
  static const core::Model model = core::Model::FromUrdfString(kUrdf, {}, "chain.urdf");
  return model;
}

struct JointMessage {
  std::vector<std::string> names;
  std::vector<char*> ptrs;
  std::vector<double> position, velocity;
  std::string frame;
  msg::JointState m{};
  JointMessage(std::vector<std::string> n, std::vector<double> p, std::vector<double> v,
               StampParts stamp)
      : names(std::move(n)), position(std::move(p)), velocity(std::move(v)) {
    for (auto& s : names) {
      ptrs.push_back(s.data());
    }
    m.header = {{stamp.sec, stamp.nanosec}, frame.data()};
    m.name = {static_cast<std::uint32_t>(ptrs.size()), static_cast<std::uint32_t>(ptrs.size()),
              ptrs.data(), false};
    m.position = {static_cast<std::uint32_t>(position.size()),
                  static_cast<std::uint32_t>(position.size()), position.data(), false};
    m.velocity = {static_cast<std::uint32_t>(velocity.size()),
                  static_cast<std::uint32_t>(velocity.size()), velocity.data(), false};
  }
};

constexpr StampParts kNone{std::numeric_limits<std::int32_t>::min(), 0};

TEST(JointStateParser, TakesAnyOrderAndMapsToModelOrder) {
  const core::Model& model = Chain();
  ASSERT_EQ(model.nq(), 3);
  JointStateParser parser(model, true);
  core::VecX q = core::VecX::Zero(3), dq = core::VecX::Zero(3);
  bool has_velocity = false;
  // Reverse order: value k*10 + model index, so the mapping is visible.
  std::vector<std::string> names;
  std::vector<double> p, v;
  for (int j = 2; j >= 0; --j) {
    names.push_back(model.joints()[j].name);
    p.push_back(10.0 + j);
    v.push_back(20.0 + j);
  }
  JointMessage m(names, p, v, {1, 0});
  ASSERT_EQ(parser.Parse(m.m, kNone, &q, &dq, &has_velocity), InputFault::kNone);
  EXPECT_TRUE(has_velocity);
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(q[j], 10.0 + j) << j;
    EXPECT_EQ(dq[j], 20.0 + j) << j;
  }
}

TEST(JointStateParser, ReportsEachFaultAndLeavesTheOutputAlone) {
  const core::Model& model = Chain();
  JointStateParser parser(model, true);
  const std::vector<std::string> good{model.joints()[0].name, model.joints()[1].name,
                                      model.joints()[2].name};
  const core::VecX untouched = core::VecX::Constant(3, -7.0);
  core::VecX q = untouched, dq = untouched;
  bool hv = false;
  auto check = [&](JointMessage m, StampParts previous, InputFault expected) {
    EXPECT_EQ(parser.Parse(m.m, previous, &q, &dq, &hv), expected) << ToString(expected);
    EXPECT_EQ(q, untouched);
    EXPECT_EQ(dq, untouched);
  };
  check(JointMessage({good[0], good[1]}, {0, 0}, {0, 0}, {1, 0}), kNone, InputFault::kWrongCount);
  check(JointMessage({good[0], good[1], "j9"}, {0, 0, 0}, {0, 0, 0}, {1, 0}), kNone,
        InputFault::kWrongNames);
  check(JointMessage({good[0], good[1], good[1]}, {0, 0, 0}, {0, 0, 0}, {1, 0}), kNone,
        InputFault::kWrongNames);
  check(JointMessage(good, {0, 0}, {0, 0, 0}, {1, 0}), kNone, InputFault::kWrongLength);
  check(JointMessage(good, {0, 0, 0}, {0}, {1, 0}), kNone, InputFault::kWrongLength);
  check(JointMessage(good, {0, 0, 0}, {}, {1, 0}), kNone, InputFault::kWrongLength);
  check(JointMessage(good, {0, std::nan(""), 0}, {0, 0, 0}, {1, 0}), kNone,
        InputFault::kNonFinite);
  check(JointMessage(good, {0, 0, 0}, {0, 0, -INFINITY}, {1, 0}), kNone, InputFault::kNonFinite);
  check(JointMessage(good, {0, 0, 0}, {0, 0, 0}, {1, 1000000000u}), kNone,
        InputFault::kNonFinite);
  check(JointMessage(good, {0, 0, 0}, {0, 0, 0}, {1, 5}), StampParts{1, 5},
        InputFault::kTimeBackwards);
  check(JointMessage(good, {0, 0, 0}, {0, 0, 0}, {1, 5}), StampParts{2, 0},
        InputFault::kTimeBackwards);
  // Without need_velocity, an empty velocity is fine and leaves dq alone.
  JointStateParser lenient(model, false);
  JointMessage m(good, {1, 2, 3}, {}, {1, 0});
  ASSERT_EQ(lenient.Parse(m.m, kNone, &q, &dq, &hv), InputFault::kNone);
  EXPECT_FALSE(hv);
  EXPECT_EQ(dq, untouched);
  EXPECT_EQ(q, core::Vec3(1, 2, 3));
}

// control_msgs/DynamicJointState: the "acceleration" interface per joint, in any joint order,
// among other interfaces; the builder's message reads back through the parser.
TEST(JointAccelerationParser, ReadsTheAccelerationInterfaceAndReportsFaults) {
  const core::Model& model = Chain();
  std::vector<std::string> names;
  for (int j = 2; j >= 0; --j) {
    names.push_back(model.joints()[j].name);
  }
  DynamicJointStateBuilder builder(names, {"position", "acceleration"});
  for (std::size_t j = 0; j < 3; ++j) {
    builder.value(j, 0) = 1.0;
    builder.value(j, 1) = 30.0 + static_cast<double>(2 - j);  // model index 2 - j
  }
  builder.SetStamp({1, 0});
  JointAccelerationParser parser(model);
  const core::VecX untouched = core::VecX::Constant(3, -7.0);
  core::VecX ddq = untouched;
  ASSERT_EQ(parser.Parse(builder.message(), kNone, &ddq), InputFault::kNone);
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(ddq[j], 30.0 + j) << j;
  }
  EXPECT_EQ(parser.Parse(builder.message(), StampParts{1, 0}, &ddq),
            InputFault::kTimeBackwards);
  // Faults leave ddq alone.
  ddq = untouched;
  builder.value(1, 1) = std::nan("");
  EXPECT_EQ(parser.Parse(builder.message(), kNone, &ddq), InputFault::kNonFinite);
  EXPECT_EQ(ddq, untouched);
  DynamicJointStateBuilder no_acceleration(names, {"position", "velocity"});
  EXPECT_EQ(parser.Parse(no_acceleration.message(), kNone, &ddq), InputFault::kWrongLength);
  EXPECT_EQ(ddq, untouched);
  DynamicJointStateBuilder short_list({names[0], names[1]}, {"acceleration"});
  EXPECT_EQ(parser.Parse(short_list.message(), kNone, &ddq), InputFault::kWrongCount);
  DynamicJointStateBuilder unknown({names[0], names[1], "j9"}, {"acceleration"});
  EXPECT_EQ(parser.Parse(unknown.message(), kNone, &ddq), InputFault::kWrongNames);
  EXPECT_EQ(ddq, untouched);
}

TEST(ImuAccelerationParser, ReadsTheAngularPartAndChecksFrameFinitenessAndTime) {
  std::string frame = "imu";
  msg::AccelStamped a{};
  a.header.frame_id = frame.data();
  a.header.stamp = {2, 0};
  a.accel.linear = {std::nan(""), 0.0, 0.0};  // unused, not checked
  a.accel.angular = {0.5, -1.0, 2.0};
  core::Vec3 dw = core::Vec3::Constant(-7.0);
  ASSERT_EQ(ParseImuAcceleration(a, kNone, "imu", &dw), InputFault::kNone);
  EXPECT_EQ(dw, core::Vec3(0.5, -1.0, 2.0));
  EXPECT_EQ(ParseImuAcceleration(a, StampParts{2, 0}, "imu", &dw), InputFault::kTimeBackwards);
  EXPECT_EQ(ParseImuAcceleration(a, kNone, "head", &dw), InputFault::kUnknownFrame);
  a.accel.angular.y = INFINITY;
  EXPECT_EQ(ParseImuAcceleration(a, kNone, "imu", &dw), InputFault::kNonFinite);
  EXPECT_EQ(dw, core::Vec3(0.5, -1.0, 2.0));
}

TEST(WrenchAndImuParsers, CheckFrameFinitenessAndTime) {
  const core::Model& model = Chain();
  ASSERT_EQ(model.sensors().size(), 1u);
  WrenchParser parser(model, 0);
  std::string frame = "ft";
  msg::WrenchStamped w{};
  w.header = {{1, 0}, frame.data()};
  w.wrench = {{1, 2, 3}, {4, 5, 6}};
  core::Vec6 out = core::Vec6::Zero();
  ASSERT_EQ(parser.Parse(w, kNone, &out), InputFault::kNone);
  EXPECT_EQ(out, (core::Vec6() << 1, 2, 3, 4, 5, 6).finished());
  std::string other = "b";
  w.header.frame_id = other.data();
  EXPECT_EQ(parser.Parse(w, kNone, &out), InputFault::kUnknownFrame);
  w.header.frame_id = frame.data();
  w.wrench.torque.y = std::nan("");
  EXPECT_EQ(parser.Parse(w, kNone, &out), InputFault::kNonFinite);
  w.wrench.torque.y = 0;
  EXPECT_EQ(parser.Parse(w, StampParts{1, 0}, &out), InputFault::kTimeBackwards);

  msg::Imu imu{};
  imu.header = {{1, 0}, frame.data()};
  imu.linear_acceleration = {0, 0, 9.81};
  imu.angular_velocity = {0.1, 0.2, 0.3};
  core::Vec3 acc, gyro;
  ASSERT_EQ(ParseImu(imu, kNone, "ft", &acc, &gyro), InputFault::kNone);
  EXPECT_EQ(acc, core::Vec3(0, 0, 9.81));
  EXPECT_EQ(gyro, core::Vec3(0.1, 0.2, 0.3));
  EXPECT_EQ(ParseImu(imu, kNone, "imu_frame", &acc, &gyro), InputFault::kUnknownFrame);
  EXPECT_EQ(ParseImu(imu, StampParts{1, 0}, "ft", &acc, &gyro), InputFault::kTimeBackwards);
  imu.linear_acceleration.x = INFINITY;
  EXPECT_EQ(ParseImu(imu, kNone, "ft", &acc, &gyro), InputFault::kNonFinite);
}

TEST(Conversions, CycleFunctionsDoNotAllocate) {
  const core::Model& model = Chain();
  JointStateParser parser(model, true);
  WrenchParser wrench_parser(model, 0);
  std::vector<std::string> names{model.joints()[2].name, model.joints()[0].name,
                                 model.joints()[1].name};
  JointMessage m(names, {1, 2, 3}, {4, 5, 6}, {3, 0});
  JointMessage reordered({names[1], names[2], names[0]}, {1, 2, 3}, {4, 5, 6}, {4, 0});
  core::VecX q = core::VecX::Zero(3), dq = core::VecX::Zero(3);
  bool hv = false;
  JointStateBuilder builder(names, false, false, true);
  WrenchStampedBuilder wrench_builder("l_hand");
  Float64ArrayBuilder array("left_arm", 7);
  std::string frame;
  msg::WrenchStamped w{};
  w.header = {{1, 0}, frame.data()};
  const core::Vec6 value = core::Vec6::Constant(2.0);
  core::Vec6 out;
  std::vector<double> parsed(7);

  test::HeapCounter counter;
  counter.Arm();
  const InputFault f1 = parser.Parse(m.m, kNone, &q, &dq, &hv);
  const InputFault f2 = parser.Parse(reordered.m, StampParts{3, 0}, &q, &dq, &hv);  // re-map
  const InputFault f3 = wrench_parser.Parse(w, kNone, &out);
  for (double& e : builder.effort()) {
    e = 1.0;
  }
  builder.SetStamp({5, 6});
  wrench_builder.Set({5, 6}, value);
  array.data()[3] = 1.5;
  const bool ok = ParseFloat64Array(array.message(), parsed);
  counter.Disarm();
  EXPECT_EQ(counter.allocations(), 0);
  EXPECT_EQ(f1, InputFault::kNone);
  EXPECT_EQ(f2, InputFault::kNone);
  EXPECT_EQ(f3, InputFault::kNone);
  EXPECT_TRUE(ok);
  EXPECT_EQ(parsed[3], 1.5);
  EXPECT_EQ(builder.message().effort._length, 3u);
  EXPECT_EQ(builder.message().header.stamp.nanosec, 6u);
  EXPECT_STREQ(wrench_builder.message().header.frame_id, "l_hand");
  EXPECT_EQ(wrench_builder.message().wrench.torque.z, 2.0);
  EXPECT_STREQ(array.message().layout.dim._buffer[0].label, "left_arm");
  EXPECT_EQ(array.message().layout.dim._buffer[0].size, 7u);
}

std::string ConfigErrorOf(const std::string& yaml) {
  try {
    (void)LoadConfigFromString(yaml, "serve.yaml", ".");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(DdsConfig, NewKeysLoadAndAreStrict) {
  const Config c = LoadConfigFromString(
      "dds:\n  input_prefix: rt/robot/\n  stale_periods: 3.5\n  status_rate_hz: 20\n"
      "  qos: {reliability: best_effort, input_reliability: best_effort, depth: 4}\n",
      "serve.yaml", ".");
  EXPECT_EQ(c.dds.input_prefix, "rt/robot/");
  EXPECT_EQ(c.dds.stale_periods, 3.5);
  EXPECT_EQ(c.dds.status_rate_hz, 20.0);
  EXPECT_EQ(c.dds.reliability, DdsReliability::kBestEffort);
  EXPECT_EQ(c.dds.input_reliability, DdsReliability::kBestEffort);
  EXPECT_EQ(c.dds.history_depth, 4);
  const Config d = LoadConfigFromString("", "empty.yaml", ".");
  EXPECT_EQ(d.dds.input_prefix, "rt/icub/");
  EXPECT_EQ(d.dds.stale_periods, 2.0);
  EXPECT_EQ(d.dds.input_reliability, DdsReliability::kReliable);

  std::string e = ConfigErrorOf("dds:\n  stale_period: 2\n");
  EXPECT_NE(e.find("serve.yaml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key 'stale_period'"), std::string::npos) << e;
  e = ConfigErrorOf("dds:\n  stale_periods: 0\n");
  EXPECT_NE(e.find("dds.stale_periods"), std::string::npos) << e;
  e = ConfigErrorOf("dds:\n  status_rate_hz: fast\n");
  EXPECT_NE(e.find("dds.status_rate_hz"), std::string::npos) << e;
  e = ConfigErrorOf("dds:\n  input_prefix: rt/a b/\n");
  EXPECT_NE(e.find("white space"), std::string::npos) << e;
  e = ConfigErrorOf("dds:\n  qos: {input_reliability: sometimes}\n");
  EXPECT_NE(e.find("dds.qos.input_reliability"), std::string::npos) << e;
  EXPECT_NE(e.find("'sometimes'"), std::string::npos) << e;
}

}  // namespace
}  // namespace wbe::service::dds
