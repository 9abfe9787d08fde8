#include "service/config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <system_error>

#include "wbe/resolver/resolver.hpp"

namespace wbe::service {

namespace {

/// The six limb names, in publication order.
constexpr std::string_view kLimbNames[] = {"left_arm", "right_arm", "left_leg",
                                           "right_leg", "torso",    "head"};

std::string Join(const std::vector<std::string>& items, std::string_view separator = ", ") {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) {
      out += separator;
    }
    out += items[i];
  }
  return out;
}

std::string NodeTypeName(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "null";
    case YAML::NodeType::Scalar:
      return "'" + node.Scalar() + "'";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Undefined:
      break;
  }
  return "nothing";
}

/// Walks one YAML document, tracking the file name for messages.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[nodiscard]] ConfigLocation Where(const YAML::Node& node, const std::string& key) const {
    ConfigLocation where;
    where.file = file_;
    where.key = key;
    const YAML::Mark mark = node.Mark();
    if (!mark.is_null()) {
      where.line = mark.line + 1;
      where.column = mark.column + 1;
    }
    return where;
  }

  [[noreturn]] void Fail(const YAML::Node& node, const std::string& key,
                         const std::string& message) const {
    throw ConfigError(Where(node, key).Describe() + ": " + message);
  }

  /// Visits every key of a mapping; `handle(key, value, path)` returns false for an unknown
  /// key. Duplicate keys are errors.
  void ForEachKey(const YAML::Node& map, const std::string& path,
                  const std::vector<std::string>& allowed,
                  const std::function<void(const std::string&, const YAML::Node&,
                                           const std::string&)>& handle) const {
    ExpectMap(map, path);
    std::set<std::string> seen;
    for (auto it = map.begin(); it != map.end(); ++it) {
      const YAML::Node key_node = it->first;
      if (!key_node.IsScalar()) {
        Fail(key_node, path, "a key must be a plain name, got " + NodeTypeName(key_node));
      }
      const std::string key = key_node.Scalar();
      const std::string child_path = path.empty() ? key : path + "." + key;
      if (!seen.insert(key).second) {
        Fail(key_node, child_path, "duplicate key");
      }
      if (!allowed.empty() &&
          std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
        Fail(key_node, child_path,
             "unknown key '" + key + "'" + (path.empty() ? "" : " in " + path) +
                 " (allowed: " + Join(allowed) + ")");
      }
      current_key_.reset(key_node);  // rebind (operator= would assign through)
      handle(key, it->second, child_path);
    }
  }

  /// Where the key being handled by ForEachKey was written (valid at the start of `handle`).
  [[nodiscard]] ConfigLocation KeyWhere(const std::string& path) const {
    return Where(current_key_, path);
  }

  void ExpectMap(const YAML::Node& node, const std::string& path) const {
    if (!node.IsMap()) {
      Fail(node, path, "expected a mapping, got " + NodeTypeName(node));
    }
  }

  void ExpectSequence(const YAML::Node& node, const std::string& path) const {
    if (!node.IsSequence()) {
      Fail(node, path, "expected a list, got " + NodeTypeName(node));
    }
  }

  [[nodiscard]] std::string String(const YAML::Node& node, const std::string& path) const {
    if (!node.IsScalar()) {
      Fail(node, path, "expected a string, got " + NodeTypeName(node));
    }
    if (node.Scalar().empty()) {
      Fail(node, path, "expected a non-empty string");
    }
    return node.Scalar();
  }

  [[nodiscard]] double Number(const YAML::Node& node, const std::string& path) const {
    if (!node.IsScalar()) {
      Fail(node, path, "expected a number, got " + NodeTypeName(node));
    }
    if (node.Tag() == "!") {
      Fail(node, path, "expected a number, got the quoted string '" + node.Scalar() + "'");
    }
    std::string_view text = node.Scalar();
    if (!text.empty() && (text.front() == '+' || text.front() == '-')) {
      const std::string_view rest = text.substr(1);
      if (rest == ".inf" || rest == ".Inf" || rest == ".INF") {
        Fail(node, path, "expected a finite number, got '" + node.Scalar() + "'");
      }
    }
    if (text == ".inf" || text == ".Inf" || text == ".INF" || text == ".nan" || text == ".NaN" ||
        text == ".NAN") {
      Fail(node, path, "expected a finite number, got '" + node.Scalar() + "'");
    }
    if (!text.empty() && text.front() == '+') {
      text.remove_prefix(1);
    }
    double value = 0.0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec == std::errc::result_out_of_range) {
      Fail(node, path, "the number '" + node.Scalar() + "' is out of range of a double");
    }
    if (ec != std::errc() || end != text.data() + text.size() || text.empty()) {
      Fail(node, path, "expected a number, got '" + node.Scalar() + "'");
    }
    if (!std::isfinite(value)) {
      Fail(node, path, "expected a finite number, got '" + node.Scalar() + "'");
    }
    return value;
  }

  [[nodiscard]] double NumberAtLeast(const YAML::Node& node, const std::string& path,
                                     double minimum, bool strict) const {
    const double value = Number(node, path);
    if (strict ? !(value > minimum) : !(value >= minimum)) {
      std::ostringstream message;
      message << "expected a number " << (strict ? "> " : ">= ") << minimum << ", got "
              << node.Scalar();
      Fail(node, path, message.str());
    }
    return value;
  }

  [[nodiscard]] int Integer(const YAML::Node& node, const std::string& path, int minimum,
                            int maximum) const {
    if (!node.IsScalar() || node.Tag() == "!") {
      Fail(node, path, "expected an integer, got " + NodeTypeName(node));
    }
    const std::string& text = node.Scalar();
    long long value = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || end != text.data() + text.size()) {
      Fail(node, path, "expected an integer, got '" + text + "'");
    }
    if (value < minimum || value > maximum) {
      Fail(node, path,
           "expected an integer in " + std::to_string(minimum) + ".." +
               std::to_string(maximum) + ", got " + text);
    }
    return static_cast<int>(value);
  }

  template <int N>
  [[nodiscard]] Eigen::Matrix<double, N, 1> Vector(const YAML::Node& node,
                                                   const std::string& path) const {
    ExpectSequence(node, path);
    if (node.size() != static_cast<std::size_t>(N)) {
      Fail(node, path,
           "expected a list of " + std::to_string(N) + " numbers, got " +
               std::to_string(node.size()));
    }
    Eigen::Matrix<double, N, 1> out;
    for (int i = 0; i < N; ++i) {
      out[i] = Number(node[static_cast<std::size_t>(i)], path + "[" + std::to_string(i) + "]");
    }
    return out;
  }

  [[nodiscard]] core::Mat6 Matrix6(const YAML::Node& node, const std::string& path) const {
    ExpectSequence(node, path);
    if (node.size() != 6) {
      Fail(node, path,
           "expected 6 rows of 6 numbers, got " + std::to_string(node.size()) + " rows");
    }
    core::Mat6 out;
    for (int r = 0; r < 6; ++r) {
      out.row(r) = Vector<6>(node[static_cast<std::size_t>(r)],
                             path + "[" + std::to_string(r) + "]")
                       .transpose();
    }
    return out;
  }

  /// A list of distinct non-empty names.
  void Names(const YAML::Node& node, const std::string& path, std::vector<std::string>* names,
             std::vector<ConfigLocation>* where) const {
    ExpectSequence(node, path);
    names->clear();
    where->clear();
    for (std::size_t i = 0; i < node.size(); ++i) {
      const std::string item_path = path + "[" + std::to_string(i) + "]";
      std::string name = String(node[i], item_path);
      if (std::find(names->begin(), names->end(), name) != names->end()) {
        Fail(node[i], item_path, "'" + name + "' is listed twice");
      }
      names->push_back(std::move(name));
      where->push_back(Where(node[i], item_path));
    }
  }

  [[nodiscard]] const std::string& file() const { return file_; }

 private:
  std::string file_;
  mutable YAML::Node current_key_;
};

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
  if (kind == "wrench") {
    return core::ContactKind::kWrench;
  }
  if (kind == "force") {
    return core::ContactKind::kForce;
  }
  if (kind == "force_direction") {
    return core::ContactKind::kForceDirection;
  }
  reader.Fail(node, path, "expected one of wrench, force, force_direction; got '" + kind + "'");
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
                    NodeTypeName(node));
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

void ReadEstimator(const Reader& reader, const YAML::Node& node, const std::string& path,
                   Config::Estimator* estimator) {
  reader.ForEachKey(
      node, path,
      {"contacts", "imu_frame", "derivatives", "derivative_cutoff_hz", "sample_period",
       "stale_after"},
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
          pre.calibration = reader.Matrix6(value, key_path);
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

void ReadDds(const Reader& reader, const YAML::Node& node, const std::string& path,
             DdsConfig* dds) {
  reader.ForEachKey(
      node, path,
      {"domain_id", "topic_prefix", "input_prefix", "stale_periods", "status_rate_hz", "qos"},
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

std::vector<LimbConfig> DefaultLimbsFor(const std::string& file) {
  std::vector<LimbConfig> limbs = DefaultIcubLimbs();
  for (LimbConfig& limb : limbs) {
    limb.where.file = file;
    for (ConfigLocation& where : limb.joint_where) {
      where.file = file;
    }
  }
  return limbs;
}

}  // namespace

std::string ConfigLocation::Describe() const {
  if (line <= 0) {
    return file + ": " + key + (defaulted ? " (default)" : "");
  }
  return file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + key;
}

std::string_view ToString(core::ContactKind kind) {
  switch (kind) {
    case core::ContactKind::kWrench:
      return "wrench";
    case core::ContactKind::kForce:
      return "force";
    case core::ContactKind::kForceDirection:
      return "force_direction";
  }
  return "?";
}

std::vector<LimbConfig> DefaultIcubLimbs() {
  std::vector<LimbConfig> limbs;
  for (const auto& [name, joints] : core::IcubLimbs()) {
    LimbConfig limb;
    limb.name = name;
    limb.joints = joints;
    limb.where.key = "limbs." + name;
    limb.where.defaulted = true;
    for (std::size_t i = 0; i < joints.size(); ++i) {
      ConfigLocation where;
      where.defaulted = true;
      where.key = limb.where.key + "[" + std::to_string(i) + "]";
      limb.joint_where.push_back(where);
    }
    limbs.push_back(std::move(limb));
  }
  return limbs;
}

Config LoadConfigFromString(std::string_view text, const std::string& source_name,
                            const std::filesystem::path& base_directory) {
  Config config;
  config.source = source_name;
  config.base_directory = base_directory;
  config.limbs = DefaultLimbsFor(source_name);
  const Reader reader(source_name);

  YAML::Node root;
  try {
    // yaml-cpp reports several documents in one stream only through LoadAll.
    std::vector<YAML::Node> documents = YAML::LoadAll(std::string(text));
    if (documents.size() > 1) {
      reader.Fail(documents[1], "", "a configuration file holds one YAML document, got " +
                                        std::to_string(documents.size()));
    }
    if (!documents.empty()) {
      root.reset(documents.front());
    }
  } catch (const YAML::ParserException& e) {
    std::ostringstream message;
    message << source_name << ":" << e.mark.line + 1 << ":" << e.mark.column + 1
            << ": YAML syntax error: " << e.msg;
    throw ConfigError(message.str());
  }
  if (!root.IsDefined() || root.IsNull()) {
    return config;  // an empty file: every default
  }
  if (!root.IsMap()) {
    reader.Fail(root, "(top level)", "expected a mapping, got " + NodeTypeName(root));
  }

  reader.ForEachKey(
      root, "", {"robot", "estimator", "ft", "limbs", "dds"},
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
          const std::vector<std::string> names(std::begin(kLimbNames), std::end(kLimbNames));
          reader.ForEachKey(value, path, names,
                            [&](const std::string& limb_name, const YAML::Node& joints,
                                const std::string& limb_path) {
                              auto limb = std::find_if(
                                  config.limbs.begin(), config.limbs.end(),
                                  [&](const LimbConfig& l) { return l.name == limb_name; });
                              reader.Names(joints, limb_path, &limb->joints, &limb->joint_where);
                              limb->where = reader.Where(joints, limb_path);
                            });
        } else if (key == "dds") {
          ReadDds(reader, value, path, &config.dds);
        }
      });
  return config;
}

Config LoadConfig(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    throw ConfigError(file.string() + ": cannot open the configuration file");
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    throw ConfigError(file.string() + ": cannot read the configuration file");
  }
  std::filesystem::path directory = file.parent_path();
  if (directory.empty()) {
    directory = ".";
  }
  return LoadConfigFromString(text.str(), file.string(), directory);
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

void ValidateAgainstModel(const Config& config, const core::Model& model,
                          const ValidationOptions& options) {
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
    if (limb.where.defaulted) {
      if (!options.check_default_limbs) {
        continue;
      }
      const bool none_known = std::none_of(
          limb.joints.begin(), limb.joints.end(),
          [&](const std::string& joint) { return model.FindJoint(joint).has_value(); });
      if (none_known && !limb.joints.empty()) {
        problem(limb.where, "none of the default (iCub) joints of this limb is a moving joint of " +
                                robot + "; give limbs." + limb.name +
                                " in the file ([] for none)");
        continue;
      }
    }
    for (std::size_t i = 0; i < limb.joints.size(); ++i) {
      const std::string& joint = limb.joints[i];
      const ConfigLocation& where = limb.joint_where.at(i);
      if (!model.FindJoint(joint)) {
        problem(where, "unknown joint '" + joint + "': not a moving joint of " + robot +
                           (where.defaulted ? " (this is the iCub default; give limbs." +
                                                  limb.name + " in the file)"
                                            : ""));
        continue;
      }
      const auto [it, inserted] = limb_of_joint.emplace(joint, limb.name);
      if (!inserted) {
        problem(where, "joint '" + joint + "' is already in limb " + it->second);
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
  return options;
}

}  // namespace wbe::service
