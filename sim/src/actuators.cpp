#include "wbe/sim/actuators.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "wbe/yaml/motors.hpp"
#include "wbe/yaml/strict_yaml.hpp"

namespace wbe::sim {

using core::JointIndex;
using core::MatX;
using core::Status;
using core::VecX;

namespace {

/// The rotor side of a motor class (the plant's part of actuators.yaml).
struct RotorParams {
  double inductance, rotor_inertia, viscous_friction, coulomb_friction;
};

RotorParams DefaultRotor() {
  const MotorParams d;
  return {d.inductance, d.rotor_inertia, d.viscous_friction, d.coulomb_friction};
}

RotorParams ReadRotor(const yaml::Reader& in, const YAML::Node& node, const std::string& path) {
  RotorParams r = DefaultRotor();
  in.ForEachKey(node, path,
                {"inductance", "rotor_inertia", "viscous_friction", "coulomb_friction"},
                [&](const std::string& key, const YAML::Node& v, const std::string& p) {
                  if (key == "inductance") {
                    r.inductance = in.Positive(v, p, true);
                  } else if (key == "rotor_inertia") {
                    r.rotor_inertia = in.Positive(v, p);
                  } else if (key == "viscous_friction") {
                    r.viscous_friction = in.Positive(v, p, true);
                  } else {
                    r.coulomb_friction = in.Positive(v, p, true);
                  }
                });
  return r;
}

MotorParams Combine(const core::MotorSpec& spec, const RotorParams& rotor) {
  MotorParams m;
  m.resistance = spec.resistance;
  m.torque_constant = spec.torque_constant;
  m.back_emf_constant = spec.back_emf_constant;
  m.gear_ratio = spec.gear_ratio;
  m.voltage_limit = spec.voltage_limit;
  m.inductance = rotor.inductance;
  m.rotor_inertia = rotor.rotor_inertia;
  m.viscous_friction = rotor.viscous_friction;
  m.coulomb_friction = rotor.coulomb_friction;
  return m;
}

}  // namespace

ActuatorConfig ParseActuatorConfig(const std::string& text, const core::Model& model,
                                   const std::string& source_name,
                                   const std::filesystem::path& relative_to) {
  const yaml::Reader in(source_name);
  const YAML::Node root = in.Parse(text);
  ActuatorConfig config;
  config.source = source_name;
  config.motors.source = source_name;  // no `motors`: every joint a direct default motor
  const int nq = model.nq();
  std::map<std::string, RotorParams> rotors;
  std::map<std::string, yaml::Location> rotor_where;
  TransmissionParams default_transmission;
  struct JointEntry {
    std::optional<double> stiffness, damping;
  };
  std::map<JointIndex, JointEntry> joint_entries;

  auto joint_of = [&](const YAML::Node& node, const std::string& name, const std::string& path) {
    const auto j = model.FindJoint(name);
    if (!j) {
      in.Fail(node, path,
              "joint '" + name + "' is not a moving joint of model '" + model.robot_name() + "'");
    }
    return *j;
  };

  if (!root.IsMap()) {
    in.Fail(root, "", "expected a mapping at the top level, got " + yaml::DescribeNode(root));
  }
  in.ForEachKey(
      root, "", {"motors", "substeps", "motor_classes", "default_transmission", "joints"},
      [&](const std::string& key, const YAML::Node& v, const std::string& path) {
        if (key == "motors") {
          const std::filesystem::path file = in.String(v, path);
          const std::filesystem::path base =
              relative_to.empty() ? std::filesystem::path(source_name).parent_path() : relative_to;
          config.motors = yaml::LoadMotors(file.is_absolute() ? file : base / file);
        } else if (key == "substeps") {
          config.substeps = in.Integer(v, path, 1, 1000);
        } else if (key == "motor_classes") {
          in.ForEachKey(v, path, {},
                        [&](const std::string& name, const YAML::Node& m, const std::string& p) {
                          rotor_where[name] = in.KeyWhere(p);  // before a nested ForEachKey
                          rotors[name] = ReadRotor(in, m, p);
                        });
        } else if (key == "default_transmission") {
          in.ForEachKey(v, path, {"stiffness", "damping"},
                        [&](const std::string& k, const YAML::Node& x, const std::string& p) {
                          if (k == "stiffness") {
                            default_transmission.stiffness = in.Positive(x, p);
                          } else {
                            default_transmission.damping = in.Positive(x, p, true);
                          }
                        });
        } else {
          in.ForEachKey(
              v, path, {}, [&](const std::string& name, const YAML::Node& x, const std::string& p) {
                const JointIndex j = joint_of(x, name, p);
                JointEntry entry;
                in.ForEachKey(x, p, {"stiffness", "damping"},
                              [&](const std::string& k, const YAML::Node& y,
                                  const std::string& kp) {
                                if (k == "stiffness") {
                                  entry.stiffness = in.Positive(y, kp);
                                } else {
                                  entry.damping = in.Positive(y, kp, true);
                                }
                              });
                joint_entries.emplace(j, entry);
              });
        }
      });

  // Every rotor class must be a class of the motor description.
  for (const auto& rotor : rotor_where) {
    // Not a structured binding: clang 14 (the fuzz preset) cannot capture one in a lambda.
    const std::string& name = rotor.first;
    const auto& where = rotor.second;
    const auto& classes = config.motors.motor_classes;
    if (std::none_of(classes.begin(), classes.end(),
                     [&](const core::MotorSpec& m) { return m.class_name == name; })) {
      throw ConfigError(where.Describe() + ": unknown motor class '" + name + "' (not in " +
                        config.motors.source + ")");
    }
  }
  // Every joint the motor description names must be a moving joint of the model.
  const auto check_joint = [&](const std::string& joint, const std::string& where) {
    if (!model.FindJoint(joint)) {
      throw ConfigError(where + ": joint '" + joint + "' is not a moving joint of model '" +
                        model.robot_name() + "'");
    }
  };
  for (const core::MotorGroupSpec& group : config.motors.groups) {
    for (const std::string& joint : group.joints) {
      check_joint(joint, group.where);
    }
  }
  for (const core::ActuationSpec::DirectMotor& direct : config.motors.direct) {
    check_joint(direct.joint, direct.where);
  }

  std::vector<std::string> joint_names;
  for (JointIndex j = 0; j < nq; ++j) {
    joint_names.push_back(model.joints()[j].name);
  }
  for (const core::MotorGroupSpec& spec : core::MotorGroupsFor(config.motors, joint_names)) {
    ActuatorGroup group;
    group.name = spec.name;
    for (const std::string& joint : spec.joints) {
      group.joints.push_back(model.JointIndexOf(joint));
    }
    group.motor_names = spec.motor_names;
    for (const core::MotorSpec& motor : spec.motors) {
      const auto rotor = rotors.find(motor.class_name);
      group.motors.push_back(
          Combine(motor, rotor == rotors.end() ? DefaultRotor() : rotor->second));
    }
    group.T = spec.T;
    config.groups.push_back(std::move(group));
  }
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
  return ParseActuatorConfig(yaml::ReadFile(file.string(), "actuator file"), model, file.string(),
                             file.parent_path().empty() ? "." : file.parent_path());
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
