#include "service/dds/serve_diagnostics.hpp"

#include <algorithm>
#include <cstdarg>
#include <cstdio>

#include "service/dds/serve.hpp"
#include "wbe/core/wire_names.hpp"

namespace wbe::service::dds {

namespace {

// The keys of each status (docs/dds.md, "Diagnostics"). Units are in the key where a value
// has one.
enum JointKey { kJTopic, kJReceived, kJDropped, kJRate, kJWriters, kJointKeys };
enum ImuKey { kITopic, kIReceived, kIDropped, kIAge, kIWriters, kImuKeys };
enum FtKey {
  kFTopic,
  kFHealth,
  kFReceived,
  kFDropped,
  kFAge,
  kFSaturated,
  kFNonFinite,
  kFOffsetForce,
  kFOffsetTorque,
  kFOffsetStatus,
  kFtKeys
};
enum EstimatorKey {
  kEValid,
  kEEstimates,
  kERate,
  kEErrors,
  kEStaleEvents,
  kESensorStale,
  kECycleMean,
  kECycleMax,
  kESetpoints,
  kELate,
  kEHolds,
  kERamps,
  kEstimatorKeys
};

const char* Bool(bool b) { return b ? "true" : "false"; }

}  // namespace

ServeDiagnostics::ServeDiagnostics(const Participant& participant, const std::string& topic,
                                   const Topics& topics, const ServeInputs& inputs,
                                   const core::Model& model)
    : writer_(participant, topic, StatusQos()), hardware_id_(model.robot_name()) {
  const std::size_t nft = model.sensors().size();
  joint_ = entries_.size();
  Add("wbe: joint states",
      {"topic", "received", "dropped", "rate [Hz]", "writers"});
  imu_ = entries_.size();
  Add("wbe: IMU", {"topic", "received", "dropped", "age [s]", "writers"});
  first_ft_ = entries_.size();
  for (std::size_t s = 0; s < nft; ++s) {
    sensors_.push_back(model.sensors()[s].name);
    Add("wbe: F/T " + sensors_.back(),
        {"topic", "health", "received", "dropped", "age [s]", "saturated samples",
         "non-finite samples", "offset force [N]", "offset torque [N m]", "offset status"});
  }
  estimator_ = entries_.size();
  Add("wbe: estimator",
      {"estimates valid", "estimates", "rate [Hz]", "estimator errors", "stale events",
       "samples with a stale sensor", "cycle time mean [s]", "cycle time max [s]", "setpoints",
       "late samples", "holds", "ramps"});
  topics_ = {topics.joint_states, topics.imu};
  topics_.insert(topics_.end(), topics.ft.begin(), topics.ft.end());
  // Topics never change: written once.
  std::snprintf(entries_[joint_].values[kJTopic].data(), kText, "%s", topics_[0].c_str());
  std::snprintf(entries_[imu_].values[kITopic].data(), kText, "%s", topics_[1].c_str());
  for (std::size_t s = 0; s < nft; ++s) {
    std::snprintf(entries_[first_ft_ + s].values[kFTopic].data(), kText, "%s",
                  topics_[ServeInputs::kFirstFt + s].c_str());
  }

  // Every pointer into the entries is taken once they are all in place.
  status_.resize(entries_.size());
  for (std::size_t e = 0; e < entries_.size(); ++e) {
    Entry& entry = entries_[e];
    entry.kv.resize(entry.keys.size());
    for (std::size_t k = 0; k < entry.keys.size(); ++k) {
      // Static storage (string literals), never written through: the C type wants char*.
      entry.kv[k].key = const_cast<char*>(entry.keys[k]);
      entry.kv[k].value = entry.values[k].data();
    }
    msg::DiagnosticStatus& st = status_[e];
    st.level = static_cast<std::uint8_t>(DiagnosticLevel::kStale);
    st.name = entry.name.data();
    st.message = entry.message.data();
    st.hardware_id = hardware_id_.data();
    st.values = {static_cast<std::uint32_t>(entry.kv.size()),
                 static_cast<std::uint32_t>(entry.kv.size()), entry.kv.data(), false};
  }
  array_.header.frame_id = empty_;
  array_.status = {static_cast<std::uint32_t>(status_.size()),
                   static_cast<std::uint32_t>(status_.size()), status_.data(), false};
  saturated_.assign(nft, 0);
  non_finite_.assign(nft, 0);
  saturated_before_.assign(nft, 0);
  non_finite_before_.assign(nft, 0);
  dropped_before_.assign(inputs.size(), 0);
  received_before_.assign(inputs.size(), 0);
}

void ServeDiagnostics::Add(std::string name, std::vector<const char*> keys) {
  Entry e;
  e.name = std::move(name);
  e.values.assign(keys.size(), Text{});
  e.keys = std::move(keys);
  entries_.push_back(std::move(e));
}

void ServeDiagnostics::Set(std::size_t e, DiagnosticLevel level, const char* format, ...) {
  status_[e].level = static_cast<std::uint8_t>(level);
  std::va_list args;
  va_start(args, format);
  std::vsnprintf(entries_[e].message.data(), kText, format, args);
  va_end(args);
}

void ServeDiagnostics::Value(std::size_t e, std::size_t v, const char* format, ...) {
  std::va_list args;
  va_start(args, format);
  std::vsnprintf(entries_[e].values[v].data(), kText, format, args);
  va_end(args);
}

void ServeDiagnostics::CountSample(const core::EstimatorOutput& out, double cycle_seconds) {
  const std::size_t n = std::min(out.sensor_health.size(), saturated_.size());
  for (std::size_t s = 0; s < n; ++s) {
    saturated_[s] += out.sensor_health[s] == core::SensorHealth::kSaturated;
    non_finite_[s] += out.sensor_health[s] == core::SensorHealth::kNonFinite;
  }
  cycle_sum_ += cycle_seconds;
  cycle_max_ = std::max(cycle_max_, cycle_seconds);
  ++cycle_count_;
}

void ServeDiagnostics::Publish(const ServiceCounters& c, const Latest& latest,
                               const ServeInputs& inputs, const core::CycleInputs& held,
                               const core::EstimationCycle& cycle,
                               const core::ControlCycle& control, ServeLog* log) {
  using L = DiagnosticLevel;
  const double elapsed = wall_before_ < 0.0 ? 0.0 : latest.wall - wall_before_;
  const auto rate = [&](std::uint64_t now, std::uint64_t before) {
    return elapsed > 0.0 ? static_cast<double>(now - before) / elapsed : 0.0;
  };
  const auto writers = [&](std::size_t i) { return std::max(inputs.matched(i), -1); };
  const auto new_drops = [&](std::size_t i) { return inputs.dropped(i) - dropped_before_[i]; };

  // The joint states: the estimator's clock.
  {
    const std::size_t e = joint_, i = ServeInputs::kJoint;
    const double hz = rate(inputs.received(i), received_before_[i]);
    if (!latest.received) {
      Set(e, L::kStale, "no joint state received yet");
    } else if (c.inputs_stale) {
      Set(e, L::kStale, "stale: no joint state within dds.stale_periods; estimates invalid");
    } else if (new_drops(i) > 0) {
      Set(e, L::kWarn, "%llu samples dropped since the last report (bad names, count, "
          "values or time; see the status)", static_cast<unsigned long long>(new_drops(i)));
    } else {
      Set(e, L::kOk, "receiving at %.0f Hz", hz);
    }
    Value(e, kJReceived, "%llu", static_cast<unsigned long long>(inputs.received(i)));
    Value(e, kJDropped, "%llu", static_cast<unsigned long long>(inputs.dropped(i)));
    Value(e, kJRate, "%.6g", hz);
    Value(e, kJWriters, "%d", writers(i));
  }
  // The IMU.
  {
    const std::size_t e = imu_, i = ServeInputs::kImu;
    const bool got = inputs.imu_received();
    const double age = got && latest.received ? latest.t - inputs.imu_time() : -1.0;
    if (!got) {
      Set(e, L::kStale, "no IMU sample received yet");
    } else if (latest.received && age > latest.stale_after) {
      Set(e, L::kStale, "stale: the latest IMU sample is %.3g s older than the joint state",
          age);
    } else if (new_drops(i) > 0) {
      Set(e, L::kWarn, "%llu samples dropped since the last report",
          static_cast<unsigned long long>(new_drops(i)));
    } else {
      Set(e, L::kOk, "ok");
    }
    Value(e, kIReceived, "%llu", static_cast<unsigned long long>(inputs.received(i)));
    Value(e, kIDropped, "%llu", static_cast<unsigned long long>(inputs.dropped(i)));
    Value(e, kIAge, "%.6g", age);
    Value(e, kIWriters, "%d", writers(i));
  }
  // Each F/T sensor: its health in the latest estimate, what happened since the last report,
  // and the offset subtracted from it.
  const core::EstimatorOutput& out = cycle.output();
  const core::OffsetTracker* tracker = cycle.offset_tracker();
  const std::vector<core::FtPreprocessing>& pre = cycle.estimator().options().ft;
  for (std::size_t s = 0; s < sensors_.size(); ++s) {
    const std::size_t e = first_ft_ + s, i = ServeInputs::kFirstFt + s;
    const bool got = inputs.ft_received(s);
    const core::SensorHealth health =
        s < out.sensor_health.size() ? out.sensor_health[s] : core::SensorHealth::kStale;
    const double age = got && latest.received ? latest.t - held.ft_time()[s] : -1.0;
    const std::uint64_t saturated = saturated_[s] - saturated_before_[s];
    const std::uint64_t non_finite = non_finite_[s] - non_finite_before_[s];
    const char* why = core::WireName(health);
    if (!got) {
      Set(e, L::kStale, "no sample received yet");
    } else if (health == core::SensorHealth::kStale) {
      Set(e, L::kStale, "stale: the latest reading is %.3g s older than the joint state", age);
    } else if (health != core::SensorHealth::kOk) {
      Set(e, L::kError, "%s: its sub-models' estimates are withheld", why);
    } else if (saturated > 0 || non_finite > 0 || new_drops(i) > 0) {
      Set(e, L::kWarn,
          "ok now; since the last report %llu saturated, %llu non-finite, %llu dropped",
          static_cast<unsigned long long>(saturated),
          static_cast<unsigned long long>(non_finite),
          static_cast<unsigned long long>(new_drops(i)));
    } else {
      Set(e, L::kOk, "ok");
    }
    Value(e, kFHealth, "%s", got ? why : "never_received");
    Value(e, kFReceived, "%llu", static_cast<unsigned long long>(inputs.received(i)));
    Value(e, kFDropped, "%llu", static_cast<unsigned long long>(inputs.dropped(i)));
    Value(e, kFAge, "%.6g", age);
    Value(e, kFSaturated, "%llu", static_cast<unsigned long long>(saturated_[s]));
    Value(e, kFNonFinite, "%llu", static_cast<unsigned long long>(non_finite_[s]));
    const core::Vec6 offset =
        tracker != nullptr ? tracker->sensors()[s].offset
                           : (s < pre.size() ? pre[s].offset : core::Vec6::Zero());
    Value(e, kFOffsetForce, "[%.6g, %.6g, %.6g]", offset[0], offset[1], offset[2]);
    Value(e, kFOffsetTorque, "[%.6g, %.6g, %.6g]", offset[3], offset[4], offset[5]);
    Value(e, kFOffsetStatus, "%s",
          tracker != nullptr ? core::ToString(tracker->sensors()[s].status).data() : "fixed");
  }
  // The estimator and the setpoints.
  {
    const std::size_t e = estimator_;
    const std::uint64_t errors = c.estimator_errors - errors_before_;
    const std::uint64_t sensor_stale = c.sensor_stale_samples - sensor_stale_before_;
    const core::SetpointGuard& guard = control.guard();
    const char* setpoints = core::ToString(control.output_state()).data();
    const double hz = rate(c.estimates, estimates_before_);
    if (!latest.received) {
      Set(e, L::kStale, "waiting for joint states");
    } else if (c.inputs_stale) {
      Set(e, L::kStale, "inputs stale: estimates invalid, setpoints %s", setpoints);
    } else if (errors > 0) {
      Set(e, L::kError, "%llu samples rejected since the last report",
          static_cast<unsigned long long>(errors));
    } else if (!c.estimates_valid) {
      Set(e, L::kError, "estimates invalid (a sensor or the IMU is not ok)");
    } else if (sensor_stale > 0 || control.output_state() != core::SetpointState::kControl) {
      Set(e, L::kWarn, "%llu samples with a stale or invalid sensor since the last report; "
          "setpoints %s", static_cast<unsigned long long>(sensor_stale), setpoints);
    } else {
      Set(e, L::kOk, "estimating at %.0f Hz", hz);
    }
    Value(e, kEValid, "%s", Bool(c.estimates_valid));
    Value(e, kEEstimates, "%llu", static_cast<unsigned long long>(c.estimates));
    Value(e, kERate, "%.6g", hz);
    Value(e, kEErrors, "%llu", static_cast<unsigned long long>(c.estimator_errors));
    Value(e, kEStaleEvents, "%llu", static_cast<unsigned long long>(c.stale_events));
    Value(e, kESensorStale, "%llu", static_cast<unsigned long long>(c.sensor_stale_samples));
    Value(e, kECycleMean, "%.6g",
          cycle_count_ > 0 ? cycle_sum_ / static_cast<double>(cycle_count_) : 0.0);
    Value(e, kECycleMax, "%.6g", cycle_max_);
    Value(e, kESetpoints, "%s", setpoints);
    Value(e, kELate, "%llu", static_cast<unsigned long long>(guard.counts().late_samples));
    Value(e, kEHolds, "%llu", static_cast<unsigned long long>(guard.counts().holds));
    Value(e, kERamps, "%llu", static_cast<unsigned long long>(guard.counts().ramps));
    errors_before_ = c.estimator_errors;
    sensor_stale_before_ = c.sensor_stale_samples;
    estimates_before_ = c.estimates;
  }
  for (std::size_t i = 0; i < inputs.size() && i < dropped_before_.size(); ++i) {
    dropped_before_[i] = inputs.dropped(i);
    received_before_[i] = inputs.received(i);
  }
  saturated_before_ = saturated_;
  non_finite_before_ = non_finite_;
  cycle_sum_ = 0.0;
  cycle_max_ = 0.0;
  cycle_count_ = 0;
  wall_before_ = latest.wall;
  array_.header.stamp = {latest.stamp_sec, latest.stamp_nanosec};
  if (writer_.Write(array_) < 0) {
    log->Line(LogKey::kPublish, "cannot publish on %s", writer_.topic_name().c_str());
  }
}

}  // namespace wbe::service::dds
