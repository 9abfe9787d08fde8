/// The IDL round trip: every wbe type (idl/ros2.idl, idl/wbe.idl) written through Cyclone DDS
/// with the service's QoS (XCDR1) and read back, field for field. Each test has its own
/// loopback domain (10..21).

#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "service/dds/types.hpp"
#include "tests/dds/dds_test_util.hpp"

namespace wbe::service::dds {
namespace {

using testing::TakeOne;
using testing::WaitFor;

/// Writes `in` on a fresh topic of domain `domain` and reads it back into `out`.
template <class T>
void RoundTrip(int domain, const T& in, Sample<T>* out) {
  Participant participant(domain);
  const std::string topic = "rt/wbe/test/roundtrip";
  QosSpec qos;
  qos.depth = 1;
  Reader<T> reader(participant, topic, qos);
  Writer<T> writer(participant, topic, qos);
  ASSERT_TRUE(WaitFor([&] { return writer.matched() == 1; })) << "writer never matched";
  ASSERT_EQ(writer.Write(in), DDS_RETCODE_OK);
  ASSERT_TRUE(TakeOne(reader, out)) << "no sample came back";
}

/// Storage that C messages point into (kept alive for the test's duration).
struct Strings {
  std::vector<std::string> values;
  std::vector<char*> pointers;
  explicit Strings(std::vector<std::string> v) : values(std::move(v)) {
    for (auto& s : values) {
      pointers.push_back(s.data());
    }
  }
};

template <class Seq, class Elem>
void Point(Seq* seq, Elem* buffer, std::size_t n) {
  seq->_maximum = static_cast<std::uint32_t>(n);
  seq->_length = static_cast<std::uint32_t>(n);
  seq->_buffer = buffer;
  seq->_release = false;
}

template <class Seq>
void ExpectDoubles(const Seq& seq, const std::vector<double>& expected, const char* what) {
  ASSERT_EQ(seq._length, expected.size()) << what;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(seq._buffer[i], expected[i]) << what << "[" << i << "]";
  }
}

void ExpectStrings(const dds_sequence_string& seq, const std::vector<std::string>& expected,
                   const char* what) {
  ASSERT_EQ(seq._length, expected.size()) << what;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_STREQ(seq._buffer[i], expected[i].c_str()) << what << "[" << i << "]";
  }
}

void ExpectVector3(const msg::Vector3& a, const msg::Vector3& b, const char* what) {
  EXPECT_EQ(a.x, b.x) << what;
  EXPECT_EQ(a.y, b.y) << what;
  EXPECT_EQ(a.z, b.z) << what;
}

void ExpectHeader(const msg::Header& a, const msg::Header& b) {
  EXPECT_EQ(a.stamp.sec, b.stamp.sec);
  EXPECT_EQ(a.stamp.nanosec, b.stamp.nanosec);
  EXPECT_STREQ(a.frame_id, b.frame_id);
}

TEST(IdlRoundTrip, Time) {
  msg::Time in{-7, 999999999u};
  Sample<msg::Time> out;
  RoundTrip(10, in, &out);
  EXPECT_EQ(out->sec, in.sec);
  EXPECT_EQ(out->nanosec, in.nanosec);
}

TEST(IdlRoundTrip, Header) {
  std::string frame = "l_hand";
  msg::Header in{{12, 345u}, frame.data()};
  Sample<msg::Header> out;
  RoundTrip(11, in, &out);
  ExpectHeader(*out, in);
}

TEST(IdlRoundTrip, Vector3QuaternionWrench) {
  {
    msg::Vector3 in{1.5, -2.25, 1e-300};
    Sample<msg::Vector3> out;
    RoundTrip(12, in, &out);
    ExpectVector3(*out, in, "vector3");
  }
  {
    msg::Quaternion in{0.1, 0.2, 0.3, 0.927};
    Sample<msg::Quaternion> out;
    RoundTrip(12, in, &out);
    EXPECT_EQ(out->x, in.x);
    EXPECT_EQ(out->y, in.y);
    EXPECT_EQ(out->z, in.z);
    EXPECT_EQ(out->w, in.w);
  }
  {
    msg::Wrench in{{1, 2, 3}, {-4, -5, -6}};
    Sample<msg::Wrench> out;
    RoundTrip(12, in, &out);
    ExpectVector3(out->force, in.force, "force");
    ExpectVector3(out->torque, in.torque, "torque");
  }
}

TEST(IdlRoundTrip, WrenchStamped) {
  std::string frame = "r_arm_ft";
  msg::WrenchStamped in{};
  in.header = {{3, 4u}, frame.data()};
  in.wrench = {{0.5, 1.5, 2.5}, {3.5, 4.5, -5.5}};
  Sample<msg::WrenchStamped> out;
  RoundTrip(13, in, &out);
  ExpectHeader(out->header, in.header);
  ExpectVector3(out->wrench.force, in.wrench.force, "force");
  ExpectVector3(out->wrench.torque, in.wrench.torque, "torque");
}

TEST(IdlRoundTrip, JointState) {
  Strings names({"l_shoulder_pitch", "l_elbow", "a_name_longer_than_any_small_string_buffer"});
  std::vector<double> position{0.1, -0.2, 0.3}, velocity{1, 2, 3}, effort{-1.5, 0, 7};
  std::string frame;
  msg::JointState in{};
  in.header = {{100, 5u}, frame.data()};
  Point(&in.name, names.pointers.data(), 3);
  Point(&in.position, position.data(), 3);
  Point(&in.velocity, velocity.data(), 3);
  Point(&in.effort, effort.data(), 3);
  Sample<msg::JointState> out;
  RoundTrip(14, in, &out);
  ExpectHeader(out->header, in.header);
  ExpectStrings(out->name, names.values, "name");
  ExpectDoubles(out->position, position, "position");
  ExpectDoubles(out->velocity, velocity, "velocity");
  ExpectDoubles(out->effort, effort, "effort");
}

TEST(IdlRoundTrip, JointStateEmptySequences) {
  std::string frame = "base";
  msg::JointState in{};
  in.header = {{1, 2u}, frame.data()};
  Sample<msg::JointState> out;
  RoundTrip(15, in, &out);
  ExpectHeader(out->header, in.header);
  EXPECT_EQ(out->name._length, 0u);
  EXPECT_EQ(out->position._length, 0u);
  EXPECT_EQ(out->velocity._length, 0u);
  EXPECT_EQ(out->effort._length, 0u);
}

TEST(IdlRoundTrip, Imu) {
  std::string frame = "imu_frame";
  msg::Imu in{};
  in.header = {{9, 8u}, frame.data()};
  in.orientation = {0.5, -0.5, 0.5, 0.5};
  in.angular_velocity = {0.01, 0.02, 0.03};
  in.linear_acceleration = {0.1, 0.2, 9.81};
  for (int i = 0; i < 9; ++i) {
    in.orientation_covariance[i] = i + 0.5;
    in.angular_velocity_covariance[i] = -i - 0.25;
    in.linear_acceleration_covariance[i] = 100.0 * i;
  }
  Sample<msg::Imu> out;
  RoundTrip(16, in, &out);
  ExpectHeader(out->header, in.header);
  EXPECT_EQ(out->orientation.x, in.orientation.x);
  EXPECT_EQ(out->orientation.y, in.orientation.y);
  EXPECT_EQ(out->orientation.z, in.orientation.z);
  EXPECT_EQ(out->orientation.w, in.orientation.w);
  ExpectVector3(out->angular_velocity, in.angular_velocity, "angular_velocity");
  ExpectVector3(out->linear_acceleration, in.linear_acceleration, "linear_acceleration");
  for (int i = 0; i < 9; ++i) {
    EXPECT_EQ(out->orientation_covariance[i], in.orientation_covariance[i]) << i;
    EXPECT_EQ(out->angular_velocity_covariance[i], in.angular_velocity_covariance[i]) << i;
    EXPECT_EQ(out->linear_acceleration_covariance[i], in.linear_acceleration_covariance[i]) << i;
  }
}

TEST(IdlRoundTrip, Float64MultiArray) {
  std::string label = "left_arm";
  std::vector<msg::MultiArrayDimension> dims{{label.data(), 7u, 7u}, {label.data(), 1u, 1u}};
  std::vector<double> data{1, 2, 3, 4, 5, 6, 7};
  msg::Float64MultiArray in{};
  Point(&in.layout.dim, dims.data(), dims.size());
  in.layout.data_offset = 3;
  Point(&in.data, data.data(), data.size());
  Sample<msg::Float64MultiArray> out;
  RoundTrip(17, in, &out);
  ASSERT_EQ(out->layout.dim._length, 2u);
  for (std::size_t i = 0; i < dims.size(); ++i) {
    EXPECT_STREQ(out->layout.dim._buffer[i].label, dims[i].label);
    EXPECT_EQ(out->layout.dim._buffer[i].size, dims[i].size);
    EXPECT_EQ(out->layout.dim._buffer[i].stride, dims[i].stride);
  }
  EXPECT_EQ(out->layout.data_offset, 3u);
  ExpectDoubles(out->data, data, "data");
}

TEST(IdlRoundTrip, EstimatorStatus) {
  Strings input_names({"joint_states", "l_arm_ft"}), healths({"ok", "stale"});
  Strings limb_names({"left_arm"}), modes({"off"}), contacts({"root_link", "l_hand"});
  std::string frame;
  std::vector<msg::InputStatus> inputs{
      {input_names.pointers[0], healths.pointers[0], 1000u, 3u, 0.0, 1},
      {input_names.pointers[1], healths.pointers[1], 998u, 1u, 0.0125, -1}};
  std::vector<msg::LimbStatus> limbs{{limb_names.pointers[0], modes.pointers[0]}};
  msg::EstimatorStatus in{};
  in.header = {{50, 60u}, frame.data()};
  in.status_number = 42;
  in.estimates_valid = false;
  in.inputs_stale = true;
  in.estimates = 123456789012ull;
  in.stale_events = 2;
  in.deadline_missed = 3;
  in.dropped_wrong_names = 4;
  in.dropped_wrong_count = 5;
  in.dropped_non_finite = 6;
  in.dropped_wrong_length = 7;
  in.dropped_time_backwards = 8;
  in.dropped_unknown_frame = 9;
  in.estimator_errors = 10;
  in.cycle_time_last = 1.5e-4;
  in.cycle_time_mean = 1.25e-4;
  in.cycle_time_max = 3e-4;
  Point(&in.inputs, inputs.data(), inputs.size());
  Point(&in.limbs, limbs.data(), limbs.size());
  Point(&in.contact_frames, contacts.pointers.data(), contacts.pointers.size());
  Strings offset_names({"l_arm_ft", "r_leg_ft"}), offset_states({"tracking", "unobservable"});
  std::vector<msg::FtOffsetStatus> offsets{
      {offset_names.pointers[0], offset_states.pointers[0],
       {{35.5, -20.25, 60.0}, {1.5, -2.0, 3.0}}},
      {offset_names.pointers[1], offset_states.pointers[1],
       {{-70.0, 40.0, 1e-9}, {-3.0, 1.0, 4.5}}}};
  Point(&in.ft_offsets, offsets.data(), offsets.size());
  Sample<msg::EstimatorStatus> out;
  RoundTrip(18, in, &out);
  ExpectHeader(out->header, in.header);
  EXPECT_EQ(out->status_number, in.status_number);
  EXPECT_EQ(out->estimates_valid, in.estimates_valid);
  EXPECT_EQ(out->inputs_stale, in.inputs_stale);
  EXPECT_EQ(out->estimates, in.estimates);
  EXPECT_EQ(out->stale_events, in.stale_events);
  EXPECT_EQ(out->deadline_missed, in.deadline_missed);
  EXPECT_EQ(out->dropped_wrong_names, in.dropped_wrong_names);
  EXPECT_EQ(out->dropped_wrong_count, in.dropped_wrong_count);
  EXPECT_EQ(out->dropped_non_finite, in.dropped_non_finite);
  EXPECT_EQ(out->dropped_wrong_length, in.dropped_wrong_length);
  EXPECT_EQ(out->dropped_time_backwards, in.dropped_time_backwards);
  EXPECT_EQ(out->dropped_unknown_frame, in.dropped_unknown_frame);
  EXPECT_EQ(out->estimator_errors, in.estimator_errors);
  EXPECT_EQ(out->cycle_time_last, in.cycle_time_last);
  EXPECT_EQ(out->cycle_time_mean, in.cycle_time_mean);
  EXPECT_EQ(out->cycle_time_max, in.cycle_time_max);
  ASSERT_EQ(out->inputs._length, inputs.size());
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const msg::InputStatus& a = out->inputs._buffer[i];
    EXPECT_STREQ(a.name, inputs[i].name);
    EXPECT_STREQ(a.health, inputs[i].health);
    EXPECT_EQ(a.received, inputs[i].received);
    EXPECT_EQ(a.dropped, inputs[i].dropped);
    EXPECT_EQ(a.age, inputs[i].age);
    EXPECT_EQ(a.writers, inputs[i].writers);
  }
  ASSERT_EQ(out->limbs._length, 1u);
  EXPECT_STREQ(out->limbs._buffer[0].name, "left_arm");
  EXPECT_STREQ(out->limbs._buffer[0].mode, "off");
  ExpectStrings(out->contact_frames, contacts.values, "contact_frames");
  ASSERT_EQ(out->ft_offsets._length, offsets.size());
  for (std::size_t i = 0; i < offsets.size(); ++i) {
    const msg::FtOffsetStatus& a = out->ft_offsets._buffer[i];
    EXPECT_STREQ(a.name, offsets[i].name);
    EXPECT_STREQ(a.status, offsets[i].status);
    EXPECT_EQ(a.offset.force.x, offsets[i].offset.force.x);
    EXPECT_EQ(a.offset.force.y, offsets[i].offset.force.y);
    EXPECT_EQ(a.offset.force.z, offsets[i].offset.force.z);
    EXPECT_EQ(a.offset.torque.x, offsets[i].offset.torque.x);
    EXPECT_EQ(a.offset.torque.y, offsets[i].offset.torque.y);
    EXPECT_EQ(a.offset.torque.z, offsets[i].offset.torque.z);
  }
}

TEST(IdlRoundTrip, Command) {
  std::string command = "set_mode", limb = "left_arm", mode = "torque";
  Strings frames({"root_link", "l_hand", "r_hand"});
  std::vector<double> gains{10.0, 0.5, -1e-9};
  msg::Command in{};
  in.request_id = 0xFFFFFFFFFFFFull;
  in.command = command.data();
  in.limb = limb.data();
  in.mode = mode.data();
  Point(&in.gains, gains.data(), gains.size());
  Point(&in.frames, frames.pointers.data(), frames.pointers.size());
  in.samples = 250;
  Sample<msg::Command> out;
  RoundTrip(19, in, &out);
  EXPECT_EQ(out->request_id, in.request_id);
  EXPECT_STREQ(out->command, "set_mode");
  EXPECT_STREQ(out->limb, "left_arm");
  EXPECT_STREQ(out->mode, "torque");
  ExpectDoubles(out->gains, gains, "gains");
  ExpectStrings(out->frames, frames.values, "frames");
  EXPECT_EQ(out->samples, 250u);
}

TEST(IdlRoundTrip, CommandReply) {
  std::string command = "get_config", reason, result = "robot:\n  model: iCubGenova04\n";
  msg::CommandReply in{7, true, command.data(), reason.data(), result.data()};
  Sample<msg::CommandReply> out;
  RoundTrip(20, in, &out);
  EXPECT_EQ(out->request_id, 7u);
  EXPECT_TRUE(out->success);
  EXPECT_STREQ(out->command, "get_config");
  EXPECT_STREQ(out->reason, "");
  EXPECT_STREQ(out->result, result.c_str());
}

TEST(IdlRoundTrip, TypeNamesAreRos2s) {
  // ROS 2 matches by these exact names; a typo here means no ROS 2 node ever connects.
  EXPECT_STREQ(Type<msg::JointState>::Descriptor()->m_typename,
               "sensor_msgs::msg::dds_::JointState_");
  EXPECT_STREQ(Type<msg::Imu>::Descriptor()->m_typename, "sensor_msgs::msg::dds_::Imu_");
  EXPECT_STREQ(Type<msg::WrenchStamped>::Descriptor()->m_typename,
               "geometry_msgs::msg::dds_::WrenchStamped_");
  EXPECT_STREQ(Type<msg::Float64MultiArray>::Descriptor()->m_typename,
               "std_msgs::msg::dds_::Float64MultiArray_");
  EXPECT_STREQ(Type<msg::Header>::Descriptor()->m_typename, "std_msgs::msg::dds_::Header_");
  EXPECT_STREQ(Type<msg::Time>::Descriptor()->m_typename, "builtin_interfaces::msg::dds_::Time_");
  // Keyless: one instance per topic.
  EXPECT_EQ(Type<msg::JointState>::Descriptor()->m_nkeys, 0u);
  EXPECT_EQ(Type<msg::EstimatorStatus>::Descriptor()->m_nkeys, 0u);
}

TEST(IdlRoundTrip, StampConversion) {
  const StampParts a = ToStamp(12.000000001);
  EXPECT_EQ(a.sec, 12);
  EXPECT_EQ(a.nanosec, 1u);
  const StampParts b = ToStamp(-0.5);
  EXPECT_EQ(b.sec, -1);
  EXPECT_EQ(b.nanosec, 500000000u);
  const StampParts c = ToStamp(0.9999999999);  // rounds up into the next second
  EXPECT_EQ(c.sec, 1);
  EXPECT_EQ(c.nanosec, 0u);
  EXPECT_DOUBLE_EQ(FromStamp(3, 250000000u), 3.25);
}

}  // namespace
}  // namespace wbe::service::dds
