#include "service/mcap/ros2_messages.hpp"

#include <map>

#include "service/mcap/cdr.hpp"

namespace wbe::service::mcap {

namespace {

// Field lists of the ROS 2 interfaces (the interface definitions' fields, without their
// comments), and the order in which dependencies follow.
constexpr std::string_view kTime = "int32 sec\nuint32 nanosec\n";
constexpr std::string_view kHeader = "builtin_interfaces/Time stamp\nstring frame_id\n";
constexpr std::string_view kVector3 = "float64 x\nfloat64 y\nfloat64 z\n";
constexpr std::string_view kQuaternion =
    "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n";
constexpr std::string_view kWrench = "Vector3 force\nVector3 torque\n";
constexpr std::string_view kWrenchStamped = "std_msgs/Header header\nWrench wrench\n";
constexpr std::string_view kPoint = "float64 x\nfloat64 y\nfloat64 z\n";
constexpr std::string_view kPointStamped = "std_msgs/Header header\nPoint point\n";
constexpr std::string_view kJointState =
    "std_msgs/Header header\n\nstring[] name\nfloat64[] position\nfloat64[] velocity\n"
    "float64[] effort\n";
constexpr std::string_view kImu =
    "std_msgs/Header header\n\ngeometry_msgs/Quaternion orientation\n"
    "float64[9] orientation_covariance\n\ngeometry_msgs/Vector3 angular_velocity\n"
    "float64[9] angular_velocity_covariance\n\ngeometry_msgs/Vector3 linear_acceleration\n"
    "float64[9] linear_acceleration_covariance\n";

constexpr std::string_view kAccel = "Vector3 linear\nVector3 angular\n";
constexpr std::string_view kAccelStamped = "std_msgs/Header header\nAccel accel\n";
constexpr std::string_view kDimension = "string label\nuint32 size\nuint32 stride\n";
constexpr std::string_view kLayout = "MultiArrayDimension[] dim\nuint32 data_offset\n";
constexpr std::string_view kFloat64MultiArray = "MultiArrayLayout layout\nfloat64[] data\n";
constexpr std::string_view kInterfaceValue = "string[] interface_names\nfloat64[] values\n";
constexpr std::string_view kDynamicJointState =
    "std_msgs/Header header\nstring[] joint_names\nInterfaceValue[] interface_values\n";
// wbe's own types (idl/wbe.idl) in .msg form, so that ROS 2 tools decode them too.
constexpr std::string_view kInputStatus =
    "string name\nstring health\nuint64 received\nuint64 dropped\nfloat64 age\n"
    "int32 writers\n";
constexpr std::string_view kLimbStatus = "string name\nstring mode\n";
constexpr std::string_view kEstimatorStatus =
    "std_msgs/Header header\nuint64 status_number\nbool estimates_valid\nbool inputs_stale\n"
    "uint64 estimates\nuint64 stale_events\nuint64 deadline_missed\n"
    "uint64 dropped_wrong_names\nuint64 dropped_wrong_count\nuint64 dropped_non_finite\n"
    "uint64 dropped_wrong_length\nuint64 dropped_time_backwards\n"
    "uint64 dropped_unknown_frame\nuint64 estimator_errors\nfloat64 cycle_time_last\n"
    "float64 cycle_time_mean\nfloat64 cycle_time_max\nInputStatus[] inputs\n"
    "LimbStatus[] limbs\nstring[] contact_frames\nstring setpoints\nuint64 late_samples\n"
    "uint64 holds\nuint64 ramps\nFtOffsetStatus[] ft_offsets\n";
constexpr std::string_view kFtOffsetStatus =
    "string name\nstring status\ngeometry_msgs/Wrench offset\n";
// idl/estimate.idl: the consolidated estimate (rt/wbe/estimate).
constexpr std::string_view kEstimate =
    "std_msgs/Header header\nbool valid\nbool imu_fresh\nuint64 sample\n"
    "float64[] joint_torques\nfloat64[] external_joint_torques\nbool[] joint_valid\n"
    "string[] sensors\nuint8[] sensor_health\nstring[] contact_frames\n"
    "geometry_msgs/Wrench[] contact_wrenches\n";
constexpr std::string_view kCommand =
    "uint64 request_id\nstring command\nstring limb\nstring mode\nfloat64[] gains\n"
    "string[] frames\nuint32 samples\n";
constexpr std::string_view kCommandReply =
    "uint64 request_id\nbool success\nstring command\nstring reason\nstring result\n";

// diagnostic_msgs (ROS 2's /diagnostics), with the level constants as in the interface.
constexpr std::string_view kKeyValue = "string key\nstring value\n";
constexpr std::string_view kDiagnosticStatus =
    "byte OK=0\nbyte WARN=1\nbyte ERROR=2\nbyte STALE=3\n\nbyte level\nstring name\n"
    "string message\nstring hardware_id\nKeyValue[] values\n";
constexpr std::string_view kDiagnosticArray =
    "std_msgs/Header header\nDiagnosticStatus[] status\n";

std::string Dependency(std::string_view name, std::string_view text) {
  return std::string(80, '=') + "\nMSG: " + std::string(name) + "\n" + std::string(text);
}

const std::map<std::string, std::string, std::less<>>& Definitions() {
  static const std::map<std::string, std::string, std::less<>> kDefinitions = {
      {"sensor_msgs/msg/JointState",
       std::string(kJointState) + Dependency("std_msgs/msg/Header", kHeader) +
           Dependency("builtin_interfaces/msg/Time", kTime)},
      {"sensor_msgs/msg/Imu",
       std::string(kImu) + Dependency("std_msgs/msg/Header", kHeader) +
           Dependency("builtin_interfaces/msg/Time", kTime) +
           Dependency("geometry_msgs/msg/Quaternion", kQuaternion) +
           Dependency("geometry_msgs/msg/Vector3", kVector3)},
      {"geometry_msgs/msg/WrenchStamped",
       std::string(kWrenchStamped) + Dependency("std_msgs/msg/Header", kHeader) +
           Dependency("builtin_interfaces/msg/Time", kTime) +
           Dependency("geometry_msgs/msg/Wrench", kWrench) +
           Dependency("geometry_msgs/msg/Vector3", kVector3)},
      {"geometry_msgs/msg/PointStamped",
       std::string(kPointStamped) + Dependency("std_msgs/msg/Header", kHeader) +
           Dependency("builtin_interfaces/msg/Time", kTime) +
           Dependency("geometry_msgs/msg/Point", kPoint)},
      {"geometry_msgs/msg/AccelStamped",
       std::string(kAccelStamped) + Dependency("std_msgs/msg/Header", kHeader) +
           Dependency("builtin_interfaces/msg/Time", kTime) +
           Dependency("geometry_msgs/msg/Accel", kAccel) +
           Dependency("geometry_msgs/msg/Vector3", kVector3)},
      {"std_msgs/msg/Header",
       std::string(kHeader) + Dependency("builtin_interfaces/msg/Time", kTime)},
      {"std_msgs/msg/Float64MultiArray",
       std::string(kFloat64MultiArray) + Dependency("std_msgs/msg/MultiArrayLayout", kLayout) +
           Dependency("std_msgs/msg/MultiArrayDimension", kDimension)},
      {"control_msgs/msg/DynamicJointState",
       std::string(kDynamicJointState) + Dependency("std_msgs/msg/Header", kHeader) +
           Dependency("builtin_interfaces/msg/Time", kTime) +
           Dependency("control_msgs/msg/InterfaceValue", kInterfaceValue)},
      {"wbe/msg/EstimatorStatus",
       std::string(kEstimatorStatus) + Dependency("std_msgs/msg/Header", kHeader) +
           Dependency("builtin_interfaces/msg/Time", kTime) +
           Dependency("wbe/msg/InputStatus", kInputStatus) +
           Dependency("wbe/msg/LimbStatus", kLimbStatus) +
           Dependency("wbe/msg/FtOffsetStatus", kFtOffsetStatus) +
           Dependency("geometry_msgs/msg/Wrench", kWrench) +
           Dependency("geometry_msgs/msg/Vector3", kVector3)},
      {"wbe/msg/Estimate",
       std::string(kEstimate) + Dependency("std_msgs/msg/Header", kHeader) +
           Dependency("builtin_interfaces/msg/Time", kTime) +
           Dependency("geometry_msgs/msg/Wrench", kWrench) +
           Dependency("geometry_msgs/msg/Vector3", kVector3)},
      {"diagnostic_msgs/msg/DiagnosticArray",
       std::string(kDiagnosticArray) + Dependency("std_msgs/msg/Header", kHeader) +
           Dependency("builtin_interfaces/msg/Time", kTime) +
           Dependency("diagnostic_msgs/msg/DiagnosticStatus", kDiagnosticStatus) +
           Dependency("diagnostic_msgs/msg/KeyValue", kKeyValue)},
      {"wbe/msg/Command", std::string(kCommand)},
      {"wbe/msg/CommandReply", std::string(kCommandReply)},
  };
  return kDefinitions;
}

bool ReadHeader(CdrReader* r, std::string* frame_id, dds::msg::Header* header) {
  header->stamp.sec = r->I32();
  header->stamp.nanosec = r->U32();
  const std::string_view frame = r->String();
  if (r->failed()) {
    return false;
  }
  frame_id->assign(frame);
  return true;
}

void WriteHeader(const dds::msg::Header& h, CdrWriter* w) {
  w->I32(h.stamp.sec);
  w->U32(h.stamp.nanosec);
  w->String(h.frame_id == nullptr ? std::string_view() : std::string_view(h.frame_id));
}

bool ReadF64Seq(CdrReader* r, std::vector<double>* out) {
  const std::uint32_t n = r->Count(8);
  if (n > 0) {
    r->AlignF64();
  }
  const std::uint32_t checked = n;
  out->resize(checked);
  for (std::uint32_t i = 0; i < checked && !r->failed(); ++i) {
    (*out)[i] = r->F64();
  }
  return !r->failed();
}

void ReadVector3(CdrReader* r, dds::msg::Vector3* v) {
  v->x = r->F64();
  v->y = r->F64();
  v->z = r->F64();
}

void WriteVector3(const dds::msg::Vector3& v, CdrWriter* w) {
  w->F64(v.x);
  w->F64(v.y);
  w->F64(v.z);
}

}  // namespace

std::string_view Ros2MessageDefinition(std::string_view type) {
  const auto it = Definitions().find(type);
  return it == Definitions().end() ? std::string_view() : std::string_view(it->second);
}

std::string OfferedQosProfiles(bool reliable, int depth) {
  // rosbag2's enumerations: history 1 keep_last; reliability 1 reliable, 2 best_effort;
  // durability 2 volatile; liveliness 1 automatic. Infinite durations as rosbag2 writes them.
  const std::string infinite = "\n    sec: 2147483647\n    nsec: 4294967295";
  return "- history: 1\n  depth: " + std::to_string(depth) +
         "\n  reliability: " + (reliable ? "1" : "2") + "\n  durability: 2\n  deadline:" +
         infinite + "\n  lifespan:" + infinite + "\n  liveliness: 1\n" +
         "  liveliness_lease_duration:" + infinite +
         "\n  avoid_ros_namespace_conventions: false";
}

std::string RosTopicOf(std::string_view dds_topic) {
  if (dds_topic.substr(0, 3) == "rt/") {
    return "/" + std::string(dds_topic.substr(3));
  }
  return dds_topic.substr(0, 1) == "/" ? std::string(dds_topic) : "/" + std::string(dds_topic);
}

bool JointStateDecoder::Decode(const std::uint8_t* data, std::size_t size) {
  CdrReader r(data, size);
  dds::msg::Header header{};
  if (!ReadHeader(&r, &frame_id_, &header)) {
    return false;
  }
  const std::uint32_t n = r.Count(5);  // each name: a u32 length and a NUL at least
  if (r.failed()) {
    return false;
  }
  if (names_.size() < n) {
    names_.resize(n);
  }
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::string_view name = r.String();
    if (r.failed()) {
      return false;
    }
    names_[i].assign(name);
  }
  if (!ReadF64Seq(&r, &position_) || !ReadF64Seq(&r, &velocity_) || !ReadF64Seq(&r, &effort_)) {
    return false;
  }
  name_ptrs_.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    name_ptrs_[i] = names_[i].data();
  }
  message_.header = header;
  message_.header.frame_id = frame_id_.data();
  message_.name = {n, n, name_ptrs_.data(), false};
  const auto seq = [](std::vector<double>& v) {
    const auto len = static_cast<std::uint32_t>(v.size());
    return dds_sequence_double{len, len, v.data(), false};
  };
  message_.position = seq(position_);
  message_.velocity = seq(velocity_);
  message_.effort = seq(effort_);
  return true;
}

bool ImuDecoder::Decode(const std::uint8_t* data, std::size_t size) {
  CdrReader r(data, size);
  dds::msg::Imu m{};
  if (!ReadHeader(&r, &frame_id_, &m.header)) {
    return false;
  }
  m.orientation.x = r.F64();
  m.orientation.y = r.F64();
  m.orientation.z = r.F64();
  m.orientation.w = r.F64();
  for (double& c : m.orientation_covariance) {
    c = r.F64();
  }
  ReadVector3(&r, &m.angular_velocity);
  for (double& c : m.angular_velocity_covariance) {
    c = r.F64();
  }
  ReadVector3(&r, &m.linear_acceleration);
  for (double& c : m.linear_acceleration_covariance) {
    c = r.F64();
  }
  if (r.failed()) {
    return false;
  }
  message_ = m;
  message_.header.frame_id = frame_id_.data();
  return true;
}

bool WrenchStampedDecoder::Decode(const std::uint8_t* data, std::size_t size) {
  CdrReader r(data, size);
  dds::msg::WrenchStamped m{};
  if (!ReadHeader(&r, &frame_id_, &m.header)) {
    return false;
  }
  ReadVector3(&r, &m.wrench.force);
  ReadVector3(&r, &m.wrench.torque);
  if (r.failed()) {
    return false;
  }
  message_ = m;
  message_.header.frame_id = frame_id_.data();
  return true;
}

void EncodeCdr(const dds::msg::JointState& m, std::vector<std::uint8_t>* out) {
  CdrWriter w(out);
  WriteHeader(m.header, &w);
  w.U32(m.name._length);
  for (std::uint32_t i = 0; i < m.name._length; ++i) {
    w.String(m.name._buffer[i]);
  }
  w.F64Seq(m.position._buffer, m.position._length);
  w.F64Seq(m.velocity._buffer, m.velocity._length);
  w.F64Seq(m.effort._buffer, m.effort._length);
}

void EncodeCdr(const dds::msg::Imu& m, std::vector<std::uint8_t>* out) {
  CdrWriter w(out);
  WriteHeader(m.header, &w);
  w.F64(m.orientation.x);
  w.F64(m.orientation.y);
  w.F64(m.orientation.z);
  w.F64(m.orientation.w);
  w.F64Array(m.orientation_covariance, 9);
  WriteVector3(m.angular_velocity, &w);
  w.F64Array(m.angular_velocity_covariance, 9);
  WriteVector3(m.linear_acceleration, &w);
  w.F64Array(m.linear_acceleration_covariance, 9);
}

void EncodeCdr(const dds::msg::WrenchStamped& m, std::vector<std::uint8_t>* out) {
  CdrWriter w(out);
  WriteHeader(m.header, &w);
  WriteVector3(m.wrench.force, &w);
  WriteVector3(m.wrench.torque, &w);
}

}  // namespace wbe::service::mcap
