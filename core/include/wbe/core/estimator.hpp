#pragma once
/// The whole-body estimator: external wrenches, tau_e and joint torques from F/T sensors
/// (the paper's eq. 4-9, generalised to a floating-base tree with any number of sensors).
///
/// Per sub-model (the pieces the tree falls into when cut at the selected F/T sensors), a wrench
/// balance about one point: the sensors that bound it give measured wrenches (sign by the side
/// of each sensor the piece lies on), RNEA over its bodies gives the wrench its motion and
/// gravity need (eq. 5), the residual (eq. 6) is the external wrench, solved for the piece's
/// contacts (eq. 7-8) by a rank-checked least squares. tau_e = sum_c J_c^T F_c (eq. 9) and
/// joint torques follow from RNEA with the estimated contact wrenches applied.
///
/// Per-limb view: EstimatorOptions::limbs names groups of joints (iCub: left_arm, right_arm,
/// left_leg, right_leg, torso, head); every sample also fills, per group, its joints' torques
/// and tau_e (EstimatorOutput::limbs, preallocated by MakeOutput).
///
/// Setup: Estimator's constructor and SetContactFrames (by name) may throw EstimatorError.
/// Cycle:  Estimate(), SetContacts(span<const Contact>) never allocate, throw or lock.
/// The method, the sign and frame conventions, the filters and the health rules are in
/// docs/estimator.md.

#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "wbe/core/dynamics.hpp"
#include "wbe/core/locator.hpp"
#include "wbe/core/model.hpp"

namespace wbe::core {

enum class ContactKind {
  kWrench,          ///< unknown full wrench (6 unknowns)
  kForce,           ///< unknown pure force at the frame origin (3 unknowns)
  kForceDirection,  ///< unknown magnitude of a force of known direction (1 unknown)
};

/// A contact: where the environment may push on the robot.
struct Contact {
  FrameIndex frame = kNone;
  ContactKind kind = ContactKind::kWrench;
  Vec3 direction = Vec3::UnitZ();  ///< unit, frame coordinates; for kForceDirection only
};
/// wrench, force, force_direction (the one table: wire_names.hpp).
std::string_view ToString(ContactKind kind);

/// Per-sensor preprocessing, each stage optional (applied in this order to the raw reading):
/// saturation check on the raw reading, secondary calibration, offset, temperature, low-pass.
struct FtPreprocessing {
  bool use_calibration = false;
  Mat6 calibration = Mat6::Identity();  ///< reading = C * raw
  Vec6 offset = Vec6::Zero();           ///< subtracted after calibration
  Vec6 temperature_coefficient = Vec6::Zero();  ///< per kelvin; subtracts k * (T - T_ref)
  double reference_temperature = 25.0;          ///< [deg C]
  bool use_saturation = false;
  Vec6 saturation = Vec6::Constant(1e9);  ///< |raw_i| >= saturation_i marks the sensor invalid
  double lowpass_cutoff_hz = 0.0;         ///< first-order low-pass; 0 = off
};

/// How dq and ddq are obtained.
enum class DerivativeSource {
  kInput,     ///< taken from the sample
  kEstimate,  ///< from encoder positions by a causal filter (see docs/estimator.md)
};

/// A named group of joints (a limb), for the per-limb view of the output.
struct LimbSpec {
  std::string name;                 ///< e.g. "left_arm"; unique, not empty
  std::vector<std::string> joints;  ///< moving-joint names, in the order they are reported
};

struct EstimatorOptions {
  /// Contacts; empty means the default: one full wrench per sub-model at the frame named in
  /// `default_contact_frames` that lies in it.
  std::vector<Contact> contacts;
  /// Used when `contacts` is empty: one frame per sub-model (e.g. root_link, l_hand, r_hand,
  /// l_sole, r_sole). A sub-model with none, or with two, is a setup error naming it.
  std::vector<std::string> default_contact_frames;
  /// Indexed like model.sensors(); empty = no preprocessing.
  std::vector<FtPreprocessing> ft;
  /// The frame whose motion EstimatorInput::imu describes; kNone = the base link.
  FrameIndex imu_frame = kNone;
  DerivativeSource derivatives = DerivativeSource::kInput;
  double derivative_cutoff_hz = 50.0;  ///< for kEstimate
  double sample_period = 0.001;        ///< [s], for filters
  /// A sensor whose timestamp is older than this (relative to EstimatorInput::t) is stale.
  double stale_after = 0.005;  ///< [s]
  /// Joint groups reported in EstimatorOutput::limbs, in this order. Empty: no per-limb view.
  /// A joint may belong to at most one limb; an unknown joint, a repeated joint or a repeated
  /// or empty limb name is a setup error naming the limb and the joint.
  std::vector<LimbSpec> limbs;
  /// Contact localisation (locator.hpp, docs/localisation.md); off while `surfaces` is null.
  /// A located sub-model's tau_e and joint torques use a pure force at the located point.
  LocalisationOptions localisation;
};

/// One sample, sized from the model by MakeInput (setup).
struct EstimatorInput {
  double t = 0.0;  ///< [s]
  VecX q, dq, ddq;  ///< nq each
  /// Motion of options.imu_frame (or the base link) in its own coordinates: proper acceleration,
  /// angular velocity, angular acceleration. The estimator moves it to the base.
  BaseMotion imu;
  std::vector<Vec6> ft;          ///< per model.sensors(), raw, URDF frame and direction
  /// Per sensor: time of its latest reading [s]. NaN (MakeInput's default) = no timestamp:
  /// staleness is not checked for that sensor.
  std::vector<double> ft_time;
  std::vector<double> ft_temperature;  ///< per sensor [deg C]; MakeInput: reference temperature
  /// Optional, per sensor: how many values the transport delivered (6 expected); any other
  /// count marks the sensor kBadSize. Empty = all complete. MakeInput fills 6s.
  std::vector<int> ft_length;
  /// Optional per-sample contact override (empty: keep the current contacts).
  std::span<const Contact> contacts_override;
};

enum class SensorHealth { kOk, kNonFinite, kSaturated, kStale, kBadSize };
/// ok, non_finite, saturated, stale, bad_size (the one table: wire_names.hpp).
std::string_view ToString(SensorHealth health);

/// Why a sub-model's estimate is (in)valid in one sample.
enum class SubModelHealth {
  kOk,
  kInvalidSensor,  ///< a bounding sensor is not kOk: its contacts are withheld
  kSingular,       ///< its contact set is rank-deficient at this sample's q: withheld
  kRejected,       ///< the whole sample was rejected (Estimate returned an error)
};
/// ok, invalid_sensor, singular, rejected (the one table: wire_names.hpp).
std::string_view ToString(SubModelHealth health);

/// One limb's slice of a sample's results: entry i is joint `joints[i]` of the whole-body
/// vectors (the same values, copied), sized by MakeOutput.
struct LimbOutput {
  std::string name;                ///< LimbSpec::name
  std::vector<JointIndex> joints;  ///< the limb's joints, model indices, LimbSpec order
  VecX joint_torques;              ///< [N m]
  VecX external_joint_torques;     ///< tau_e [N m]
  std::vector<bool> joint_valid;   ///< as EstimatorOutput::joint_valid
};

/// Results of one sample, sized from the model and the contacts by MakeOutput (setup).
struct EstimatorOutput {
  double t = 0.0;
  VecX joint_torques;           ///< nq [N m]
  VecX external_joint_torques;  ///< tau_e, nq [N m]
  /// Per active contact, the wrench the environment exerts on the robot at the contact
  /// frame's origin, in that frame's coordinates (F_e^e). Same order as contacts().
  std::vector<Vec6> contact_wrenches;
  std::vector<Contact> contacts;  ///< the active contacts (capacity reserved at setup)
  std::vector<SensorHealth> sensor_health;  ///< per model.sensors()
  std::vector<bool> submodel_valid;         ///< false: bounded by an invalid sensor
  std::vector<bool> joint_valid;  ///< false: its torque/tau_e depends on an invalid estimate
  std::vector<SubModelHealth> submodel_health;  ///< per model.submodels(): why (in)valid
  /// The base motion used (EstimatorInput::imu moved to the base link), base coordinates.
  BaseMotion base;
  VecX dq, ddq;  ///< nq: the joint velocities and accelerations used (input or estimated)
  /// Per EstimatorOptions::limbs, same order; zeros and invalid when the sample is rejected.
  std::vector<LimbOutput> limbs;
  /// Per localised sub-model (ContactLocator::sub_models() order): where it is touched.
  /// kNone entries carry nothing. Sized by MakeOutput; empty when localisation is off.
  std::vector<LocatedContact> located;
};

class EstimatorError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Estimator {
 public:
  /// Setup: validates contacts (one set per sub-model, well-posed: unknowns <= 6, full rank),
  /// throwing EstimatorError that names the sub-model, its links and its contacts.
  Estimator(const Model& model, EstimatorOptions options);
  /// Copies are independent (own workspace and filter state), e.g. one per thread. Setup.
  Estimator(const Estimator& other);
  Estimator& operator=(const Estimator& other);
  Estimator(Estimator&& other) noexcept;
  Estimator& operator=(Estimator&& other) noexcept;
  ~Estimator();

  [[nodiscard]] EstimatorInput MakeInput() const;
  [[nodiscard]] EstimatorOutput MakeOutput() const;

  /// Cycle: one sample. Returns kOk, or an error status (bad sizes, non-finite q/dq/ddq/imu:
  /// the whole sample is rejected). Sensor faults are not errors: they show in
  /// out->sensor_health and withhold the affected estimates (zeros + valid flags false).
  [[nodiscard]] Status Estimate(const EstimatorInput& in, EstimatorOutput* out);

  /// Cycle: replaces the contacts; kIllPosed (contacts unchanged) when a sub-model's set is
  /// rank-deficient or exceeds 6 unknowns, kBadSize beyond the reserved capacity.
  [[nodiscard]] Status SetContacts(std::span<const Contact> contacts);
  /// Setup: one full-wrench contact per named frame; throws EstimatorError (unknown frame, or
  /// an ill-posed set: the message names the sub-model, its links and its contacts).
  void SetContactFrames(const std::vector<std::string>& frames);
  /// Setup: "" when `contacts` is a valid set, else the reason SetContacts would refuse it
  /// (naming the sub-model, its links and its contacts).
  [[nodiscard]] std::string CheckContacts(std::span<const Contact> contacts) const;
  /// The active contacts, in the order of EstimatorOutput::contact_wrenches.
  [[nodiscard]] std::span<const Contact> contacts() const;
  /// Cycle: forget the filter states (F/T low-pass, derivative estimator); the next sample
  /// restarts them.
  void ResetFilters();

  /// Offset calibration: accumulate samples in a known contact condition, then offsets =
  /// mean(measured - predicted). Setup-time API (may allocate). `condition`: the contacts
  /// through which the world holds the robot during calibration (every other frame free);
  /// the default, empty, is a full wrench at the base link (robot on its base / a pole).
  /// Their wrenches are solved from the model alone (whole-body balance, no F/T sensor); with
  /// more than 6 unknowns (e.g. both soles) the minimum-norm split is used (docs/estimator.md).
  /// Throws EstimatorError when the condition is rank-deficient.
  void BeginOffsetCalibration(std::span<const Contact> condition = {});
  /// kNotComputed before BeginOffsetCalibration; kBadSize / kNonFinite for a bad sample (not
  /// used). A sensor that is not healthy in this sample is skipped for this sample only.
  [[nodiscard]] Status AddCalibrationSample(const EstimatorInput& in);
  /// Returns offsets per sensor and installs them into the preprocessing. Throws
  /// EstimatorError naming any sensor without a healthy sample.
  std::vector<Vec6> FinishOffsetCalibration();
  /// Offsets per model.sensors() (the FtPreprocessing::offset values). Setup.
  [[nodiscard]] std::vector<Vec6> offsets() const;
  /// Installs offsets (e.g. loaded from a file), one per model.sensors(); throws
  /// EstimatorError on a wrong count or a non-finite value. Setup.
  void SetOffsets(std::span<const Vec6> offsets);

  // --- Online offset tracking (offset_tracking.hpp; core/src/offset_innovation.cpp) -----------
  /// Cycle: after an Estimate that returned kOk, the innovation of sensor k against sub-model s,
  /// which k must bound alone: k's preprocessed reading minus the reading s's contact-free
  /// balance predicts, in k's URDF frame and direction [N; N m] (= offset error + noise + any
  /// contact on s). False (z untouched) when s is not bounded by k alone or k was not healthy.
  [[nodiscard]] bool OffsetInnovation(SubModelIndex s, SensorIndex k, Vec6* z) const;
  /// Cycle: replaces sensor k's FtPreprocessing::offset; false (nothing changed) for a bad
  /// index, a non-finite value or no preprocessing installed (SetOffsets installs it).
  bool SetOffset(SensorIndex k, const Vec6& offset);

  [[nodiscard]] const Model& model() const { return *model_; }
  [[nodiscard]] const EstimatorOptions& options() const { return options_; }
  /// The contact locator, or nullptr when localisation is off.
  [[nodiscard]] const ContactLocator* locator() const;

 private:
  const Model* model_;
  EstimatorOptions options_;
  // Implementation state (workspace) lives behind this pointer, allocated at setup.
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wbe::core
