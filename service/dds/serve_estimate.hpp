#pragma once
/// The consolidated estimate of `wbe serve`: one wbe/msg/Estimate (idl/estimate.idl) per
/// estimated sample on <prefix>estimate, with every joint's torque and tau_e, their validity,
/// each F/T sensor's health and the active contacts' wrenches (docs/serve_performance.md).
///
/// Setup: the constructor and SetContacts (allocate every buffer). Cycle: Set (copies only).

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "estimate.h"
#include "service/dds/dds.hpp"
#include "service/dds/types.hpp"
#include "wbe/core/estimator.hpp"
#include "wbe/core/model.hpp"

namespace wbe::service::dds {

namespace msg {
using Estimate = wbe_msg_dds__Estimate_;
}  // namespace msg

template <>
struct Type<msg::Estimate> {
  static const dds_topic_descriptor_t* Descriptor() { return &wbe_msg_dds__Estimate__desc; }
};

/// Owns one msg::Estimate whose sequences point at buffers sized at setup.
class EstimateBuilder {
 public:
  /// Setup: sized for the model's joints and F/T sensors.
  explicit EstimateBuilder(const core::Model& model);
  EstimateBuilder(const EstimateBuilder&) = delete;
  EstimateBuilder& operator=(const EstimateBuilder&) = delete;

  /// Setup: the active contact frames (EstimatorOutput::contacts order).
  void SetContacts(std::span<const std::string> frames);
  /// Cycle: fills the message from `out` (sizes as at setup; extra contacts are left out).
  void Set(StampParts stamp, bool valid, bool imu_fresh, std::uint64_t sample,
           const core::EstimatorOutput& out);
  [[nodiscard]] const msg::Estimate& message() const { return message_; }

 private:
  std::vector<double> torques_, external_;
  std::unique_ptr<bool[]> joint_valid_;  ///< not vector<bool>: the message needs bool*
  std::vector<std::string> sensors_;
  std::vector<char*> sensor_ptrs_;
  std::vector<std::uint8_t> health_;
  std::vector<std::string> contacts_;
  std::vector<char*> contact_ptrs_;
  std::vector<msg::Wrench> wrenches_;
  char empty_[1] = "";
  msg::Estimate message_{};
};

}  // namespace wbe::service::dds
