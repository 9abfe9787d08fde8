#include "wbe/yaml/motors.hpp"

#include <Eigen/LU>
#include <cmath>
#include <map>

#include "wbe/yaml/strict_yaml.hpp"

namespace wbe::yaml {

namespace {

core::MotorSpec ReadMotorClass(const Reader& in, const std::string& name, const YAML::Node& node,
                               const std::string& path) {
  core::MotorSpec m;
  m.class_name = name;
  in.ForEachKey(node, path,
                {"resistance", "torque_constant", "back_emf_constant", "gear_ratio",
                 "voltage_limit"},
                [&](const std::string& key, const YAML::Node& v, const std::string& p) {
                  if (key == "resistance") {
                    m.resistance = in.Positive(v, p);
                  } else if (key == "torque_constant") {
                    m.torque_constant = in.Positive(v, p);
                  } else if (key == "back_emf_constant") {
                    m.back_emf_constant = in.Positive(v, p);
                  } else if (key == "gear_ratio") {
                    m.gear_ratio = in.Positive(v, p);
                  } else {
                    m.voltage_limit = in.Positive(v, p);
                  }
                });
  return m;
}

}  // namespace

core::ActuationSpec ParseMotors(std::string_view text, const std::string& source_name) {
  const Reader in(source_name);
  const YAML::Node root = in.Parse(text);
  core::ActuationSpec spec;
  spec.source = source_name;
  if (!root.IsDefined() || root.IsNull()) {
    return spec;  // an empty file: every joint a direct motor with the defaults
  }
  in.ExpectMap(root, "");

  std::map<std::string, core::MotorSpec> classes;
  std::string default_class;
  YAML::Node default_class_node;
  struct GroupEntry {
    core::MotorGroupSpec group;
    std::vector<std::string> classes;
    YAML::Node node;
    std::string path;
  };
  std::vector<GroupEntry> groups;
  struct JointEntry {
    std::string joint, motor_class, path;
    YAML::Node node;
  };
  std::vector<JointEntry> joints;

  in.ForEachKey(
      root, "", {"motor_classes", "default_class", "groups", "joints"},
      [&](const std::string& key, const YAML::Node& v, const std::string& path) {
        if (key == "motor_classes") {
          in.ForEachKey(v, path, {},
                        [&](const std::string& name, const YAML::Node& m, const std::string& p) {
                          classes[name] = ReadMotorClass(in, name, m, p);
                          spec.motor_classes.push_back(classes[name]);
                        });
        } else if (key == "default_class") {
          default_class = in.String(v, path);
          default_class_node.reset(v);
        } else if (key == "groups") {
          in.ForEachKey(v, path, {}, [&](const std::string& name, const YAML::Node& g,
                                         const std::string& p) {
            GroupEntry entry;
            core::MotorGroupSpec& group = entry.group;
            group.name = name;
            entry.node.reset(g);
            entry.path = p;
            std::string coupling = "direct";
            YAML::Node coupling_node = g;
            bool has_r = false;
            std::vector<std::vector<double>> matrix;
            in.ForEachKey(
                g, p, {"coupling", "pulley_ratio", "matrix", "joints", "motors"},
                [&](const std::string& k, const YAML::Node& x, const std::string& kp) {
                  if (k == "coupling") {
                    coupling = in.String(x, kp);
                    coupling_node.reset(x);
                  } else if (k == "pulley_ratio") {
                    group.pulley_ratio = in.Positive(x, kp);
                    has_r = true;
                  } else if (k == "matrix") {
                    in.ExpectSequence(x, kp);
                    for (std::size_t i = 0; i < x.size(); ++i) {
                      matrix.push_back(in.Numbers(x[i], kp + "[" + std::to_string(i) + "]"));
                    }
                  } else if (k == "joints") {
                    group.joints = in.Strings(x, kp);
                    group.where = in.Describe(x, kp);
                  } else {
                    entry.classes = in.Strings(x, kp);
                  }
                });
            const int n = static_cast<int>(group.joints.size());
            if (n == 0) {
              in.Fail(g, p, "a group needs 'joints'");
            }
            if (coupling == "shoulder") {
              if (n != 3 || !has_r) {
                in.Fail(coupling_node, p + ".coupling",
                        "'shoulder' (eq. 1) needs 3 joints [pitch, roll, yaw] and pulley_ratio");
              }
              group.coupling = core::CouplingKind::kShoulder;
              group.T = core::ShoulderCouplingMatrix(group.pulley_ratio);
            } else if (coupling == "waist") {
              if (n != 2 || !has_r) {
                in.Fail(coupling_node, p + ".coupling",
                        "'waist' (eq. 3) needs 2 joints [pitch, yaw] and pulley_ratio");
              }
              group.coupling = core::CouplingKind::kWaist;
              group.T = core::WaistCouplingMatrix(group.pulley_ratio);
            } else if (coupling == "matrix") {
              if (static_cast<int>(matrix.size()) != n) {
                in.Fail(coupling_node, p + ".matrix",
                        "needs " + std::to_string(n) + " rows of " + std::to_string(n));
              }
              group.coupling = core::CouplingKind::kMatrix;
              group.T.resize(n, n);
              for (int i = 0; i < n; ++i) {
                if (static_cast<int>(matrix[i].size()) != n) {
                  in.Fail(g, p + ".matrix",
                          "row " + std::to_string(i) + " needs " + std::to_string(n) + " numbers");
                }
                for (int c = 0; c < n; ++c) {
                  group.T(i, c) = matrix[i][c];
                }
              }
            } else if (coupling == "direct") {
              group.coupling = core::CouplingKind::kDirect;
              group.T = core::MatX::Identity(n, n);
            } else {
              in.Fail(coupling_node, p + ".coupling",
                      "unknown coupling '" + coupling +
                          "' (expected shoulder, waist, matrix or direct)");
            }
            if (std::abs(group.T.determinant()) < 1e-9) {
              in.Fail(g, p, "the coupling matrix is singular");
            }
            if (!entry.classes.empty() && static_cast<int>(entry.classes.size()) != n) {
              in.Fail(g, p + ".motors",
                      "needs one motor class per joint (" + std::to_string(n) + ")");
            }
            for (int i = 0; i < n; ++i) {
              group.motor_names.push_back(name + "_m" + std::to_string(i + 1));
            }
            groups.push_back(std::move(entry));
          });
        } else {
          in.ForEachKey(v, path, {},
                        [&](const std::string& joint, const YAML::Node& x, const std::string& p) {
                          JointEntry entry;
                          entry.joint = joint;
                          entry.motor_class = in.String(x, p);
                          entry.path = p;
                          entry.node.reset(x);
                          joints.push_back(std::move(entry));
                        });
        }
      });

  const auto motor_class = [&](const std::string& name, const YAML::Node& node,
                               const std::string& path) {
    if (name.empty()) {
      return core::MotorSpec{};
    }
    const auto it = classes.find(name);
    if (it == classes.end()) {
      in.Fail(node, path, "unknown motor class '" + name + "'");
    }
    return it->second;
  };
  spec.default_motor = motor_class(default_class, default_class_node, "default_class");

  std::map<std::string, std::string> group_of_joint;
  for (GroupEntry& entry : groups) {
    core::MotorGroupSpec& group = entry.group;
    for (std::size_t i = 0; i < group.joints.size(); ++i) {
      const std::string& joint = group.joints[i];
      const auto [it, inserted] = group_of_joint.emplace(joint, group.name);
      if (!inserted) {
        in.Fail(entry.node, entry.path,
                "joint '" + joint + "' is already in group '" + it->second + "'");
      }
      group.motors.push_back(entry.classes.empty()
                                 ? spec.default_motor
                                 : motor_class(entry.classes[i], entry.node, entry.path + ".motors"));
    }
    spec.groups.push_back(std::move(group));
  }
  for (const JointEntry& entry : joints) {
    const auto group = group_of_joint.find(entry.joint);
    if (group != group_of_joint.end()) {
      in.Fail(entry.node, entry.path,
              "joint is driven by group '" + group->second + "': give its motors in groups." +
                  group->second + ".motors");
    }
    spec.direct.push_back({entry.joint, motor_class(entry.motor_class, entry.node, entry.path),
                           in.Describe(entry.node, entry.path)});
  }
  return spec;
}

core::ActuationSpec LoadMotors(const std::filesystem::path& file) {
  return ParseMotors(ReadFile(file.string(), "motor description"), file.string());
}

}  // namespace wbe::yaml
