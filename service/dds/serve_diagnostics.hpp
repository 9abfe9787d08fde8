#pragma once
/// `wbe serve`'s ROS 2 diagnostics: one diagnostic_msgs/DiagnosticArray on
/// dds.diagnostics.topic (rt/diagnostics, ROS 2's /diagnostics) at dds.diagnostics.rate_hz
/// (1 Hz), one DiagnosticStatus per input (the joint states, the IMU, each F/T sensor) and one
/// for the estimator, as ROS 2's diagnostic aggregator, rqt_robot_monitor and Foxglove's
/// diagnostics panels read them. Levels, messages and keys: docs/dds.md, "Diagnostics".
///
/// Setup: the constructor (throws DdsError). Cycle: CountSample (every estimate) and Publish:
/// every string lives in buffers sized at setup, so neither allocates.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "service/dds/dds.hpp"
#include "service/dds/serve_inputs.hpp"
#include "service/dds/serve_log.hpp"
#include "service/dds/types.hpp"
#include "wbe/core/control_cycle.hpp"
#include "wbe/core/cycle.hpp"
#include "wbe/core/model.hpp"

namespace wbe::service::dds {

struct ServiceCounters;
struct Topics;

/// diagnostic_msgs/DiagnosticStatus's levels (the message's byte constants).
enum class DiagnosticLevel : std::uint8_t { kOk = 0, kWarn = 1, kError = 2, kStale = 3 };

class ServeDiagnostics {
 public:
  /// What the diagnostics report about the latest joint state and the clock.
  struct Latest {
    bool received = false;   ///< a joint state was received (since the start or restart)
    double t = 0.0;          ///< its stamp [s]
    double stale_after = 0.0;  ///< estimator.stale_after [s]: an older IMU or F/T is stale
    double wall = 0.0;       ///< the steady clock now [s] (the rates' time base)
    std::int32_t stamp_sec = 0;  ///< the array's header stamp (system clock, as ROS nodes do)
    std::uint32_t stamp_nanosec = 0;
  };

  /// `topic`: dds.diagnostics.topic. Each status is named "wbe: <component>" and carries the
  /// model's robot name as hardware_id.
  ServeDiagnostics(const Participant& participant, const std::string& topic,
                   const Topics& topics, const ServeInputs& inputs, const core::Model& model);

  /// Cycle: counts the sample's saturated and non-finite F/T readings (between publications
  /// a sensor can saturate and recover; the counts say so) and its cycle time [s].
  void CountSample(const core::EstimatorOutput& out, double cycle_seconds);

  /// Cycle: fills every status from the service's state and writes the array.
  void Publish(const ServiceCounters& counters, const Latest& latest, const ServeInputs& inputs,
               const core::CycleInputs& held, const core::EstimationCycle& cycle,
               const core::ControlCycle& control, ServeLog* log);

  /// The array last written (tests).
  [[nodiscard]] const msg::DiagnosticArray& message() const { return array_; }

 private:
  static constexpr std::size_t kText = 96;  ///< bytes per value and per message, NUL included
  using Text = std::array<char, kText>;

  /// One DiagnosticStatus with its own storage.
  struct Entry {
    std::string name;
    std::vector<const char*> keys;
    std::vector<Text> values;
    std::vector<msg::KeyValue> kv;
    Text message{};
  };
  /// Setup: an entry named `name` with these keys.
  void Add(std::string name, std::vector<const char*> keys);
  /// Cycle: level and message (printf-style, truncated to the buffer) of entry e.
  void Set(std::size_t e, DiagnosticLevel level, const char* format, ...)
      __attribute__((format(printf, 4, 5)));
  /// Cycle: value v of entry e (printf-style, truncated).
  void Value(std::size_t e, std::size_t v, const char* format, ...)
      __attribute__((format(printf, 4, 5)));

  Writer<msg::DiagnosticArray> writer_;
  msg::DiagnosticArray array_{};
  std::vector<Entry> entries_;
  std::vector<msg::DiagnosticStatus> status_;
  std::string hardware_id_;
  std::vector<std::string> topics_;  ///< per input: its topic
  std::size_t joint_ = 0, imu_ = 0, first_ft_ = 0, estimator_ = 0;  ///< entry indices
  std::vector<std::string> sensors_;
  // Per sensor, since the start: samples estimated with a saturated or non-finite reading.
  std::vector<std::uint64_t> saturated_, non_finite_, saturated_before_, non_finite_before_;
  // At the previous publication, to tell what happened since.
  std::vector<std::uint64_t> dropped_before_, received_before_;
  std::uint64_t estimates_before_ = 0, errors_before_ = 0, sensor_stale_before_ = 0;
  double wall_before_ = -1.0;
  double cycle_sum_ = 0.0, cycle_max_ = 0.0;
  std::uint64_t cycle_count_ = 0;
  char empty_[1] = "";
};

}  // namespace wbe::service::dds
