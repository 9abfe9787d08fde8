#pragma once
/// The wbe YAML configuration (docs/config.md): robot model, estimator, F/T preprocessing, limbs
/// and the DDS section. Loading is strict: an unknown key, a wrong type, a duplicate key or a
/// non-finite number is a ConfigError that names the file, the line and the key path, e.g.
///   config/icub.yaml:12:5: estimator.contacts[2].kind: expected one of wrench, force,
///   force_direction; got 'torque'
/// Names (joints, frames, sensors) are checked against a model in a second stage,
/// ValidateAgainstModel, once the model is loaded.
///
/// Everything here is setup code: it allocates and throws ConfigError.

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "wbe/core/actuation.hpp"
#include "wbe/core/control_setup.hpp"
#include "wbe/core/estimator.hpp"
#include "wbe/core/model.hpp"
#include "wbe/core/setpoint_guard.hpp"
#include "wbe/yaml/config_error.hpp"
#include "service/offset_tracking_config.hpp"

namespace wbe::service {

/// The one configuration error of wbe (wbe/yaml/config_error.hpp).
using ConfigError = yaml::ConfigError;
/// Where a value was written: file, line, column and key path (wbe/yaml/config_error.hpp).
using ConfigLocation = yaml::Location;

/// One contact of estimator.contacts: a bare frame name is a full wrench.
struct ContactConfig {
  std::string frame;
  core::ContactKind kind = core::ContactKind::kWrench;
  core::Vec3 direction = core::Vec3::UnitZ();  ///< unit; frame coordinates; force_direction only
  ConfigLocation where;
};

/// ft.<sensor>: preprocessing of one sensor's raw reading.
struct FtConfig {
  std::string sensor;
  core::FtPreprocessing preprocessing;
  ConfigLocation where;
};

/// limbs.<name>: the joints of one limb, in the order they are published.
struct LimbConfig {
  /// Any name (the iCub's: left_arm, right_arm, left_leg, right_leg, torso, head).
  std::string name;
  std::vector<std::string> joints;
  std::vector<ConfigLocation> joint_where;  ///< per joint
  ConfigLocation where;
};

enum class DdsReliability { kReliable, kBestEffort };

/// dds.cycle: which thread runs a joint state's cycle in `wbe serve` (docs/serve_performance.md).
/// kListener: a DDS listener on the joint-state reader, on Cyclone's receive thread that
/// delivered the sample (no hand-over between threads; the first sample after a start or a stale
/// spell still goes to the service's thread). kWaitSet: the service's thread, woken by a wait
/// set over every input.
enum class DdsCycle { kListener, kWaitSet };

/// dds.outputs.<topic>.rate_hz: how often one estimate output is written
/// (docs/serve_performance.md). Topics: estimate, joint_torques, external_torques (every limb's),
/// contacts (every contact's). Setpoints and setpoints_done are always written every sample.
struct OutputRate {
  std::string topic;
  double rate_hz = 0.0;  ///< > 0: every round(1 / (sample_period rate_hz)) samples; 0: never
  ConfigLocation where;
};

/// dds.realtime: what `wbe serve` asks of the operating system (service/realtime.hpp).
struct RealtimeConfig {
  bool enabled = false;  ///< ask at all (also `wbe serve --rt`)
  int priority = 80;     ///< SCHED_FIFO priority, 1..99
  int cpu = -1;          ///< pin the service's threads to this CPU; -1: no affinity
  bool lock_memory = true;  ///< mlockall(MCL_CURRENT | MCL_FUTURE)
};

/// dds: settings the service (issue 5) uses; validated here so a typo fails at load.
struct DdsConfig {
  int domain_id = 0;                   ///< 0..232
  std::string topic_prefix = "rt/wbe/";  ///< prefix of every published topic
  DdsReliability reliability = DdsReliability::kReliable;  ///< dds.qos.reliability (outputs)
  /// dds.qos.input_reliability: what the input readers request; best_effort also matches a
  /// best-effort (ROS 2 sensor-data) publisher, reliable matches only reliable ones.
  DdsReliability input_reliability = DdsReliability::kReliable;
  int history_depth = 1;                                   ///< dds.qos.depth, >= 1
  /// Prefix of the robot's input topics: <input_prefix>joint_states, <input_prefix>imu,
  /// <input_prefix>ft/<sensor> (what a robot bridge or `wbe sim --dds` publishes).
  std::string input_prefix = "rt/icub/";
  /// Inputs are stale after this many estimator.sample_period without a joint state, > 0.
  double stale_periods = 2.0;
  double status_rate_hz = 10.0;  ///< rate of <topic_prefix>status, > 0
  /// dds.diagnostics.rate_hz: rate of the ROS 2 diagnostics (DiagnosticArray), >= 0; 0: none.
  double diagnostics_rate_hz = 1.0;
  /// dds.diagnostics.topic: ROS 2's /diagnostics (not under topic_prefix).
  std::string diagnostics_topic = "rt/diagnostics";
  /// dds.security.dir: the DDS Security identity of every participant (docs/security.md),
  /// relative to the file's directory; empty: unsecured. `--security DIR` overrides it.
  std::filesystem::path security_dir;
  std::vector<OutputRate> output_rates;  ///< dds.outputs; a topic not listed: every sample
  RealtimeConfig realtime;               ///< dds.realtime
  DdsCycle cycle = DdsCycle::kListener;  ///< dds.cycle
};

/// controller: the regulators of `wbe serve` and the experiments (docs/config.md).
struct ControllerConfig {
  /// controller.motors: the shared motor description (config/motors.yaml), resolved against
  /// the file's directory; empty: not given (no limb has a controller).
  std::filesystem::path motors_file;
  ConfigLocation motors_where;
  /// The description loaded from motors_file (std::nullopt when not given).
  std::optional<core::ActuationSpec> motors;
  core::ControllerGains gains;  ///< lowpass_hz, impedance_rate, reference stiffnesses, limits
  /// controller.late_samples: hold, ramp, zero (period: set from estimator.sample_period).
  core::SetpointGuardOptions late_samples;
  /// controller.late_samples.clock: "wall" (default: the arrival time on the steady clock) or
  /// "stamp" (the joint states' stamps: for a lock-step plant, whose samples are never late in
  /// its own time however slowly it runs; the setpoints still go to zero once the inputs are
  /// stale by dds.stale_periods).
  bool late_samples_stamp_clock = false;
};

struct Config {
  std::string source;  ///< the file loaded, or "<embedded config/icub.yaml>"
  /// Relative paths in the file resolve against this (the file's directory).
  std::filesystem::path base_directory;

  struct Robot {
    /// A robot name (resolved by resolver::ResolveRobotModel) or a URDF path; a relative path has
    /// already been made relative to base_directory. Empty: not given.
    std::string model;
    ConfigLocation model_where;
    std::string base_frame;  ///< empty: the URDF root link
    ConfigLocation base_frame_where;
    /// F/T sensors used as cuts; std::nullopt: every sensor in the URDF.
    std::optional<std::vector<std::string>> sensors;
    std::vector<ConfigLocation> sensors_where;
  } robot;

  struct Estimator {
    /// std::nullopt: not given (the command line must give them).
    std::optional<std::vector<ContactConfig>> contacts;
    ConfigLocation contacts_where;
    std::string imu_frame;  ///< empty: the base frame
    ConfigLocation imu_frame_where;
    core::DerivativeSource derivatives = core::DerivativeSource::kInput;
    double derivative_cutoff_hz = 50.0;
    double sample_period = 0.001;  ///< [s]
    double stale_after = 0.005;    ///< [s]
    /// estimator.offset_tracking (docs/offset_tracking.md); off by default.
    OffsetTrackingConfig offset_tracking;
    /// estimator.localisation (docs/localisation.md): contact localisation, off by default.
    struct Localisation {
      bool enabled = false;
      std::vector<std::string> sub_models;  ///< by sub-model name (model-info lists them)
      std::vector<ConfigLocation> sub_models_where;
      double force_noise = 0.0;   ///< [N] per-axis F/T force noise (standard deviation)
      double moment_noise = 0.0;  ///< [N m] per-axis F/T moment noise
      double lever = 0.6;         ///< [m] largest sensor-to-surface distance in a sub-model
      std::optional<double> min_force;              ///< [N]; default from the noise
      std::optional<double> consistency_tolerance;  ///< [N m]; default from the noise
      double memory = 0.5;                          ///< [s]
      double reach = 0.05;  ///< [m] hidden entries (core::LocalisationOptions::reach)
      double smoothing = 0.02;  ///< [s] the line's average (core::LocalisationOptions::smoothing)
      ConfigLocation where;
    } localisation;
  } estimator;

  std::vector<FtConfig> ft;  ///< in file order
  /// The limbs of the file's `limbs` section, in file order; empty when the file has none
  /// (then there is no per-limb view: no per-limb outputs, no controllers).
  std::vector<LimbConfig> limbs;
  DdsConfig dds;
  ControllerConfig controller;
};

/// Setup: loads and strictly validates a YAML file (structure, types, ranges; not names).
Config LoadConfig(const std::filesystem::path& file);
/// Setup: the same, from text; `source_name` appears in messages, `base_directory` anchors
/// relative paths.
Config LoadConfigFromString(std::string_view text, const std::string& source_name,
                            const std::filesystem::path& base_directory);

/// The text of config/icub.yaml as it was at build time (embedded into the binary).
std::string_view EmbeddedDefaultConfigText();
/// The name that messages use for the embedded configuration.
inline constexpr std::string_view kEmbeddedConfigName = "<embedded config/icub.yaml>";
/// The text of config/motors.yaml as it was at build time: what the embedded configuration's
/// `controller.motors: motors.yaml` reads (a file beside it does not exist).
std::string_view EmbeddedMotorsText();
inline constexpr std::string_view kEmbeddedMotorsName = "<embedded config/motors.yaml>";

/// Setup: the default configuration: config/icub.yaml under the working directory if it
/// exists (its controller.motors then relative to it), else the copy embedded in the binary at
/// build time, whose `controller.motors: motors.yaml` is the embedded config/motors.yaml.
Config LoadDefaultConfig();

/// Setup: resolves robot.model with resolver::ResolveRobotModel; throws ConfigError naming the file
/// and line when it is not given or not found.
std::filesystem::path ResolveModelPath(const Config& config);

/// Setup: ModelOptions (sensors, base link) from robot.sensors and robot.base_frame.
core::ModelOptions MakeModelOptions(const Config& config);

/// Setup: checks every name against the model (sensors in robot.sensors and ft, frames in
/// robot.base_frame, estimator.contacts and estimator.imu_frame, joints in limbs and in the
/// controller's motor description) and that no joint belongs to two limbs. Throws ConfigError
/// listing every problem, each with its file, line and key.
void ValidateAgainstModel(const Config& config, const core::Model& model);

/// Setup: a DDS command's configuration: `path` (empty: the default, LoadDefaultConfig), then
/// its command-line overrides: `domain` (>= 0) and `security` (non-empty: dds.security.dir).
Config LoadDdsCommandConfig(const std::string& path, int domain, const std::string& security);

/// Setup: the model's indices of `limb`'s joints, in the limb's order. Throws ConfigError at the
/// limb's place in the file for a joint that is not a moving joint of the model.
std::vector<int> LimbJointIndices(const LimbConfig& limb, const core::Model& model);

/// Setup: EstimatorOptions from the config: contacts (as Contact entries when any has a kind
/// other than a bare frame, else as default_contact_frames so the estimator names the
/// sub-models), ft preprocessing indexed like model.sensors(), imu frame, derivatives, filter
/// and staleness settings. Call ValidateAgainstModel first.
core::EstimatorOptions MakeEstimatorOptions(const Config& config, const core::Model& model);

/// Setup: LocalisationOptions from estimator.localisation: thresholds (given, or from the
/// noise), sub-models checked by name, the link surfaces loaded from the model's URDF. Throws
/// ConfigError naming the file and key (and, for a mesh, the link and the file).
core::LocalisationOptions MakeLocalisationOptions(const Config& config, const core::Model& model);

}  // namespace wbe::service
