#pragma once
/// The paper's force controllers (Sec. III-C, III-D, IV-B), per limb: joint torque regulation
/// eq. (10), its low-pass regulator eq. (13) and joint impedance eq. (11). See
/// docs/experiments.md ("Controllers") for the method, the sign convention and the
/// discretisation.
///
/// Sign convention. wbe's tau_ext is the joint-space projection of the wrenches the environment
/// exerts on the robot (core::Estimator's external_joint_torques). The paper's tau_e in (10) and
/// (11) is the robot's action on the environment, -tau_ext: only that reading makes (10) + (11)
/// a spring that yields to a push. In wbe's convention, with tau_d the desired tau_ext,
///   (11)  tau_d = K_d (q - q_d)
///   (10)  u = S C_w( k_p T^-T (tau_ext - tau_d) ) + S T^-T tau_ff,  saturated at +-u_max
/// which is the paper's  u = -K_p T^-T (tau_e - tau_d)  with K_p = S k_p (and both signs of
/// tau_e, tau_d flipped). T is the limb's joint-to-motor velocity coupling (eq. 1 shoulder,
/// eq. 3 waist, identity elsewhere; block-diagonal for a limb spanning several groups), so the
/// output is per motor. S is the torque-to-voltage scaling (volts per N m of gear-output torque
/// at stall, R / (N K_t) for a DC motor), k_p a dimensionless motor-space gain matrix, C_w the unit-DC-gain
/// low-pass w / (s + w) (or 1 when lowpass_hz = 0: the plain proportional law), tau_ff an
/// optional feed-forward joint torque (e.g. gravity compensation from the model).
///
/// Regimes: constructors are setup (may throw ControlError naming the limb and the field).
/// Set* commands validate and either switch the mode or reject with a message, leaving the
/// previous mode in force; they allocate only to build a rejection message. Update() and
/// FirstOrderLowPass::Step are cycle: no allocation, no throw, no lock.

#include <complex>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "wbe/core/actuation.hpp"  // ShoulderCouplingMatrix, WaistCouplingMatrix
#include "wbe/core/dynamics.hpp"
#include "wbe/core/model.hpp"

namespace wbe::core {

class ControlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// C(s) = gain * w / (s + w), w = 2 pi cutoff_hz, discretised by the bilinear (Tustin)
/// transform with pre-warping at w: the discrete pole sits exactly at the continuous corner, DC
/// gain is exact, and H_d(e^{j W T}) = C(j (2/T) tan(W T / 2) * w / w_warp), with
/// w_warp = (2/T) tan(w T / 2) (see docs/experiments.md).
class FirstOrderLowPass {
 public:
  FirstOrderLowPass() = default;
  /// Setup: throws ControlError unless 0 < cutoff_hz < 0.5 / sample_period, gain finite,
  /// sample_period > 0.
  FirstOrderLowPass(double cutoff_hz, double gain, double sample_period);

  /// Cycle: one sample in, one out.
  double Step(double x) {
    const double y = b0_ * x + b1_ * x_prev_ - a1_ * y_prev_;
    x_prev_ = x;
    y_prev_ = y;
    return y;
  }
  /// Cycle: sets the state to the steady state of a constant input x.
  void Reset(double x = 0.0) {
    x_prev_ = x;
    y_prev_ = gain_ * x;
  }
  /// The discrete filter's frequency response at f_hz (exact, from its coefficients).
  [[nodiscard]] std::complex<double> Response(double f_hz) const;
  /// The continuous C(j 2 pi f_hz).
  [[nodiscard]] std::complex<double> ContinuousResponse(double f_hz) const;
  [[nodiscard]] double cutoff_hz() const { return cutoff_hz_; }
  [[nodiscard]] double gain() const { return gain_; }
  [[nodiscard]] double sample_period() const { return period_; }
  /// y[n] = b0 x[n] + b1 x[n-1] - a1 y[n-1].
  [[nodiscard]] double b0() const { return b0_; }
  [[nodiscard]] double b1() const { return b1_; }
  [[nodiscard]] double a1() const { return a1_; }

 private:
  double cutoff_hz_ = 0.0, gain_ = 1.0, period_ = 0.001;
  double b0_ = 1.0, b1_ = 0.0, a1_ = 0.0;
  double x_prev_ = 0.0, y_prev_ = 0.0;
};

/// One limb's torque regulator (its n joints driven by n motors).
struct LimbControlParams {
  std::string name;                 ///< e.g. "right_arm"
  std::vector<std::string> joints;  ///< n model joints, in the order of T's columns
  MatX T;                           ///< n x n: motor velocities = T * joint velocities
  std::vector<std::string> motors;  ///< n motor names, in the order of T's rows (for messages)
  /// n x n motor-space loop gain k_p (dimensionless: N m of stall gear-output torque per N m
  /// of motor-space torque error); diagonal in the paper's typical case, full allowed (e.g. a
  /// decoupling gain, docs/experiments.md).
  MatX kp;
  VecX volts_per_newton_metre;      ///< n, per motor, S [V / (N m)] of gear-output torque
  VecX voltage_limit;               ///< n, per motor, |u| <= this [V] (> 0)
  double lowpass_hz = 0.0;          ///< pole of eq. (13) [Hz]; 0 = proportional eq. (10)
  double sample_period = 0.001;     ///< [s]
  double max_stiffness = 20.0;      ///< accepted K_d range [0, max] [N m / rad]
  double max_torque = 20.0;         ///< accepted |tau_d| [N m]
};

enum class ControlMode { kOff, kTorque, kImpedance };
/// off, torque, impedance (the one table: wire_names.hpp).
std::string_view ToString(ControlMode mode);

/// The outcome of a Set* command: accepted, or rejected with a reason (mode unchanged).
struct CommandReply {
  bool accepted = true;
  std::string message;  ///< empty when accepted; names the limb and the joint/field otherwise
};

class LimbController {
 public:
  /// Setup: resolves the joints in the model and checks the sizes, finiteness and ranges of
  /// every field, and that T is well conditioned; throws ControlError naming the limb/field.
  LimbController(const Model& model, LimbControlParams params);

  /// Command: off (zero voltage, filter state cleared).
  CommandReply SetOff();
  /// Command: torque mode, tau_d per joint [N m] (environment-on-robot convention). `joints`
  /// names the entries of tau_d (empty: the limb's joints in order); joints not named keep
  /// tau_d = 0. Rejects unknown or repeated joints, wrong counts, non-finite or too large values.
  CommandReply SetTorque(std::span<const double> tau_desired,
                         std::span<const std::string> joints = {});
  /// Command: impedance mode, K_d [N m / rad] and q_d [rad] per joint (as SetTorque for
  /// `joints`; joints not named get K_d = 0, q_d = 0). Rejects NaN, negative or too large K_d,
  /// q_d outside the joint's URDF limits, unknown joints.
  CommandReply SetImpedance(std::span<const double> stiffness, std::span<const double> q_desired,
                            std::span<const std::string> joints = {});

  /// Cycle: the motor voltages for one sample. q, tau_ext and tau_feedforward are nq vectors in
  /// model joint order ([rad], [N m], [N m]; tau_feedforward may be empty = none); voltage
  /// receives n values in the order of `motors`. kBadSize / kNonFinite on bad input (voltage
  /// then zero and the filter state kept).
  [[nodiscard]] Status Update(const Eigen::Ref<const VecX>& q,
                              const Eigen::Ref<const VecX>& tau_ext,
                              const Eigen::Ref<const VecX>& tau_feedforward,
                              Eigen::Ref<VecX> voltage);

  [[nodiscard]] ControlMode mode() const { return mode_; }
  [[nodiscard]] int size() const { return n_; }
  [[nodiscard]] const LimbControlParams& params() const { return params_; }
  [[nodiscard]] const std::vector<JointIndex>& joint_indices() const { return joints_; }
  /// After Update: tau_d used (limb joint order) [N m], and whether any output saturated.
  [[nodiscard]] const VecX& tau_desired() const { return tau_d_; }
  [[nodiscard]] bool saturated() const { return saturated_; }
  /// T^-T (the map of eq. 2 from joint torques to motor torques), n x n.
  [[nodiscard]] const MatX& joint_to_motor() const { return T_inv_t_; }
  [[nodiscard]] const VecX& stiffness() const { return kd_; }
  [[nodiscard]] const VecX& q_desired() const { return qd_; }

 private:
  /// The limb-local index of each named joint (or all); "" or a rejection message.
  std::string MapJoints(std::span<const std::string> joints, std::size_t count,
                        std::vector<int>* local) const;
  void ResetFilters();

  const Model* model_;
  LimbControlParams params_;
  int n_ = 0;
  std::vector<JointIndex> joints_;
  MatX T_inv_t_;
  std::vector<FirstOrderLowPass> filters_;
  ControlMode mode_ = ControlMode::kOff;
  VecX tau_cmd_, kd_, qd_;  ///< the accepted command, limb order
  VecX tau_d_, error_, error_m_, gain_out_, ff_, ff_m_;
  bool saturated_ = false;
};

/// Gravity compensation from the model: g(q), the joint torques that hold q at rest on a fixed
/// base, Rnea(q, 0, 0) (the feed-forward tau_ff of the regulator).
class GravityCompensation {
 public:
  /// Setup: gravity_base is g in base-link coordinates, e.g. [0, 0, -9.81] [m/s^2].
  GravityCompensation(const Model& model, const Vec3& gravity_base);
  /// Cycle: tau (nq) = g(q) [N m] for the setup's gravity.
  [[nodiscard]] Status Compute(const Eigen::Ref<const VecX>& q, Eigen::Ref<VecX> tau);
  /// Cycle: tau (nq) = g(q) [N m] for gravity_base [m/s^2] in base coordinates this sample,
  /// e.g. minus the base's proper acceleration from the IMU (the static load in the base's
  /// frame of reference, so it follows a tilted base). Non-finite gravity_base: kNonFinite,
  /// tau untouched.
  [[nodiscard]] Status Compute(const Eigen::Ref<const VecX>& q, const Vec3& gravity_base,
                               Eigen::Ref<VecX> tau);

 private:
  const Model* model_;
  Data data_;
  VecX zero_;
  BaseMotion base_, sample_base_;
};

}  // namespace wbe::core
