#pragma once
/// Geared elastic actuators beside the Bullet plant (see docs/sim.md, config/actuators.yaml).
///
/// Per motor k: a DC motor  V = R i + L di/dt + K_e w,  tau_m = K_t i,  rotor inertia J,
/// viscous b and Coulomb c friction on the rotor, gear ratio N (rotor angle phi, gear output
/// psi = phi / N). A group of n motors drives n joints through a coupling
///   psi_dot = T theta_dot   (the paper's eq. 1 for the shoulder, eq. 3 for the waist; T = I for
///                            a direct joint),
/// so the transmission imposes the joint-space position  vartheta = T^-1 psi . Between it and
/// the link sits a joint-side spring and damper:
///   tau_j = K_j (vartheta_j - q_j) + D_j (vartheta_dot_j - q_dot_j),
/// the torque applied to the Bullet link; the motors feel  tau_psi = T^-T tau  (eq. 2) through
/// the gears, tau_psi / N on the rotors. The input is the motor voltage (the paper's u).
///
/// The motor ODE is integrated beside Bullet over each step with the link motion interpolated
/// between the step's ends, in substeps, implicitly in the rotor's damping (back-EMF and
/// viscous), with an exact stick/slip treatment of the Coulomb friction and (when L > 0) an
/// implicit current: stable at 1 ms whatever the friction.
///
/// Regimes: LoadActuatorConfig and the constructor are setup (may throw). SpringTorques,
/// Advance and the accessors are cycle (no allocation, no throw).

#include <filesystem>
#include <string>
#include <vector>

#include "wbe/core/actuation.hpp"
#include "wbe/core/dynamics.hpp"
#include "wbe/core/model.hpp"
#include "wbe/sim/config_error.hpp"

namespace wbe::sim {

struct MotorParams {
  double resistance = 2.0;           ///< R [ohm]
  double inductance = 0.0;           ///< L [H]; 0 neglects it (i follows V instantly)
  double torque_constant = 0.035;    ///< K_t [N m / A]
  double back_emf_constant = 0.035;  ///< K_e [V s / rad]
  double rotor_inertia = 1.0e-5;     ///< J [kg m^2], rotor side
  double viscous_friction = 1.0e-5;  ///< b [N m s / rad], rotor side
  double coulomb_friction = 2.0e-3;  ///< c [N m], rotor side
  double gear_ratio = 100.0;         ///< N
  double voltage_limit = 12.0;       ///< |V| is clamped to this [V]
};

struct TransmissionParams {
  double stiffness = 1000.0;  ///< K [N m / rad] joint side
  double damping = 1.0;       ///< D [N m s / rad]
};

/// n motors driving n joints through psi_dot = T theta_dot.
struct ActuatorGroup {
  std::string name;
  std::vector<core::JointIndex> joints;
  std::vector<std::string> motor_names;
  std::vector<MotorParams> motors;
  core::MatX T;  ///< n x n, joint velocities to gear-output velocities
};

struct ActuatorConfig {
  std::vector<ActuatorGroup> groups;             ///< together cover every model joint exactly once
  std::vector<TransmissionParams> transmission;  ///< per model joint
  int substeps = 4;                              ///< motor-ODE substeps per plant step
  std::string source;  ///< file the configuration came from (for messages)
  /// The shared motor description the groups were built from (the file's `motors`,
  /// config/motors.yaml; without it every joint a direct motor with the defaults).
  core::ActuationSpec motors;
};

/// Setup: reads config/actuators.yaml-style YAML (strict: unknown keys, unknown joints or motor
/// classes, non-positive parameters are errors naming file, line and key), and the motor
/// description its `motors` key names (wbe/yaml/motors.hpp; relative to the file). Every model
/// joint is driven: the motor description's groups, then one direct motor per other joint.
ActuatorConfig LoadActuatorConfig(const std::filesystem::path& file, const core::Model& model);
/// The same from text; `relative_to` anchors `motors` (empty: source_name's directory).
ActuatorConfig ParseActuatorConfig(const std::string& yaml, const core::Model& model,
                                   const std::string& source_name,
                                   const std::filesystem::path& relative_to = {});

class Actuators {
 public:
  /// Setup.
  Actuators(const core::Model& model, ActuatorConfig config);

  [[nodiscard]] int nmotors() const { return nm_; }
  [[nodiscard]] const std::vector<std::string>& motor_names() const { return motor_names_; }
  [[nodiscard]] const ActuatorConfig& config() const { return config_; }
  /// Motor index of a name; -1 when unknown.
  [[nodiscard]] int FindMotor(const std::string& name) const;

  /// Setup: rotors at rest with the springs deflected to carry `tau_preload` at `q`
  /// (vartheta = q + K^-1 tau_preload).
  void Initialize(const core::VecX& q, const core::VecX& tau_preload);

  /// Cycle: the spring-damper torques on the links at the current motor state, model joint
  /// order [N m].
  void SpringTorques(const Eigen::Ref<const core::VecX>& q, const Eigen::Ref<const core::VecX>& dq,
                     Eigen::Ref<core::VecX> tau) const;

  /// Cycle: integrates the motors over dt with the links moving linearly from (q0, dq0) to
  /// (q1, dq1) and voltages `voltage` (per motor) held. Returns kBadSize/kNonFinite on bad input.
  core::Status Advance(double dt, const Eigen::Ref<const core::VecX>& q0,
                       const Eigen::Ref<const core::VecX>& dq0,
                       const Eigen::Ref<const core::VecX>& q1,
                       const Eigen::Ref<const core::VecX>& dq1,
                       const Eigen::Ref<const core::VecX>& voltage);

  /// Cycle: joint-space generalised forces to motor (gear-output) space, T^-T per group (eq. 2).
  void JointToMotor(const Eigen::Ref<const core::VecX>& joint, Eigen::Ref<core::VecX> motor) const;
  /// Cycle: motor voltages that produce, at stall, gear-output torques T^-T tau (tau per joint):
  /// V = R tau_psi / (N K_t). The paper's T^-T mapping of eq. (10).
  void JointTorqueToVoltage(const Eigen::Ref<const core::VecX>& tau,
                            Eigen::Ref<core::VecX> voltage) const;

  // --- state, per motor (model joint order for the joint-side quantities) ---
  [[nodiscard]] const core::VecX& rotor_angle() const { return phi_; }       ///< [rad]
  [[nodiscard]] const core::VecX& rotor_velocity() const { return omega_; }  ///< [rad/s]
  [[nodiscard]] const core::VecX& current() const { return current_; }       ///< [A]
  [[nodiscard]] const core::VecX& voltage() const { return voltage_; }       ///< applied [V]
  /// The transmission's joint-space position vartheta = T^-1 phi / N, per joint [rad].
  [[nodiscard]] const core::VecX& transmission_position() const { return vartheta_; }
  [[nodiscard]] const core::VecX& transmission_velocity() const { return vartheta_dot_; }

 private:
  void UpdateJointSide();

  const core::Model& model_;
  ActuatorConfig config_;
  int nm_ = 0;
  int nq_ = 0;
  std::vector<std::string> motor_names_;
  std::vector<int> group_of_motor_;
  std::vector<int> first_motor_;  ///< per group
  std::vector<core::MatX> T_inv_, T_inv_t_;
  std::vector<MotorParams> params_;  ///< per motor
  core::VecX phi_, omega_, current_, voltage_, vartheta_, vartheta_dot_;
  core::VecX tau_scratch_, q_scratch_, dq_scratch_;
};

}  // namespace wbe::sim
