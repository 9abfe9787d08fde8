#pragma once
/// The motor description that the controller (eq. 10) and the plant share: per motor the
/// electrical and gear data, per group of coupled joints the coupling T (psi_dot = T
/// theta_dot: eq. 1 shoulder, eq. 3 waist, identity for a direct joint). Read from
/// config/motors.yaml by wbe::yaml (wbe/yaml/motors.hpp); the plant adds its rotor-side data
/// (sim/actuators.hpp), the service its gains (control_setup.hpp).
///
/// Setup code: allocates; MotorGroupsFor throws std::invalid_argument.

#include <string>
#include <string_view>
#include <vector>

#include "wbe/core/spatial.hpp"

namespace wbe::core {

/// One DC motor behind a gear: what eq. (10) and the motor ODE both need.
struct MotorSpec {
  std::string class_name;            ///< the motor class it came from; "" = these defaults
  double resistance = 2.0;           ///< R [ohm]
  double torque_constant = 0.035;    ///< K_t [N m / A]
  double back_emf_constant = 0.035;  ///< K_e [V s / rad]
  double gear_ratio = 100.0;         ///< N
  double voltage_limit = 12.0;       ///< |V| <= this [V]

  /// S = R / (N K_t): volts per N m of gear-output torque at stall [V / (N m)].
  [[nodiscard]] double VoltsPerNewtonMetre() const {
    return resistance / (gear_ratio * torque_constant);
  }
  /// B = N^2 K_t K_e / R: back-EMF damping at the gear output [N m s / rad].
  [[nodiscard]] double BackEmfDamping() const {
    return gear_ratio * gear_ratio * torque_constant * back_emf_constant / resistance;
  }
};

enum class CouplingKind { kDirect, kShoulder, kWaist, kMatrix };
/// "direct", "shoulder", "waist", "matrix" (the names in motors.yaml).
std::string_view ToString(CouplingKind kind);

/// The paper's eq. (1): motor velocities from joint velocities [pitch, roll, yaw] of the
/// shoulder, pulley ratio r.
MatX ShoulderCouplingMatrix(double r);
/// The paper's eq. (3): motor velocities from joint velocities [pitch, yaw] of the waist.
MatX WaistCouplingMatrix(double r);

/// n motors driving n joints through psi_dot = T theta_dot.
struct MotorGroupSpec {
  std::string name;
  std::vector<std::string> joints;       ///< n joint names, T's columns
  std::vector<std::string> motor_names;  ///< n, T's rows
  std::vector<MotorSpec> motors;         ///< n
  CouplingKind coupling = CouplingKind::kDirect;
  double pulley_ratio = 0.0;  ///< r of kShoulder and kWaist
  MatX T;                     ///< n x n
  std::string where;          ///< where it was written ("file:line:col: groups.x"), for messages
};

/// A robot's motors: coupled groups, the joints with their own motor, and the motor of every
/// other joint.
struct ActuationSpec {
  std::vector<MotorGroupSpec> groups;  ///< coupled groups, in file order; disjoint joints
  struct DirectMotor {
    std::string joint;
    MotorSpec motor;
    std::string where;
  };
  std::vector<DirectMotor> direct;  ///< joints (not in a group) with a named motor
  std::vector<MotorSpec> motor_classes;  ///< the named classes, in file order
  MotorSpec default_motor;          ///< every joint neither in a group nor in `direct`
  std::string source;               ///< the file it came from (for messages)
};

/// Setup: the groups that drive `joints`: every group of spec.groups whose joints meet
/// `joints` (in file order), then one direct group per remaining joint of `joints` (in its
/// order), named after the joint, with one motor named after the joint (from spec.direct or
/// spec.default_motor). With every model joint this is the plant's motor list. Throws
/// std::invalid_argument naming the source and group when a group couples a joint of
/// `joints` with one outside it.
std::vector<MotorGroupSpec> MotorGroupsFor(const ActuationSpec& spec,
                                           const std::vector<std::string>& joints);

}  // namespace wbe::core
