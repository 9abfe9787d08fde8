#pragma once
/// The controller step beside the estimation cycle: per limb, a control mode (off, torque,
/// impedance) run by one LimbController (eq. 10, 11, 13), with the gravity feed-forward
/// g(q) for the gravity the IMU measures. `wbe serve` and the experiment rig both run it on
/// the cycle's estimate (docs/experiments.md, "Controllers"; docs/dds.md, "Control modes").
///
/// The regulator's parameters come from a factory the front end builds from its configuration
/// (the motors and gains of config.controller): the decoupling gain depends on the commanded
/// stiffness, so a mode change builds a new regulator.
///
/// Setup: the constructor and the Set* commands (may allocate; never throw: a rejected command
/// returns its reason and leaves the previous mode in force). Cycle: Compute never allocates,
/// throws or locks.

#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "wbe/core/control.hpp"
#include "wbe/core/control_setup.hpp"
#include "wbe/core/estimator.hpp"
#include "wbe/core/setpoint_guard.hpp"

namespace wbe::core {

class ControlCycle {
 public:
  /// Builds limb `limb`'s regulator for the reference stiffness `kd_ref` [N m/rad]; throws
  /// (any std::exception) when the limb cannot have one (its message says why).
  using ParamsFactory = std::function<LimbControlParams(std::size_t limb, double kd_ref)>;

  /// Setup: `limbs` in output order. Every limb starts in mode off; a limb whose factory throws
  /// (or every limb, when `factory` is empty with `no_factory_reason`) has mode off only.
  /// `gains` gives the reference stiffness of each mode (core::ReferenceStiffness).
  ControlCycle(const Model& model, std::vector<LimbSpec> limbs, ParamsFactory factory,
               const ControllerGains& gains, std::string no_factory_reason = {});

  [[nodiscard]] std::size_t size() const { return limbs_.size(); }
  [[nodiscard]] const LimbSpec& limb(std::size_t l) const { return limbs_[l]; }
  /// Limb index by name; -1 when unknown.
  [[nodiscard]] int FindLimb(const std::string& name) const;
  [[nodiscard]] ControlMode mode(std::size_t l) const { return mode_[l]; }
  /// True when limb l runs a regulator (mode torque or impedance).
  [[nodiscard]] bool active(std::size_t l) const;
  /// Why limb l has no regulator (empty: it has one).
  [[nodiscard]] const std::string& unavailable(std::size_t l) const { return unavailable_[l]; }
  /// Limb l's regulator (null when unavailable).
  [[nodiscard]] const LimbController* controller(std::size_t l) const { return ctl_[l].get(); }

  /// Commands. SetTorque: tau_d per limb joint [N m]; SetImpedance: K_d [N m/rad] and q_d
  /// [rad] per limb joint. The reply's message names the limb (and the joint/field).
  CommandReply SetOff(std::size_t l);
  CommandReply SetTorque(std::size_t l, std::span<const double> tau_desired);
  CommandReply SetImpedance(std::size_t l, std::span<const double> stiffness,
                            std::span<const double> q_desired);

  /// What went wrong in the last Compute (for the front end's rate-limited log).
  struct Fault {
    int limb = -1;  ///< -1: the gravity compensation (every active limb zero)
    Status status = Status::kOk;
  };

  /// Cycle: the setpoints for the current modes from an estimate: q [rad] and tau_ext [N m]
  /// (model joint order), gravity_base [m/s^2] the gravity in base coordinates (minus the
  /// base's proper acceleration from the IMU). Mode off, `zero` or a failure give zero
  /// voltage. A limb in torque or impedance mode gets u = LimbController::Update(q, tau_ext,
  /// g(q) - tau_ext) (motor order) and the joint-space voltages T^T u. Returns the first
  /// fault (limb -1 with kOk status: none).
  Fault Compute(const Eigen::Ref<const VecX>& q, const Eigen::Ref<const VecX>& tau_ext,
                const Vec3& gravity_base, bool zero);

  /// Setup: the hold-ramp-zero rule of Sample and Tick (wbe/core/setpoint_guard.hpp); until
  /// called, SetpointGuardOptions{}. Throws std::invalid_argument on an option out of range.
  void SetGuard(const SetpointGuardOptions& options);

  /// Cycle: one sample at `now` [s, the caller's steady clock]; `valid`: its estimate is usable.
  /// A valid sample with the guard in state control gives Compute(q, tau_ext, gravity_base,
  /// false), which is kept; otherwise (an unusable estimate, a late spell) the setpoints are the
  /// kept ones times the guard's scale: held, ramped, zero. Returns Compute's fault (none if not run).
  Fault Sample(double now, bool valid, const Eigen::Ref<const VecX>& q,
               const Eigen::Ref<const VecX>& tau_ext, const Vec3& gravity_base);
  /// Cycle: no sample by `now` [s]: hold, ramp or zero the kept setpoints. True when they
  /// changed (publish them again).
  bool Tick(double now);
  [[nodiscard]] const SetpointGuard& guard() const { return guard_; }
  /// Cycle: every output zero until the next Sample (or a Tick that changes the guard's
  /// scale); the guard and the kept setpoints stay as they are. For a guard on a lock-step
  /// plant's clock (controller.late_samples.clock: stamp): a wall-clock stale spell sends zero,
  /// but the plant's own time has not moved, so its next sample, one period on, resumes control.
  void ZeroOutputs();
  /// Cycle: the guard zero now (SetpointGuard::Zero) and the outputs with it: a restart of the
  /// guard's clock, after which resume_samples fresh samples are needed.
  void ZeroGuard();
  [[nodiscard]] bool outputs_zeroed() const { return zeroed_; }
  /// What the outputs are: kZero after ZeroOutputs, else the guard's state.
  [[nodiscard]] SetpointState output_state() const {
    return zeroed_ ? SetpointState::kZero : guard_.state();
  }

  /// After Compute, Sample or Tick: limb l's motor voltages (LimbControlParams::motors order) [V] and its
  /// joint-space voltages T^T u (LimbSpec::joints order) [V].
  [[nodiscard]] const VecX& motor_voltages(std::size_t l) const { return u_motor_[l]; }
  [[nodiscard]] const VecX& joint_voltages(std::size_t l) const { return u_joint_[l]; }

 private:
  CommandReply Rebuild(std::size_t l, double kd_ref, ControlMode mode,
                       std::span<const double> a, std::span<const double> b);

  const Model* model_;
  std::vector<LimbSpec> limbs_;
  ParamsFactory factory_;
  ControllerGains gains_;
  std::vector<std::unique_ptr<LimbController>> ctl_;
  std::vector<ControlMode> mode_;
  std::vector<std::string> unavailable_;
  std::vector<MatX> motor_to_joint_;  ///< T^T per limb
  std::vector<VecX> u_motor_, u_joint_;
  GravityCompensation gravity_;
  VecX g_, hold_;
  SetpointGuard guard_;
  std::vector<VecX> kept_motor_, kept_joint_;  ///< the setpoints of the last fresh sample
  bool zeroed_ = false;  ///< ZeroOutputs since the outputs were last written (Sample, ApplyGuard)

  /// Cycle: outputs = kept setpoints times the guard's scale (zero for an inactive limb).
  void ApplyGuard();
};

}  // namespace wbe::core
