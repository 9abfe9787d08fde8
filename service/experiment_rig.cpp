/// The in-process rig of `wbe experiment` (experiment_rig.hpp): the plant, the estimation cycle
/// and the controller step of core, stepped together at 1 kHz.

#include <algorithm>
#include <memory>
#include <stdexcept>
#include <string>

#include "service/experiment_common.hpp"
#include "service/experiment_rig.hpp"
#include "service/plant_estimation.hpp"
#include "service/signals.hpp"
#include "wbe/core/control_cycle.hpp"
#include "wbe/core/cycle.hpp"
#include "wbe/sim/simulation.hpp"

namespace wbe::service::experiment {

namespace {

/// The plant, the estimation cycle and the controller step in this process, stepped together
/// at 1 kHz.
class LocalRig final : public Rig {
 public:
  LocalRig(const Context& c, const RigSetup& setup)
      : model_(*c.model),
        cycle_(*c.model, c.estimator),
        sim_(std::make_unique<sim::Simulation>(model_, RigScenario(model_, setup), &c.actuators)),
        hold_ff_(model_, setup, *sim_->actuators()),
        control_(model_,
                 setup.control_arm ? std::vector<core::LimbSpec>{{"right_arm", ArmJoints()}}
                                   : std::vector<core::LimbSpec>{},
                 [&c](std::size_t /*limb*/, double kd_ref) {
                   return ArmControlParams(c, kd_ref, c.config.controller.gains.lowpass_hz);
                 },
                 c.config.controller.gains) {
    const sim::Actuators& act = *sim_->actuators();
    u_ = core::VecX::Zero(act.nmotors());
    if (setup.control_arm) {
      if (const core::LimbController* arm = control_.controller(0)) {
        for (const std::string& m : arm->params().motors) {
          const int k = act.FindMotor(m);
          if (k < 0) {
            throw std::runtime_error("experiment: the plant has no motor '" + m + "'");
          }
          arm_motor_.push_back(k);
        }
      } else {
        throw std::runtime_error("experiment: the right arm has no controller: " +
                                 control_.unavailable(0));
      }
    }
    (void)sim_->SetMotorVoltages(hold_ff_.Initial(setup));
  }

  const sim::Simulation& sim() const override { return *sim_; }
  const core::VecX& external_torques() const override {
    return cycle_.output().external_joint_torques;
  }
  const core::VecX& joint_torques() const override { return cycle_.output().joint_torques; }
  const core::VecX& tau_desired() const override {
    return control_.controller(0)->tau_desired();
  }
  bool over_dds() const override { return false; }

  void SetImpedance(const std::vector<double>& kd, const std::vector<double>& qd) override {
    if (control_.size() == 0) {
      throw std::logic_error("experiment rig: SetImpedance without control_arm");
    }
    const core::CommandReply reply = control_.SetImpedance(0, kd, qd);
    if (!reply.accepted) {
      throw std::runtime_error("experiment: impedance command rejected: " + reply.message);
    }
  }

  void Step() override {
    ThrowIfStopRequested();  // SIGINT/SIGTERM: unwinds to experiment_command.cpp
    core::Status status = sim_->Step();
    if (status != core::Status::kOk) {
      Fail("plant step", status);
    }
    const sim::SimSample& s = sim_->sample();
    status = EstimateFromPlant(s, {}, &cycle_);
    if (status != core::Status::kOk) {
      Fail("estimator", status);
    }
    u_ = hold_ff_.Compute(s.q, s.t);
    if (control_.size() > 0) {
      // Load-holding feed-forward: the plant's gears are back-drivable (friction only), the
      // iCub's are not; the stall torque of g(q) - tau_ext makes the motors hold the arm's
      // static load as the iCub's gearbox does, so eq. (10) only moves the arm (see
      // docs/experiments.md, "How the arm is held"). The same controller step as wbe serve's.
      const core::EstimatorOutput& out = cycle_.output();
      const core::ControlCycle::Fault fault =
          control_.Compute(s.q, out.external_joint_torques, -out.base.proper_acceleration,
                           false);
      if (fault.status != core::Status::kOk) {
        Fail("arm controller", fault.status);
      }
      const core::VecX& u_arm = control_.motor_voltages(0);
      for (std::size_t i = 0; i < arm_motor_.size(); ++i) {
        u_[arm_motor_[i]] = u_arm[static_cast<int>(i)];
      }
    }
    status = sim_->SetMotorVoltages(u_);
    if (status != core::Status::kOk) {
      Fail("motor voltages", status);
    }
  }

 private:
  [[noreturn]] void Fail(const char* what, core::Status status) const {
    throw std::runtime_error("experiment '" + sim_->scenario().name + "': " + what +
                             " failed at t = " + std::to_string(sim_->sample().t) +
                             " s: " + std::string(core::ToString(status)));
  }

  const core::Model& model_;
  core::EstimationCycle cycle_;
  std::unique_ptr<sim::Simulation> sim_;
  HoldFeedForward hold_ff_;
  core::ControlCycle control_;
  std::vector<int> arm_motor_;
  core::VecX u_;
};

}  // namespace

const std::vector<std::string>& ArmJoints() {
  static const std::vector<std::string> joints = {"r_shoulder_pitch", "r_shoulder_roll",
                                                  "r_shoulder_yaw", "r_elbow"};
  return joints;
}

sim::Scenario RigScenario(const core::Model& model, const RigSetup& setup) {
  sim::Scenario s;
  s.name = setup.name;
  s.source = "<wbe experiment " + setup.name + ">";
  s.duration = setup.duration;
  s.time_step = kDt;
  s.base = sim::Scenario::BaseMode::kFixed;
  for (const auto& [joint, value] : setup.pose) {
    s.initial_pose.push_back({sim::Named{joint, s.source}, value});
  }
  s.pd.enabled = true;
  s.pd.kp = kHoldKp;
  s.pd.kd = kHoldKd;
  s.pd.gravity_feedforward = false;  // the rig adds g(q) at the current q itself
  const std::vector<std::string>& arm = ArmJoints();
  for (const core::Joint& j : model.joints()) {
    if (!setup.control_arm || std::find(arm.begin(), arm.end(), j.name) == arm.end()) {
      s.pd.joints.push_back({j.name, s.source});
    }
  }
  s.voltages = setup.programs;
  s.pushes = setup.pushes;
  s.sensors.seed = setup.seed;
  s.sensors.ft = sim::NoiseSpec::Ideal(6);
  s.sensors.ft.stddev << setup.ft_force_stddev, setup.ft_force_stddev, setup.ft_force_stddev,
      setup.ft_moment_stddev, setup.ft_moment_stddev, setup.ft_moment_stddev;
  return s;
}

HoldFeedForward::HoldFeedForward(const core::Model& model, const RigSetup& setup,
                                 const sim::Actuators& act)
    : model_(model),
      act_(act),
      gravity_(model, core::Vec3(0.0, 0.0, -9.81)),
      controlled_(model.nq(), false),
      g_(core::VecX::Zero(model.nq())),
      g_held_(core::VecX::Zero(model.nq())),
      u_(core::VecX::Zero(act.nmotors())) {
  if (setup.control_arm) {
    for (const std::string& j : ArmJoints()) {
      controlled_[model.JointIndexOf(j)] = true;
    }
  }
}

const core::VecX& HoldFeedForward::Initial(const RigSetup& setup) {
  core::VecX q0 = core::VecX::Zero(model_.nq());
  for (const auto& [joint, value] : setup.pose) {
    q0[model_.JointIndexOf(joint)] = value;
  }
  if (gravity_.Compute(q0, g_) != core::Status::kOk) {
    throw std::runtime_error("experiment '" + setup.name +
                             "': cannot compute gravity torques at the initial pose");
  }
  act_.JointTorqueToVoltage(g_, u_);
  return u_;
}

const core::VecX& HoldFeedForward::Compute(const core::VecX& q, double t) {
  if (gravity_.Compute(q, g_) != core::Status::kOk) {
    throw std::runtime_error("experiment: gravity compensation failed at t = " +
                             std::to_string(t) + " s");
  }
  for (int j = 0; j < model_.nq(); ++j) {
    g_held_[j] = controlled_[j] ? 0.0 : g_[j];
  }
  act_.JointTorqueToVoltage(g_held_, u_);
  return u_;
}

std::unique_ptr<Rig> MakeLocalRig(const Context& c, const RigSetup& setup) {
  return std::make_unique<LocalRig>(c, setup);
}


std::unique_ptr<Rig> MakeRig(const Context& c, const RigSetup& setup) {
  return c.dds ? MakeDdsRig(c, setup, c.dds_timeout) : MakeLocalRig(c, setup);
}

}  // namespace wbe::service::experiment
