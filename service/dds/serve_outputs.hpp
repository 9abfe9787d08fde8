#pragma once
/// `wbe serve`'s outputs: per-limb tau_e, every joint's torque, one WrenchStamped per active
/// contact, the consolidated estimate, per-limb setpoints and the setpoints_done stamp, each
/// message built in buffers sized at setup (docs/dds.md, "Topics"). The estimate topics are
/// written at their dds.outputs rates (docs/serve_performance.md): every `every` samples, never
/// for 0 (then no writer is created).
///
/// Setup: the constructor and SetContacts (throw DdsError). Cycle: Publish*.

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "service/config.hpp"
#include "service/dds/dds.hpp"
#include "service/dds/messages.hpp"
#include "service/dds/serve_estimate.hpp"
#include "service/dds/serve_log.hpp"
#include "service/dds/types.hpp"
#include "wbe/core/control_cycle.hpp"
#include "wbe/core/estimator.hpp"

namespace wbe::service::dds {

struct Topics;

class ServeOutputs {
 public:
  ServeOutputs(const Participant& participant, const Topics& topics, const Config& config,
               const core::Model& model);

  /// Setup: one writer and message per contact (at start and after set_contacts).
  void SetContacts(std::span<const core::Contact> contacts);
  [[nodiscard]] const std::vector<std::string>& contact_names() const { return contact_names_; }

  /// Cycle: the consolidated <prefix>estimate of `out` (first after the setpoints); `valid`:
  /// the cycle's estimate is usable, `imu_fresh`: its IMU sample was. Counts the sample for
  /// the rates of every estimate topic, so call it once per estimated sample.
  void PublishConsolidated(StampParts stamp, bool valid, bool imu_fresh,
                           const core::EstimatorOutput& out, ServeLog* log);
  /// Cycle: per-limb tau_e, all joint torques and the contact wrenches of `out`, stamped; and
  /// per localised sub-model (estimator.localisation) the located contact: a WrenchStamped on
  /// <prefix>located/<sub-model> (frame_id the link; the force at the located point, so its
  /// moment about the link's origin is p x f) and a PointStamped on .../point (frame_id the
  /// link, m), at the contacts' rate. Nothing located (none, not_point): zeros, frame_id "".
  void PublishEstimate(StampParts stamp, const core::EstimatorOutput& out, ServeLog* log);
  /// Cycle: every limb's joint-space setpoints from `control` (zeros for a limb without a
  /// controller). Float64MultiArray has no header: PublishDone says which sample they answer.
  void PublishSetpoints(const core::ControlCycle& control, ServeLog* log);
  /// Cycle: `stamp` on setpoints_done, after every output of that sample: the lock-step plant
  /// waits for it.
  void PublishDone(StampParts stamp);

  /// The setpoints last published for limb l.
  [[nodiscard]] std::span<const double> setpoints(std::size_t l) const {
    return setpoint_builders_[l]->data();
  }

 private:
  struct ContactOut {
    Writer<msg::WrenchStamped> writer;
    WrenchStampedBuilder builder;
    ContactOut(const Participant& p, const std::string& topic, const QosSpec& qos,
               const std::string& frame)
        : writer(p, topic, qos), builder(frame) {}
  };

  /// One localised sub-model's located contact (messages filled in place; no allocation).
  struct LocatedOut {
    Writer<msg::WrenchStamped> wrench_writer;
    Writer<msg::PointStamped> point_writer;
    msg::WrenchStamped wrench{};
    msg::PointStamped point{};
    LocatedOut(const Participant& p, const std::string& topic, const QosSpec& qos)
        : wrench_writer(p, topic, qos), point_writer(p, topic + "/point", qos) {}
  };
  /// Cycle: publishes out.located.
  void PublishLocated(StampParts stamp, const core::EstimatorOutput& out);

  /// Cycle: whether a topic written every `every` samples is due at the current sample.
  [[nodiscard]] bool Due(int every) const {
    return every > 0 && (sample_ - 1) % static_cast<std::uint64_t>(every) == 0;
  }

  const Participant& participant_;
  const Topics& topics_;
  const core::Model& model_;
  QosSpec qos_;
  // Every how many samples each estimate topic is written (0: never); dds.outputs.
  int estimate_every_ = 1, torques_every_ = 1, limbs_every_ = 1, contacts_every_ = 1;
  std::uint64_t sample_ = 0;  ///< estimated samples so far
  Writer<msg::Estimate> estimate_writer_;
  std::unique_ptr<EstimateBuilder> estimate_builder_;
  Writer<msg::JointState> torque_writer_;
  std::unique_ptr<JointStateBuilder> torque_builder_;
  std::vector<Writer<msg::JointState>> limb_writers_;
  std::vector<std::unique_ptr<JointStateBuilder>> limb_builders_;
  std::vector<std::vector<int>> limb_joints_;  ///< per limb: model joint indices
  std::vector<Writer<msg::Float64MultiArray>> setpoint_writers_;
  std::vector<std::unique_ptr<Float64ArrayBuilder>> setpoint_builders_;
  std::vector<std::unique_ptr<ContactOut>> contacts_;
  std::vector<std::string> contact_names_;
  std::vector<std::unique_ptr<LocatedOut>> located_;  ///< in EstimatorOutput::located order
  Writer<msg::Header> done_writer_;
  char empty_[1] = "";
  msg::Header done_{{0, 0u}, empty_};
};

}  // namespace wbe::service::dds
