/// The paper's experiments on the simulated iCub (see experiment.hpp, docs/experiments.md).

#include "service/experiment.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "service/config.hpp"
#include "service/experiment_analysis.hpp"
#include "service/experiment_rig.hpp"
#include "wbe/core/control.hpp"
#include "wbe/core/estimator.hpp"
#include "wbe/sim/simulation.hpp"

#ifndef WBE_SOURCE_DIR
#define WBE_SOURCE_DIR "."
#endif

namespace wbe::service {

namespace {

using nlohmann::ordered_json;
namespace fs = std::filesystem;

using experiment::Context;
using experiment::kDt;
using experiment::kHoldKd;
using experiment::kHoldKp;
using experiment::Rig;
using experiment::RigSetup;
constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
const std::vector<std::string>& kArmJoints = experiment::ArmJoints();
/// The paper's stiffness pose q_d = [-30, 37, 6, 73] deg.
const std::vector<double> kStiffnessPoseDeg = {-30.0, 37.0, 6.0, 73.0};
/// The regulator's pole, the paper's choice (Sec. IV-B) [Hz].
constexpr double kLowpassHz = 2.0;
/// Each push's data point: the mean over the last this many seconds of its plateau.
constexpr double kPlateauAverage = 1.0;  // [s]

fs::path FindFile(const std::string& relative) {
  if (fs::exists(relative)) {
    return relative;
  }
  return fs::path(WBE_SOURCE_DIR) / relative;
}

Context LoadContext(const ExperimentOptions& options) {
  Context c;
  c.config = options.config.empty() ? LoadDefaultConfig() : LoadConfig(options.config);
  if (options.domain >= 0) {
    c.config.dds.domain_id = options.domain;
  }
  c.dds = options.dds;
  c.dds_timeout = options.dds_timeout;
  c.model = std::make_unique<core::Model>(
      core::Model::FromUrdfFile(ResolveModelPath(c.config), MakeModelOptions(c.config)));
  ValidateAgainstModel(c.config, *c.model);
  c.estimator = MakeEstimatorOptions(c.config, *c.model);
  const fs::path file =
      options.actuators.empty() ? FindFile("config/actuators.yaml") : fs::path(options.actuators);
  c.actuators = sim::LoadActuatorConfig(file, *c.model);
  return c;
}

/// The right arm's regulator for a commanded stiffness k_d (impedance) or a reference
/// stiffness (torque mode): LimbImpedanceParams over kArmJoints.
core::LimbControlParams ArmControlParams(const Context& c, double kd_ref, double lowpass_hz) {
  return LimbImpedanceParams("right_arm", kArmJoints,
                             LimbMotorParams(c.actuators.motors, kArmJoints), kd_ref, lowpass_hz,
                             kDt);
}

std::unique_ptr<Rig> MakeRig(const Context& c, const RigSetup& setup,
                             const core::LimbControlParams* arm);

/// The plant, the estimator and the controller in this process, stepped together at 1 kHz.
class LocalRig final : public Rig {
 public:
  LocalRig(const Context& c, const RigSetup& setup, const core::LimbControlParams* arm)
      : model_(*c.model),
        estimator_(*c.model, c.estimator),
        sim_(std::make_unique<sim::Simulation>(model_, experiment::RigScenario(model_, setup),
                                               &c.actuators)),
        hold_ff_(model_, setup, *sim_->actuators()) {
    const sim::Actuators& act = *sim_->actuators();
    u_ = core::VecX::Zero(act.nmotors());
    hold_ = core::VecX::Zero(model_.nq());
    in_ = estimator_.MakeInput();
    out_ = estimator_.MakeOutput();
    if (setup.control_arm) {
      if (arm == nullptr) {
        throw std::logic_error("experiment rig: control_arm without parameters");
      }
      arm_ = std::make_unique<core::LimbController>(model_, *arm);
      for (const std::string& m : arm->motors) {
        const int k = act.FindMotor(m);
        if (k < 0) {
          throw std::runtime_error("experiment: the plant has no motor '" + m + "'");
        }
        arm_motor_.push_back(k);
      }
      u_arm_ = core::VecX::Zero(arm_->size());
    }
    (void)sim_->SetMotorVoltages(hold_ff_.Initial(setup));
  }

  const sim::Simulation& sim() const override { return *sim_; }
  const core::VecX& external_torques() const override { return out_.external_joint_torques; }
  const core::VecX& joint_torques() const override { return out_.joint_torques; }
  const core::VecX& tau_desired() const override { return arm_->tau_desired(); }
  bool over_dds() const override { return false; }

  void SetImpedance(const std::vector<double>& kd, const std::vector<double>& qd) override {
    if (!arm_) {
      throw std::logic_error("experiment rig: SetImpedance without control_arm");
    }
    const core::CommandReply reply = arm_->SetImpedance(kd, qd);
    if (!reply.accepted) {
      throw std::runtime_error("experiment: impedance command rejected: " + reply.message);
    }
  }

  void Step() override {
    core::Status status = sim_->Step();
    if (status != core::Status::kOk) {
      Fail("plant step", status);
    }
    const sim::SimSample& s = sim_->sample();
    in_.t = s.t;
    in_.q = s.q;
    in_.dq = s.dq;
    in_.ddq = s.ddq;
    in_.imu = core::BaseMotion{s.base_proper_acceleration, s.base_angular_velocity,
                               s.base_angular_acceleration};
    for (std::size_t i = 0; i < s.ft.size(); ++i) {
      in_.ft[i] = s.ft[i];
    }
    status = estimator_.Estimate(in_, &out_);
    if (status != core::Status::kOk) {
      Fail("estimator", status);
    }
    u_ = hold_ff_.Compute(s.q, s.t);
    if (arm_) {
      // Load-holding feed-forward: the plant's gears are back-drivable (friction only), the
      // iCub's are not; the stall torque of g(q) - tau_ext makes the motors hold the arm's
      // static load as the iCub's gearbox does, so eq. (10) only moves the arm (see
      // docs/experiments.md, "How the arm is held"). `wbe serve` does the same.
      hold_ = hold_ff_.g() - out_.external_joint_torques;
      status = arm_->Update(s.q, out_.external_joint_torques, hold_, u_arm_);
      if (status != core::Status::kOk) {
        Fail("arm controller", status);
      }
      for (std::size_t i = 0; i < arm_motor_.size(); ++i) {
        u_[arm_motor_[i]] = u_arm_[static_cast<int>(i)];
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
  core::Estimator estimator_;
  std::unique_ptr<sim::Simulation> sim_;
  experiment::HoldFeedForward hold_ff_;
  std::unique_ptr<core::LimbController> arm_;
  std::vector<int> arm_motor_;
  core::VecX u_, hold_, u_arm_;
  core::EstimatorInput in_;
  core::EstimatorOutput out_;
};

}  // namespace

namespace experiment {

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

std::unique_ptr<Rig> MakeLocalRig(const Context& c, const RigSetup& setup,
                                  const core::LimbControlParams* arm) {
  return std::make_unique<LocalRig>(c, setup, arm);
}

}  // namespace experiment

namespace {

/// The rig the options ask for: in-process, or over DDS against `wbe serve`.
std::unique_ptr<Rig> MakeRig(const Context& c, const RigSetup& setup,
                             const core::LimbControlParams* arm) {
  return c.dds ? experiment::MakeDdsRig(c, setup, c.dds_timeout)
               : experiment::MakeLocalRig(c, setup, arm);
}

// --- output helpers --------------------------------------------------------------------------

std::ofstream OpenCsv(const fs::path& file) {
  std::ofstream f(file);
  if (!f) {
    throw std::runtime_error(file.string() + ": cannot open for writing");
  }
  f << std::setprecision(10);
  return f;
}

void WriteSummary(const fs::path& out, const ordered_json& summary) {
  std::ofstream f(out / "summary.json");
  f << summary.dump(2) << '\n';
  if (!f) {
    throw std::runtime_error((out / "summary.json").string() + ": write failed");
  }
}

double Db(double x) { return 20.0 * std::log10(std::max(x, 1e-300)); }
double PhaseDeg(std::complex<double> z) { return std::arg(z) / kDeg; }

// --- identification (Fig. 6) -----------------------------------------------------------------

/// The arm pose of the identification (the plant's elbow calibration pose, docs/sim.md).
std::vector<std::pair<std::string, double>> IdentificationPose() {
  return {{"r_shoulder_pitch", -0.5}, {"r_shoulder_roll", 0.4}, {"r_shoulder_yaw", 0.2},
          {"r_elbow", 0.9},           {"l_shoulder_pitch", -0.5}, {"l_shoulder_roll", 0.4},
          {"l_elbow", 0.9}};
}

struct Trial {
  std::uint64_t seed = 1;
  std::vector<double> t, u, tau, tau_truth;
  TransferEstimate P;
};

/// The elbow chirp: u -> tau with tau by eq. (12) from the arm's F/T sensor (F_i = 0).
Trial RunChirp(const Context& c, std::uint64_t seed, double chirp_s, int segment) {
  const core::Model& model = *c.model;
  RigSetup setup;
  setup.name = "identify_elbow";
  setup.seed = seed;
  setup.duration = 0.5 + chirp_s;
  setup.pose = IdentificationPose();
  sim::ProgramEntry chirp;
  chirp.motor = {"r_elbow", setup.name};
  chirp.program.type = sim::Program::Type::kChirp;
  chirp.program.amplitude = 1.0;  // [V]
  chirp.program.frequency = 1.0;
  chirp.program.frequency_end = 13.0;
  chirp.program.start = 0.5;
  chirp.program.duration = chirp_s;
  setup.programs.push_back(chirp);
  const std::unique_ptr<Rig> rig_owner = MakeRig(c, setup, nullptr);
  Rig& rig = *rig_owner;

  const core::JointIndex elbow = model.JointIndexOf("r_elbow");
  const int motor = rig.sim().actuators()->FindMotor("r_elbow");
  const auto sensor = model.FindSensor("r_arm_ft");
  const auto hand = model.FindFrame("r_hand");
  if (!sensor || !hand || motor < 0) {
    throw std::runtime_error("identify_elbow: the model needs sensor r_arm_ft, frame r_hand and "
                             "motor r_elbow");
  }
  const core::FtSensor& ft = model.sensors()[*sensor];
  if (ft.frame_kind != core::FtFrameKind::kChild ||
      ft.direction != core::FtDirection::kChildToParent || !ft.child_is_tree_child) {
    throw std::runtime_error("identify_elbow: r_arm_ft must read child-to-parent in the child "
                             "frame with the child distal (as iCubGenova04)");
  }
  core::Data data(model);
  core::Mat6X J(6, model.nq());
  Trial trial;
  trial.seed = seed;
  while (!rig.sim().done()) {
    rig.Step();
    const sim::SimSample& s = rig.sim().sample();
    if (s.t < 0.5) {
      continue;
    }
    trial.t.push_back(s.t);
    trial.u.push_back(s.voltage[motor]);
    trial.tau_truth.push_back(rig.sim().truth().tau[elbow]);
    if (rig.over_dds()) {
      // Over DDS: the service's torque at r_elbow (its joint_torques topic), the torque the
      // joint transmits by the model and the sensors (docs/experiments.md, "Over DDS").
      trial.tau.push_back(rig.joint_torques()[elbow]);
      continue;
    }
    // Eq. (12): tau = J_e^T T_e^b H_s^e F_s with F_s the wrench the upper arm exerts on the
    // distal part (minus the child-to-parent reading), moved to the hand, in base axes.
    (void)core::ForwardKinematics(model, &data, s.q);
    const core::Transform X_base_s = core::FramePose(model, data, ft.frame);
    const core::Transform X_base_h = core::FramePose(model, data, *hand);
    const core::Vec6 W_base = X_base_s.ForceToParent(-s.ft[*sensor]);  // about the base origin
    core::Vec6 W_hand;
    W_hand.head<3>() = W_base.head<3>();
    W_hand.tail<3>() = W_base.tail<3>() - X_base_h.p.cross(W_base.head<3>());
    (void)core::FrameJacobian(model, data, *hand, core::JacobianFrame::kBaseAligned, J);
    trial.tau.push_back(J.col(elbow).dot(W_hand));
  }
  trial.P = EstimateTransfer(trial.u, trial.tau, kDt, segment);
  return trial;
}

/// The resonance: the |P| peak between 2 and 12 Hz.
int PeakBin(const TransferEstimate& P, double lo = 2.0, double hi = 12.0) {
  int best = -1;
  for (std::size_t k = 0; k < P.H.size(); ++k) {
    const double f = P.frequency_hz[k];
    if (f >= lo && f <= hi && (best < 0 || std::abs(P.H[k]) > std::abs(P.H[best]))) {
      best = static_cast<int>(k);
    }
  }
  return best;
}

int BinAt(const TransferEstimate& P, double f) {
  int best = 0;
  for (std::size_t k = 0; k < P.H.size(); ++k) {
    if (std::abs(P.frequency_hz[k] - f) < std::abs(P.frequency_hz[best] - f)) {
      best = static_cast<int>(k);
    }
  }
  return best;
}

void WriteBode(const fs::path& file, const std::vector<Trial>& trials) {
  std::ofstream f = OpenCsv(file);
  f << "frequency_hz";
  for (const Trial& t : trials) {
    f << ",seed" << t.seed << "_gain_db,seed" << t.seed << "_phase_deg,seed" << t.seed
      << "_coherence";
  }
  f << '\n';
  const TransferEstimate& P0 = trials.front().P;
  for (std::size_t k = 1; k < P0.H.size() && P0.frequency_hz[k] <= 15.0; ++k) {
    f << P0.frequency_hz[k];
    for (const Trial& t : trials) {
      f << ',' << Db(std::abs(t.P.H[k])) << ',' << PhaseDeg(t.P.H[k]) << ',' << t.P.coherence[k];
    }
    f << '\n';
  }
}

ordered_json IdentifyElbow(const Context& c, const ExperimentOptions& o) {
  const int seeds = o.quick ? 1 : std::max(1, o.seeds);
  const double chirp_s = o.quick ? 6.0 : 12.0;
  const int segment = o.quick ? 2048 : 4096;
  std::vector<Trial> trials;
  for (int k = 1; k <= seeds; ++k) {
    trials.push_back(RunChirp(c, static_cast<std::uint64_t>(k), chirp_s, segment));
  }
  {
    std::ofstream f = OpenCsv(o.out / "identify_elbow_timeseries.csv");
    f << "t_s,voltage_v,tau_eq12_nm,tau_joint_truth_nm\n";
    const Trial& t = trials.front();
    for (std::size_t i = 0; i < t.t.size(); ++i) {
      f << t.t[i] << ',' << t.u[i] << ',' << t.tau[i] << ',' << t.tau_truth[i] << '\n';
    }
  }
  WriteBode(o.out / "identify_elbow_bode.csv", trials);
  ordered_json summary;
  summary["experiment"] = "identify_elbow";
  summary["input"] = "r_elbow motor voltage, chirp 1 -> 13 Hz, 1 V";
  summary["output"] = c.dds ? "r_elbow joint torque from wbe serve (its joint_torques topic)"
                            : "r_elbow torque by eq. (12) from r_arm_ft (F_i = 0)";
  summary["chirp_s"] = chirp_s;
  summary["segment_samples"] = segment;
  summary["frequency_resolution_hz"] = 1.0 / (segment * kDt);
  ordered_json per_trial = ordered_json::array();
  double sum = 0.0;
  double lo = 1e9, hi = -1e9;
  for (const Trial& t : trials) {
    const int peak = PeakBin(t.P);
    const int b1 = BinAt(t.P, 1.5), b2 = BinAt(t.P, 3.0);
    const double slope = (Db(std::abs(t.P.H[b2])) - Db(std::abs(t.P.H[b1]))) /
                         std::log10(t.P.frequency_hz[b2] / t.P.frequency_hz[b1]);
    double min_coherence = 1.0;
    for (std::size_t k = 0; k < t.P.H.size(); ++k) {
      if (t.P.frequency_hz[k] >= 1.5 && t.P.frequency_hz[k] <= 12.0) {
        min_coherence = std::min(min_coherence, t.P.coherence[k]);
      }
    }
    const double f_peak = t.P.frequency_hz[peak];
    sum += f_peak;
    lo = std::min(lo, f_peak);
    hi = std::max(hi, f_peak);
    per_trial.push_back({{"seed", t.seed},
                         {"resonance_hz", f_peak},
                         {"peak_gain_db", Db(std::abs(t.P.H[peak]))},
                         {"low_frequency_slope_db_per_decade", slope},
                         {"min_coherence_1p5_to_12hz", min_coherence}});
  }
  summary["resonance_hz"] = sum / static_cast<double>(trials.size());
  summary["resonance_hz_range"] = {lo, hi};
  summary["trials"] = per_trial;
  return summary;
}

// --- the low-pass regulator (Fig. 7) ---------------------------------------------------------

ordered_json LowpassRegulator(const Context& c, const ExperimentOptions& o) {
  const Trial trial = RunChirp(c, 1, o.quick ? 6.0 : 12.0, o.quick ? 2048 : 4096);
  const std::vector<double> omegas = {1.0, 2.0, 3.0};
  std::vector<core::FirstOrderLowPass> filters;
  for (double w : omegas) {
    filters.emplace_back(w, 1.0, kDt);  // unit k_p: the shape of C_w P (k_p scales it)
  }
  std::ofstream f = OpenCsv(o.out / "lowpass_regulator_bode.csv");
  f << "frequency_hz,P_gain_db,P_phase_deg";
  for (double w : omegas) {
    f << ",CP_w" << w << "_gain_db,CP_w" << w << "_phase_deg";
  }
  f << '\n';
  const TransferEstimate& P = trial.P;
  for (std::size_t k = 1; k < P.H.size() && P.frequency_hz[k] <= 15.0; ++k) {
    f << P.frequency_hz[k] << ',' << Db(std::abs(P.H[k])) << ',' << PhaseDeg(P.H[k]);
    for (const auto& filter : filters) {
      const std::complex<double> cp = filter.Response(P.frequency_hz[k]) * P.H[k];
      f << ',' << Db(std::abs(cp)) << ',' << PhaseDeg(cp);
    }
    f << '\n';
  }
  ordered_json summary;
  summary["experiment"] = "lowpass_regulator";
  summary["regulator"] = "C_w(s) = k_p w / (s + w), Tustin pre-warped at w, 1 kHz, k_p = 1";
  const int peak = PeakBin(P);
  summary["P_resonance_hz"] = P.frequency_hz[peak];
  summary["P_peak_gain_db"] = Db(std::abs(P.H[peak]));
  const int b1 = BinAt(P, 1.0);
  ordered_json per = ordered_json::array();
  for (std::size_t i = 0; i < omegas.size(); ++i) {
    double best = 0.0;
    double f_best = 0.0;
    for (std::size_t k = 0; k < P.H.size(); ++k) {
      const double fk = P.frequency_hz[k];
      if (fk >= 2.0 && fk <= 12.0) {
        const double g = std::abs(filters[i].Response(fk) * P.H[k]);
        if (g > best) {
          best = g;
          f_best = fk;
        }
      }
    }
    const std::complex<double> c1 = filters[i].Response(1.0);
    per.push_back({{"omega_hz", omegas[i]},
                   {"peak_gain_db", Db(best)},
                   {"peak_frequency_hz", f_best},
                   {"peak_over_1hz_db", Db(best) - Db(std::abs(filters[i].Response(
                                                            P.frequency_hz[b1]) *
                                                        P.H[b1]))},
                   {"phase_lag_at_1hz_deg", -PhaseDeg(c1)},
                   {"gain_at_1hz_db", Db(std::abs(c1))}});
  }
  summary["per_omega"] = per;
  return summary;
}

// --- impedance runs (Fig. 8-10, Table I) -----------------------------------------------------

/// A push at the right hand, in world axes, trapezoidal.
sim::Push HandPush(const core::Vec3& force, double start, double ramp, double hold) {
  sim::Push p;
  p.frame = {"r_hand", "<wbe experiment>"};
  p.force = force;
  p.world_axes = true;
  p.start = start;
  p.ramp = ramp;
  p.duration = hold;
  return p;
}

std::vector<std::pair<std::string, double>> StiffnessPose() {
  std::vector<std::pair<std::string, double>> pose;
  for (std::size_t i = 0; i < kArmJoints.size(); ++i) {
    pose.emplace_back(kArmJoints[i], kStiffnessPoseDeg[i] * kDeg);
  }
  pose.emplace_back("l_shoulder_pitch", -30.0 * kDeg);
  pose.emplace_back("l_shoulder_roll", 37.0 * kDeg);
  pose.emplace_back("l_elbow", 73.0 * kDeg);
  return pose;
}

/// The push directions (world axes): every joint of the four sees torques of both signs and
/// several sizes.
std::vector<core::Vec3> PushDirections() {
  return {core::Vec3(1, 0, 0),  core::Vec3(0, 0, -1), core::Vec3(0, 1, 0),
          core::Vec3(-1, 0, 0), core::Vec3(0, 0, 1),  core::Vec3(0, -1, 0),
          core::Vec3(1, 0, -1).normalized(), core::Vec3(0, 1, 1).normalized(),
          core::Vec3(-1, -1, 0).normalized(), core::Vec3(1, 1, 1).normalized()};
}

struct PushPoint {
  int push = 0;
  std::vector<double> displacement, torque, torque_truth;  ///< per joint, plateau means
};

struct ImpedanceRun {
  std::vector<PushPoint> points;
  std::vector<double> t;
  std::vector<std::vector<double>> tau_d, tau_est, tau_truth, q;  ///< [joint][sample]
};

/// k_d on the four joints at q_d, `pushes` pushes of magnitude scale (k_d / 0.6) * size N.
ImpedanceRun RunImpedance(const Context& c, double kd, int pushes, double hold, bool log,
                          std::uint64_t seed) {
  const double ramp = 0.3, gap = 0.4;
  RigSetup setup;
  setup.name = "impedance_kd" + std::to_string(kd);
  setup.seed = seed;
  setup.pose = StiffnessPose();
  setup.control_arm = true;
  const std::vector<double> sizes = {1.0, 0.5, 0.8, 0.35, 0.65};
  const auto directions = PushDirections();
  double t0 = 0.5;
  std::vector<std::pair<double, double>> windows;  // plateau averaging windows
  for (int p = 0; p < pushes; ++p) {
    const double magnitude = 1.2 * (kd / 0.6) * sizes[p % sizes.size()];  // [N]
    setup.pushes.push_back(HandPush(magnitude * directions[p % directions.size()], t0, ramp, hold));
    windows.emplace_back(t0 + ramp + hold - kPlateauAverage, t0 + ramp + hold);
    t0 += 2.0 * ramp + hold + gap;
  }
  setup.duration = t0;
  const core::LimbControlParams params = ArmControlParams(c, kd, kLowpassHz);
  const std::unique_ptr<Rig> rig_owner = MakeRig(c, setup, &params);
  Rig& rig = *rig_owner;
  std::vector<double> qd(kArmJoints.size()), kds(kArmJoints.size(), kd);
  for (std::size_t i = 0; i < qd.size(); ++i) {
    qd[i] = kStiffnessPoseDeg[i] * kDeg;
  }
  rig.SetImpedance(kds, qd);
  const core::Model& model = *c.model;
  const int n = static_cast<int>(kArmJoints.size());
  std::vector<core::JointIndex> joints;
  for (const std::string& j : kArmJoints) {
    joints.push_back(model.JointIndexOf(j));
  }
  ImpedanceRun run;
  run.tau_d.resize(n);
  run.tau_est.resize(n);
  run.tau_truth.resize(n);
  run.q.resize(n);
  std::vector<PushPoint> acc(windows.size());
  std::vector<int> count(windows.size(), 0);
  for (auto& a : acc) {
    a.displacement.assign(n, 0.0);
    a.torque.assign(n, 0.0);
    a.torque_truth.assign(n, 0.0);
  }
  while (!rig.sim().done()) {
    rig.Step();
    const sim::SimSample& s = rig.sim().sample();
    const core::VecX& tau_e = rig.external_torques();
    const core::VecX& tau_true = rig.sim().truth().tau_external;
    if (log && s.step % 5 == 0) {
      run.t.push_back(s.t);
      for (int i = 0; i < n; ++i) {
        run.tau_d[i].push_back(rig.tau_desired()[i]);
        run.tau_est[i].push_back(tau_e[joints[i]]);
        run.tau_truth[i].push_back(tau_true[joints[i]]);
        run.q[i].push_back(s.q[joints[i]]);
      }
    }
    for (std::size_t w = 0; w < windows.size(); ++w) {
      if (s.t >= windows[w].first && s.t < windows[w].second) {
        for (int i = 0; i < n; ++i) {
          acc[w].displacement[i] += s.q[joints[i]] - qd[i];
          acc[w].torque[i] += tau_e[joints[i]];
          acc[w].torque_truth[i] += tau_true[joints[i]];
        }
        ++count[w];
      }
    }
  }
  for (std::size_t w = 0; w < windows.size(); ++w) {
    for (int i = 0; i < n; ++i) {
      acc[w].displacement[i] /= count[w];
      acc[w].torque[i] /= count[w];
      acc[w].torque_truth[i] /= count[w];
    }
    acc[w].push = static_cast<int>(w);
    run.points.push_back(acc[w]);
  }
  return run;
}

ordered_json TorqueTracking(const Context& c, const ExperimentOptions& o) {
  const double kd = 0.6;
  const int pushes = o.pushes > 0 ? o.pushes : (o.quick ? 3 : 8);
  const ImpedanceRun run = RunImpedance(c, kd, pushes, o.quick ? 1.5 : 2.0, true, 1);
  std::ofstream f = OpenCsv(o.out / "torque_tracking.csv");
  f << "t_s";
  for (const std::string& j : kArmJoints) {
    f << ',' << j << "_tau_desired_nm," << j << "_tau_ext_nm," << j << "_tau_ext_truth_nm," << j
      << "_q_rad";
  }
  f << '\n';
  const int n = static_cast<int>(kArmJoints.size());
  for (std::size_t k = 0; k < run.t.size(); ++k) {
    f << run.t[k];
    for (int i = 0; i < n; ++i) {
      f << ',' << run.tau_d[i][k] << ',' << run.tau_est[i][k] << ',' << run.tau_truth[i][k] << ','
        << run.q[i][k];
    }
    f << '\n';
  }
  ordered_json summary;
  summary["experiment"] = "torque_tracking";
  summary["stiffness_nm_per_rad"] = kd;
  summary["q_desired_deg"] = kStiffnessPoseDeg;
  ordered_json joints = ordered_json::object();
  for (int i = 0; i < n; ++i) {
    double e2 = 0.0, r2 = 0.0, est2 = 0.0;
    for (std::size_t k = 0; k < run.t.size(); ++k) {
      e2 += std::pow(run.tau_est[i][k] - run.tau_d[i][k], 2);
      r2 += std::pow(run.tau_d[i][k], 2);
      est2 += std::pow(run.tau_est[i][k] - run.tau_truth[i][k], 2);
    }
    const auto m = static_cast<double>(run.t.size());
    joints[kArmJoints[i]] = {{"rms_error_nm", std::sqrt(e2 / m)},
                             {"rms_tau_desired_nm", std::sqrt(r2 / m)},
                             {"rms_estimate_error_nm", std::sqrt(est2 / m)}};
  }
  summary["joints"] = joints;
  return summary;
}

ordered_json Stiffness(const Context& c, const ExperimentOptions& o) {
  std::vector<double> kds = o.stiffness;
  if (kds.empty()) {
    kds = o.quick ? std::vector<double>{0.3} : std::vector<double>{0.1, 0.3, 0.6};
  }
  const int pushes = o.pushes > 0 ? o.pushes : (o.quick ? 8 : 10);
  const double hold = o.quick ? 5.0 : 6.0;
  std::ofstream points = OpenCsv(o.out / "stiffness_points.csv");
  points << "kd_nm_per_rad,push,joint,displacement_rad,tau_ext_nm,tau_ext_truth_nm\n";
  std::ofstream fits = OpenCsv(o.out / "stiffness_fit.csv");
  fits << "kd_nm_per_rad,joint,k_measured,ci_low,ci_high,intercept_nm,k_truth\n";
  ordered_json table = ordered_json::array();
  std::ostringstream text;
  text << "Table I (simulated): measured stiffness k [N m/rad], 95% CI in brackets\n";
  text << std::left << std::setw(18) << "joint";
  for (double kd : kds) {
    text << std::setw(30) << ("k_d = " + std::to_string(kd).substr(0, 4));
  }
  text << '\n';
  std::vector<std::vector<LineFit>> all(kArmJoints.size());
  for (double kd : kds) {
    const ImpedanceRun run = RunImpedance(c, kd, pushes, hold, false, 1);
    ordered_json entry;
    entry["kd"] = kd;
    ordered_json joints = ordered_json::object();
    for (std::size_t i = 0; i < kArmJoints.size(); ++i) {
      std::vector<double> x, y, yt;
      for (const PushPoint& p : run.points) {
        x.push_back(p.displacement[i]);
        y.push_back(p.torque[i]);
        yt.push_back(p.torque_truth[i]);
        points << kd << ',' << p.push << ',' << kArmJoints[i] << ',' << p.displacement[i] << ','
               << p.torque[i] << ',' << p.torque_truth[i] << '\n';
      }
      const LineFit fit = FitLine(x, y);
      const LineFit fit_truth = FitLine(x, yt);
      all[i].push_back(fit);
      fits << kd << ',' << kArmJoints[i] << ',' << fit.slope << ',' << fit.ci_low << ','
           << fit.ci_high << ',' << fit.intercept << ',' << fit_truth.slope << '\n';
      joints[kArmJoints[i]] = {{"k_measured", fit.slope},
                               {"ci_low", fit.ci_low},
                               {"ci_high", fit.ci_high},
                               {"relative_error", fit.slope / kd - 1.0},
                               {"k_from_truth", fit_truth.slope},
                               {"points", fit.n}};
    }
    entry["joints"] = joints;
    table.push_back(entry);
  }
  for (std::size_t i = 0; i < kArmJoints.size(); ++i) {
    text << std::setw(18) << kArmJoints[i];
    for (const LineFit& fit : all[i]) {
      std::ostringstream cell;
      cell << std::fixed << std::setprecision(4) << fit.slope << " [" << fit.ci_low << ", "
           << fit.ci_high << "]";
      text << std::setw(30) << cell.str();
    }
    text << '\n';
  }
  std::cout << text.str();
  std::ofstream(o.out / "stiffness_table.txt") << text.str();
  ordered_json summary;
  summary["experiment"] = "stiffness";
  summary["q_desired_deg"] = kStiffnessPoseDeg;
  summary["pushes_per_kd"] = pushes;
  summary["stiffness"] = table;
  return summary;
}

// --- plotting --------------------------------------------------------------------------------

void Plot(const ExperimentOptions& o) {
  const fs::path script = FindFile("scripts/plot_experiment.py");
  if (!fs::exists(script)) {
    std::cerr << "wbe experiment: no plots: " << script.string() << " not found\n";
    return;
  }
  std::vector<std::string> candidates;
  if (!o.python.empty()) {
    candidates.push_back(o.python);
  } else {
    if (const char* env = std::getenv("WBE_PYTHON")) {
      candidates.emplace_back(env);
    }
    candidates.emplace_back("/usr/bin/python3");  // Debian's, where python3-matplotlib lives
    candidates.emplace_back("python3");
  }
  for (const std::string& python : candidates) {
    const std::string probe = "'" + python + "' -c 'import matplotlib' >/dev/null 2>&1";
    if (std::system(probe.c_str()) != 0) {
      continue;
    }
    const std::string command = "'" + python + "' '" + script.string() + "' " + o.name + " '" +
                                o.out.string() + "'";
    if (std::system(command.c_str()) != 0) {
      std::cerr << "wbe experiment: the plot script failed: " << command << '\n';
    }
    return;
  }
  std::cerr << "wbe experiment: no plots: no Python with matplotlib (tried";
  for (const std::string& p : candidates) {
    std::cerr << ' ' << p;
  }
  std::cerr << "); install python3-matplotlib (Debian) and run: python3 " << script.string()
            << ' ' << o.name << ' ' << o.out.string() << '\n';
}

}  // namespace

std::filesystem::path DefaultActuatorFile() { return FindFile("config/actuators.yaml"); }

const std::vector<std::string>& ExperimentNames() {
  static const std::vector<std::string> names = {"identify_elbow", "lowpass_regulator",
                                                 "torque_tracking", "stiffness"};
  return names;
}

ordered_json RunExperiment(const ExperimentOptions& options) {
  const auto& names = ExperimentNames();
  if (std::find(names.begin(), names.end(), options.name) == names.end()) {
    std::string known;
    for (const auto& n : names) {
      known += (known.empty() ? "" : ", ") + n;
    }
    throw std::runtime_error("unknown experiment '" + options.name + "' (experiments: " + known +
                             ")");
  }
  std::error_code ec;
  fs::create_directories(options.out, ec);
  if (ec || !fs::is_directory(options.out)) {
    throw std::runtime_error(options.out.string() + ": cannot create the output directory" +
                             (ec ? ": " + ec.message() : ""));
  }
  const Context context = LoadContext(options);
  ordered_json summary;
  if (options.name == "identify_elbow") {
    summary = IdentifyElbow(context, options);
  } else if (options.name == "lowpass_regulator") {
    summary = LowpassRegulator(context, options);
  } else if (options.name == "torque_tracking") {
    summary = TorqueTracking(context, options);
  } else {
    summary = Stiffness(context, options);
  }
  summary["quick"] = options.quick;
  summary["transport"] = options.dds ? "dds" : "in-process";
  if (options.dds) {
    summary["dds_domain"] = context.config.dds.domain_id;
  }
  WriteSummary(options.out, summary);
  if (options.plot) {
    Plot(options);
  }
  return summary;
}

}  // namespace wbe::service
