#pragma once
/// The plant's side of the DDS link to `wbe serve` (docs/dds.md, "Lock-step protocol"): the
/// writers a robot bridge would have (joint states, IMU, one WrenchStamped per F/T sensor, under
/// dds.input_prefix) and the readers of the service's per-limb setpoints and setpoints_done.
/// Used by `wbe sim --dds` and `wbe experiment --dds`.
///
/// Setup: the constructor and WaitForService (throw std::runtime_error / DdsError).
/// Cycle: Publish, WaitAnswer and DrainSetpoints reuse preallocated messages (WaitAnswer
/// sleeps in 200 us slices). WaitForService and WaitAnswer throw StopRequestedError on
/// SIGINT/SIGTERM (see PollUntil).

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "service/config.hpp"
#include "service/dds/dds.hpp"
#include "service/dds/messages.hpp"
#include "service/dds/serve.hpp"
#include "service/dds/types.hpp"
#include "service/signals.hpp"

namespace wbe::sim {
struct SimSample;
}

namespace wbe::service::dds {

/// Polls `ready()` every 200 us until it is true (returns true) or `timeout` [s] has passed
/// (returns false). Throws StopRequestedError when SIGINT/SIGTERM arrives (service/signals.hpp),
/// so that a command waiting on its peer stops at once.
template <class F>
bool PollUntil(F ready, double timeout) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  while (!ready()) {
    ThrowIfStopRequested();
    if (std::chrono::steady_clock::now() > end) {
      return false;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  return true;
}

class PlantLink {
 public:
  /// Setup. `imu_frame`: the frame whose motion is published on the IMU topic (its frame_id);
  /// `imu_is_base`: publish the base's motion (else the sample's simulated IMU).
  PlantLink(const Config& config, const core::Model& model, const std::string& imu_frame,
            bool imu_is_base);
  ~PlantLink();
  PlantLink(const PlantLink&) = delete;
  PlantLink& operator=(const PlantLink&) = delete;

  /// Setup: waits until `wbe serve` and this plant have discovered each other in *both*
  /// directions: our writers and readers matched (our view), and the service's status reports
  /// at least one matched writer on each input this plant feeds (its view). Discovery is
  /// asymmetric: without the second half, step 0's samples can reach a service whose readers
  /// have not yet matched us, and a lock-step run would not repeat. The service must also be
  /// idle (inputs_stale: no joint state for dds.stale_periods), so that this run's time, which
  /// starts again at 0, is taken as a restart. Throws naming the topics still unmatched (or
  /// the busy service) after `timeout` [s]. `min_readers`: how many readers each of our input
  /// writers (joint state, IMU, fed F/T) must have matched first: the service, plus any
  /// recorder or viewer that must see step 0 (its readers must already exist).
  void WaitForService(double timeout, int min_readers = 1);

  /// Cycle: publishes the IMU, then every F/T sensor (unless `publish_ft` is false: a dropout),
  /// and last the joint state, all stamped s.t.
  void Publish(const sim::SimSample& s, bool publish_ft);

  /// Cycle: waits up to `timeout` [s] for setpoints_done with `stamp`; false on timeout.
  [[nodiscard]] bool WaitAnswer(StampParts stamp, double timeout);

  /// Cycle: takes every waiting setpoint message into joint_voltages() (per limb; a malformed
  /// one is counted in bad_setpoints() and skipped).
  void DrainSetpoints();

  /// Joint-space voltages [V] (model joint order) from the latest setpoints; zero before any.
  [[nodiscard]] const core::VecX& joint_voltages() const { return u_joint_; }
  [[nodiscard]] std::uint64_t bad_setpoints() const { return bad_setpoints_; }
  [[nodiscard]] const Topics& topics() const { return topics_; }
  [[nodiscard]] const Participant& participant() const { return participant_; }

 private:
  /// The inputs (status names: joint_states, imu, F/T sensors) whose service-side match we
  /// wait for; the F/T sensors are those in robot.sensors (all when not given).
  std::vector<std::string> fed_inputs_;
  const core::Model& model_;
  bool imu_is_base_;
  Topics topics_;
  Participant participant_;
  Writer<msg::JointState> joint_writer_;
  Writer<msg::Imu> imu_writer_;
  Writer<msg::DynamicJointState> accel_writer_;
  Writer<msg::AccelStamped> imu_accel_writer_;
  msg::AccelStamped imu_accel_{};
  std::vector<Writer<msg::WrenchStamped>> ft_writers_;
  std::vector<bool> ft_fed_;
  std::vector<std::unique_ptr<WrenchStampedBuilder>> ft_messages_;
  std::unique_ptr<JointStateBuilder> joints_;
  std::unique_ptr<DynamicJointStateBuilder> accelerations_;
  std::string imu_frame_id_;
  msg::Imu imu_{};
  std::vector<Reader<msg::Float64MultiArray>> setpoint_readers_;
  std::vector<std::vector<int>> limb_joints_;
  Reader<msg::Header> done_reader_;
  Sample<msg::Float64MultiArray> setpoint_sample_;
  Sample<msg::Header> done_sample_;
  core::VecX u_joint_;
  std::vector<double> limb_buffer_;
  std::uint64_t bad_setpoints_ = 0;
};

}  // namespace wbe::service::dds
