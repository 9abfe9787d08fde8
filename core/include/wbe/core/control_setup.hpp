#pragma once
/// Building a limb's regulator (control.hpp) from the shared motor description
/// (actuation.hpp) and the controller gains of a configuration (the `controller:` section of
/// the service's configuration, docs/config.md). Used by `wbe serve` and the experiments, so
/// that neither reads the simulator's actuator file. See docs/experiments.md ("Controllers").
///
/// Setup code: allocates and throws (std::invalid_argument naming the limb or the file).

#include <span>
#include <string>
#include <vector>

#include "wbe/core/actuation.hpp"
#include "wbe/core/control.hpp"

namespace wbe::core {

/// The gains and limits of the regulators, per configuration (the defaults are the paper's
/// choices and the service's until now).
struct ControllerGains {
  double lowpass_hz = 2.0;       ///< pole of eq. (13) [Hz]; 0 = proportional eq. (10)
  double impedance_rate = 8.0;   ///< a [1/s] of the decoupling gain (LimbImpedanceParams)
  /// Reference stiffness of the decoupling gain in torque mode [N m/rad].
  double torque_reference_stiffness = 0.3;
  /// Lower bound of the reference stiffness in impedance mode [N m/rad]: softer K_d settle more
  /// slowly instead of raising the loop gain without bound.
  double min_reference_stiffness = 0.1;
  double max_stiffness = 20.0;  ///< accepted K_d range [0, max] [N m/rad]
  double max_torque = 20.0;     ///< accepted |tau_d| [N m]
};

/// The physical parameters behind one limb's regulator.
struct LimbMotors {
  MatX T;                           ///< n x n block-diagonal coupling over the joints
  std::vector<std::string> motors;  ///< in T's row order
  VecX volts_per_nm;                ///< S = R / (N K_t) [V / (N m)]
  VecX damping;                     ///< B = N^2 K_t K_e / R at the gear output [N m s/rad]
  VecX voltage_limit;               ///< [V]
};

/// Setup: T, S, B and the voltage limits for `joints` (model names, in this order) from the
/// motor description. Throws std::invalid_argument naming the description's file and the
/// group when a group couples a joint of the set with one outside it.
LimbMotors LimbMotorParams(const ActuationSpec& motors, const std::vector<std::string>& joints);

/// Setup: the regulator for a commanded stiffness kd_ref [N m/rad] (impedance) or a reference
/// stiffness (torque mode). The motors act as velocity sources (back-EMF damping B dominates),
/// so the loop is  T q_dot ~ B^-1 k_p T^-T e ; the decoupling gain
/// k_p = (a / kd_ref) B T T^T (a = impedance_rate) makes it  q_dot = (a / kd_ref) e : every
/// joint's impedance settles at the rate a whatever the coupling. Throws std::invalid_argument
/// unless kd_ref is finite and > 0.
LimbControlParams LimbImpedanceParams(const std::string& name,
                                      const std::vector<std::string>& joints,
                                      const LimbMotors& motors, double kd_ref, double lowpass_hz,
                                      double sample_period, double impedance_rate = 8.0);

/// Setup: the same with every gain and limit from `gains` (lowpass_hz, impedance_rate,
/// max_stiffness, max_torque), for a reference stiffness kd_ref.
LimbControlParams LimbControlParamsFor(const std::string& name,
                                       const std::vector<std::string>& joints,
                                       const LimbMotors& motors, const ControllerGains& gains,
                                       double kd_ref, double sample_period);

/// The reference stiffness of the decoupling gain: gains.torque_reference_stiffness in torque
/// mode (`stiffness` empty), else the largest finite commanded K_d, at least
/// gains.min_reference_stiffness.
double ReferenceStiffness(const ControllerGains& gains, std::span<const double> stiffness);

}  // namespace wbe::core
