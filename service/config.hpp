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

#include "wbe/core/estimator.hpp"
#include "wbe/core/model.hpp"

namespace wbe::service {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Where a value was written: file, 1-based line and column, and its key path
/// ("estimator.contacts[2].frame"). line == 0: not written in a file (a default, or a
/// command-line flag: file "command line", key "--contacts").
struct ConfigLocation {
  std::string file;
  int line = 0;
  int column = 0;
  std::string key;
  bool defaulted = false;  ///< a built-in default, not written anywhere
  /// "file:line:col: key", "file: key" or, for a default, "file: key (default)".
  [[nodiscard]] std::string Describe() const;
};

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
  std::string name;  ///< left_arm, right_arm, left_leg, right_leg, torso or head
  std::vector<std::string> joints;
  std::vector<ConfigLocation> joint_where;  ///< per joint
  ConfigLocation where;
};

enum class DdsReliability { kReliable, kBestEffort };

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
  } estimator;

  std::vector<FtConfig> ft;  ///< in file order
  /// Always the six limbs, in the order left_arm, right_arm, left_leg, right_leg, torso, head;
  /// a limb the file does not give keeps its iCub default.
  std::vector<LimbConfig> limbs;
  DdsConfig dds;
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

/// Setup: the default configuration: config/icub.yaml under the working directory if it
/// exists, else the copy embedded in the binary at build time.
Config LoadDefaultConfig();

/// The six limbs with the iCub joint names (what a file that omits `limbs` gets).
std::vector<LimbConfig> DefaultIcubLimbs();

/// Setup: resolves robot.model with resolver::ResolveRobotModel; throws ConfigError naming the file
/// and line when it is not given or not found.
std::filesystem::path ResolveModelPath(const Config& config);

/// Setup: ModelOptions (sensors, base link) from robot.sensors and robot.base_frame.
core::ModelOptions MakeModelOptions(const Config& config);

struct ValidationOptions {
  /// Check the limbs the file does not give (the iCub defaults). A tool that does not use
  /// limbs (wbe replay) turns this off so that a config for another robot need not list them;
  /// limbs written in the file are always checked.
  bool check_default_limbs = true;
};

/// Setup: checks every name against the model (sensors in robot.sensors and ft, frames in
/// robot.base_frame, estimator.contacts and estimator.imu_frame, joints in limbs) and that no
/// joint belongs to two limbs. Throws ConfigError listing every problem, each with its file,
/// line and key. A default limb none of whose joints exists gives one message for the limb.
void ValidateAgainstModel(const Config& config, const core::Model& model,
                          const ValidationOptions& options = {});

/// Setup: EstimatorOptions from the config: contacts (as Contact entries when any has a kind
/// other than a bare frame, else as default_contact_frames so the estimator names the
/// sub-models), ft preprocessing indexed like model.sensors(), imu frame, derivatives, filter
/// and staleness settings. Call ValidateAgainstModel first.
core::EstimatorOptions MakeEstimatorOptions(const Config& config, const core::Model& model);

std::string_view ToString(core::ContactKind kind);

}  // namespace wbe::service
