#include "service/dds/serve_status.hpp"

#include <algorithm>

#include "service/dds/serve.hpp"
#include "service/dds/serve_offsets.hpp"
#include "wbe/core/wire_names.hpp"

namespace wbe::service::dds {

namespace {

// Health and mode strings the status points at: core's one table of wire names
// (wbe/core/wire_names.hpp; static storage, never written through: the C type wants char*),
// and the service's own never_received (not an estimator state).
char* HealthString(core::SensorHealth health) { return const_cast<char*>(core::WireName(health)); }
char* ModeString(core::ControlMode mode) { return const_cast<char*>(core::WireName(mode)); }
char* const kHealthOk = HealthString(core::SensorHealth::kOk);
char* const kHealthStale = HealthString(core::SensorHealth::kStale);
char kHealthNever[] = "never_received";

}  // namespace

ServeStatus::ServeStatus(const Participant& participant, const Topics& topics,
                         const ServeInputs& inputs, const core::ControlCycle& control)
    : writer_(participant, topics.status, StatusQos()) {
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    input_names_.push_back(inputs.name(i));
  }
  input_status_.resize(input_names_.size());
  for (std::size_t i = 0; i < input_names_.size(); ++i) {
    input_status_[i].name = input_names_[i].data();
    input_status_[i].health = kHealthNever;
  }
  for (std::size_t l = 0; l < control.size(); ++l) {
    limb_names_.push_back(control.limb(l).name);
  }
  limb_status_.resize(limb_names_.size());
  for (std::size_t l = 0; l < limb_names_.size(); ++l) {
    limb_status_[l].name = limb_names_[l].data();
    limb_status_[l].mode = ModeString(control.mode(l));
  }
  status_.header.frame_id = empty_;
  status_.inputs = {static_cast<std::uint32_t>(input_status_.size()),
                    static_cast<std::uint32_t>(input_status_.size()), input_status_.data(), false};
  status_.limbs = {static_cast<std::uint32_t>(limb_status_.size()),
                   static_cast<std::uint32_t>(limb_status_.size()), limb_status_.data(), false};
}

void ServeStatus::SetContacts(const std::vector<std::string>& frames) {
  contact_names_ = frames;
  contact_name_ptrs_.clear();
  for (std::string& n : contact_names_) {
    contact_name_ptrs_.push_back(n.data());
  }
  status_.contact_frames = {static_cast<std::uint32_t>(contact_name_ptrs_.size()),
                            static_cast<std::uint32_t>(contact_name_ptrs_.size()),
                            contact_name_ptrs_.data(), false};
}

void ServeStatus::AddCycleTime(double seconds) {
  cycle_last_ = seconds;
  cycle_sum_ += seconds;
  cycle_max_ = std::max(cycle_max_, seconds);
  ++cycle_count_;
}

void ServeStatus::Publish(const ServiceCounters& c, const Latest& latest,
                          const ServeInputs& inputs, const core::CycleInputs& held,
                          const core::EstimatorOutput& out, const core::ControlCycle& control,
                          ServeOffsets* offsets, ServeLog* log) {
  status_.header.stamp = {latest.received ? latest.stamp.sec : 0,
                          latest.received ? latest.stamp.nanosec : 0u};
  status_.status_number = number_++;
  status_.estimates_valid = c.estimates_valid;
  status_.inputs_stale = c.inputs_stale;
  status_.estimates = c.estimates;
  status_.stale_events = c.stale_events;
  status_.deadline_missed = c.sensor_stale_samples;
  status_.dropped_wrong_names = c.dropped[static_cast<int>(InputFault::kWrongNames)];
  status_.dropped_wrong_count = c.dropped[static_cast<int>(InputFault::kWrongCount)];
  status_.dropped_non_finite = c.dropped[static_cast<int>(InputFault::kNonFinite)];
  status_.dropped_wrong_length = c.dropped[static_cast<int>(InputFault::kWrongLength)];
  status_.dropped_time_backwards = c.dropped[static_cast<int>(InputFault::kTimeBackwards)];
  status_.dropped_unknown_frame = c.dropped[static_cast<int>(InputFault::kUnknownFrame)];
  status_.estimator_errors = c.estimator_errors;
  status_.cycle_time_last = cycle_last_;
  status_.cycle_time_mean =
      cycle_count_ > 0 ? cycle_sum_ / static_cast<double>(cycle_count_) : 0.0;
  status_.cycle_time_max = cycle_max_;
  const core::SetpointGuard& guard = control.guard();
  // Static storage (core's string literals), never written through: the C type wants char*.
  status_.setpoints = const_cast<char*>(core::ToString(control.output_state()).data());
  status_.late_samples = guard.counts().late_samples;
  status_.holds = guard.counts().holds;
  status_.ramps = guard.counts().ramps;
  cycle_sum_ = 0.0;
  cycle_max_ = 0.0;
  cycle_count_ = 0;
  for (std::size_t i = 0; i < input_status_.size(); ++i) {
    msg::InputStatus& s = input_status_[i];
    s.received = inputs.received(i);
    s.dropped = inputs.dropped(i);
    bool got = false;
    double t = 0.0;
    if (i == ServeInputs::kJoint) {
      got = latest.received;
      t = latest.t;
      s.health = !got ? kHealthNever : (c.inputs_stale ? kHealthStale : kHealthOk);
    } else if (i == ServeInputs::kImu) {
      got = inputs.imu_received();
      t = inputs.imu_time();
      s.health = !got ? kHealthNever
                      : (latest.t - t > latest.stale_after ? kHealthStale : kHealthOk);
    } else if (i == inputs.acceleration_index() || i == inputs.imu_acceleration_index()) {
      const bool joints = i == inputs.acceleration_index();
      got = joints ? inputs.accelerations_received() : inputs.imu_acceleration_received();
      t = joints ? inputs.accelerations_time() : inputs.imu_acceleration_time();
      s.health = !got ? kHealthNever
                      : (latest.t - t > latest.stale_after ? kHealthStale : kHealthOk);
    } else {
      const std::size_t sensor = i - ServeInputs::kFirstFt;
      got = inputs.ft_received(sensor);
      t = held.ft_time()[sensor];
      s.health = !got ? kHealthNever : HealthString(out.sensor_health[sensor]);
    }
    s.age = got && latest.received ? latest.t - t : -1.0;
    const int writers = inputs.matched(i);
    s.writers = writers >= 0 ? static_cast<std::int32_t>(writers) : -1;
  }
  for (std::size_t l = 0; l < limb_status_.size(); ++l) {
    limb_status_[l].mode = ModeString(control.mode(l));
  }
  if (offsets != nullptr) {
    offsets->FillStatus(&status_);
  }
  if (writer_.Write(status_) < 0) {
    log->Line(LogKey::kPublish, "cannot publish on %s", writer_.topic_name().c_str());
  }
}

}  // namespace wbe::service::dds
