#include "wbe/core/control_setup.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace wbe::core {

LimbMotors LimbMotorParams(const ActuationSpec& motors, const std::vector<std::string>& joints) {
  const int n = static_cast<int>(joints.size());
  LimbMotors limb;
  limb.T = MatX::Zero(n, n);
  limb.motors.resize(n);
  limb.volts_per_nm = VecX::Zero(n);
  limb.damping = VecX::Zero(n);
  limb.voltage_limit = VecX::Zero(n);
  for (const MotorGroupSpec& group : MotorGroupsFor(motors, joints)) {
    std::vector<int> local;
    for (const std::string& joint : group.joints) {
      local.push_back(static_cast<int>(std::find(joints.begin(), joints.end(), joint) -
                                       joints.begin()));
    }
    for (std::size_t a = 0; a < local.size(); ++a) {
      const MotorSpec& m = group.motors[a];
      limb.motors[local[a]] = group.motor_names[a];
      limb.volts_per_nm[local[a]] = m.VoltsPerNewtonMetre();
      limb.damping[local[a]] = m.BackEmfDamping();
      limb.voltage_limit[local[a]] = m.voltage_limit;
      for (std::size_t b = 0; b < local.size(); ++b) {
        limb.T(local[a], local[b]) = group.T(static_cast<int>(a), static_cast<int>(b));
      }
    }
  }
  return limb;
}

LimbControlParams LimbImpedanceParams(const std::string& name,
                                      const std::vector<std::string>& joints,
                                      const LimbMotors& motors, double kd_ref, double lowpass_hz,
                                      double sample_period, double impedance_rate) {
  if (!(kd_ref > 0.0) || !std::isfinite(kd_ref)) {
    throw std::invalid_argument(name + ": reference stiffness must be finite and > 0, got " +
                                std::to_string(kd_ref));
  }
  LimbControlParams p;
  p.name = name;
  p.joints = joints;
  p.T = motors.T;
  p.motors = motors.motors;
  p.kp = (impedance_rate / kd_ref) * motors.damping.asDiagonal() * motors.T *
         motors.T.transpose();
  p.volts_per_newton_metre = motors.volts_per_nm;
  p.voltage_limit = motors.voltage_limit;
  p.lowpass_hz = lowpass_hz;
  p.sample_period = sample_period;
  return p;
}

LimbControlParams LimbControlParamsFor(const std::string& name,
                                       const std::vector<std::string>& joints,
                                       const LimbMotors& motors, const ControllerGains& gains,
                                       double kd_ref, double sample_period) {
  LimbControlParams p = LimbImpedanceParams(name, joints, motors, kd_ref, gains.lowpass_hz,
                                            sample_period, gains.impedance_rate);
  p.max_stiffness = gains.max_stiffness;
  p.max_torque = gains.max_torque;
  return p;
}

double ReferenceStiffness(const ControllerGains& gains, std::span<const double> stiffness) {
  if (stiffness.empty()) {
    return gains.torque_reference_stiffness;
  }
  double kd_ref = gains.min_reference_stiffness;
  for (const double kd : stiffness) {
    if (std::isfinite(kd)) {
      kd_ref = std::max(kd_ref, kd);
    }
  }
  return kd_ref;
}

}  // namespace wbe::core
