/// `wbe experiment --dds`: the experiments' rig over DDS (experiment_rig.hpp). The plant runs
/// here and talks to a running `wbe serve` exactly as `wbe sim --dds --lockstep` does
/// (service/plant_link.hpp); the controller under test is the service's, set with
/// set_mode on its command topic; tau_e and the joint torques come back on its topics.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "service/dds/dds.hpp"
#include "service/dds/messages.hpp"
#include "service/plant_link.hpp"
#include "service/dds/serve.hpp"
#include "service/dds/types.hpp"
#include "service/experiment_rig.hpp"
#include "service/signals.hpp"
#include "wbe/sim/simulation.hpp"

namespace wbe::service::experiment {

namespace {

using SteadyClock = std::chrono::steady_clock;

/// How often an unanswered command is resent (docs/dds.md, "Resending").
constexpr double kResendPeriod = 0.5;  // [s]

bool SameStamp(const dds::msg::Time& a, dds::StampParts b) {
  return a.sec == b.sec && a.nanosec == b.nanosec;
}

/// The limb of `config` that holds every one of ArmJoints(); throws naming the file otherwise.
std::size_t ArmLimb(const Config& config) {
  for (std::size_t l = 0; l < config.limbs.size(); ++l) {
    const auto& joints = config.limbs[l].joints;
    bool all = true;
    for (const std::string& j : ArmJoints()) {
      all = all && std::find(joints.begin(), joints.end(), j) != joints.end();
    }
    if (all) {
      return l;
    }
  }
  throw std::runtime_error(config.source + ": wbe experiment --dds needs one limb in `limbs` "
                           "with r_shoulder_pitch, r_shoulder_roll, r_shoulder_yaw and r_elbow");
}

class DdsRig final : public Rig {
 public:
  DdsRig(const Context& c, const RigSetup& setup, double timeout)
      : config_(c.config),
        model_(*c.model),
        timeout_(timeout),
        name_(setup.name),
        sim_(std::make_unique<sim::Simulation>(model_, RigScenario(model_, setup), &c.actuators)),
        hold_ff_(model_, setup, *sim_->actuators()),
        link_(c.config, model_,
              c.config.estimator.imu_frame.empty() ? model_.base_link()
                                                   : c.config.estimator.imu_frame,
              true),
        limb_(ArmLimb(c.config)),
        tau_reader_(link_.participant(),
                    link_.topics().ExternalTorques(c.config.limbs[limb_].name), ReaderQos()),
        torque_reader_(link_.participant(), link_.topics().joint_torques, ReaderQos()),
        command_writer_(link_.participant(), link_.topics().command, dds::CommandQos()),
        reply_reader_(link_.participant(), link_.topics().command_reply, dds::CommandQos()),
        tau_e_(core::VecX::Zero(model_.nq())),
        torques_(core::VecX::Zero(model_.nq())),
        tau_d_(core::VecX::Zero(static_cast<Eigen::Index>(ArmJoints().size()))),
        u_(core::VecX::Zero(sim_->actuators()->nmotors())),
        u_setpoint_(core::VecX::Zero(sim_->actuators()->nmotors())),
        v_masked_(core::VecX::Zero(model_.nq())) {
    if (!c.config.estimator.imu_frame.empty() &&
        c.config.estimator.imu_frame != model_.base_link()) {
      throw std::runtime_error(c.config.estimator.imu_frame_where.Describe() +
                               ": wbe experiment --dds publishes the base's IMU; set "
                               "estimator.imu_frame to the base link (or leave it empty)");
    }
    for (const std::string& j : c.config.limbs[limb_].joints) {
      limb_joints_.push_back(model_.JointIndexOf(j));
    }
    for (const std::string& j : ArmJoints()) {
      arm_joints_.push_back(model_.JointIndexOf(j));
    }
    for (const auto& [joint, value] : setup.pose) {
      pose_.emplace_back(model_.JointIndexOf(joint), value);
    }
    const bool ours = dds::PollUntil(
        [&] {
          return tau_reader_.matched() > 0 && torque_reader_.matched() > 0 &&
                 command_writer_.matched() > 0 && reply_reader_.matched() > 0;
        },
        timeout_);
    if (!ours) {
      throw std::runtime_error("wbe experiment --dds: no wbe serve on domain " +
                               std::to_string(c.config.dds.domain_id) + " within " +
                               std::to_string(timeout_) + " s (topics " +
                               tau_reader_.topic_name() + ", " + command_writer_.topic_name() +
                               "); start it with `wbe serve` and the same configuration");
    }
    try {
      link_.WaitForService(timeout_);
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(std::string("wbe experiment --dds: ") + e.what());
    }
    // The arm starts uncontrolled (zero setpoints) until SetImpedance. The reply also shows
    // that the service has matched this rig's readers: reply_reader_ was created last, and a
    // participant's readers are announced in order on one reliable built-in topic, so the
    // service knew the tau_e, joint torque and setpoint readers before it could reply.
    SetMode("off", {});
    (void)sim_->SetMotorVoltages(hold_ff_.Initial(setup));
  }

  ~DdsRig() override {
    // Leave the service as found: the arm's mode off (best effort: never throws).
    try {
      if (impedance_) {
        SetMode("off", {}, std::min(timeout_, 1.0));
      }
    } catch (...) {
    }
  }

  const sim::Simulation& sim() const override { return *sim_; }
  const core::VecX& external_torques() const override { return tau_e_; }
  const core::VecX& joint_torques() const override { return torques_; }
  const core::VecX& tau_desired() const override { return tau_d_; }
  bool over_dds() const override { return true; }

  void SetImpedance(const std::vector<double>& kd, const std::vector<double>& qd) override {
    if (kd.size() != ArmJoints().size() || qd.size() != ArmJoints().size()) {
      throw std::logic_error("experiment rig: SetImpedance needs one K_d and q_d per arm joint");
    }
    // The whole limb: the joints outside ArmJoints() (the wrist) get the largest K_d, so the
    // service's loop rate is set by the arm's (LimbImpedanceParams), and their pose; the rig
    // holds them with its PD and does not apply their setpoints, as in-process.
    const double kd_max = *std::max_element(kd.begin(), kd.end());
    const std::size_t n = limb_joints_.size();
    std::vector<double> gains(2 * n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      gains[i] = kd_max;
      gains[n + i] = PoseOf(limb_joints_[i]);
      for (std::size_t a = 0; a < arm_joints_.size(); ++a) {
        if (arm_joints_[a] == limb_joints_[i]) {
          gains[i] = kd[a];
          gains[n + i] = qd[a];
        }
      }
    }
    SetMode("impedance", gains);
    kd_ = kd;
    qd_ = qd;
    impedance_ = true;
  }

  void Step() override {
    ThrowIfStopRequested();  // SIGINT/SIGTERM (the waits below throw it too)
    const core::Status status = sim_->Step();
    if (status != core::Status::kOk) {
      Fail("plant step failed: " + std::string(core::ToString(status)));
    }
    const sim::SimSample& s = sim_->sample();
    link_.Publish(s, true);
    const dds::StampParts stamp = dds::ToStamp(s.t);
    if (!link_.WaitAnswer(stamp, timeout_)) {
      Fail("no setpoints on " + link_.topics().setpoints_done + " within " +
           std::to_string(timeout_) + " s");
    }
    link_.DrainSetpoints();
    if (!TakeEstimates(stamp)) {
      Fail("no tau_e on " + tau_reader_.topic_name() + " and joint torques on " +
           torque_reader_.topic_name() + " for this step within " + std::to_string(timeout_) +
           " s (was the estimate rejected? see wbe serve's log)");
    }
    // The service's law, eq. (11) in wbe's sign (docs/experiments.md): tau_d = K_d (q - q_d).
    for (std::size_t a = 0; a < arm_joints_.size() && impedance_; ++a) {
      tau_d_[static_cast<Eigen::Index>(a)] = kd_[a] * (s.q[arm_joints_[a]] - qd_[a]);
    }
    // The rig's own holding of the joints not under test, plus the service's setpoints for
    // the joints under test (joint-space voltages T^T u, mapped back to the motors).
    u_ = hold_ff_.Compute(s.q, s.t);
    v_masked_.setZero();
    const core::VecX& v = link_.joint_voltages();
    for (int j = 0; j < model_.nq(); ++j) {
      if (hold_ff_.controlled()[j]) {
        v_masked_[j] = v[j];
      }
    }
    sim_->actuators()->JointToMotor(v_masked_, u_setpoint_);
    u_ += u_setpoint_;
    if (sim_->SetMotorVoltages(u_) != core::Status::kOk) {
      Fail("cannot apply the motor voltages");
    }
  }

 private:
  static dds::QosSpec ReaderQos() {
    dds::QosSpec q;  // reliable
    q.depth = 64;
    return q;
  }

  double PoseOf(core::JointIndex j) const {
    for (const auto& [joint, value] : pose_) {
      if (joint == j) {
        return value;
      }
    }
    return 0.0;
  }

  [[noreturn]] void Fail(const std::string& what) const {
    throw std::runtime_error("experiment '" + name_ + "' over DDS (domain " +
                             std::to_string(config_.dds.domain_id) + "), step " +
                             std::to_string(sim_->sample().step) + " (t = " +
                             std::to_string(sim_->sample().t) + " s): " + what);
  }

  /// The service's tau_e (the arm's limb) and joint torques for `stamp`, into tau_e_ and
  /// torques_. Other stamps (earlier answers) are skipped.
  bool TakeEstimates(dds::StampParts stamp) {
    bool have_tau = false, have_torques = false;
    dds_sample_info_t info{};
    return dds::PollUntil(
        [&] {
          while (!have_tau && tau_reader_.Take(&tau_sample_, &info) == 1) {
            if (SameStamp(tau_sample_->header.stamp, stamp) &&
                tau_sample_->effort._length == limb_joints_.size()) {
              for (std::size_t i = 0; i < limb_joints_.size(); ++i) {
                tau_e_[limb_joints_[i]] = tau_sample_->effort._buffer[i];
              }
              have_tau = true;
            }
          }
          while (!have_torques && torque_reader_.Take(&torque_sample_, &info) == 1) {
            if (SameStamp(torque_sample_->header.stamp, stamp) &&
                torque_sample_->effort._length == static_cast<std::uint32_t>(model_.nq())) {
              for (int j = 0; j < model_.nq(); ++j) {
                torques_[j] = torque_sample_->effort._buffer[j];
              }
              have_torques = true;
            }
          }
          return have_tau && have_torques;
        },
        timeout_);
  }

  /// set_mode on the arm's limb; resent every kResendPeriod until answered. Throws with the
  /// service's reason when refused, or when no reply comes within the timeout.
  void SetMode(const std::string& mode, std::vector<double> gains) {
    SetMode(mode, std::move(gains), timeout_);
  }
  void SetMode(const std::string& mode, std::vector<double> gains, double timeout) {
    std::string command = "set_mode", limb = config_.limbs[limb_].name, m = mode;
    dds::msg::Command c{};
    c.request_id = ++request_id_;
    c.command = command.data();
    c.limb = limb.data();
    c.mode = m.data();
    c.gains = {static_cast<std::uint32_t>(gains.size()), static_cast<std::uint32_t>(gains.size()),
               gains.data(), false};
    const auto end = SteadyClock::now() + std::chrono::duration<double>(timeout);
    auto next_send = SteadyClock::now();
    dds_sample_info_t info{};
    for (;;) {
      const auto now = SteadyClock::now();
      if (now > end) {
        throw std::runtime_error("wbe experiment --dds: no reply from wbe serve to set_mode " +
                                 limb + " " + mode + " within " + std::to_string(timeout) +
                                 " s (topic " + command_writer_.topic_name() + ")");
      }
      if (now >= next_send) {
        (void)command_writer_.Write(c);
        next_send = now + std::chrono::duration_cast<SteadyClock::duration>(
                              std::chrono::duration<double>(kResendPeriod));
      }
      while (reply_reader_.Take(&reply_, &info) == 1) {
        if (reply_->request_id != c.request_id) {
          continue;  // another client's, or an earlier request's resent reply
        }
        if (!reply_->success) {
          throw std::runtime_error("wbe serve refused set_mode " + limb + " " + mode + ": " +
                                   std::string(reply_->reason != nullptr ? reply_->reason : ""));
        }
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }

  const Config& config_;  ///< the Context's, which outlives the rig
  const core::Model& model_;
  double timeout_;
  std::string name_;
  std::unique_ptr<sim::Simulation> sim_;
  HoldFeedForward hold_ff_;
  dds::PlantLink link_;
  std::size_t limb_;
  dds::Reader<dds::msg::JointState> tau_reader_, torque_reader_;
  dds::Writer<dds::msg::Command> command_writer_;
  dds::Reader<dds::msg::CommandReply> reply_reader_;
  dds::Sample<dds::msg::JointState> tau_sample_, torque_sample_;
  dds::Sample<dds::msg::CommandReply> reply_;
  std::vector<core::JointIndex> limb_joints_, arm_joints_;
  std::vector<std::pair<core::JointIndex, double>> pose_;
  std::vector<double> kd_, qd_;
  bool impedance_ = false;
  std::uint64_t request_id_ = 0;
  core::VecX tau_e_, torques_, tau_d_, u_, u_setpoint_, v_masked_;
};

}  // namespace

std::unique_ptr<Rig> MakeDdsRig(const Context& c, const RigSetup& setup, double timeout) {
  return std::make_unique<DdsRig>(c, setup, timeout);
}

}  // namespace wbe::service::experiment
