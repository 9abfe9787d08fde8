#include "service/dds/messages.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>

namespace wbe::service::dds {

std::string_view ToString(InputFault fault) {
  switch (fault) {
    case InputFault::kNone:
      return "ok";
    case InputFault::kWrongNames:
      return "wrong joint names";
    case InputFault::kWrongCount:
      return "wrong joint count";
    case InputFault::kNonFinite:
      return "non-finite value";
    case InputFault::kWrongLength:
      return "wrong vector length";
    case InputFault::kTimeBackwards:
      return "time not after the previous sample";
    case InputFault::kUnknownFrame:
      return "unexpected frame_id";
  }
  return "unknown";
}

namespace {

bool Equal(const char* a, const std::string& b) {
  return a != nullptr && std::strcmp(a, b.c_str()) == 0;
}

bool AllFinite(const double* v, std::uint32_t n) {
  for (std::uint32_t i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) {
      return false;
    }
  }
  return true;
}

bool Finite(const msg::Vector3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

/// A stamp whose nanosec is out of range is treated as non-finite (not a valid time).
bool ValidStamp(const msg::Header& h) { return h.stamp.nanosec < 1000000000u; }

template <class Seq>
void PointAt(Seq* seq, decltype(seq->_buffer) buffer, std::size_t n) {
  seq->_maximum = static_cast<std::uint32_t>(n);
  seq->_length = static_cast<std::uint32_t>(n);
  seq->_buffer = n == 0 ? nullptr : buffer;
  seq->_release = false;
}

}  // namespace

JointNameMap::JointNameMap(const core::Model& model)
    : order_(model.nq()), seen_(model.nq(), -1) {
  for (const core::Joint& j : model.joints()) {
    names_.push_back(j.name);
  }
  for (int i = 0; i < model.nq(); ++i) {
    order_[i] = i;
  }
}

InputFault JointNameMap::Map(const dds_sequence_string& names) {
  const std::uint32_t n = names._length;
  if (n != names_.size()) {
    return InputFault::kWrongCount;
  }
  bool cached = true;
  for (std::uint32_t i = 0; i < n && cached; ++i) {
    cached = Equal(names._buffer[i], names_[order_[i]]);
  }
  if (cached) {
    return InputFault::kNone;
  }
  for (int& s : seen_) {
    s = -1;
  }
  for (std::uint32_t i = 0; i < n; ++i) {
    int found = -1;
    for (std::size_t j = 0; j < names_.size(); ++j) {
      if (Equal(names._buffer[i], names_[j])) {
        found = static_cast<int>(j);
        break;
      }
    }
    if (found < 0 || seen_[found] >= 0) {
      for (std::uint32_t k = 0; k < n; ++k) {  // keep the cache's indices valid
        order_[k] = static_cast<int>(k);
      }
      return InputFault::kWrongNames;
    }
    seen_[found] = static_cast<int>(i);
    order_[i] = found;
  }
  return InputFault::kNone;
}

JointStateParser::JointStateParser(const core::Model& model, bool need_velocity)
    : names_(model), need_velocity_(need_velocity) {}

InputFault JointStateParser::Parse(const msg::JointState& m, StampParts previous, core::VecX* q,
                                   core::VecX* dq, bool* has_velocity) {
  if (const InputFault fault = names_.Map(m.name); fault != InputFault::kNone) {
    return fault;
  }
  const std::uint32_t n = m.name._length;
  const bool velocity = m.velocity._length != 0;
  if (m.position._length != n || (velocity && m.velocity._length != n) ||
      (!velocity && need_velocity_)) {
    return InputFault::kWrongLength;
  }
  if (!ValidStamp(m.header) || !AllFinite(m.position._buffer, n) ||
      (velocity && !AllFinite(m.velocity._buffer, n))) {
    return InputFault::kNonFinite;
  }
  if (!After(PartsOf(m.header), previous)) {
    return InputFault::kTimeBackwards;
  }
  for (std::uint32_t i = 0; i < n; ++i) {
    (*q)[names_.model_index(i)] = m.position._buffer[i];
  }
  if (velocity) {
    for (std::uint32_t i = 0; i < n; ++i) {
      (*dq)[names_.model_index(i)] = m.velocity._buffer[i];
    }
  }
  *has_velocity = velocity;
  return InputFault::kNone;
}

JointAccelerationParser::JointAccelerationParser(const core::Model& model) : names_(model) {}

InputFault JointAccelerationParser::Parse(const msg::DynamicJointState& m, StampParts previous,
                                          core::VecX* ddq) {
  if (const InputFault fault = names_.Map(m.joint_names); fault != InputFault::kNone) {
    return fault;
  }
  const std::uint32_t n = m.joint_names._length;
  if (m.interface_values._length != n) {
    return InputFault::kWrongLength;
  }
  if (!ValidStamp(m.header)) {
    return InputFault::kNonFinite;
  }
  if (!After(PartsOf(m.header), previous)) {
    return InputFault::kTimeBackwards;
  }
  // Validate everything before writing: a bad message leaves ddq untouched.
  for (std::uint32_t i = 0; i < n; ++i) {
    const msg::InterfaceValue& v = m.interface_values._buffer[i];
    if (v.values._length != v.interface_names._length) {
      return InputFault::kWrongLength;
    }
    bool found = false;
    for (std::uint32_t k = 0; k < v.interface_names._length && !found; ++k) {
      if (v.interface_names._buffer[k] != nullptr &&
          std::strcmp(v.interface_names._buffer[k], "acceleration") == 0) {
        if (!std::isfinite(v.values._buffer[k])) {
          return InputFault::kNonFinite;
        }
        found = true;
      }
    }
    if (!found) {
      return InputFault::kWrongLength;
    }
  }
  for (std::uint32_t i = 0; i < n; ++i) {
    const msg::InterfaceValue& v = m.interface_values._buffer[i];
    for (std::uint32_t k = 0; k < v.interface_names._length; ++k) {
      if (v.interface_names._buffer[k] != nullptr &&
          std::strcmp(v.interface_names._buffer[k], "acceleration") == 0) {
        (*ddq)[names_.model_index(i)] = v.values._buffer[k];
        break;
      }
    }
  }
  return InputFault::kNone;
}

DynamicJointStateBuilder::DynamicJointStateBuilder(std::vector<std::string> joints,
                                                   std::vector<std::string> interfaces)
    : joints_(std::move(joints)), interfaces_(std::move(interfaces)) {
  for (std::string& s : joints_) {
    joint_ptrs_.push_back(s.data());
  }
  for (std::string& s : interfaces_) {
    interface_ptrs_.push_back(s.data());
  }
  values_.assign(joints_.size() * interfaces_.size(), 0.0);
  per_joint_.resize(joints_.size());
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    PointAt(&per_joint_[j].interface_names, interface_ptrs_.data(), interface_ptrs_.size());
    PointAt(&per_joint_[j].values, values_.data() + j * interfaces_.size(), interfaces_.size());
  }
  message_.header.frame_id = empty_;
  PointAt(&message_.joint_names, joint_ptrs_.data(), joint_ptrs_.size());
  PointAt(&message_.interface_values, per_joint_.data(), per_joint_.size());
}

WrenchParser::WrenchParser(const core::Model& model, core::SensorIndex sensor) {
  if (sensor < 0 || sensor >= static_cast<int>(model.sensors().size())) {
    throw std::invalid_argument("F/T sensor index " + std::to_string(sensor) + " out of range");
  }
  const core::FtSensor& s = model.sensors()[sensor];
  sensor_name_ = s.name;
  frame_name_ = s.frame >= 0 ? model.frames()[s.frame].name : s.child_link;
}

InputFault WrenchParser::Parse(const msg::WrenchStamped& m, StampParts previous,
                               core::Vec6* wrench) const {
  const char* frame = m.header.frame_id;
  if (frame != nullptr && frame[0] != '\0' && !Equal(frame, sensor_name_) &&
      !Equal(frame, frame_name_)) {
    return InputFault::kUnknownFrame;
  }
  if (!ValidStamp(m.header) || !Finite(m.wrench.force) || !Finite(m.wrench.torque)) {
    return InputFault::kNonFinite;
  }
  if (!After(PartsOf(m.header), previous)) {
    return InputFault::kTimeBackwards;
  }
  *wrench << m.wrench.force.x, m.wrench.force.y, m.wrench.force.z, m.wrench.torque.x,
      m.wrench.torque.y, m.wrench.torque.z;
  return InputFault::kNone;
}

InputFault ParseImu(const msg::Imu& m, StampParts previous, std::string_view frame,
                    core::Vec3* proper_acceleration, core::Vec3* angular_velocity) {
  const char* id = m.header.frame_id;
  if (id != nullptr && id[0] != '\0' && frame != id) {
    return InputFault::kUnknownFrame;
  }
  if (!ValidStamp(m.header) || !Finite(m.linear_acceleration) || !Finite(m.angular_velocity)) {
    return InputFault::kNonFinite;
  }
  if (!After(PartsOf(m.header), previous)) {
    return InputFault::kTimeBackwards;
  }
  *proper_acceleration << m.linear_acceleration.x, m.linear_acceleration.y,
      m.linear_acceleration.z;
  *angular_velocity << m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z;
  return InputFault::kNone;
}

InputFault ParseImuAcceleration(const msg::AccelStamped& m, StampParts previous,
                                std::string_view frame, core::Vec3* angular_acceleration) {
  const char* id = m.header.frame_id;
  if (id != nullptr && id[0] != '\0' && frame != id) {
    return InputFault::kUnknownFrame;
  }
  if (!ValidStamp(m.header) || !Finite(m.accel.angular)) {
    return InputFault::kNonFinite;
  }
  if (!After(PartsOf(m.header), previous)) {
    return InputFault::kTimeBackwards;
  }
  *angular_acceleration << m.accel.angular.x, m.accel.angular.y, m.accel.angular.z;
  return InputFault::kNone;
}

JointStateBuilder::JointStateBuilder(std::vector<std::string> names, bool position, bool velocity,
                                     bool effort, std::string frame_id)
    : names_(std::move(names)), frame_id_(std::move(frame_id)) {
  const std::size_t n = names_.size();
  for (std::string& s : names_) {
    name_ptrs_.push_back(s.data());
  }
  position_.assign(position ? n : 0, 0.0);
  velocity_.assign(velocity ? n : 0, 0.0);
  effort_.assign(effort ? n : 0, 0.0);
  message_.header.frame_id = frame_id_.data();
  PointAt(&message_.name, name_ptrs_.data(), n);
  PointAt(&message_.position, position_.data(), position_.size());
  PointAt(&message_.velocity, velocity_.data(), velocity_.size());
  PointAt(&message_.effort, effort_.data(), effort_.size());
}

WrenchStampedBuilder::WrenchStampedBuilder(std::string frame_id) : frame_id_(std::move(frame_id)) {
  message_.header.frame_id = frame_id_.data();
}

void WrenchStampedBuilder::Set(StampParts stamp, const core::Vec6& w) {
  message_.header.stamp = {stamp.sec, stamp.nanosec};
  message_.wrench.force = {w[0], w[1], w[2]};
  message_.wrench.torque = {w[3], w[4], w[5]};
}

Float64ArrayBuilder::Float64ArrayBuilder(std::string label, int size)
    : label_(std::move(label)), data_(size, 0.0) {
  if (size < 0) {
    throw std::invalid_argument("Float64MultiArray '" + label_ + "': negative size");
  }
  dimension_.label = label_.data();
  dimension_.size = static_cast<std::uint32_t>(size);
  dimension_.stride = static_cast<std::uint32_t>(size);
  PointAt(&message_.layout.dim, &dimension_, 1);
  message_.layout.data_offset = 0;
  PointAt(&message_.data, data_.data(), data_.size());
}

bool ParseFloat64Array(const msg::Float64MultiArray& m, std::span<double> out) {
  if (m.data._length != out.size() || !AllFinite(m.data._buffer, m.data._length)) {
    return false;
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = m.data._buffer[i];
  }
  return true;
}

}  // namespace wbe::service::dds
