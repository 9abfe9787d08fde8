#include "service/dds/serve_estimate.hpp"

#include <algorithm>

namespace wbe::service::dds {

namespace {

template <class Seq, class T>
void PointAt(Seq* seq, T* buffer, std::size_t n) {
  seq->_maximum = static_cast<std::uint32_t>(n);
  seq->_length = static_cast<std::uint32_t>(n);
  seq->_buffer = n == 0 ? nullptr : buffer;
  seq->_release = false;
}

}  // namespace

EstimateBuilder::EstimateBuilder(const core::Model& model)
    : torques_(static_cast<std::size_t>(model.nq()), 0.0),
      external_(static_cast<std::size_t>(model.nq()), 0.0),
      joint_valid_(std::make_unique<bool[]>(static_cast<std::size_t>(model.nq()))),
      health_(model.sensors().size(), 0) {
  for (const core::FtSensor& s : model.sensors()) {
    sensors_.push_back(s.name);
  }
  for (std::string& s : sensors_) {
    sensor_ptrs_.push_back(s.data());
  }
  message_.header.frame_id = empty_;
  const auto nq = static_cast<std::size_t>(model.nq());
  PointAt(&message_.joint_torques, torques_.data(), nq);
  PointAt(&message_.external_joint_torques, external_.data(), nq);
  PointAt(&message_.joint_valid, joint_valid_.get(), nq);
  PointAt(&message_.sensors, sensor_ptrs_.data(), sensor_ptrs_.size());
  PointAt(&message_.sensor_health, health_.data(), health_.size());
  SetContacts({});
}

void EstimateBuilder::SetContacts(std::span<const std::string> frames) {
  contacts_.assign(frames.begin(), frames.end());
  contact_ptrs_.clear();
  for (std::string& c : contacts_) {
    contact_ptrs_.push_back(c.data());
  }
  wrenches_.assign(contacts_.size(), msg::Wrench{});
  PointAt(&message_.contact_frames, contact_ptrs_.data(), contact_ptrs_.size());
  PointAt(&message_.contact_wrenches, wrenches_.data(), wrenches_.size());
}

void EstimateBuilder::Set(StampParts stamp, bool valid, bool imu_fresh, std::uint64_t sample,
                          const core::EstimatorOutput& out) {
  message_.header.stamp = {stamp.sec, stamp.nanosec};
  message_.valid = valid;
  message_.imu_fresh = imu_fresh;
  message_.sample = sample;
  const std::size_t nq = torques_.size();
  for (std::size_t j = 0; j < nq; ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    torques_[j] = out.joint_torques[i];
    external_[j] = out.external_joint_torques[i];
    joint_valid_[j] = out.joint_valid[j];
  }
  for (std::size_t s = 0; s < health_.size(); ++s) {
    health_[s] = static_cast<std::uint8_t>(out.sensor_health[s]);
  }
  const std::size_t n = std::min(wrenches_.size(), out.contact_wrenches.size());
  for (std::size_t k = 0; k < n; ++k) {
    const core::Vec6& w = out.contact_wrenches[k];
    wrenches_[k].force = {w[0], w[1], w[2]};
    wrenches_[k].torque = {w[3], w[4], w[5]};
  }
  message_.contact_wrenches._length = static_cast<std::uint32_t>(n);
  message_.contact_frames._length = static_cast<std::uint32_t>(n);
}

}  // namespace wbe::service::dds
