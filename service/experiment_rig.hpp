#pragma once
/// Inside `wbe experiment` (experiment.cpp, experiment_dds.cpp): the rig an experiment steps at
/// 1 kHz. Two kinds with one interface:
///   - in-process (MakeLocalRig): plant, core::EstimationCycle and core::ControlCycle in this
///     process, called directly (the same cycle and controller step `wbe serve` runs);
///   - over DDS (MakeDdsRig): the plant in this process publishes its sensors like a robot
///     bridge, lock-step, to a running `wbe serve`; the service estimates and runs the
///     controller (set over its command topic), and the rig applies the setpoints it publishes
///     and reads tau_e and the joint torques back from its topics.
/// Both hold every joint not under test with the same motor-side PD and gravity feed-forward,
/// so an experiment's numbers from the two should agree (docs/experiments.md, "Over DDS").

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "service/config.hpp"
#include "wbe/core/control.hpp"
#include "wbe/core/estimator.hpp"
#include "wbe/core/model.hpp"
#include "wbe/sim/actuators.hpp"
#include "wbe/sim/scenario.hpp"

namespace wbe::sim {
class Simulation;
}

namespace wbe::service::experiment {

constexpr double kDt = 0.001;  ///< [s] plant step and control period
/// The right arm's four joints of the paper's Sec. IV (three shoulder, elbow).
const std::vector<std::string>& ArmJoints();
/// Gains of the plant's motor-side PD that holds every joint not under the controller.
constexpr double kHoldKp = 40.0;  // [V/rad]
constexpr double kHoldKd = 0.5;   // [V s/rad]

/// Everything loaded once per experiment: configuration, model, actuators, estimator options.
struct Context {
  Config config;
  std::unique_ptr<core::Model> model;
  sim::ActuatorConfig actuators;
  core::EstimatorOptions estimator;
  bool dds = false;           ///< run over DDS (MakeDdsRig) instead of in-process
  double dds_timeout = 10.0;  ///< [s] to wait for `wbe serve` (discovery, each step)
};

struct RigSetup {
  std::string name;
  double duration = 1.0;
  std::uint64_t seed = 1;
  std::vector<std::pair<std::string, double>> pose;  ///< joint -> [rad]
  bool control_arm = false;  ///< ArmJoints() under the controller (else held by the PD)
  std::vector<sim::ProgramEntry> programs;
  std::vector<sim::Push> pushes;
  double ft_force_stddev = 0.02;    ///< [N]
  double ft_moment_stddev = 0.001;  ///< [N m]
};

/// The plant scenario of a rig: fixed base, the pose, the PD on every joint not under test
/// (gravity feed-forward off: the rig adds g(q) itself), the programs, pushes and F/T noise.
sim::Scenario RigScenario(const core::Model& model, const RigSetup& setup);

/// The rig's own holding of the joints not under test (the iCub's gearbox holds them; the
/// plant's back-drivable gears need the stall voltages of g(q)), with the PD of RigScenario.
class HoldFeedForward {
 public:
  /// Setup. `act`: the plant's actuators.
  HoldFeedForward(const core::Model& model, const RigSetup& setup, const sim::Actuators& act);
  /// Setup: the first step's motor voltages: g(q0) at stall on every joint (the pose held).
  const core::VecX& Initial(const RigSetup& setup);
  /// Cycle: motor voltages for g(q) on the joints not under test (zero torque on the others);
  /// g() then holds g(q) on every joint. Throws naming the time `t` [s] on failure.
  const core::VecX& Compute(const core::VecX& q, double t);
  [[nodiscard]] const core::VecX& g() const { return g_; }
  /// Per model joint: under test (ArmJoints() with control_arm).
  [[nodiscard]] const std::vector<bool>& controlled() const { return controlled_; }

 private:
  const core::Model& model_;
  const sim::Actuators& act_;
  core::GravityCompensation gravity_;
  std::vector<bool> controlled_;
  core::VecX g_, g_held_, u_;
};

class Rig {
 public:
  virtual ~Rig() = default;
  /// One cycle: plant step, then the estimate and the voltages for the next step. Throws
  /// std::runtime_error naming the experiment, the time and what failed.
  virtual void Step() = 0;
  [[nodiscard]] virtual const sim::Simulation& sim() const = 0;
  /// tau_e for the latest step, model joint order [N m].
  [[nodiscard]] virtual const core::VecX& external_torques() const = 0;
  /// Every joint's torque for the latest step, model joint order [N m].
  [[nodiscard]] virtual const core::VecX& joint_torques() const = 0;
  /// Impedance on ArmJoints(): K_d [N m/rad] and q_d [rad] per joint. Throws when refused.
  virtual void SetImpedance(const std::vector<double>& kd, const std::vector<double>& qd) = 0;
  /// tau_d = K_d (q - q_d) of the latest step (eq. 11 in wbe's sign, docs/experiments.md),
  /// per ArmJoints() [N m].
  [[nodiscard]] virtual const core::VecX& tau_desired() const = 0;
  /// True when the estimate and the controller run in `wbe serve` over DDS.
  [[nodiscard]] virtual bool over_dds() const = 0;
};

/// The in-process rig: the plant, core::EstimationCycle and (with control_arm) a
/// core::ControlCycle over ArmJoints(), as `wbe serve` runs them.
std::unique_ptr<Rig> MakeLocalRig(const Context& c, const RigSetup& setup);

/// The rig over DDS, against `wbe serve` on c.config's domain (it must run with the same
/// configuration's topics and limbs). Waits up to `timeout` [s] for the service, and sets the
/// limb holding ArmJoints() to mode off (the controller is set by SetImpedance). Throws
/// std::runtime_error naming the domain and topics when no service answers.
std::unique_ptr<Rig> MakeDdsRig(const Context& c, const RigSetup& setup, double timeout);

}  // namespace wbe::service::experiment
