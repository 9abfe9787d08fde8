#pragma once
/// The idlc-generated C types of idl/ros2.idl and idl/wbe.idl, made usable with the templates
/// of dds.hpp: Type<T>::Descriptor() names each one's topic descriptor. Short aliases:
/// msg::JointState is sensor_msgs::msg::dds_::JointState_ and so on.

#include "ros2.h"
#include "wbe.h"
#include "service/dds/dds.hpp"

namespace wbe::service::dds {

namespace msg {
using Time = builtin_interfaces_msg_dds__Time_;
using Header = std_msgs_msg_dds__Header_;
using Float64MultiArray = std_msgs_msg_dds__Float64MultiArray_;
using MultiArrayDimension = std_msgs_msg_dds__MultiArrayDimension_;
using Vector3 = geometry_msgs_msg_dds__Vector3_;
using Quaternion = geometry_msgs_msg_dds__Quaternion_;
using Wrench = geometry_msgs_msg_dds__Wrench_;
using WrenchStamped = geometry_msgs_msg_dds__WrenchStamped_;
using AccelStamped = geometry_msgs_msg_dds__AccelStamped_;
using PointStamped = geometry_msgs_msg_dds__PointStamped_;
using JointState = sensor_msgs_msg_dds__JointState_;
using Imu = sensor_msgs_msg_dds__Imu_;
using InterfaceValue = control_msgs_msg_dds__InterfaceValue_;
using DynamicJointState = control_msgs_msg_dds__DynamicJointState_;
using KeyValue = diagnostic_msgs_msg_dds__KeyValue_;
using DiagnosticStatus = diagnostic_msgs_msg_dds__DiagnosticStatus_;
using DiagnosticArray = diagnostic_msgs_msg_dds__DiagnosticArray_;
using InputStatus = wbe_msg_dds__InputStatus_;
using LimbStatus = wbe_msg_dds__LimbStatus_;
using FtOffsetStatus = wbe_msg_dds__FtOffsetStatus_;
using EstimatorStatus = wbe_msg_dds__EstimatorStatus_;
using Command = wbe_msg_dds__Command_;
using CommandReply = wbe_msg_dds__CommandReply_;
}  // namespace msg

#define WBE_DDS_TYPE(T, DESC)                                                   \
  template <>                                                                   \
  struct Type<T> {                                                              \
    static const dds_topic_descriptor_t* Descriptor() { return &DESC; }         \
  };
WBE_DDS_TYPE(msg::Time, builtin_interfaces_msg_dds__Time__desc)
WBE_DDS_TYPE(msg::Header, std_msgs_msg_dds__Header__desc)
WBE_DDS_TYPE(msg::Float64MultiArray, std_msgs_msg_dds__Float64MultiArray__desc)
WBE_DDS_TYPE(msg::Vector3, geometry_msgs_msg_dds__Vector3__desc)
WBE_DDS_TYPE(msg::Quaternion, geometry_msgs_msg_dds__Quaternion__desc)
WBE_DDS_TYPE(msg::Wrench, geometry_msgs_msg_dds__Wrench__desc)
WBE_DDS_TYPE(msg::WrenchStamped, geometry_msgs_msg_dds__WrenchStamped__desc)
WBE_DDS_TYPE(msg::AccelStamped, geometry_msgs_msg_dds__AccelStamped__desc)
WBE_DDS_TYPE(msg::PointStamped, geometry_msgs_msg_dds__PointStamped__desc)
WBE_DDS_TYPE(msg::JointState, sensor_msgs_msg_dds__JointState__desc)
WBE_DDS_TYPE(msg::Imu, sensor_msgs_msg_dds__Imu__desc)
WBE_DDS_TYPE(msg::DynamicJointState, control_msgs_msg_dds__DynamicJointState__desc)
WBE_DDS_TYPE(msg::DiagnosticArray, diagnostic_msgs_msg_dds__DiagnosticArray__desc)
WBE_DDS_TYPE(msg::EstimatorStatus, wbe_msg_dds__EstimatorStatus__desc)
WBE_DDS_TYPE(msg::Command, wbe_msg_dds__Command__desc)
WBE_DDS_TYPE(msg::CommandReply, wbe_msg_dds__CommandReply__desc)
#undef WBE_DDS_TYPE

}  // namespace wbe::service::dds
