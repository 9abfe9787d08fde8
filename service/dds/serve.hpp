#pragma once
/// `wbe serve`: the estimation service on DDS (docs/dds.md).
///
/// Service subscribes to the robot's inputs (joint states, one WrenchStamped per F/T sensor,
/// the IMU), runs the estimator on every joint-state sample with the latest F/T and IMU
/// readings, and publishes per-limb tau_e, all joint torques, the contact wrenches and the
/// per-limb motor setpoints, each stamped with the input's stamp; the status at 10 Hz; and a
/// reply to every command. Each limb has a control mode (off, torque, impedance: set_mode,
/// docs/dds.md "Control modes") run by one core::LimbController.
///
/// The service is a transport around core::EstimationCycle (the inputs' hold, staleness and
/// derivatives, the estimator) and core::ControlCycle (the limbs' controllers), split along its
/// seams: serve_inputs (readers and parsers), serve_outputs (writers and builders),
/// serve_commands (commands and the offset calibration), serve_status (the status message).
///
/// Setup: the constructor (creates every entity and buffer; throws DdsError, EstimatorError,
/// ConfigError). Cycle: the per-sample path inside Spin (take, parse, estimate, publish) uses
/// only preallocated storage; commands run between samples and may allocate.

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "service/config.hpp"
#include "service/dds/dds.hpp"
#include "service/dds/messages.hpp"
#include "service/dds/serve_log.hpp"
#include "service/dds/types.hpp"
#include "wbe/core/control_cycle.hpp"
#include "wbe/core/estimator.hpp"

namespace wbe::service::dds {

/// Topic names, from the dds section of the configuration.
struct Topics {
  std::string joint_states, imu;
  std::string joint_accelerations;  ///< optional: control_msgs/DynamicJointState
  std::string imu_acceleration;     ///< optional: geometry_msgs/AccelStamped
  std::vector<std::string> ft;  ///< per model.sensors()
  std::string joint_torques, status, command, command_reply, setpoints_done;
  std::string estimate;  ///< the consolidated wbe/msg/Estimate (service/dds/serve_estimate.hpp)
  std::string ft_offsets;  ///< the tracked F/T offsets (service/dds/serve_offsets.hpp)
  explicit Topics(const DdsConfig& dds, const core::Model& model);
  Topics(const DdsConfig& dds, std::vector<std::string> sensor_names);
  [[nodiscard]] std::string ExternalTorques(const std::string& limb) const {
    return prefix + limb + "/external_torques";
  }
  [[nodiscard]] std::string Setpoints(const std::string& limb) const {
    return prefix + limb + "/setpoints";
  }
  [[nodiscard]] std::string Contact(const std::string& frame) const {
    return prefix + "contacts/" + frame;
  }
  std::string prefix;  ///< dds.topic_prefix
};

/// The QoS of each topic (docs/dds.md, "QoS per topic").
QosSpec InputQos(const DdsConfig& dds);
QosSpec OutputQos(const DdsConfig& dds);
QosSpec StatusQos();
QosSpec CommandQos();

/// Counters and state, as published in the status (also read by tests).
struct ServiceCounters {
  std::uint64_t estimates = 0;
  std::uint64_t stale_events = 0;
  std::uint64_t sensor_stale_samples = 0;  ///< estimates with a stale F/T or IMU input
  std::uint64_t estimator_errors = 0;
  std::array<std::uint64_t, kInputFaultCount> dropped{};  ///< by InputFault
  std::uint64_t status_published = 0;
  std::uint64_t diagnostics_published = 0;  ///< DiagnosticArrays written (dds.diagnostics)
  std::uint64_t zero_setpoints_published = 0;  ///< setpoint sets forced to zero (stale)
  std::uint64_t receive_thread_cycles = 0;  ///< cycles run on a DDS receive thread (dds.cycle)
  bool inputs_stale = true;       ///< no joint state yet, or none for > stale_periods
  bool estimates_valid = false;   ///< the latest estimate is usable
};

class Service {
 public:
  /// Setup. `log`: where diagnostics go (stderr in `wbe serve`). `clock`: empty = steady_clock.
  /// The limbs' controllers are built from the configuration's controller section
  /// (service/controller_setup.hpp; docs/dds.md "Control modes"); when it cannot be used every
  /// limb has mode "off" only (logged).
  Service(const Config& config, const core::Model& model, std::FILE* log, Clock clock = {});
  ~Service();
  Service(const Service&) = delete;
  Service& operator=(const Service&) = delete;

  /// Waits up to `timeout` for input, then handles everything pending: inputs, commands, the
  /// staleness check and the status when due.
  void Spin(std::chrono::nanoseconds timeout);
  /// Runs until `stop` becomes true (checked at least every 1.5 sample periods; a Trigger of the
  /// wait sets is not needed). dds.cycle listener (the default): a joint state's cycle runs on
  /// the DDS receive thread that delivered it, everything else (the first sample of a start or
  /// a stale spell, commands, staleness, status, diagnostics) on this thread, the two taking
  /// turns without blocking each other; waitset: Spin in a loop on this thread. Rethrows what a
  /// cycle on the receive thread threw.
  void Run(const std::atomic<bool>& stop);

  [[nodiscard]] const ServiceCounters& counters() const;
  [[nodiscard]] const Topics& topics() const;
  /// The setpoints last published for limb `index` (config.limbs order).
  [[nodiscard]] std::span<const double> setpoints(std::size_t index) const;
  /// The control mode of limb `index` (config.limbs order): "off", "torque" or "impedance".
  [[nodiscard]] const std::string& mode(std::size_t index) const;
  /// Why limb `index` has no controller (empty: it has one).
  [[nodiscard]] const std::string& controller_unavailable(std::size_t index) const;
  /// The controllers and their setpoint guard (what the outputs are: output_state()).
  [[nodiscard]] const core::ControlCycle& control() const;

  /// Online F/T offset tracking is on (estimator.offset_tracking.enabled).
  [[nodiscard]] bool offset_tracking() const;
  /// Setup-grade (between spins; `wbe serve` calls it on SIGINT/SIGTERM): saves the tracked
  /// offsets to the offsets file atomically and returns it. Throws ConfigError with the reason
  /// (tracking off, no file configured, cannot write).
  std::filesystem::path SaveOffsets();
  /// The tracked offsets, one per sensor [N, N m] (empty when tracking is off).
  [[nodiscard]] std::vector<core::Vec6> offsets() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wbe::service::dds
