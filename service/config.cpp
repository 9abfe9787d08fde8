#include "service/config.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <system_error>

#include "service/serve_config.hpp"
#include "wbe/resolver/resolver.hpp"
#include "wbe/core/mesh.hpp"
#include "wbe/core/wire_names.hpp"
#include "wbe/yaml/motors.hpp"
#include "wbe/yaml/strict_yaml.hpp"

namespace wbe::service {

namespace {

using yaml::Join;  // the YAML reader's, for the lists in messages

using yaml::DescribeNode;
using Reader = yaml::Reader;

std::string ModelValue(const std::string& value, const std::filesystem::path& base_directory) {
  const bool is_path = value.find('/') != std::string::npos ||
                       (value.size() > 5 && value.ends_with(".urdf"));
  if (!is_path) {
    return value;
  }
  const std::filesystem::path path(value);
  if (path.is_absolute()) {
    return value;
  }
  return (base_directory / path).lexically_normal().string();
}

void ReadRobot(const Reader& reader, const YAML::Node& node, const std::string& path,
               const std::filesystem::path& base_directory, Config::Robot* robot) {
  reader.ForEachKey(
      node, path, {"model", "base_frame", "sensors"},
      [&](const std::string& key, const YAML::Node& value, const std::string& key_path) {
        if (key == "model") {
          robot->model = ModelValue(reader.String(value, key_path), base_directory);
          robot->model_where = reader.Where(value, key_path);
        } else if (key == "base_frame") {
          robot->base_frame = reader.String(value, key_path);
          robot->base_frame_where = reader.Where(value, key_path);
        } else if (key == "sensors") {
          std::vector<std::string> sensors;
          reader.Names(value, key_path, &sensors, &robot->sensors_where);
          robot->sensors = std::move(sensors);
        }
      });
}

core::ContactKind ParseContactKind(const Reader& reader, const YAML::Node& node,
                                   const std::string& path) {
  const std::string kind = reader.String(node, path);
  if (const auto parsed = core::ParseContactKind(kind)) {
    return *parsed;
  }
  reader.Fail(node, path,
              "expected one of " + core::ContactKindNames() + "; got '" + kind + "'");
}

ContactConfig ReadContact(const Reader& reader, const YAML::Node& node,
                          const std::string& path) {
  ContactConfig contact;
  contact.where = reader.Where(node, path);
  if (node.IsScalar()) {
    contact.frame = reader.String(node, path);
    return contact;
  }
  if (!node.IsMap()) {
    reader.Fail(node, path,
                "expected a frame name or a mapping {frame, kind, direction}, got " +
                    DescribeNode(node));
  }
  bool has_direction = false;
  YAML::Node direction_node;
  reader.ForEachKey(
      node, path, {"frame", "kind", "direction"},
      [&](const std::string& key, const YAML::Node& value, const std::string& key_path) {
        if (key == "frame") {
          contact.frame = reader.String(value, key_path);
        } else if (key == "kind") {
          contact.kind = ParseContactKind(reader, value, key_path);
        } else if (key == "direction") {
          contact.direction = reader.Vector<3>(value, key_path);
          has_direction = true;
          direction_node.reset(value);
        }
      });
  if (contact.frame.empty()) {
    reader.Fail(node, path, "missing key 'frame'");
  }
  if (contact.kind == core::ContactKind::kForceDirection) {
    if (!has_direction) {
      reader.Fail(node, path, "kind force_direction needs 'direction: [x, y, z]'");
    }
    const double norm = contact.direction.norm();
    if (!(norm > 1e-9)) {
      reader.Fail(direction_node, path + ".direction", "the direction must not be zero");
    }
    contact.direction /= norm;
  } else if (has_direction) {
    reader.Fail(direction_node, path + ".direction",
                "'direction' applies only to kind force_direction");
  }
  return contact;
}

void ReadLocalisation(const Reader& reader, const YAML::Node& node, const std::string& path,
                      Config::Estimator::Localisation* loc) {
  loc->where = reader.Where(node, path);
  reader.ForEachKey(
      node, path,
      {"enabled", "sub_models", "force_noise", "moment_noise", "lever", "min_force",
       "consistency_tolerance", "memory", "reach", "smoothing"},
      [&](const std::string& key, const YAML::Node& value, const std::string& key_path) {
        if (key == "enabled") {
          loc->enabled = reader.Bool(value, key_path);
        } else if (key == "sub_models") {
          reader.Names(value, key_path, &loc->sub_models, &loc->sub_models_where);
        } else if (key == "force_noise") {
          loc->force_noise = reader.NumberAtLeast(value, key_path, 0.0, false);
        } else if (key == "moment_noise") {
          loc->moment_noise = reader.NumberAtLeast(value, key_path, 0.0, false);
        } else if (key == "lever") {
          loc->lever = reader.NumberAtLeast(value, key_path, 0.0, false);
        } else if (key == "min_force") {
          loc->min_force = reader.NumberAtLeast(value, key_path, 0.0, true);
        } else if (key == "consistency_tolerance") {
          loc->consistency_tolerance = reader.NumberAtLeast(value, key_path, 0.0, true);
        } else if (key == "memory") {
          loc->memory = reader.NumberAtLeast(value, key_path, 0.0, false);
        } else if (key == "reach") {
          loc->reach = reader.NumberAtLeast(value, key_path, 0.0, false);
        } else if (key == "smoothing") {
          loc->smoothing = reader.NumberAtLeast(value, key_path, 0.0, false);
        }
      });
}

void ReadEstimator(const Reader& reader, const YAML::Node& node, const std::string& path,
                   Config::Estimator* estimator) {
  reader.ForEachKey(
      node, path,
      {"contacts", "imu_frame", "derivatives", "derivative_cutoff_hz", "sample_period",
       "stale_after", "offset_tracking", "localisation"},
      [&](const std::string& key, const YAML::Node& value, const std::string& key_path) {
        if (key == "contacts") {
          reader.ExpectSequence(value, key_path);
          std::vector<ContactConfig> contacts;
          for (std::size_t i = 0; i < value.size(); ++i) {
            const std::string item_path = key_path + "[" + std::to_string(i) + "]";
            ContactConfig contact = ReadContact(reader, value[i], item_path);
            for (const ContactConfig& other : contacts) {
              if (other.frame == contact.frame) {
                reader.Fail(value[i], item_path,
                            "frame '" + contact.frame + "' is already a contact (" +
                                other.where.key + ")");
              }
            }
            contacts.push_back(std::move(contact));
          }
          estimator->contacts = std::move(contacts);
          estimator->contacts_where = reader.Where(value, key_path);
        } else if (key == "imu_frame") {
          estimator->imu_frame = reader.String(value, key_path);
          estimator->imu_frame_where = reader.Where(value, key_path);
        } else if (key == "derivatives") {
          const std::string source = reader.String(value, key_path);
          if (source == "input") {
            estimator->derivatives = core::DerivativeSource::kInput;
          } else if (source == "estimate") {
            estimator->derivatives = core::DerivativeSource::kEstimate;
          } else {
            reader.Fail(value, key_path, "expected one of input, estimate; got '" + source + "'");
          }
        } else if (key == "derivative_cutoff_hz") {
          estimator->derivative_cutoff_hz = reader.NumberAtLeast(value, key_path, 0.0, true);
        } else if (key == "sample_period") {
          estimator->sample_period = reader.NumberAtLeast(value, key_path, 0.0, true);
        } else if (key == "stale_after") {
          estimator->stale_after = reader.NumberAtLeast(value, key_path, 0.0, true);
        } else if (key == "offset_tracking") {
          ReadOffsetTracking(reader, value, key_path, &estimator->offset_tracking);
        } else if (key == "localisation") {
          ReadLocalisation(reader, value, key_path, &estimator->localisation);
        }
      });
}

FtConfig ReadFtSensor(const Reader& reader, const std::string& sensor, const YAML::Node& node,
                      const std::string& path) {
  FtConfig ft;
  ft.sensor = sensor;
  ft.where = reader.KeyWhere(path);
  core::FtPreprocessing& pre = ft.preprocessing;
  reader.ForEachKey(
      node, path,
      {"offset", "calibration", "temperature_coefficient", "reference_temperature", "saturation",
       "lowpass_cutoff_hz"},
      [&](const std::string& key, const YAML::Node& value, const std::string& key_path) {
        if (key == "offset") {
          pre.offset = reader.Vector<6>(value, key_path);
        } else if (key == "calibration") {
          pre.calibration = reader.Matrix<6, 6>(value, key_path);
          pre.use_calibration = true;
        } else if (key == "temperature_coefficient") {
          pre.temperature_coefficient = reader.Vector<6>(value, key_path);
        } else if (key == "reference_temperature") {
          pre.reference_temperature = reader.Number(value, key_path);
        } else if (key == "saturation") {
          pre.saturation = reader.Vector<6>(value, key_path);
          for (int i = 0; i < 6; ++i) {
            if (!(pre.saturation[i] > 0.0)) {
              reader.Fail(value[static_cast<std::size_t>(i)],
                          key_path + "[" + std::to_string(i) + "]",
                          "a saturation limit must be > 0");
            }
          }
          pre.use_saturation = true;
        } else if (key == "lowpass_cutoff_hz") {
          pre.lowpass_cutoff_hz = reader.NumberAtLeast(value, key_path, 0.0, false);
        }
      });
  return ft;
}

/// dds.security: {dir: DIR}, DIR relative to the file's directory (docs/security.md).
void ReadDdsSecurity(const Reader& reader, const YAML::Node& node, const std::string& path,
                     DdsConfig* dds) {
  reader.ForEachKey(node, path, {"dir"},
                    [&](const std::string& /*key*/, const YAML::Node& value,
                        const std::string& key_path) {
                      const std::string dir = reader.String(value, key_path);
                      if (dir.empty()) {
                        reader.Fail(value, key_path, "an empty security directory");
                      }
                      dds->security_dir = dir;
                    });
}

/// dds.diagnostics: {rate_hz: R >= 0 (0: none), topic: T} (docs/dds.md, "Diagnostics").
void ReadDiagnostics(const Reader& reader, const YAML::Node& node, const std::string& path,
                     DdsConfig* dds) {
  reader.ForEachKey(node, path, {"rate_hz", "topic"},
                    [&](const std::string& key, const YAML::Node& value,
                        const std::string& key_path) {
                      if (key == "rate_hz") {
                        dds->diagnostics_rate_hz =
                            reader.NumberAtLeast(value, key_path, 0.0, false);
                      } else {
                        dds->diagnostics_topic = reader.String(value, key_path);
                        if (dds->diagnostics_topic.empty() ||
                            dds->diagnostics_topic.find_first_of(" \t\n") !=
                                std::string::npos) {
                          reader.Fail(value, key_path,
                                      "a topic name must be non-empty, without white space");
                        }
                      }
                    });
}

void ReadDds(const Reader& reader, const YAML::Node& node, const std::string& path,
             DdsConfig* dds) {
  reader.ForEachKey(
      node, path,
      {"domain_id", "topic_prefix", "input_prefix", "stale_periods", "status_rate_hz", "qos",
       "security", "outputs", "realtime", "diagnostics", "cycle"},
      [&](const std::string& key, const YAML::Node& value, const std::string& key_path) {
        if (key == "domain_id") {
          // Cyclone DDS accepts domain ids 0..232 (the RTPS port mapping's limit).
          dds->domain_id = reader.Integer(value, key_path, 0, 232);
        } else if (key == "topic_prefix") {
          dds->topic_prefix = reader.String(value, key_path);
          if (dds->topic_prefix.find_first_of(" \t\n") != std::string::npos) {
            reader.Fail(value, key_path, "a topic prefix must not contain white space");
          }
        } else if (key == "input_prefix") {
          dds->input_prefix = reader.String(value, key_path);
          if (dds->input_prefix.find_first_of(" \t\n") != std::string::npos) {
            reader.Fail(value, key_path, "a topic prefix must not contain white space");
          }
        } else if (key == "stale_periods") {
          dds->stale_periods = reader.NumberAtLeast(value, key_path, 0.0, true);
        } else if (key == "status_rate_hz") {
          dds->status_rate_hz = reader.NumberAtLeast(value, key_path, 0.0, true);
        } else if (key == "diagnostics") {
          ReadDiagnostics(reader, value, key_path, dds);
        } else if (key == "cycle") {
          const std::string cycle = reader.String(value, key_path);
          if (cycle == "listener") {
            dds->cycle = DdsCycle::kListener;
          } else if (cycle == "waitset") {
            dds->cycle = DdsCycle::kWaitSet;
          } else {
            reader.Fail(value, key_path,
                        "expected one of listener, waitset; got '" + cycle + "'");
          }
        } else if (key == "security") {
          ReadDdsSecurity(reader, value, key_path, dds);
        } else if (key == "outputs") {
          ReadOutputRates(reader, value, key_path, &dds->output_rates);
        } else if (key == "realtime") {
          ReadRealtime(reader, value, key_path, &dds->realtime);
        } else if (key == "qos") {
          reader.ForEachKey(
              value, key_path, {"reliability", "input_reliability", "depth"},
              [&](const std::string& qos_key, const YAML::Node& qos_value,
                  const std::string& qos_path) {
                if (qos_key == "reliability" || qos_key == "input_reliability") {
                  DdsReliability* target =
                      qos_key == "reliability" ? &dds->reliability : &dds->input_reliability;
                  const std::string reliability = reader.String(qos_value, qos_path);
                  if (reliability == "reliable") {
                    *target = DdsReliability::kReliable;
                  } else if (reliability == "best_effort") {
                    *target = DdsReliability::kBestEffort;
                  } else {
                    reader.Fail(qos_value, qos_path,
                                "expected one of reliable, best_effort; got '" + reliability +
                                    "'");
                  }
                } else if (qos_key == "depth") {
                  dds->history_depth = reader.Integer(qos_value, qos_path, 1, 100000);
                }
              });
        }
      });
}

/// controller: the motor description (loaded here, relative to the file's directory) and the
/// gains of core::ControllerGains.
void ReadController(const Reader& reader, const YAML::Node& node, const std::string& path,
                    const std::filesystem::path& base_directory, bool embedded,
                    ControllerConfig* controller) {
  core::ControllerGains& g = controller->gains;
  reader.ForEachKey(
      node, path,
      {"motors", "lowpass_hz", "impedance_rate", "torque_reference_stiffness",
       "min_reference_stiffness", "max_stiffness", "max_torque", "late_samples"},
      [&](const std::string& key, const YAML::Node& value, const std::string& key_path) {
        if (key == "motors") {
          const std::filesystem::path file = reader.String(value, key_path);
          controller->motors_where = reader.Where(value, key_path);
          controller->motors_file =
              file.is_absolute() ? file : (base_directory / file).lexically_normal();
          try {
            // The embedded configuration's motors file is the embedded copy of motors.yaml.
            controller->motors =
                embedded && file == "motors.yaml"
                    ? yaml::ParseMotors(EmbeddedMotorsText(), std::string(kEmbeddedMotorsName))
                    : yaml::LoadMotors(controller->motors_file);
          } catch (const ConfigError& e) {
            const std::string what = e.what();
            // A file that cannot be opened is this key's problem; an error inside it names it.
            if (what.find(": cannot ") != std::string::npos &&
                what.rfind(controller->motors_file.string(), 0) == 0) {
              reader.Fail(value, key_path, what);
            }
            throw;
          }
        } else if (key == "lowpass_hz") {
          g.lowpass_hz = reader.NumberAtLeast(value, key_path, 0.0, false);
        } else if (key == "impedance_rate") {
          g.impedance_rate = reader.Positive(value, key_path);
        } else if (key == "torque_reference_stiffness") {
          g.torque_reference_stiffness = reader.Positive(value, key_path);
        } else if (key == "min_reference_stiffness") {
          g.min_reference_stiffness = reader.Positive(value, key_path);
        } else if (key == "max_stiffness") {
          g.max_stiffness = reader.Positive(value, key_path, true);
        } else if (key == "max_torque") {
          g.max_torque = reader.Positive(value, key_path, true);
        } else if (key == "late_samples") {
          core::SetpointGuardOptions& late = controller->late_samples;
          reader.ForEachKey(
              value, key_path, {"grace_periods", "ramp_time", "resume_samples", "clock"},
              [&](const std::string& late_key, const YAML::Node& late_value,
                  const std::string& late_path) {
                if (late_key == "grace_periods") {
                  late.grace_periods = reader.NumberAtLeast(late_value, late_path, 0.0, false);
                } else if (late_key == "ramp_time") {
                  late.ramp_time = reader.NumberAtLeast(late_value, late_path, 0.0, false);
                } else if (late_key == "resume_samples") {
                  late.resume_samples = reader.Integer(late_value, late_path, 1, 1000000);
                } else if (late_key == "clock") {
                  const std::string clock = reader.String(late_value, late_path);
                  if (clock != "wall" && clock != "stamp") {
                    reader.Fail(late_value, late_path,
                                "expected wall or stamp, got '" + clock + "'");
                  }
                  controller->late_samples_stamp_clock = clock == "stamp";
                }
              });
        }
      });
}

}  // namespace

namespace {

Config ParseConfig(std::string_view text, const std::string& source_name,
                   const std::filesystem::path& base_directory, bool embedded) {
  Config config;
  config.source = source_name;
  config.base_directory = base_directory;
  const Reader reader(source_name);
  const YAML::Node root = reader.Parse(text);
  if (!root.IsDefined() || root.IsNull()) {
    return config;  // an empty file: every default
  }
  if (!root.IsMap()) {
    reader.Fail(root, "(top level)", "expected a mapping, got " + DescribeNode(root));
  }

  reader.ForEachKey(
      root, "", {"robot", "estimator", "ft", "limbs", "dds", "controller"},
      [&](const std::string& key, const YAML::Node& value, const std::string& path) {
        if (key == "robot") {
          ReadRobot(reader, value, path, base_directory, &config.robot);
        } else if (key == "estimator") {
          ReadEstimator(reader, value, path, &config.estimator);
        } else if (key == "ft") {
          reader.ForEachKey(value, path, {},
                            [&](const std::string& sensor, const YAML::Node& sensor_value,
                                const std::string& sensor_path) {
                              config.ft.push_back(
                                  ReadFtSensor(reader, sensor, sensor_value, sensor_path));
                            });
        } else if (key == "limbs") {
          reader.ForEachKey(value, path, {},
                            [&](const std::string& limb_name, const YAML::Node& joints,
                                const std::string& limb_path) {
                              LimbConfig limb;
                              limb.name = limb_name;
                              reader.Names(joints, limb_path, &limb.joints, &limb.joint_where);
                              limb.where = reader.Where(joints, limb_path);
                              config.limbs.push_back(std::move(limb));
                            });
        } else if (key == "dds") {
          ReadDds(reader, value, path, &config.dds);
          if (!config.dds.security_dir.empty() && config.dds.security_dir.is_relative()) {
            config.dds.security_dir = (base_directory / config.dds.security_dir).lexically_normal();
          }
        } else if (key == "controller") {
          ReadController(reader, value, path, base_directory, embedded, &config.controller);
        }
      });
  return config;
}

}  // namespace

Config LoadConfigFromString(std::string_view text, const std::string& source_name,
                            const std::filesystem::path& base_directory) {
  return ParseConfig(text, source_name, base_directory,
                     source_name == std::string_view(kEmbeddedConfigName));
}

Config LoadConfig(const std::filesystem::path& file) {
  const std::string text = yaml::ReadFile(file.string(), "configuration file");
  std::filesystem::path directory = file.parent_path();
  if (directory.empty()) {
    directory = ".";
  }
  return LoadConfigFromString(text, file.string(), directory);
}

Config LoadDefaultConfig() {
  const std::filesystem::path local = "config/icub.yaml";
  std::error_code ec;
  if (std::filesystem::is_regular_file(local, ec)) {
    return LoadConfig(local);
  }
  return LoadConfigFromString(EmbeddedDefaultConfigText(), std::string(kEmbeddedConfigName),
                              std::filesystem::current_path());
}

std::filesystem::path ResolveModelPath(const Config& config) {
  if (config.robot.model.empty()) {
    throw ConfigError(config.source + ": robot.model: no robot model given");
  }
  try {
    return resolver::ResolveRobotModel(config.robot.model);
  } catch (const std::exception& e) {
    throw ConfigError(config.robot.model_where.Describe() + ": " + e.what());
  }
}

core::ModelOptions MakeModelOptions(const Config& config) {
  core::ModelOptions options;
  options.sensors = config.robot.sensors;
  options.base_link = config.robot.base_frame;
  return options;
}

void ValidateAgainstModel(const Config& config, const core::Model& model) {
  std::vector<std::string> problems;
  const std::string robot = model.robot_name().empty() ? model.source() : model.robot_name();
  const auto problem = [&](const ConfigLocation& where, const std::string& message) {
    problems.push_back(where.Describe() + ": " + message);
  };
  const auto known_sensor = [&](const std::string& name) {
    const auto& all = model.all_sensor_names();
    return std::find(all.begin(), all.end(), name) != all.end();
  };
  const std::string sensor_list = Join(model.all_sensor_names());

  if (config.robot.sensors) {
    for (std::size_t i = 0; i < config.robot.sensors->size(); ++i) {
      const std::string& name = (*config.robot.sensors)[i];
      if (!known_sensor(name)) {
        problem(config.robot.sensors_where.at(i),
                "unknown F/T sensor '" + name + "' (" + robot + " has: " + sensor_list + ")");
      }
    }
  }
  for (const FtConfig& ft : config.ft) {
    if (!known_sensor(ft.sensor)) {
      problem(ft.where,
              "unknown F/T sensor '" + ft.sensor + "' (" + robot + " has: " + sensor_list + ")");
    }
  }
  if (!config.robot.base_frame.empty() && !model.FindFrame(config.robot.base_frame)) {
    problem(config.robot.base_frame_where,
            "unknown frame '" + config.robot.base_frame + "' in " + robot);
  }
  if (!config.estimator.imu_frame.empty() && !model.FindFrame(config.estimator.imu_frame)) {
    problem(config.estimator.imu_frame_where,
            "unknown frame '" + config.estimator.imu_frame + "' in " + robot);
  }
  if (config.estimator.contacts) {
    for (const ContactConfig& contact : *config.estimator.contacts) {
      if (!model.FindFrame(contact.frame)) {
        problem(contact.where, "unknown frame '" + contact.frame + "' in " + robot);
      }
    }
  }
  std::map<std::string, std::string> limb_of_joint;
  for (const LimbConfig& limb : config.limbs) {
    for (std::size_t i = 0; i < limb.joints.size(); ++i) {
      const std::string& joint = limb.joints[i];
      const ConfigLocation& where = limb.joint_where.at(i);
      if (!model.FindJoint(joint)) {
        problem(where, "unknown joint '" + joint + "': not a moving joint of " + robot);
        continue;
      }
      const auto [it, inserted] = limb_of_joint.emplace(joint, limb.name);
      if (!inserted) {
        problem(where, "joint '" + joint + "' is already in limb " + it->second);
      }
    }
  }
  if (config.controller.motors) {
    // The motor description's joints: a typo there would leave a joint on a default motor.
    const core::ActuationSpec& motors = *config.controller.motors;
    for (const core::MotorGroupSpec& group : motors.groups) {
      for (const std::string& joint : group.joints) {
        if (!model.FindJoint(joint)) {
          problems.push_back(group.where + ": unknown joint '" + joint +
                             "': not a moving joint of " + robot);
        }
      }
    }
    for (const core::ActuationSpec::DirectMotor& direct : motors.direct) {
      if (!model.FindJoint(direct.joint)) {
        problems.push_back(direct.where + ": unknown joint '" + direct.joint +
                           "': not a moving joint of " + robot);
      }
    }
  }
  if (!problems.empty()) {
    throw ConfigError(Join(problems, "\n"));
  }
}

core::EstimatorOptions MakeEstimatorOptions(const Config& config, const core::Model& model) {
  core::EstimatorOptions options;
  if (config.estimator.contacts) {
    const auto& contacts = *config.estimator.contacts;
    const bool all_wrenches =
        std::all_of(contacts.begin(), contacts.end(), [](const ContactConfig& c) {
          return c.kind == core::ContactKind::kWrench;
        });
    for (const ContactConfig& contact : contacts) {
      if (all_wrenches) {
        options.default_contact_frames.push_back(contact.frame);
      } else {
        core::Contact c;
        c.frame = model.FrameIndexOf(contact.frame);
        c.kind = contact.kind;
        c.direction = contact.direction;
        options.contacts.push_back(c);
      }
    }
  }
  if (!config.ft.empty()) {
    options.ft.assign(model.sensors().size(), core::FtPreprocessing{});
    for (const FtConfig& ft : config.ft) {
      if (const auto index = model.FindSensor(ft.sensor)) {
        options.ft[static_cast<std::size_t>(*index)] = ft.preprocessing;
      }
    }
  }
  if (!config.estimator.imu_frame.empty()) {
    options.imu_frame = model.FrameIndexOf(config.estimator.imu_frame);
  }
  options.derivatives = config.estimator.derivatives;
  options.derivative_cutoff_hz = config.estimator.derivative_cutoff_hz;
  options.sample_period = config.estimator.sample_period;
  options.stale_after = config.estimator.stale_after;
  if (config.estimator.localisation.enabled) {
    options.localisation = MakeLocalisationOptions(config, model);
  }
  return options;
}

core::LocalisationOptions MakeLocalisationOptions(const Config& config, const core::Model& model) {
  const Config::Estimator::Localisation& loc = config.estimator.localisation;
  core::LocalisationOptions options;
  core::ThresholdsFromNoise(loc.force_noise, loc.moment_noise, loc.lever, &options);
  options.min_force = loc.min_force.value_or(options.min_force);
  options.consistency_tolerance = loc.consistency_tolerance.value_or(options.consistency_tolerance);
  options.memory = loc.memory;
  options.reach = loc.reach;
  options.smoothing = loc.smoothing;
  options.sub_models = loc.sub_models;
  if (loc.sub_models.empty()) {
    throw ConfigError(loc.where.Describe() +
                      ": enabled, but sub_models names no sub-model to localise");
  }
  const auto& subs = model.submodels();
  for (std::size_t i = 0; i < loc.sub_models.size(); ++i) {
    if (std::none_of(subs.begin(), subs.end(),
                     [&](const core::SubModel& sm) { return sm.name == loc.sub_models[i]; })) {
      std::string names;
      for (const core::SubModel& sm : subs) {
        names += (names.empty() ? "" : ", ") + sm.name;
      }
      throw ConfigError(loc.sub_models_where[i].Describe() + ": '" + loc.sub_models[i] +
                        "' is not a sub-model of " + model.source() + " (they are: " + names +
                        ")");
    }
  }
  try {
    options.surfaces = std::make_shared<const core::LinkSurfaces>(
        core::LoadLinkSurfaces(model, model.source()));
  } catch (const core::MeshError& e) {
    throw ConfigError(loc.where.Describe() + ": " + e.what());
  }
  return options;
}

Config LoadDdsCommandConfig(const std::string& path, int domain, const std::string& security) {
  Config config = path.empty() ? LoadDefaultConfig() : LoadConfig(path);
  if (domain >= 0) {
    config.dds.domain_id = domain;
  }
  if (!security.empty()) {
    config.dds.security_dir = security;
  }
  return config;
}

std::vector<int> LimbJointIndices(const LimbConfig& limb, const core::Model& model) {
  std::vector<int> indices;
  for (const std::string& joint : limb.joints) {
    const auto index = model.FindJoint(joint);
    if (!index) {
      throw ConfigError(limb.where.Describe() + ": joint '" + joint +
                        "' is not a moving joint of the model");
    }
    indices.push_back(static_cast<int>(*index));
  }
  return indices;
}

}  // namespace wbe::service
