// The strict YAML configuration (service/config.hpp): structure and type errors name the file,
// the line and the key path; names are checked against the model; the shipped and embedded
// defaults load and describe iCubGenova04.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "service/config.hpp"
#include "wbe/core/model.hpp"
#include "wbe/resolver/resolver.hpp"

namespace wbe::service {
namespace {

namespace fs = std::filesystem;

const fs::path kSourceDir = WBE_SOURCE_DIR;
const fs::path kIcubYaml = kSourceDir / "config" / "icub.yaml";

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// The message LoadConfigFromString throws for `yaml` (fails the test when it loads).
std::string LoadError(const std::string& yaml, const std::string& name = "test.yaml") {
  try {
    LoadConfigFromString(yaml, name, ".");
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "loaded without error:\n" << yaml;
  return "";
}

const core::Model& Icub() {
  static const core::Model model =
      core::Model::FromUrdfFile(resolver::ResolveRobotModel("iCubGenova04"));
  return model;
}

std::string ValidationError(const std::string& yaml, const core::Model& model) {
  const Config config = LoadConfigFromString(yaml, "check.yaml", ".");
  try {
    ValidateAgainstModel(config, model);
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "validated without error:\n" << yaml;
  return "";
}

TEST(Config, ShippedIcubConfigDescribesIcubGenova04) {
  const Config config = LoadConfig(kIcubYaml);
  EXPECT_EQ(config.source, kIcubYaml.string());
  EXPECT_EQ(config.robot.model, "iCubGenova04");
  EXPECT_EQ(config.robot.base_frame, "root_link");
  ASSERT_TRUE(config.robot.sensors.has_value());
  EXPECT_EQ(*config.robot.sensors,
            (std::vector<std::string>{"l_arm_ft", "r_arm_ft", "l_leg_ft", "r_leg_ft"}));
  ASSERT_TRUE(config.estimator.contacts.has_value());
  std::vector<std::string> frames;
  for (const ContactConfig& c : *config.estimator.contacts) {
    frames.push_back(c.frame);
    EXPECT_EQ(c.kind, core::ContactKind::kWrench);
  }
  EXPECT_EQ(frames,
            (std::vector<std::string>{"root_link", "l_hand", "r_hand", "l_sole", "r_sole"}));
  ASSERT_EQ(config.limbs.size(), 6U);
  const std::vector<std::size_t> sizes = {7, 7, 6, 6, 3, 3};
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(config.limbs[i].joints.size(), sizes[i]) << config.limbs[i].name;
    EXPECT_GT(config.limbs[i].where.line, 0) << "limbs given in the file";
  }
  EXPECT_EQ(config.dds.topic_prefix, "rt/wbe/");
  EXPECT_EQ(config.dds.domain_id, 0);
  // Every name in it exists in the official model, and every moving joint is in one limb.
  ValidateAgainstModel(config, Icub());
  std::size_t joints = 0;
  for (const LimbConfig& limb : config.limbs) {
    joints += limb.joints.size();
  }
  EXPECT_EQ(joints, static_cast<std::size_t>(Icub().nq()));
}

TEST(Config, EmbeddedCopyIsTheShippedFile) {
  EXPECT_EQ(std::string(EmbeddedDefaultConfigText()), ReadFile(kIcubYaml));
  const Config config = LoadConfigFromString(EmbeddedDefaultConfigText(),
                                             std::string(kEmbeddedConfigName), ".");
  EXPECT_EQ(config.robot.model, "iCubGenova04");
  ValidateAgainstModel(config, Icub());
}

TEST(Config, DefaultFallsBackToTheEmbeddedCopy) {
  const fs::path old = fs::current_path();
  const fs::path empty =
      fs::temp_directory_path() / ("wbe_config_test_" + std::to_string(getpid()));
  fs::create_directories(empty);
  fs::current_path(empty);
  const Config fallback = LoadDefaultConfig();
  fs::create_directories(empty / "config");
  std::ofstream(empty / "config" / "icub.yaml") << "robot:\n  model: local_robot\n";
  const Config local = LoadDefaultConfig();
  fs::current_path(old);
  fs::remove_all(empty);
  EXPECT_EQ(fallback.source, kEmbeddedConfigName);
  EXPECT_EQ(fallback.robot.model, "iCubGenova04");
  EXPECT_EQ(local.source, "config/icub.yaml");
  EXPECT_EQ(local.robot.model, "local_robot");
}

TEST(Config, UnknownKeyNamesFileLineAndKeyPath) {
  const std::string message = LoadError(
      "robot:\n"
      "  model: iCubGenova04\n"
      "estimator:\n"
      "  sample_period: 0.001\n"
      "  contact: [root_link]\n",
      "my.yaml");
  EXPECT_NE(message.find("my.yaml:5:3: estimator.contact: unknown key 'contact' in estimator"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("contacts"), std::string::npos) << "lists the allowed keys: " << message;
  EXPECT_NE(LoadError("robots:\n  model: x\n").find("test.yaml:1:1: robots: unknown key"),
            std::string::npos);
  EXPECT_NE(LoadError("dds:\n  qos:\n    durability: transient\n")
                .find("test.yaml:3:5: dds.qos.durability: unknown key"),
            std::string::npos);
}

TEST(Config, WrongTypesNameFileLineAndKeyPath) {
  EXPECT_NE(LoadError("estimator:\n  sample_period: fast\n")
                .find("test.yaml:2:18: estimator.sample_period: expected a number, got 'fast'"),
            std::string::npos);
  EXPECT_NE(LoadError("estimator:\n  sample_period: \"0.001\"\n")
                .find("estimator.sample_period: expected a number, got the quoted string"),
            std::string::npos);
  EXPECT_NE(LoadError("robot:\n  sensors: l_arm_ft\n")
                .find("test.yaml:2:12: robot.sensors: expected a list, got 'l_arm_ft'"),
            std::string::npos);
  EXPECT_NE(LoadError("robot: [a, b]\n").find("test.yaml:1:8: robot: expected a mapping"),
            std::string::npos);
  EXPECT_NE(LoadError("robot:\n  base_frame:\n")
                .find("robot.base_frame: expected a string, got null"),
            std::string::npos);
  EXPECT_NE(LoadError("dds:\n  domain_id: 1.5\n")
                .find("test.yaml:2:14: dds.domain_id: expected an integer, got '1.5'"),
            std::string::npos);
  EXPECT_NE(LoadError("dds:\n  domain_id: 300\n")
                .find("dds.domain_id: expected an integer in 0..232"),
            std::string::npos);
  EXPECT_NE(LoadError("estimator:\n  derivatives: guess\n")
                .find("estimator.derivatives: expected one of input, estimate; got 'guess'"),
            std::string::npos);
  EXPECT_NE(LoadError("estimator:\n  stale_after: -1\n")
                .find("estimator.stale_after: expected a number > 0"),
            std::string::npos);
  EXPECT_NE(LoadError("estimator:\n  stale_after: .inf\n").find("expected a finite number"),
            std::string::npos);
  EXPECT_NE(LoadError("estimator:\n  stale_after: 1e999\n").find("out of range"),
            std::string::npos);
}

TEST(Config, FtSectionShapesAreChecked) {
  EXPECT_NE(LoadError("ft:\n  l_arm_ft:\n    offset: [1, 2, 3, 4, 5]\n")
                .find("test.yaml:3:13: ft.l_arm_ft.offset: expected a list of 6 numbers, got 5"),
            std::string::npos);
  EXPECT_NE(LoadError("ft:\n  l_arm_ft:\n    calibration:\n"
                      "      - [1, 0, 0, 0, 0, 0]\n      - [0, 1, 0, 0, 0, 0]\n"
                      "      - [0, 0, 1, 0, 0]\n      - [0, 0, 0, 1, 0, 0]\n"
                      "      - [0, 0, 0, 0, 1, 0]\n      - [0, 0, 0, 0, 0, 1]\n")
                .find("test.yaml:6:9: ft.l_arm_ft.calibration[2]: expected a list of 6 numbers"),
            std::string::npos);
  EXPECT_NE(LoadError("ft:\n  l_arm_ft:\n    saturation: [1, 1, 0, 1, 1, 1]\n")
                .find("ft.l_arm_ft.saturation[2]: a saturation limit must be > 0"),
            std::string::npos);
  EXPECT_NE(LoadError("ft:\n  l_arm_ft:\n    gain: 2\n").find("ft.l_arm_ft.gain: unknown key"),
            std::string::npos);

  const Config config = LoadConfigFromString(
      "ft:\n"
      "  r_arm_ft:\n"
      "    offset: [1, 2, 3, 4, 5, 6]\n"
      "    calibration: [[2, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, 0, 1, 0, 0, 0],\n"
      "                  [0, 0, 0, 1, 0, 0], [0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 3]]\n"
      "    temperature_coefficient: [0.1, 0, 0, 0, 0, 0]\n"
      "    reference_temperature: 30\n"
      "    saturation: [100, 100, 100, 10, 10, 10]\n"
      "    lowpass_cutoff_hz: 20\n",
      "ft.yaml", ".");
  ASSERT_EQ(config.ft.size(), 1U);
  const core::FtPreprocessing& pre = config.ft[0].preprocessing;
  EXPECT_EQ(config.ft[0].sensor, "r_arm_ft");
  EXPECT_EQ(pre.offset, (core::Vec6() << 1, 2, 3, 4, 5, 6).finished());
  EXPECT_TRUE(pre.use_calibration);
  EXPECT_EQ(pre.calibration(0, 0), 2.0);
  EXPECT_EQ(pre.calibration(5, 5), 3.0);
  EXPECT_EQ(pre.temperature_coefficient[0], 0.1);
  EXPECT_EQ(pre.reference_temperature, 30.0);
  EXPECT_TRUE(pre.use_saturation);
  EXPECT_EQ(pre.saturation[3], 10.0);
  EXPECT_EQ(pre.lowpass_cutoff_hz, 20.0);

  // Into EstimatorOptions, indexed like model.sensors().
  const core::Model& model = Icub();
  ValidateAgainstModel(config, model);
  const core::EstimatorOptions options = MakeEstimatorOptions(config, model);
  ASSERT_EQ(options.ft.size(), model.sensors().size());
  const auto r_arm = static_cast<std::size_t>(*model.FindSensor("r_arm_ft"));
  const auto l_arm = static_cast<std::size_t>(*model.FindSensor("l_arm_ft"));
  EXPECT_EQ(options.ft[r_arm].offset, pre.offset);
  EXPECT_FALSE(options.ft[l_arm].use_saturation);
}

TEST(Config, DuplicatesAndContactShapes) {
  EXPECT_NE(LoadError("robot:\n  model: a\n  model: b\n")
                .find("test.yaml:3:3: robot.model: duplicate key"),
            std::string::npos);
  EXPECT_NE(LoadError("robot:\n  sensors: [l_arm_ft, l_arm_ft]\n")
                .find("robot.sensors[1]: 'l_arm_ft' is listed twice"),
            std::string::npos);
  EXPECT_NE(LoadError("estimator:\n  contacts: [l_hand, {frame: l_hand, kind: force}]\n")
                .find("estimator.contacts[1]: frame 'l_hand' is already a contact"),
            std::string::npos);
  EXPECT_NE(LoadError("estimator:\n  contacts:\n    - {frame: l_hand, kind: torque}\n")
                .find("test.yaml:3:29: estimator.contacts[0].kind: expected one of wrench, force, "
                      "force_direction; got 'torque'"),
            std::string::npos);
  EXPECT_NE(LoadError("estimator:\n  contacts: [{frame: l_sole, kind: force_direction}]\n")
                .find("needs 'direction"),
            std::string::npos);
  EXPECT_NE(LoadError("estimator:\n  contacts: [{frame: l_sole, direction: [0, 0, 1]}]\n")
                .find("applies only to kind force_direction"),
            std::string::npos);
  EXPECT_NE(LoadError("estimator:\n  contacts: [{kind: force}]\n").find("missing key 'frame'"),
            std::string::npos);

  const Config config = LoadConfigFromString(
      "estimator:\n  contacts: [root_link, {frame: l_sole, kind: force_direction, "
      "direction: [0, 0, 2]}, {frame: r_sole, kind: force}]\n",
      "c.yaml", ".");
  const auto& contacts = *config.estimator.contacts;
  ASSERT_EQ(contacts.size(), 3U);
  EXPECT_EQ(contacts[1].kind, core::ContactKind::kForceDirection);
  EXPECT_DOUBLE_EQ(contacts[1].direction.z(), 1.0) << "normalised";
  EXPECT_EQ(contacts[2].kind, core::ContactKind::kForce);
  // Mixed kinds go to EstimatorOptions::contacts; bare frames to default_contact_frames.
  const core::EstimatorOptions mixed = MakeEstimatorOptions(config, Icub());
  EXPECT_EQ(mixed.contacts.size(), 3U);
  EXPECT_TRUE(mixed.default_contact_frames.empty());
  const core::EstimatorOptions bare =
      MakeEstimatorOptions(LoadConfig(kIcubYaml), Icub());
  EXPECT_TRUE(bare.contacts.empty());
  EXPECT_EQ(bare.default_contact_frames.size(), 5U);
}

TEST(Config, YamlSyntaxErrorNamesFileAndLine) {
  const std::string message = LoadError("robot:\n  model: [unclosed\n", "broken.yaml");
  EXPECT_NE(message.find("broken.yaml:"), std::string::npos) << message;
  EXPECT_NE(message.find("YAML syntax error"), std::string::npos) << message;
  EXPECT_NE(LoadError("- a\n- b\n").find("test.yaml:1:1: (top level): expected a mapping"),
            std::string::npos);
}

TEST(Config, EmptyFileGivesDefaults) {
  const Config config = LoadConfigFromString("", "empty.yaml", ".");
  EXPECT_TRUE(config.robot.model.empty());
  EXPECT_FALSE(config.robot.sensors.has_value());
  EXPECT_FALSE(config.estimator.contacts.has_value());
  EXPECT_TRUE(config.limbs.empty()) << "no limbs section: no per-limb view (no built-in limbs)";
  EXPECT_FALSE(config.controller.motors.has_value());
  EXPECT_EQ(config.controller.gains.lowpass_hz, 2.0);
  EXPECT_EQ(config.dds.topic_prefix, "rt/wbe/");
}

TEST(Config, RelativeModelPathIsRelativeToTheFile) {
  const fs::path dir = fs::temp_directory_path() / ("wbe_config_rel_" + std::to_string(getpid()));
  fs::create_directories(dir / "configs");
  std::ofstream(dir / "configs" / "robot.yaml") << "robot:\n  model: ../urdf/arm.urdf\n";
  const Config config = LoadConfig(dir / "configs" / "robot.yaml");
  fs::remove_all(dir);
  EXPECT_EQ(fs::path(config.robot.model), (dir / "urdf" / "arm.urdf").lexically_normal());
  // A bare name stays a robot name for the resolver.
  EXPECT_EQ(LoadConfigFromString("robot:\n  model: iCubGenova04\n", "x.yaml", "/somewhere")
                .robot.model,
            "iCubGenova04");
  // And an unresolvable one names the file and line.
  const Config missing = LoadConfigFromString("robot:\n  model: NoSuchRobot\n", "m.yaml", ".");
  try {
    (void)ResolveModelPath(missing);
    ADD_FAILURE() << "resolved NoSuchRobot";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("m.yaml:2:10: robot.model: "), std::string::npos)
        << e.what();
  }
}

TEST(Config, BadNamesAgainstTheModelNameFileKeyAndLine) {
  const std::string message = ValidationError(
      "robot:\n"
      "  base_frame: root_link\n"
      "  sensors: [l_arm_ft, l_arm_fx]\n"
      "estimator:\n"
      "  contacts: [root_link, l_hnd]\n"
      "  imu_frame: no_imu\n"
      "ft:\n"
      "  r_leg_fx:\n"
      "    offset: [0, 0, 0, 0, 0, 0]\n"
      "limbs:\n"
      "  left_arm: [l_shoulder_pitch, l_elbw]\n"
      "  torso: [torso_pitch, torso_roll, torso_yaw, l_shoulder_pitch]\n",
      Icub());
  // Every problem is listed, each with file:line:column and key path.
  EXPECT_NE(message.find("check.yaml:3:23: robot.sensors[1]: unknown F/T sensor 'l_arm_fx'"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("l_foot_ft"), std::string::npos) << "lists the sensors: " << message;
  EXPECT_NE(message.find("check.yaml:5:25: estimator.contacts[1]: unknown frame 'l_hnd'"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("check.yaml:6:14: estimator.imu_frame: unknown frame 'no_imu'"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("check.yaml:8:3: ft.r_leg_fx: unknown F/T sensor 'r_leg_fx'"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("check.yaml:11:32: limbs.left_arm[1]: unknown joint 'l_elbw'"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("check.yaml:12:47: limbs.torso[3]: joint 'l_shoulder_pitch' is already "
                         "in limb left_arm"),
            std::string::npos)
      << message;
}

TEST(Config, AnotherRobotNamesItsOwnLimbs) {
  const core::Model arm =
      core::Model::FromUrdfFile(fs::path(WBE_TEST_DATA) / "two_sensor_arm.urdf");
  // Any limb names, in file order; no iCub limb is implied.
  const Config config =
      LoadConfigFromString("limbs:\n  upper: [j1]\n  lower: [j2]\n", "check.yaml", ".");
  ASSERT_EQ(config.limbs.size(), 2U);
  EXPECT_EQ(config.limbs[0].name, "upper");
  EXPECT_EQ(config.limbs[1].name, "lower");
  ValidateAgainstModel(config, arm);
  // Limbs written in the file are always checked.
  try {
    ValidateAgainstModel(LoadConfigFromString("limbs:\n  left_arm: [j1, j3]\n", "w.yaml", "."),
                         arm);
    ADD_FAILURE() << "accepted j3";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "w.yaml:2:18: limbs.left_arm[1]: unknown joint 'j3': not a moving joint of "
              "two_sensor_arm");
  }
}

// The one YAML dialect: a quoted number is a string, an empty string is an error, in every
// configuration file (tests/sim checks the scenario and actuator files say the same).
TEST(Config, QuotedNumbersAndEmptyStringsAreErrors) {
  EXPECT_NE(LoadError("controller:\n  lowpass_hz: '2.0'\n")
                .find("test.yaml:2:15: controller.lowpass_hz: expected a number, got the quoted "
                      "string '2.0'"),
            std::string::npos);
  EXPECT_NE(LoadError("robot:\n  model: ''\n").find("robot.model: expected a non-empty string"),
            std::string::npos);
}

TEST(Config, ControllerSectionReadsTheSharedMotorDescription) {
  const Config config = LoadConfig(kIcubYaml);
  ASSERT_TRUE(config.controller.motors.has_value());
  EXPECT_EQ(config.controller.motors_file, (kSourceDir / "config" / "motors.yaml").lexically_normal());
  EXPECT_EQ(config.controller.motors->groups.size(), 3U);
  EXPECT_EQ(config.controller.gains.lowpass_hz, 2.0);
  EXPECT_EQ(config.controller.gains.impedance_rate, 8.0);
  EXPECT_EQ(config.controller.gains.torque_reference_stiffness, 0.3);
  EXPECT_EQ(config.controller.gains.min_reference_stiffness, 0.1);
  EXPECT_EQ(config.controller.gains.max_stiffness, 20.0);
  EXPECT_EQ(config.controller.gains.max_torque, 20.0);
  // The embedded copy reads the embedded motors.yaml, whatever the working directory.
  const Config embedded = LoadConfigFromString(EmbeddedDefaultConfigText(),
                                               std::string(kEmbeddedConfigName), "/nonexistent");
  ASSERT_TRUE(embedded.controller.motors.has_value());
  EXPECT_EQ(embedded.controller.motors->source, kEmbeddedMotorsName);
  EXPECT_EQ(embedded.controller.motors->groups.size(), 3U);
  // A right arm's regulator from the configuration alone: core's S, B and T.
  const core::LimbMotors arm = core::LimbMotorParams(
      *config.controller.motors,
      {"r_shoulder_pitch", "r_shoulder_roll", "r_shoulder_yaw", "r_elbow"});
  EXPECT_TRUE(arm.T.topLeftCorner(3, 3).isApprox(core::ShoulderCouplingMatrix(0.6154), 0.0));
  EXPECT_DOUBLE_EQ(arm.volts_per_nm[0], 1.5 / (100 * 0.05));  // large: R / (N K_t)
  EXPECT_DOUBLE_EQ(arm.damping[3], 100.0 * 100.0 * 0.035 * 0.035 / 2.1);  // medium elbow
  const core::LimbControlParams p = core::LimbControlParamsFor(
      "right_arm", {"r_shoulder_pitch", "r_shoulder_roll", "r_shoulder_yaw", "r_elbow"}, arm,
      config.controller.gains, core::ReferenceStiffness(config.controller.gains, {}), 0.001);
  EXPECT_EQ(p.lowpass_hz, 2.0);
  EXPECT_EQ(p.max_torque, 20.0);
  ValidateAgainstModel(config, Icub());
  // A missing motors file is the key's error.
  EXPECT_NE(LoadError("controller:\n  motors: nope.yaml\n")
                .find("test.yaml:2:11: controller.motors: nope.yaml: cannot open the motor "
                      "description"),
            std::string::npos);
}

}  // namespace
}  // namespace wbe::service

namespace wbe::service {
namespace {

/// dds.security.dir (docs/security.md): relative to the file's directory, absolute kept, and a
/// typo or an empty value is an error naming the key.
TEST(Config, DdsSecurityDirResolvesAgainstTheFile) {
  EXPECT_TRUE(LoadConfigFromString("dds:\n  domain_id: 3\n", "a.yaml", "/etc/wbe")
                  .dds.security_dir.empty());
  EXPECT_EQ(LoadConfigFromString("dds:\n  security:\n    dir: pki/serve\n", "a.yaml", "/etc/wbe")
                .dds.security_dir,
            std::filesystem::path("/etc/wbe/pki/serve"));
  EXPECT_EQ(LoadConfigFromString("dds:\n  security:\n    dir: /srv/pki/op\n", "a.yaml", "/etc/wbe")
                .dds.security_dir,
            std::filesystem::path("/srv/pki/op"));
  EXPECT_NE(LoadError("dds:\n  security:\n    directory: x\n").find("dds.security.directory"),
            std::string::npos);
  EXPECT_NE(LoadError("dds:\n  security:\n    dir: ''\n").find("dds.security.dir"),
            std::string::npos);
}

}  // namespace
}  // namespace wbe::service

namespace wbe::service {
namespace {

// Found by tests/fuzz (motors, actuators, scenario): yaml-cpp 0.7's LoadAll never returns on
// a lone ','. Every configuration reader goes through yaml::Reader::Parse, which now refuses it.
TEST(ConfigYamlSyntax, ALoneCommaIsASyntaxErrorNotAHang) {
  for (const std::string text : {",", ",\n", "  ,", ",x"}) {
    const std::string what = LoadError(text, "comma.yaml");
    EXPECT_NE(what.find("comma.yaml:1:"), std::string::npos) << text << ": " << what;
    EXPECT_NE(what.find("YAML syntax error"), std::string::npos) << text << ": " << what;
  }
}

TEST(ConfigYamlSyntax, ASecondDocumentIsRefusedWhereItStarts) {
  const std::string what = LoadError("dds:\n  domain_id: 3\n---\ndds:\n  domain_id: 4\n",
                                     "two.yaml");
  EXPECT_NE(what.find("two.yaml:3:"), std::string::npos) << what;
  EXPECT_NE(what.find("one YAML document"), std::string::npos) << what;
}

TEST(ConfigYamlSyntax, OneDocumentWithAnExplicitStartLoads) {
  const Config config = LoadConfigFromString("---\ndds:\n  domain_id: 7\n", "one.yaml", ".");
  EXPECT_EQ(config.dds.domain_id, 7);
}

}  // namespace
}  // namespace wbe::service

namespace wbe::service {
namespace {

TEST(Config, LocalisationReachAndSmoothingAreReadAndChecked) {
  const Config defaults = LoadConfigFromString("estimator:\n  localisation:\n    enabled: false\n",
                                               "loc.yaml", ".");
  EXPECT_DOUBLE_EQ(defaults.estimator.localisation.reach, 0.05);
  EXPECT_DOUBLE_EQ(defaults.estimator.localisation.smoothing, 0.02);
  const Config set = LoadConfigFromString(
      "estimator:\n  localisation:\n    reach: 0.1\n    smoothing: 0\n", "loc.yaml", ".");
  EXPECT_DOUBLE_EQ(set.estimator.localisation.reach, 0.1);
  EXPECT_DOUBLE_EQ(set.estimator.localisation.smoothing, 0.0);
  EXPECT_NE(LoadError("estimator:\n  localisation:\n    reach: -0.01\n")
                .find("test.yaml:3:12: estimator.localisation.reach"),
            std::string::npos)
      << LoadError("estimator:\n  localisation:\n    reach: -0.01\n");
  EXPECT_NE(LoadError("estimator:\n  localisation:\n    smoothing: soon\n")
                .find("estimator.localisation.smoothing: expected a number"),
            std::string::npos);
  EXPECT_NE(LoadError("estimator:\n  localisation:\n    smooth: 0.1\n").find("smoothing"),
            std::string::npos)
      << "the unknown key's message lists the allowed ones";
}

}  // namespace
}  // namespace wbe::service
