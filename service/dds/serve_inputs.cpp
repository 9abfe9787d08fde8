#include "service/dds/serve_inputs.hpp"

#include "service/dds/serve.hpp"

namespace wbe::service::dds {

ServeInputs::ServeInputs(const Participant& participant, const Topics& topics,
                         const Config& config, const core::Model& model, WaitSet* waitset)
    : imu_frame_(config.estimator.imu_frame.empty() ? model.base_link()
                                                    : config.estimator.imu_frame),
      joint_reader_(participant, topics.joint_states, InputQos(config.dds)),
      imu_reader_(participant, topics.imu, InputQos(config.dds)),
      accel_reader_(participant, topics.joint_accelerations, InputQos(config.dds)),
      imu_accel_reader_(participant, topics.imu_acceleration, InputQos(config.dds)),
      joint_parser_(model, config.estimator.derivatives == core::DerivativeSource::kInput),
      accel_parser_(model),
      accel_(core::VecX::Zero(model.nq())),
      accel_scratch_(core::VecX::Zero(model.nq())) {
  const std::size_t nsensors = model.sensors().size();
  for (std::size_t s = 0; s < nsensors; ++s) {
    ft_readers_.emplace_back(participant, topics.ft[s], InputQos(config.dds));
    ft_parsers_.emplace_back(model, static_cast<core::SensorIndex>(s));
  }
  ft_stamp_.assign(nsensors, kNoStamp);
  ft_received_.assign(nsensors, false);
  names_.push_back("joint_states");
  names_.push_back("imu");
  for (const core::FtSensor& s : model.sensors()) {
    names_.push_back(s.name);
  }
  names_.push_back("joint_accelerations");
  names_.push_back("imu_acceleration");
  received_.assign(names_.size(), 0);
  dropped_.assign(names_.size(), 0);
  waitset->Attach(joint_reader_);
  waitset->Attach(imu_reader_);
  waitset->Attach(accel_reader_);
  waitset->Attach(imu_accel_reader_);
  for (const auto& r : ft_readers_) {
    waitset->Attach(r);
  }
}

int ServeInputs::matched(std::size_t i) const {
  if (i == kJoint) {
    return joint_reader_.matched();
  }
  if (i == kImu) {
    return imu_reader_.matched();
  }
  if (i == acceleration_index()) {
    return accel_reader_.matched();
  }
  if (i == imu_acceleration_index()) {
    return imu_accel_reader_.matched();
  }
  return ft_readers_[i - kFirstFt].matched();
}

void ServeInputs::Drop(std::size_t input, InputFault fault, const char* topic,
                       ServiceCounters* counters, ServeLog* log) {
  ++dropped_[input];
  ++counters->dropped[static_cast<std::size_t>(fault)];
  const std::string_view why = ToString(fault);
  log->Line(static_cast<std::size_t>(fault), "dropped a sample on %s: %.*s", topic,
            static_cast<int>(why.size()), why.data());
}

void ServeInputs::DrainSensors(bool restart, core::CycleInputs* cycle,
                               ServiceCounters* counters, ServeLog* log) {
  dds_sample_info_t info{};
  // The IMU's angular acceleration first: a bridge writes it before the IMU sample it belongs to.
  const std::size_t ia = imu_acceleration_index();
  while (imu_accel_reader_.Take(&imu_accel_sample_, &info) == 1) {
    ++received_[ia];
    const InputFault fault = ParseImuAcceleration(
        *imu_accel_sample_, imu_accel_received_ && !restart ? imu_accel_stamp_ : kNoStamp,
        imu_frame_, &imu_accel_scratch_);
    if (fault != InputFault::kNone) {
      Drop(ia, fault, imu_accel_reader_.topic_name().c_str(), counters, log);
      continue;
    }
    imu_accel_ = imu_accel_scratch_;
    imu_accel_stamp_ = PartsOf(imu_accel_sample_->header);
    imu_accel_t_ = SecondsOf(imu_accel_sample_->header);
    imu_accel_received_ = true;
  }
  while (imu_reader_.Take(&imu_sample_, &info) == 1) {
    ++received_[kImu];
    if (restart && imu_received_ && !After(PartsOf(imu_sample_->header), imu_stamp_)) {
      imu_received_ = false;  // a source that restarted its clock: start over
    }
    const InputFault fault = ParseImu(*imu_sample_, imu_received_ ? imu_stamp_ : kNoStamp,
                                      imu_frame_, &acc_, &gyro_);
    if (fault != InputFault::kNone) {
      Drop(kImu, fault, imu_reader_.topic_name().c_str(), counters, log);
      continue;
    }
    imu_t_ = SecondsOf(imu_sample_->header);
    imu_stamp_ = PartsOf(imu_sample_->header);
    imu_received_ = true;
    // sensor_msgs/Imu carries no angular acceleration: from <input_prefix>imu_acceleration when
    // a sample with this stamp came, else the cycle differentiates the rate.
    const bool carried = imu_accel_received_ && imu_accel_stamp_.sec == imu_stamp_.sec &&
                         imu_accel_stamp_.nanosec == imu_stamp_.nanosec;
    cycle->PushImu(imu_t_, acc_, gyro_, carried ? &imu_accel_ : nullptr);
  }
  const std::size_t a = acceleration_index();
  while (accel_reader_.Take(&accel_sample_, &info) == 1) {
    ++received_[a];
    const InputFault fault = accel_parser_.Parse(
        *accel_sample_, accel_received_ && !restart ? accel_stamp_ : kNoStamp, &accel_scratch_);
    if (fault != InputFault::kNone) {
      Drop(a, fault, accel_reader_.topic_name().c_str(), counters, log);
      continue;
    }
    accel_.swap(accel_scratch_);
    accel_stamp_ = PartsOf(accel_sample_->header);
    accel_t_ = SecondsOf(accel_sample_->header);
    accel_received_ = true;
  }
  for (std::size_t s = 0; s < ft_readers_.size(); ++s) {
    while (ft_readers_[s].Take(&ft_sample_, &info) == 1) {
      ++received_[kFirstFt + s];
      const InputFault fault = ft_parsers_[s].Parse(
          *ft_sample_, ft_received_[s] && !restart ? ft_stamp_[s] : kNoStamp, &wrench_);
      if (fault != InputFault::kNone) {
        Drop(kFirstFt + s, fault, ft_readers_[s].topic_name().c_str(), counters, log);
        continue;
      }
      ft_stamp_[s] = PartsOf(ft_sample_->header);
      ft_received_[s] = true;
      cycle->PushFt(static_cast<core::SensorIndex>(s), SecondsOf(ft_sample_->header), wrench_);
    }
  }
}

bool ServeInputs::TakeJointState() {
  dds_sample_info_t info{};
  if (joint_reader_.Take(&joint_sample_, &info) != 1) {
    return false;
  }
  ++received_[kJoint];
  return true;
}

bool ServeInputs::ParseJointState(StampParts previous, core::VecX* q, core::VecX* dq,
                                  ServiceCounters* counters, ServeLog* log) {
  bool has_velocity = false;
  const InputFault fault = joint_parser_.Parse(*joint_sample_, previous, q, dq, &has_velocity);
  if (fault != InputFault::kNone) {
    Drop(kJoint, fault, joint_reader_.topic_name().c_str(), counters, log);
    return false;
  }
  return true;
}

bool ServeInputs::AccelerationsFor(StampParts stamp, core::VecX* ddq) const {
  if (!accel_received_ || accel_stamp_.sec != stamp.sec || accel_stamp_.nanosec != stamp.nanosec) {
    return false;
  }
  *ddq = accel_;
  return true;
}

void ServeInputs::Restart(StampParts stamp) {
  if (accel_received_ && After(accel_stamp_, stamp)) {
    accel_received_ = false;
  }
  if (imu_accel_received_ && After(imu_accel_stamp_, stamp)) {
    imu_accel_received_ = false;
  }
  for (std::size_t s = 0; s < ft_stamp_.size(); ++s) {
    if (ft_received_[s] && After(ft_stamp_[s], stamp)) {
      ft_received_[s] = false;
    }
  }
}

}  // namespace wbe::service::dds
