#pragma once
/// One estimation cycle without a transport: the single place where every front end's inputs
/// (`wbe serve` over DDS, `wbe replay` over JSONL or a bag, the experiment rig over the
/// in-process plant) become an EstimatorInput, by one set of rules (docs/estimator.md, "The
/// estimation cycle"):
///
///  - Hold. The latest reading of each input (the IMU, each F/T sensor) is kept with its stamp
///    until a newer one arrives. A joint-state sample triggers an estimate with the readings
///    held at that moment.
///  - Staleness. An F/T reading older than `stale_after` at the joint state's stamp, or none
///    yet, marks its sensor stale: the estimator withholds what depends on it. An IMU reading
///    older than `stale_after`, or none yet, withholds every estimate of the sample (zeros,
///    every valid flag false): without it gravity's direction and the base's motion are unknown.
///  - Derivatives (EstimatorOptions::derivatives). kInput: dq from the joint state; ddq from it
///    when the front end's transport carries accelerations (a replay line, the in-process
///    plant), else the backward difference of dq between successive joint states (0 on the
///    first one and after a restart: a ROS JointState carries no accelerations). The IMU's
///    angular acceleration likewise: from the IMU when carried, else the backward difference of
///    its angular velocity between IMU readings. kEstimate: the estimator's causal filter over
///    q (dq and ddq of the input are not used).
///  - Contact overrides: per sample (EstimatorInput::contacts_override), as the estimator
///    defines them.
///  - Restart. A front end whose source restarted its clock (detected by the transport) calls
///    Restart(t): filters and differences start over, and held readings stamped after t are
///    forgotten.
///
/// Setup: constructors may throw EstimatorError. Cycle: Push*, Assemble, Run, FinishSample
/// never allocate, throw or lock. The offset calibration's Begin/Finish are setup-grade.

#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "wbe/core/estimator.hpp"
#include "wbe/core/offset_tracking.hpp"

namespace wbe::core {

/// A held reading's time before any reading arrived: stale at any sample time (finite, so that
/// the estimator's staleness test applies).
inline constexpr double kNeverReceived = -1e300;

/// What Assemble found about the sample's inputs.
struct AssembledSample {
  bool imu_fresh = false;  ///< an IMU reading no older than stale_after
  /// Age of the held IMU reading at the sample's stamp [s]; negative when none yet.
  double imu_age = -1.0;
};

/// The input stage of the cycle: held readings, staleness times and derivatives.
class CycleInputs {
 public:
  /// Setup: sized for `model`'s sensors; `options` gives stale_after, the derivative policy and
  /// the sensors' reference temperatures.
  CycleInputs(const Model& model, const EstimatorOptions& options);

  /// Cycle: an IMU reading at stamp t [s]: proper acceleration [m/s^2] and angular velocity
  /// [rad/s] of the IMU frame in its own coordinates, and its angular acceleration [rad/s^2]
  /// when the transport carries one (nullptr: differentiated from the angular velocity).
  void PushImu(double t, const Vec3& proper_acceleration, const Vec3& angular_velocity,
               const Vec3* angular_acceleration);
  /// Cycle: sensor s's raw reading at stamp t [s] (URDF frame and direction). `length`: how
  /// many values the transport delivered (6 expected; anything else marks the sensor
  /// kBadSize). Out-of-range s is ignored (the caller validated it at setup).
  void PushFt(SensorIndex s, double t, const Vec6& wrench, int length = 6);

  /// Cycle: completes `in` for a joint state at stamp t [s]. The caller has written in->q,
  /// in->dq and, when `ddq_carried`, in->ddq. Writes in->t, in->ddq when not carried (kInput),
  /// the held IMU into in->imu, and the held F/T readings, their times, temperatures and
  /// lengths. Remembers (t, dq) for the next difference.
  AssembledSample Assemble(double t, bool ddq_carried, EstimatorInput* in);

  /// Cycle: the source restarted its clock at t [s]: the next differences start over, and
  /// held readings stamped after t are forgotten (their sensors stale until a new reading).
  void Restart(double t);
  /// Cycle: forget every held reading and difference (as at construction).
  void Clear();

  [[nodiscard]] bool imu_received() const { return imu_received_; }
  [[nodiscard]] double imu_time() const { return imu_t_; }
  /// Per sensor: stamp of the held reading [s], kNeverReceived when none.
  [[nodiscard]] std::span<const double> ft_time() const { return ft_time_; }

 private:
  int nq_ = 0;
  double stale_after_ = 0.0;
  bool estimate_derivatives_ = false;
  // Joint-state difference.
  bool joint_previous_ = false;
  double joint_t_ = 0.0;
  VecX dq_previous_;
  // IMU.
  bool imu_received_ = false;
  double imu_t_ = 0.0;
  Vec3 imu_acc_ = Vec3::Zero(), imu_gyro_ = Vec3::Zero(), imu_angular_acc_ = Vec3::Zero();
  // F/T.
  std::vector<Vec6> ft_;
  std::vector<double> ft_time_;
  std::vector<double> ft_temperature_;
  std::vector<int> ft_length_;
};

/// Cycle: the IMU rule after an estimate: when the sample had no fresh IMU, every estimate is
/// withheld (zeros; sub-model and joint validity false). Returns whether the sample is valid:
/// the estimate succeeded, the IMU was fresh and every sensor healthy. Used by EstimationCycle
/// and by front ends that estimate assembled samples on several threads (wbe replay).
bool FinishSample(Status status, const AssembledSample& assembled, EstimatorOutput* out);

/// What the estimate step gave for one assembled sample.
struct StepResult {
  Status status = Status::kOk;  ///< the estimator's
  bool valid = false;           ///< estimated, with a fresh IMU and every sensor healthy
};

/// Cycle: the cycle's step for an assembled sample: the estimate, the IMU rule (FinishSample),
/// then, when `tracker` is given and the sample was usable (status kOk, IMU fresh), the online
/// offset tracker, which writes the offsets for the next sample into `estimator`. The one
/// place of that order, for EstimationCycle::Run and for `wbe replay`, which assembles its
/// samples itself (in order, then estimates them on one thread or several).
StepResult EstimateStep(const EstimatorInput& in, const AssembledSample& assembled,
                        Estimator* estimator, OffsetTracker* tracker, EstimatorOutput* out);

/// The whole cycle: inputs, estimator, the IMU rule and the offset calibration.
class EstimationCycle {
 public:
  /// Setup: throws EstimatorError as the Estimator does.
  EstimationCycle(const Model& model, EstimatorOptions options);

  /// The sample's joint state: the front end writes q, dq (and ddq when carried) here before
  /// Run. Cycle.
  [[nodiscard]] EstimatorInput& joint_input() { return in_; }
  [[nodiscard]] CycleInputs& inputs() { return inputs_; }

  /// Cycle: estimates the joint state at stamp t [s] with the held readings. Returns the
  /// estimator's status (an error rejects the sample; output() then holds zeros).
  Status Run(double t, bool ddq_carried);

  /// Cycle: the source restarted at t (see CycleInputs::Restart); also resets the filters.
  void Restart(double t);

  [[nodiscard]] const EstimatorOutput& output() const { return out_; }
  [[nodiscard]] const EstimatorInput& input() const { return in_; }
  [[nodiscard]] const AssembledSample& assembled() const { return assembled_; }
  /// The last sample was estimated, with a fresh IMU and every sensor healthy.
  [[nodiscard]] bool valid() const { return valid_; }

  /// Setup: replaces the contacts by frame name (Estimator::SetContactFrames) and resizes the
  /// output. Throws EstimatorError.
  void SetContactFrames(const std::vector<std::string>& frames);

  /// Setup: starts an offset calibration over the next `samples` estimated samples with a fresh
  /// IMU (Estimator::BeginOffsetCalibration with the default condition). Throws EstimatorError.
  void BeginOffsetCalibration(std::uint32_t samples);
  [[nodiscard]] bool calibrating() const { return calibration_remaining_ > 0; }
  /// True once, after the Run that took the calibration's last sample; then call
  /// FinishOffsetCalibration.
  [[nodiscard]] bool calibration_complete() const { return calibration_complete_; }
  /// Setup: ends the calibration (Estimator::FinishOffsetCalibration; throws EstimatorError).
  std::vector<Vec6> FinishOffsetCalibration();

  [[nodiscard]] Estimator& estimator() { return estimator_; }
  [[nodiscard]] const Estimator& estimator() const { return estimator_; }
  [[nodiscard]] const Model& model() const { return estimator_.model(); }

  // --- Online offset tracking (offset_tracking.hpp, docs/offset_tracking.md) ----------------
  /// Setup: runs an OffsetTracker after every usable sample's estimate (status kOk, IMU fresh),
  /// starting from the estimator's current offsets (`trusted`: see OffsetTracker). Throws
  /// EstimatorError. A calibration that completes resets it to the calibrated offsets.
  void EnableOffsetTracking(const OffsetTrackingOptions& options, bool trusted);
  /// The tracker, or nullptr when tracking is not enabled.
  [[nodiscard]] OffsetTracker* offset_tracker() { return tracker_ ? &*tracker_ : nullptr; }
  [[nodiscard]] const OffsetTracker* offset_tracker() const {
    return tracker_ ? &*tracker_ : nullptr;
  }

 private:
  Estimator estimator_;
  CycleInputs inputs_;
  EstimatorInput in_;
  EstimatorOutput out_;
  AssembledSample assembled_;
  bool valid_ = false;
  std::uint32_t calibration_remaining_ = 0;
  bool calibration_complete_ = false;
  std::optional<OffsetTracker> tracker_;
};

}  // namespace wbe::core
