#include "wbe/sim/actuators.hpp"

#include <Eigen/LU>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "yaml_reader.hpp"

namespace wbe::sim {

using core::JointIndex;
using core::MatX;
using core::Status;
using core::VecX;

core::MatX ShoulderCoupling(double r) {
  MatX T(3, 3);
  T << 1.0, 0.0, 0.0, -r, r, 0.0, -2.0 * r, r, r;
  return T;
}

core::MatX WaistCoupling(double r) {
  MatX T(2, 2);
  T << r, r, -r, r;
  return T;
}

namespace {

MotorParams ReadMotor(const YamlReader& in, const YAML::Node& node, const std::string& path,
                      MotorParams m) {
  in.ForEach(node, path,
             {"resistance", "inductance", "torque_constant", "back_emf_constant", "rotor_inertia",
              "viscous_friction", "coulomb_friction", "gear_ratio", "voltage_limit"},
             [&](const std::string& key, const YAML::Node& v, const std::string& p) {
               if (key == "resistance") {
                 m.resistance = in.Positive(v, p);
               } else if (key == "inductance") {
                 m.inductance = in.Positive(v, p, true);
               } else if (key == "torque_constant") {
                 m.torque_constant = in.Positive(v, p);
               } else if (key == "back_emf_constant") {
                 m.back_emf_constant = in.Positive(v, p);
               } else if (key == "rotor_inertia") {
                 m.rotor_inertia = in.Positive(v, p);
               } else if (key == "viscous_friction") {
                 m.viscous_friction = in.Positive(v, p, true);
               } else if (key == "coulomb_friction") {
                 m.coulomb_friction = in.Positive(v, p, true);
               } else if (key == "gear_ratio") {
                 m.gear_ratio = in.Positive(v, p);
               } else {
                 m.voltage_limit = in.Positive(v, p);
               }
             });
  return m;
}

}  // namespace

ActuatorConfig ParseActuatorConfig(const std::string& yaml, const core::Model& model,
                                   const std::string& source_name) {
  const YamlReader in(source_name);
  const YAML::Node root = in.Parse(yaml);
  ActuatorConfig config;
  config.source = source_name;
  const int nq = model.nq();
  std::map<std::string, MotorParams> classes;
  std::string default_class;
  YAML::Node default_class_node;
  TransmissionParams default_transmission;
  struct JointEntry {
    std::optional<std::string> motor;
    YAML::Node motor_node;
    std::optional<double> stiffness, damping;
  };
  std::map<JointIndex, JointEntry> joint_entries;
  std::vector<ActuatorGroup> groups;
  std::vector<std::vector<std::string>> group_motor_classes;
  std::vector<YAML::Node> group_nodes;

  auto joint_of = [&](const YAML::Node& node, const std::string& name, const std::string& path) {
    const auto j = model.FindJoint(name);
    if (!j) {
      in.Fail(node, path,
              "joint '" + name + "' is not a moving joint of model '" + model.robot_name() + "'");
    }
    return *j;
  };

  if (!root.IsMap()) {
    in.Fail(root, "", "expected a mapping at the top level");
  }
  in.ForEach(
      root, "",
      {"substeps", "motor_classes", "default_class", "default_transmission", "groups", "joints"},
      [&](const std::string& key, const YAML::Node& v, const std::string& path) {
        if (key == "substeps") {
          config.substeps = in.Int(v, path);
          if (config.substeps < 1 || config.substeps > 1000) {
            in.Fail(v, path, "must be between 1 and 1000");
          }
        } else if (key == "motor_classes") {
          in.ForEach(v, path, {},
                     [&](const std::string& name, const YAML::Node& m, const std::string& p) {
                       classes[name] = ReadMotor(in, m, p, MotorParams{});
                     });
        } else if (key == "default_class") {
          default_class = in.String(v, path);
          default_class_node.reset(v);
        } else if (key == "default_transmission") {
          in.ForEach(v, path, {"stiffness", "damping"},
                     [&](const std::string& k, const YAML::Node& x, const std::string& p) {
                       if (k == "stiffness") {
                         default_transmission.stiffness = in.Positive(x, p);
                       } else {
                         default_transmission.damping = in.Positive(x, p, true);
                       }
                     });
        } else if (key == "groups") {
          in.ForEach(
              v, path, {}, [&](const std::string& name, const YAML::Node& g, const std::string& p) {
                ActuatorGroup group;
                group.name = name;
                std::string coupling = "direct";
                YAML::Node coupling_node = g;
                double r = 0.0;
                bool has_r = false;
                std::vector<std::vector<double>> matrix;
                std::vector<std::string> motor_classes;
                in.ForEach(
                    g, p, {"coupling", "pulley_ratio", "matrix", "joints", "motors"},
                    [&](const std::string& k, const YAML::Node& x, const std::string& kp) {
                      if (k == "coupling") {
                        coupling = in.String(x, kp);
                        coupling_node.reset(x);
                      } else if (k == "pulley_ratio") {
                        r = in.Positive(x, kp);
                        has_r = true;
                      } else if (k == "matrix") {
                        in.ExpectSequence(x, kp);
                        for (std::size_t i = 0; i < x.size(); ++i) {
                          matrix.push_back(in.Doubles(x[i], kp + "[" + std::to_string(i) + "]"));
                        }
                      } else if (k == "joints") {
                        for (const std::string& jn : in.Strings(x, kp)) {
                          group.joints.push_back(joint_of(x, jn, kp));
                        }
                      } else {
                        motor_classes = in.Strings(x, kp);
                      }
                    });
                const int n = static_cast<int>(group.joints.size());
                if (n == 0) {
                  in.Fail(g, p, "a group needs 'joints'");
                }
                if (coupling == "shoulder") {
                  if (n != 3 || !has_r) {
                    in.Fail(
                        coupling_node, p + ".coupling",
                        "'shoulder' (eq. 1) needs 3 joints [pitch, roll, yaw] and pulley_ratio");
                  }
                  group.T = ShoulderCoupling(r);
                } else if (coupling == "waist") {
                  if (n != 2 || !has_r) {
                    in.Fail(coupling_node, p + ".coupling",
                            "'waist' (eq. 3) needs 2 joints [pitch, yaw] and pulley_ratio");
                  }
                  group.T = WaistCoupling(r);
                } else if (coupling == "matrix") {
                  if (static_cast<int>(matrix.size()) != n) {
                    in.Fail(coupling_node, p + ".matrix",
                            "needs " + std::to_string(n) + " rows of " + std::to_string(n));
                  }
                  group.T.resize(n, n);
                  for (int i = 0; i < n; ++i) {
                    if (static_cast<int>(matrix[i].size()) != n) {
                      in.Fail(
                          g, p + ".matrix",
                          "row " + std::to_string(i) + " needs " + std::to_string(n) + " numbers");
                    }
                    for (int c = 0; c < n; ++c) {
                      group.T(i, c) = matrix[i][c];
                    }
                  }
                } else if (coupling == "direct") {
                  group.T = MatX::Identity(n, n);
                } else {
                  in.Fail(coupling_node, p + ".coupling",
                          "unknown coupling '" + coupling +
                              "' (expected shoulder, waist, matrix or direct)");
                }
                if (std::abs(group.T.determinant()) < 1e-9) {
                  in.Fail(g, p, "the coupling matrix is singular");
                }
                if (!motor_classes.empty() && static_cast<int>(motor_classes.size()) != n) {
                  in.Fail(g, p + ".motors",
                          "needs one motor class per joint (" + std::to_string(n) + ")");
                }
                for (int i = 0; i < n; ++i) {
                  group.motor_names.push_back(name + "_m" + std::to_string(i + 1));
                }
                groups.push_back(std::move(group));
                group_motor_classes.push_back(motor_classes);
                group_nodes.push_back(g);
              });
        } else {
          in.ForEach(
              v, path, {}, [&](const std::string& name, const YAML::Node& x, const std::string& p) {
                const JointIndex j = joint_of(x, name, p);
                JointEntry entry;
                in.ForEach(x, p, {"motor", "stiffness", "damping"},
                           [&](const std::string& k, const YAML::Node& y, const std::string& kp) {
                             if (k == "motor") {
                               entry.motor = in.String(y, kp);
                               entry.motor_node.reset(y);
                             } else if (k == "stiffness") {
                               entry.stiffness = in.Positive(y, kp);
                             } else {
                               entry.damping = in.Positive(y, kp, true);
                             }
                           });
                joint_entries.emplace(j, entry);  // YAML::Node assignment would copy values
              });
        }
      });

  auto motor_class = [&](const std::string& name, const YAML::Node& node, const std::string& path) {
    if (name.empty()) {
      return MotorParams{};
    }
    const auto it = classes.find(name);
    if (it == classes.end()) {
      in.Fail(node, path, "unknown motor class '" + name + "'");
    }
    return it->second;
  };
  const MotorParams default_motor = motor_class(default_class, default_class_node, "default_class");

  std::vector<int> group_of_joint(nq, -1);
  for (std::size_t g = 0; g < groups.size(); ++g) {
    ActuatorGroup& group = groups[g];
    for (std::size_t i = 0; i < group.joints.size(); ++i) {
      const JointIndex j = group.joints[i];
      if (group_of_joint[j] >= 0) {
        in.Fail(group_nodes[g], "groups." + group.name,
                "joint '" + model.joints()[j].name + "' is already in group '" +
                    groups[group_of_joint[j]].name + "'");
      }
      group_of_joint[j] = static_cast<int>(g);
      const auto entry = joint_entries.find(j);
      if (entry != joint_entries.end() && entry->second.motor) {
        in.Fail(entry->second.motor_node, "joints." + model.joints()[j].name + ".motor",
                "joint is driven by group '" + group.name + "': give its motors in groups." +
                    group.name + ".motors");
      }
      const auto& classes_of_group = group_motor_classes[g];
      group.motors.push_back(classes_of_group.empty()
                                 ? default_motor
                                 : motor_class(classes_of_group[i], group_nodes[g],
                                               "groups." + group.name + ".motors"));
    }
  }
  // Every other joint: one direct motor named after the joint.
  for (JointIndex j = 0; j < nq; ++j) {
    if (group_of_joint[j] >= 0) {
      continue;
    }
    ActuatorGroup group;
    group.name = model.joints()[j].name;
    group.joints = {j};
    group.motor_names = {model.joints()[j].name};
    group.T = MatX::Identity(1, 1);
    const auto entry = joint_entries.find(j);
    if (entry != joint_entries.end() && entry->second.motor) {
      group.motors = {motor_class(*entry->second.motor, entry->second.motor_node,
                                  "joints." + group.name + ".motor")};
    } else {
      group.motors = {default_motor};
    }
    groups.push_back(std::move(group));
  }
  config.groups = std::move(groups);
  config.transmission.assign(nq, default_transmission);
  for (const auto& [j, entry] : joint_entries) {
    if (entry.stiffness) {
      config.transmission[j].stiffness = *entry.stiffness;
    }
    if (entry.damping) {
      config.transmission[j].damping = *entry.damping;
    }
  }
  return config;
}

ActuatorConfig LoadActuatorConfig(const std::filesystem::path& file, const core::Model& model) {
  std::ifstream stream(file);
  if (!stream) {
    throw ConfigError(file.string() + ": cannot open the actuator file");
  }
  std::stringstream text;
  text << stream.rdbuf();
  return ParseActuatorConfig(text.str(), model, file.string());
}

Actuators::Actuators(const core::Model& model, ActuatorConfig config)
    : model_(model), config_(std::move(config)), nq_(model.nq()) {
  std::vector<bool> covered(nq_, false);
  for (std::size_t g = 0; g < config_.groups.size(); ++g) {
    const ActuatorGroup& group = config_.groups[g];
    const auto n = static_cast<Eigen::Index>(group.joints.size());
    if (group.T.rows() != n || group.T.cols() != n ||
        static_cast<Eigen::Index>(group.motors.size()) != n ||
        static_cast<Eigen::Index>(group.motor_names.size()) != n) {
      throw std::invalid_argument("sim: actuator group '" + group.name +
                                  "': joints, motors and coupling sizes differ");
    }
    for (JointIndex j : group.joints) {
      if (j < 0 || j >= nq_ || covered[j]) {
        throw std::invalid_argument("sim: actuator group '" + group.name +
                                    "': joint index out of range or driven twice");
      }
      covered[j] = true;
    }
    first_motor_.push_back(nm_);
    T_inv_.push_back(group.T.inverse());
    T_inv_t_.push_back(group.T.inverse().transpose());
    for (Eigen::Index i = 0; i < n; ++i) {
      motor_names_.push_back(group.motor_names[i]);
      params_.push_back(group.motors[i]);
      group_of_motor_.push_back(static_cast<int>(g));
      ++nm_;
    }
  }
  for (JointIndex j = 0; j < nq_; ++j) {
    if (!covered[j]) {
      throw std::invalid_argument("sim: no actuator drives joint '" + model.joints()[j].name + "'");
    }
  }
  if (static_cast<int>(config_.transmission.size()) != nq_) {
    throw std::invalid_argument("sim: actuator transmission parameters: expected " +
                                std::to_string(nq_) + ", got " +
                                std::to_string(config_.transmission.size()));
  }
  phi_ = VecX::Zero(nm_);
  omega_ = VecX::Zero(nm_);
  current_ = VecX::Zero(nm_);
  voltage_ = VecX::Zero(nm_);
  vartheta_ = VecX::Zero(nq_);
  vartheta_dot_ = VecX::Zero(nq_);
  tau_scratch_ = VecX::Zero(nq_);
  q_scratch_ = VecX::Zero(nq_);
  dq_scratch_ = VecX::Zero(nq_);
}

int Actuators::FindMotor(const std::string& name) const {
  for (int k = 0; k < nm_; ++k) {
    if (motor_names_[k] == name) {
      return k;
    }
  }
  return -1;
}

void Actuators::Initialize(const VecX& q, const VecX& tau_preload) {
  if (q.size() != nq_ || tau_preload.size() != nq_) {
    throw std::invalid_argument("sim: Actuators::Initialize: expected " + std::to_string(nq_) +
                                " joint values");
  }
  for (std::size_t g = 0; g < config_.groups.size(); ++g) {
    const ActuatorGroup& group = config_.groups[g];
    const auto n = static_cast<Eigen::Index>(group.joints.size());
    VecX vartheta(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const JointIndex j = group.joints[i];
      vartheta[i] = q[j] + tau_preload[j] / config_.transmission[j].stiffness;
    }
    const VecX psi = group.T * vartheta;
    for (Eigen::Index i = 0; i < n; ++i) {
      const int k = first_motor_[g] + static_cast<int>(i);
      phi_[k] = psi[i] * params_[k].gear_ratio;
      omega_[k] = 0.0;
      current_[k] = 0.0;
      voltage_[k] = 0.0;
    }
  }
  UpdateJointSide();
}

void Actuators::UpdateJointSide() {
  for (std::size_t g = 0; g < config_.groups.size(); ++g) {
    const ActuatorGroup& group = config_.groups[g];
    const auto n = static_cast<Eigen::Index>(group.joints.size());
    const MatX& Ti = T_inv_[g];
    for (Eigen::Index i = 0; i < n; ++i) {
      double pos = 0.0;
      double vel = 0.0;
      for (Eigen::Index c = 0; c < n; ++c) {
        const int k = first_motor_[g] + static_cast<int>(c);
        pos += Ti(i, c) * phi_[k] / params_[k].gear_ratio;
        vel += Ti(i, c) * omega_[k] / params_[k].gear_ratio;
      }
      vartheta_[group.joints[i]] = pos;
      vartheta_dot_[group.joints[i]] = vel;
    }
  }
}

void Actuators::SpringTorques(const Eigen::Ref<const VecX>& q, const Eigen::Ref<const VecX>& dq,
                              Eigen::Ref<VecX> tau) const {
  for (JointIndex j = 0; j < nq_; ++j) {
    const TransmissionParams& t = config_.transmission[j];
    tau[j] = t.stiffness * (vartheta_[j] - q[j]) + t.damping * (vartheta_dot_[j] - dq[j]);
  }
}

void Actuators::JointToMotor(const Eigen::Ref<const VecX>& joint, Eigen::Ref<VecX> motor) const {
  for (std::size_t g = 0; g < config_.groups.size(); ++g) {
    const ActuatorGroup& group = config_.groups[g];
    const auto n = static_cast<Eigen::Index>(group.joints.size());
    for (Eigen::Index i = 0; i < n; ++i) {
      double value = 0.0;
      for (Eigen::Index c = 0; c < n; ++c) {
        value += T_inv_t_[g](i, c) * joint[group.joints[c]];
      }
      motor[first_motor_[g] + static_cast<int>(i)] = value;
    }
  }
}

void Actuators::JointTorqueToVoltage(const Eigen::Ref<const VecX>& tau,
                                     Eigen::Ref<VecX> voltage) const {
  for (std::size_t g = 0; g < config_.groups.size(); ++g) {
    const ActuatorGroup& group = config_.groups[g];
    const auto n = static_cast<Eigen::Index>(group.joints.size());
    for (Eigen::Index i = 0; i < n; ++i) {
      double tau_psi = 0.0;
      for (Eigen::Index c = 0; c < n; ++c) {
        tau_psi += T_inv_t_[g](i, c) * tau[group.joints[c]];
      }
      const int k = first_motor_[g] + static_cast<int>(i);
      const MotorParams& m = params_[k];
      voltage[k] = m.resistance * tau_psi / (m.gear_ratio * m.torque_constant);
    }
  }
}

Status Actuators::Advance(double dt, const Eigen::Ref<const VecX>& q0,
                          const Eigen::Ref<const VecX>& dq0, const Eigen::Ref<const VecX>& q1,
                          const Eigen::Ref<const VecX>& dq1,
                          const Eigen::Ref<const VecX>& voltage) {
  if (q0.size() != nq_ || dq0.size() != nq_ || q1.size() != nq_ || dq1.size() != nq_ ||
      voltage.size() != nm_) {
    return Status::kBadSize;
  }
  if (!voltage.allFinite() || !std::isfinite(dt) || !(dt > 0.0)) {
    return Status::kNonFinite;
  }
  const int substeps = config_.substeps;
  const double h = dt / substeps;
  for (int k = 0; k < nm_; ++k) {
    voltage_[k] = std::clamp(voltage[k], -params_[k].voltage_limit, params_[k].voltage_limit);
  }
  for (int s = 0; s < substeps; ++s) {
    // Link motion at the substep's middle, linear between the step's ends.
    const double alpha = (s + 0.5) / substeps;
    q_scratch_ = q0 + alpha * (q1 - q0);
    dq_scratch_ = dq0 + alpha * (dq1 - dq0);
    SpringTorques(q_scratch_, dq_scratch_, tau_scratch_);
    for (std::size_t g = 0; g < config_.groups.size(); ++g) {
      const ActuatorGroup& group = config_.groups[g];
      const auto n = static_cast<Eigen::Index>(group.joints.size());
      for (Eigen::Index i = 0; i < n; ++i) {
        double tau_psi = 0.0;  // eq. (2): gear-output torque of motor i
        for (Eigen::Index c = 0; c < n; ++c) {
          tau_psi += T_inv_t_[g](i, c) * tau_scratch_[group.joints[c]];
        }
        const int k = first_motor_[g] + static_cast<int>(i);
        const MotorParams& m = params_[k];
        const double load = tau_psi / m.gear_ratio;  // on the rotor
        double drive = 0.0;  // everything but the implicit damping and Coulomb friction
        double damping = m.viscous_friction;
        if (m.inductance > 0.0) {
          // Implicit current: L di/dt = V - R i - K_e w.
          current_[k] =
              (m.inductance * current_[k] + h * (voltage_[k] - m.back_emf_constant * omega_[k])) /
              (m.inductance + h * m.resistance);
          drive = m.torque_constant * current_[k] - load;
        } else {
          drive = m.torque_constant * voltage_[k] / m.resistance - load;
          damping += m.torque_constant * m.back_emf_constant / m.resistance;
        }
        // Backward Euler in the damping; Coulomb friction as a set-valued force: it holds the
        // rotor when it can stop it within the substep.
        const double p = m.rotor_inertia * omega_[k] + h * drive;
        if (std::abs(p) <= h * m.coulomb_friction) {
          omega_[k] = 0.0;
        } else {
          omega_[k] =
              (p - std::copysign(h * m.coulomb_friction, p)) / (m.rotor_inertia + h * damping);
        }
        phi_[k] += h * omega_[k];
        if (m.inductance <= 0.0) {
          current_[k] = (voltage_[k] - m.back_emf_constant * omega_[k]) / m.resistance;
        }
      }
    }
    UpdateJointSide();
  }
  return Status::kOk;
}

}  // namespace wbe::sim
