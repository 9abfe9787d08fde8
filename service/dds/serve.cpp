#include "service/dds/serve.hpp"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <sstream>
#include <optional>
#include <stdexcept>

#include "service/experiment.hpp"
#include "wbe/core/control.hpp"
#include "wbe/core/wire_names.hpp"
#include "wbe/sim/actuators.hpp"

namespace wbe::service::dds {

namespace {

using SteadyTime = std::chrono::steady_clock::time_point;

constexpr StampParts kNoStamp{std::numeric_limits<std::int32_t>::min(), 0};
/// ft_time for a sensor never received: any sample time makes it stale.
constexpr double kNeverTime = -1e300;

// Health strings the status points at: the one table of wire names (wbe/core/wire_names.hpp;
// static storage, never written through: the C type wants char*), and the service's own
// never_received.
char* HealthString(core::SensorHealth health) {
  return const_cast<char*>(core::WireName(health));
}
char* const kHealthOk = HealthString(core::SensorHealth::kOk);
char* const kHealthStale = HealthString(core::SensorHealth::kStale);
char kHealthNever[] = "never_received";
char kEmpty[] = "";

/// The regulator's pole, the paper's choice (Sec. IV-B) [Hz].
constexpr double kLowpassHz = 2.0;
/// Reference stiffness of the decoupling gain in torque mode [N m/rad] (LimbImpedanceParams).
constexpr double kTorqueReferenceStiffness = 0.3;
/// Lower bound of the reference stiffness in impedance mode [N m/rad]: softer K_d settle more
/// slowly instead of raising the loop gain without bound.
constexpr double kMinReferenceStiffness = 0.1;
/// Gravity in base-link coordinates for the feed-forward g(q): an upright base [m/s^2].
const core::Vec3 kGravityBase(0.0, 0.0, -9.81);


double Seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) {
    out += (out.empty() ? "" : ", ") + n;
  }
  return out;
}

}  // namespace

Topics::Topics(const DdsConfig& dds, const core::Model& model)
    : Topics(dds, [&] {
        std::vector<std::string> names;
        for (const core::FtSensor& s : model.sensors()) {
          names.push_back(s.name);
        }
        return names;
      }()) {}

Topics::Topics(const DdsConfig& dds, std::vector<std::string> sensor_names)
    : prefix(dds.topic_prefix) {
  joint_states = dds.input_prefix + "joint_states";
  imu = dds.input_prefix + "imu";
  for (const std::string& s : sensor_names) {
    ft.push_back(dds.input_prefix + "ft/" + s);
  }
  joint_torques = prefix + "joint_torques";
  status = prefix + "status";
  command = prefix + "command";
  command_reply = prefix + "command_reply";
  setpoints_done = prefix + "setpoints_done";
}

QosSpec InputQos(const DdsConfig& dds) {
  QosSpec q;
  q.reliable = dds.input_reliability == DdsReliability::kReliable;
  // Deep enough that a burst (every input of one step arriving together) is never overwritten
  // before the service takes it.
  q.depth = std::max(dds.history_depth, 16);
  return q;
}

QosSpec OutputQos(const DdsConfig& dds) {
  QosSpec q;
  q.reliable = dds.reliability == DdsReliability::kReliable;
  q.depth = dds.history_depth;
  return q;
}

QosSpec StatusQos() {
  QosSpec q;
  q.reliable = true;
  q.depth = 1;
  q.transient_local = true;  // a late `wbe echo` still sees the latest status
  return q;
}

QosSpec CommandQos() {
  QosSpec q;
  q.reliable = true;
  q.depth = 16;
  return q;
}

struct Service::Impl {
  Service* owner;
  Config config;
  const core::Model& model;
  std::FILE* log;
  Clock clock;
  std::string imu_frame_name;  ///< estimator.imu_frame, or the base link
  double period;          ///< estimator.sample_period [s]
  double stale_after;     ///< estimator.stale_after [s]
  std::chrono::steady_clock::duration stale_limit;  ///< stale_periods * period
  std::chrono::steady_clock::duration status_period;

  Participant participant;
  Reader<msg::JointState> joint_reader;
  Reader<msg::Imu> imu_reader;
  std::vector<Reader<msg::WrenchStamped>> ft_readers;
  Reader<msg::Command> command_reader;
  Writer<msg::JointState> torque_writer;
  std::vector<Writer<msg::JointState>> limb_writers;
  std::vector<Writer<msg::Float64MultiArray>> setpoint_writers;
  struct ContactOut {
    Writer<msg::WrenchStamped> writer;
    WrenchStampedBuilder builder;
    ContactOut(const Participant& p, const std::string& topic, const QosSpec& qos,
               const std::string& frame)
        : writer(p, topic, qos), builder(frame) {}
  };
  std::vector<std::unique_ptr<ContactOut>> contact_outs;
  Writer<msg::EstimatorStatus> status_writer;
  Writer<msg::CommandReply> reply_writer;
  Writer<msg::Header> done_writer;
  msg::Header done{{0, 0u}, kEmpty};
  WaitSet waitset;

  Sample<msg::JointState> joint_sample;
  Sample<msg::Imu> imu_sample;
  Sample<msg::WrenchStamped> ft_sample;
  Sample<msg::Command> command_sample;

  core::Estimator estimator;
  core::EstimatorInput in;
  core::EstimatorOutput out;
  JointStateParser joint_parser;
  std::vector<WrenchParser> ft_parsers;

  // Latest inputs.
  StampParts joint_stamp = kNoStamp;
  bool joint_received = false;
  double joint_t = 0.0;
  core::VecX dq_previous;
  SteadyTime last_joint_arrival{};
  StampParts imu_stamp = kNoStamp;
  bool imu_received = false;
  double imu_t = 0.0;
  core::Vec3 imu_acc = core::Vec3::Zero(), imu_gyro = core::Vec3::Zero();
  core::Vec3 imu_gyro_previous = core::Vec3::Zero(), imu_angular_acc = core::Vec3::Zero();
  std::vector<StampParts> ft_stamp;
  std::vector<bool> ft_received;
  core::Vec3 scratch_acc = core::Vec3::Zero(), scratch_gyro = core::Vec3::Zero();
  core::Vec6 scratch_wrench = core::Vec6::Zero();

  // Per input: 0 joint_states, 1 imu, 2.. F/T sensors.
  std::vector<std::uint64_t> received, dropped;

  // Outputs.
  std::unique_ptr<JointStateBuilder> torque_builder;
  std::vector<std::unique_ptr<JointStateBuilder>> limb_builders;
  std::vector<std::vector<int>> limb_joints;  ///< per limb: model joint indices
  std::vector<std::unique_ptr<Float64ArrayBuilder>> setpoint_builders;
  std::vector<std::string> limb_mode;

  // Controllers (docs/dds.md, "Control modes"), per limb; null when the limb has none.
  std::vector<std::unique_ptr<core::LimbController>> controllers;
  std::vector<std::optional<LimbMotors>> limb_motors;
  std::vector<std::string> no_controller;  ///< why a limb has no controller
  std::vector<core::MatX> motor_to_joint;  ///< T^T: joint-space voltages from motor voltages
  std::vector<core::VecX> u_motor;         ///< per limb, motor order [V]
  core::GravityCompensation gravity;
  core::VecX g, hold;

  // Status storage.
  msg::EstimatorStatus status{};
  std::vector<std::string> input_names;
  std::vector<msg::InputStatus> input_status;
  std::vector<msg::LimbStatus> limb_status;
  std::vector<std::string> limb_names;
  std::vector<std::string> contact_names;
  std::vector<char*> contact_name_ptrs;
  std::uint64_t status_number = 0;
  SteadyTime next_status{};
  double cycle_last = 0.0, cycle_sum = 0.0, cycle_max = 0.0;
  std::uint64_t cycle_count = 0;

  // Calibration in progress.
  bool calibrating = false;
  std::uint32_t calibration_remaining = 0;
  std::uint64_t calibration_request = 0;

  // Reply storage.
  std::string reply_command, reply_reason, reply_result;

  // Requests already handled, per (writer, request_id): a client that got no reply (a lost
  // sample, or a reply sent before its reader matched) resends the same request, which gets the
  // stored reply instead of running twice. The last kRequestHistory requests are kept.
  struct HandledRequest {
    dds_instance_handle_t writer = 0;
    std::uint64_t id = 0;
    bool answered = false;  ///< false while a calibration runs
    bool success = false;
    std::string command, reason, result;
  };
  static constexpr std::size_t kRequestHistory = 64;
  std::deque<HandledRequest> handled;
  dds_instance_handle_t request_writer = 0;      ///< of the request being handled
  dds_instance_handle_t calibration_writer = 0;  ///< of the calibration's request

  // Rate-limited log: per key, the last time logged and the count suppressed since.
  struct LogLimit {
    SteadyTime last{};
    bool ever = false;
    std::uint64_t suppressed = 0;
  };
  std::array<LogLimit, kInputFaultCount + 7> limits{};
  static constexpr std::size_t kLogEstimator = kInputFaultCount;
  static constexpr std::size_t kLogPublish = kInputFaultCount + 1;
  static constexpr std::size_t kLogCommand = kInputFaultCount + 2;
  static constexpr std::size_t kLogStale = kInputFaultCount + 3;
  static constexpr std::size_t kLogRecovered = kInputFaultCount + 4;
  static constexpr std::size_t kLogRestart = kInputFaultCount + 5;
  static constexpr std::size_t kLogControl = kInputFaultCount + 6;

  Impl(Service* o, const Config& c, const core::Model& m, std::FILE* log_file, Clock k,
       const std::filesystem::path& actuator_file)
      : owner(o),
        config(c),
        model(m),
        log(log_file),
        clock(k ? std::move(k) : Clock([] { return std::chrono::steady_clock::now(); })),
        imu_frame_name(c.estimator.imu_frame.empty() ? m.base_link() : c.estimator.imu_frame),
        period(c.estimator.sample_period),
        stale_after(c.estimator.stale_after),
        stale_limit(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
            std::chrono::duration<double>(c.dds.stale_periods * c.estimator.sample_period))),
        status_period(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
            std::chrono::duration<double>(1.0 / c.dds.status_rate_hz))),
        participant(c.dds.domain_id),
        joint_reader(participant, o->topics_.joint_states, InputQos(c.dds)),
        imu_reader(participant, o->topics_.imu, InputQos(c.dds)),
        command_reader(participant, o->topics_.command, CommandQos()),
        torque_writer(participant, o->topics_.joint_torques, OutputQos(c.dds)),
        status_writer(participant, o->topics_.status, StatusQos()),
        reply_writer(participant, o->topics_.command_reply, CommandQos()),
        done_writer(participant, o->topics_.setpoints_done, OutputQos(c.dds)),
        waitset(participant),
        estimator(m, [&] {
          core::EstimatorOptions options = MakeEstimatorOptions(c, m);
          return options;
        }()),
        in(estimator.MakeInput()),
        out(estimator.MakeOutput()),
        joint_parser(m, c.estimator.derivatives == core::DerivativeSource::kInput),
        gravity(m, kGravityBase),
        g(core::VecX::Zero(m.nq())),
        hold(core::VecX::Zero(m.nq())) {
    const std::size_t nsensors = m.sensors().size();
    for (std::size_t s = 0; s < nsensors; ++s) {
      ft_readers.emplace_back(participant, o->topics_.ft[s], InputQos(c.dds));
      ft_parsers.emplace_back(m, static_cast<core::SensorIndex>(s));
      in.ft_time[s] = kNeverTime;
    }
    ft_stamp.assign(nsensors, kNoStamp);
    ft_received.assign(nsensors, false);
    received.assign(2 + nsensors, 0);
    dropped.assign(2 + nsensors, 0);
    dq_previous = core::VecX::Zero(m.nq());
    in.dq.setZero();
    in.ddq.setZero();

    waitset.Attach(joint_reader);
    waitset.Attach(imu_reader);
    waitset.Attach(command_reader);
    for (const auto& r : ft_readers) {
      waitset.Attach(r);
    }

    std::vector<std::string> all_names;
    for (const core::Joint& j : m.joints()) {
      all_names.push_back(j.name);
    }
    torque_builder = std::make_unique<JointStateBuilder>(all_names, false, false, true);
    for (const LimbConfig& limb : c.limbs) {
      std::vector<int> indices;
      std::vector<std::string> names;
      for (const std::string& joint : limb.joints) {
        const auto index = m.FindJoint(joint);
        if (!index) {
          throw ConfigError(limb.where.Describe() + ": joint '" + joint +
                            "' is not a moving joint of the model");
        }
        indices.push_back(static_cast<int>(*index));
        names.push_back(joint);
      }
      limb_joints.push_back(indices);
      limb_builders.push_back(std::make_unique<JointStateBuilder>(names, false, false, true));
      setpoint_builders.push_back(
          std::make_unique<Float64ArrayBuilder>(limb.name, static_cast<int>(names.size())));
      limb_writers.emplace_back(participant, o->topics_.ExternalTorques(limb.name),
                                OutputQos(c.dds));
      setpoint_writers.emplace_back(participant, o->topics_.Setpoints(limb.name),
                                    OutputQos(c.dds));
      limb_mode.push_back("off");
      limb_names.push_back(limb.name);
    }
    MakeContactOutputs();
    MakeControllers(actuator_file);

    input_names.push_back("joint_states");
    input_names.push_back("imu");
    for (const core::FtSensor& s : m.sensors()) {
      input_names.push_back(s.name);
    }
    input_status.resize(input_names.size());
    for (std::size_t i = 0; i < input_names.size(); ++i) {
      input_status[i].name = input_names[i].data();
      input_status[i].health = kHealthNever;
    }
    limb_status.resize(limb_names.size());
    for (std::size_t l = 0; l < limb_names.size(); ++l) {
      limb_status[l].name = limb_names[l].data();
      limb_status[l].mode = limb_mode[l].data();
    }
    status.header.frame_id = kEmpty;
    status.inputs = {static_cast<std::uint32_t>(input_status.size()),
                     static_cast<std::uint32_t>(input_status.size()), input_status.data(), false};
    status.limbs = {static_cast<std::uint32_t>(limb_status.size()),
                    static_cast<std::uint32_t>(limb_status.size()), limb_status.data(), false};
    next_status = clock();
  }

  /// Setup: one LimbController per limb whose joints the actuator description drives (T, S,
  /// limits from it; the gains of LimbImpedanceParams), all in mode off.
  void MakeControllers(const std::filesystem::path& actuator_file) {
    std::optional<sim::ActuatorConfig> actuators;
    std::string why;
    const std::filesystem::path file =
        actuator_file.empty() ? DefaultActuatorFile() : actuator_file;
    try {
      actuators = sim::LoadActuatorConfig(file, model);
    } catch (const std::exception& error) {
      if (!actuator_file.empty()) {
        throw ConfigError("wbe serve: actuator description " + file.string() + ": " +
                          error.what());
      }
      why = "no actuator description (" + std::string(error.what()) + ")";
      std::fprintf(log, "wbe serve: %s: every limb has mode 'off' only\n", why.c_str());
    }
    for (const LimbConfig& limb : config.limbs) {
      controllers.emplace_back();
      limb_motors.emplace_back();
      no_controller.emplace_back();
      motor_to_joint.emplace_back();
      u_motor.emplace_back();
      if (!actuators) {
        no_controller.back() = why;
        continue;
      }
      try {
        LimbMotors motors = LimbMotorParams(actuators->motors, limb.joints);
        controllers.back() = std::make_unique<core::LimbController>(
            model, LimbImpedanceParams(limb.name, limb.joints, motors,
                                       kTorqueReferenceStiffness, kLowpassHz, period));
        motor_to_joint.back() = motors.T.transpose();
        u_motor.back() = core::VecX::Zero(static_cast<Eigen::Index>(limb.joints.size()));
        limb_motors.back() = std::move(motors);
      } catch (const std::exception& error) {
        controllers.back().reset();
        no_controller.back() = error.what();
        std::fprintf(log, "wbe serve: limb %s has no controller (mode 'off' only): %s\n",
                     limb.name.c_str(), error.what());
      }
    }
  }

  /// Setup (also after set_contacts): one writer and message per active contact.
  void MakeContactOutputs() {
    contact_outs.clear();
    contact_names.clear();
    contact_name_ptrs.clear();
    for (const core::Contact& contact : estimator.contacts()) {
      const std::string& frame = model.frames()[contact.frame].name;
      contact_outs.push_back(std::make_unique<ContactOut>(
          participant, owner->topics_.Contact(frame), OutputQos(config.dds), frame));
      contact_names.push_back(frame);
    }
    for (std::string& n : contact_names) {
      contact_name_ptrs.push_back(n.data());
    }
    status.contact_frames = {static_cast<std::uint32_t>(contact_name_ptrs.size()),
                             static_cast<std::uint32_t>(contact_name_ptrs.size()),
                             contact_name_ptrs.data(), false};
  }

  /// Cycle: a log line per key at most once a second, with the count suppressed since.
  template <class... Args>
  void Log(std::size_t key, const char* format, Args... args) {
    LogLimit& limit = limits[key];
    const SteadyTime now = clock();
    if (limit.ever && now - limit.last < std::chrono::seconds(1)) {
      ++limit.suppressed;
      return;
    }
    std::fprintf(log, "wbe serve: ");
    std::fprintf(log, format, args...);
    if (limit.suppressed > 0) {
      std::fprintf(log, " (and %" PRIu64 " more since the last such message)", limit.suppressed);
    }
    std::fprintf(log, "\n");
    std::fflush(log);
    limit.ever = true;
    limit.last = now;
    limit.suppressed = 0;
  }

  void Drop(std::size_t input, InputFault fault, const char* topic) {
    ++dropped[input];
    ++owner->counters_.dropped[static_cast<std::size_t>(fault)];
    const std::string_view why = ToString(fault);
    Log(static_cast<std::size_t>(fault), "dropped a sample on %s: %.*s", topic,
        static_cast<int>(why.size()), why.data());
  }

  /// Cycle: takes every waiting IMU and F/T sample, keeping the latest good ones.
  void DrainSensors() {
    // While the inputs are stale any stamp is accepted: a source that restarted (a new plant
    // run, a rebooted bridge) starts its time again.
    const bool restart = owner->counters_.inputs_stale;
    dds_sample_info_t info{};
    while (imu_reader.Take(&imu_sample, &info) == 1) {
      ++received[1];
      if (restart && imu_received && !After(PartsOf(imu_sample->header), imu_stamp)) {
        imu_received = false;
        imu_angular_acc.setZero();
      }
      const InputFault fault = ParseImu(*imu_sample, imu_received ? imu_stamp : kNoStamp,
                                        imu_frame_name, &scratch_acc, &scratch_gyro);
      if (fault != InputFault::kNone) {
        Drop(1, fault, imu_reader.topic_name().c_str());
        continue;
      }
      const double t = SecondsOf(imu_sample->header);
      if (imu_received && t > imu_t) {
        imu_angular_acc = (scratch_gyro - imu_gyro) / (t - imu_t);
      }
      imu_acc = scratch_acc;
      imu_gyro = scratch_gyro;
      imu_t = t;
      imu_stamp = PartsOf(imu_sample->header);
      imu_received = true;
    }
    for (std::size_t s = 0; s < ft_readers.size(); ++s) {
      while (ft_readers[s].Take(&ft_sample, &info) == 1) {
        ++received[2 + s];
        const InputFault fault = ft_parsers[s].Parse(
            *ft_sample, ft_received[s] && !restart ? ft_stamp[s] : kNoStamp, &scratch_wrench);
        if (fault != InputFault::kNone) {
          Drop(2 + s, fault, ft_readers[s].topic_name().c_str());
          continue;
        }
        in.ft[s] = scratch_wrench;
        ft_stamp[s] = PartsOf(ft_sample->header);
        in.ft_time[s] = SecondsOf(ft_sample->header);
        ft_received[s] = true;
      }
    }
  }

  bool Active(std::size_t l) const {
    return controllers[l] && controllers[l]->mode() != core::ControlMode::kOff;
  }

  /// Cycle: fills the setpoints for the current modes from the latest estimate (in.q,
  /// out.external_joint_torques). Mode off commands zero voltage; so do stale inputs or an
  /// invalid estimate (`zero`), whatever the mode. A limb in torque or impedance mode gets
  /// u = LimbController::Update(q, tau_ext, g(q) - tau_ext) (motor order), published as the
  /// joint-space voltages T^T u (docs/dds.md, "Control modes").
  void ComputeSetpoints(bool zero) {
    bool any = false;
    for (std::size_t l = 0; l < setpoint_builders.size(); ++l) {
      std::span<double> u = setpoint_builders[l]->data();
      if (zero || !Active(l)) {
        std::fill(u.begin(), u.end(), 0.0);
      } else {
        any = true;
      }
    }
    if (!any) {
      return;
    }
    // g(q) for the gravity the IMU measures (minus the base's proper acceleration, base
    // coordinates): the static load follows a tilted or accelerating base.
    const bool have_g =
        gravity.Compute(in.q, -out.base.proper_acceleration, g) == core::Status::kOk;
    if (have_g) {
      hold.noalias() = g - out.external_joint_torques;
    } else {
      Log(kLogControl, "gravity compensation failed: setpoints zero");
    }
    for (std::size_t l = 0; l < setpoint_builders.size(); ++l) {
      if (!Active(l)) {
        continue;
      }
      std::span<double> u = setpoint_builders[l]->data();
      const core::Status result =
          have_g ? controllers[l]->Update(in.q, out.external_joint_torques, hold, u_motor[l])
                 : core::Status::kNonFinite;
      if (result != core::Status::kOk) {
        std::fill(u.begin(), u.end(), 0.0);
        if (have_g) {
          const std::string_view why = core::ToString(result);
          Log(kLogControl, "controller of %s: %.*s: setpoints zero", limb_names[l].c_str(),
              static_cast<int>(why.size()), why.data());
        }
        continue;
      }
      Eigen::Map<core::VecX>(u.data(), static_cast<Eigen::Index>(u.size())).noalias() =
          motor_to_joint[l] * u_motor[l];
    }
  }

  /// Cycle: every limb's setpoints, then the stamp of the input they answer on setpoints_done
  /// (Float64MultiArray has no header; the lock-step plant waits for this stamp).
  void PublishSetpoints(StampParts stamp) {
    for (std::size_t l = 0; l < setpoint_writers.size(); ++l) {
      if (setpoint_writers[l].Write(setpoint_builders[l]->message()) < 0) {
        Log(kLogPublish, "cannot publish on %s", setpoint_writers[l].topic_name().c_str());
      }
    }
    done.stamp = {stamp.sec, stamp.nanosec};
    (void)done_writer.Write(done);
  }

  /// Cycle: one joint-state sample: parse, estimate, publish.
  void ProcessJointState(SteadyTime arrival) {
    const auto start = std::chrono::steady_clock::now();
    ++received[0];
    bool has_velocity = false;
    ServiceCounters& counters = owner->counters_;
    const InputFault fault = joint_parser.Parse(
        *joint_sample, joint_received && !counters.inputs_stale ? joint_stamp : kNoStamp, &in.q,
        &in.dq, &has_velocity);
    if (fault != InputFault::kNone) {
      Drop(0, fault, joint_reader.topic_name().c_str());
      return;
    }
    if (counters.inputs_stale && joint_received &&
        !After(PartsOf(joint_sample->header), joint_stamp)) {
      // Time restarted after a stale spell: start over as on the first sample. F/T readings
      // from before the restart (later stamps) must not pass for fresh ones.
      joint_received = false;
      estimator.ResetFilters();
      for (std::size_t s = 0; s < ft_stamp.size(); ++s) {
        if (ft_received[s] && After(ft_stamp[s], PartsOf(joint_sample->header))) {
          ft_received[s] = false;
          in.ft_time[s] = kNeverTime;
        }
      }
      Log(kLogRestart, "joint-state time restarted (%.6f s after %.6f s): filters reset",
          SecondsOf(joint_sample->header), joint_t);
    }
    DrainSensors();  // the F/T and IMU samples of this step may have arrived meanwhile
    const StampParts stamp = PartsOf(joint_sample->header);
    const double t = SecondsOf(joint_sample->header);
    if (config.estimator.derivatives == core::DerivativeSource::kInput) {
      if (joint_received && t > joint_t) {
        in.ddq = (in.dq - dq_previous) / (t - joint_t);
      } else {
        in.ddq.setZero();
      }
      dq_previous = in.dq;
    }
    in.t = t;
    in.imu.proper_acceleration = imu_acc;
    in.imu.angular_velocity = imu_gyro;
    in.imu.angular_acceleration = imu_angular_acc;
    const bool imu_fresh = imu_received && t - imu_t <= stale_after;

    joint_stamp = stamp;
    joint_t = t;
    joint_received = true;
    last_joint_arrival = arrival;
    if (counters.inputs_stale) {
      if (counters.estimates > 0 || counters.stale_events > 0) {
        Log(kLogRecovered, "joint states are back: estimating again");
      }
      counters.inputs_stale = false;
    }

    const core::Status result = estimator.Estimate(in, &out);
    if (result == core::Status::kOk && !imu_fresh) {
      // No usable base motion (never received, or older than stale_after): gravity's direction
      // and the base acceleration are unknown, so every estimate of this sample is withheld,
      // as the estimator withholds a sub-model with a bad sensor.
      out.external_joint_torques.setZero();
      out.joint_torques.setZero();
      for (core::Vec6& w : out.contact_wrenches) {
        w.setZero();
      }
    }
    bool valid = result == core::Status::kOk && imu_fresh;
    bool sensors_ok = imu_fresh;
    for (const core::SensorHealth h : out.sensor_health) {
      sensors_ok = sensors_ok && h == core::SensorHealth::kOk;
    }
    valid = valid && sensors_ok;
    if (!sensors_ok) {
      ++counters.sensor_stale_samples;
    }
    if (result != core::Status::kOk) {
      ++counters.estimator_errors;
      const std::string_view why = core::ToString(result);
      Log(kLogEstimator, "the estimator rejected the sample at t = %.6f s: %.*s", t,
          static_cast<int>(why.size()), why.data());
    } else {
      ++counters.estimates;
      if (calibrating && imu_fresh) {
        (void)estimator.AddCalibrationSample(in);
        if (--calibration_remaining == 0) {
          FinishCalibration();
        }
      }
      // Per-limb tau_e, all joint torques, contact wrenches.
      for (std::size_t l = 0; l < limb_builders.size(); ++l) {
        JointStateBuilder& b = *limb_builders[l];
        std::span<double> effort = b.effort();
        for (std::size_t i = 0; i < effort.size(); ++i) {
          effort[i] = out.external_joint_torques[limb_joints[l][i]];
        }
        b.SetStamp(stamp);
        if (limb_writers[l].Write(b.message()) < 0) {
          Log(kLogPublish, "cannot publish on %s", limb_writers[l].topic_name().c_str());
        }
      }
      std::span<double> torque = torque_builder->effort();
      for (std::size_t j = 0; j < torque.size(); ++j) {
        torque[j] = out.joint_torques[static_cast<Eigen::Index>(j)];
      }
      torque_builder->SetStamp(stamp);
      (void)torque_writer.Write(torque_builder->message());
      const std::size_t ncontacts = std::min(contact_outs.size(), out.contact_wrenches.size());
      for (std::size_t k = 0; k < ncontacts; ++k) {
        contact_outs[k]->builder.Set(stamp, out.contact_wrenches[k]);
        (void)contact_outs[k]->writer.Write(contact_outs[k]->builder.message());
      }
    }
    counters.estimates_valid = valid;
    ComputeSetpoints(!valid);
    PublishSetpoints(stamp);
    cycle_last = Seconds(std::chrono::steady_clock::now() - start);
    cycle_sum += cycle_last;
    cycle_max = std::max(cycle_max, cycle_last);
    ++cycle_count;
  }

  void CheckStale(SteadyTime now) {
    ServiceCounters& counters = owner->counters_;
    if (!joint_received || counters.inputs_stale) {
      return;
    }
    if (now - last_joint_arrival > stale_limit) {
      counters.inputs_stale = true;
      counters.estimates_valid = false;
      ++counters.stale_events;
      ComputeSetpoints(true);
      PublishSetpoints(joint_stamp);
      ++counters.zero_setpoints_published;
      Log(kLogStale,
          "no joint state for %.1f ms (over %.3g periods): estimates invalid, setpoints zero",
          1e3 * Seconds(now - last_joint_arrival), config.dds.stale_periods);
    }
  }

  void PublishStatus() {
    const ServiceCounters& c = owner->counters_;
    status.header.stamp = {joint_received ? joint_stamp.sec : 0,
                           joint_received ? joint_stamp.nanosec : 0u};
    status.status_number = status_number++;
    status.estimates_valid = c.estimates_valid;
    status.inputs_stale = c.inputs_stale;
    status.estimates = c.estimates;
    status.stale_events = c.stale_events;
    status.deadline_missed = c.sensor_stale_samples;
    status.dropped_wrong_names = c.dropped[static_cast<int>(InputFault::kWrongNames)];
    status.dropped_wrong_count = c.dropped[static_cast<int>(InputFault::kWrongCount)];
    status.dropped_non_finite = c.dropped[static_cast<int>(InputFault::kNonFinite)];
    status.dropped_wrong_length = c.dropped[static_cast<int>(InputFault::kWrongLength)];
    status.dropped_time_backwards = c.dropped[static_cast<int>(InputFault::kTimeBackwards)];
    status.dropped_unknown_frame = c.dropped[static_cast<int>(InputFault::kUnknownFrame)];
    status.estimator_errors = c.estimator_errors;
    status.cycle_time_last = cycle_last;
    status.cycle_time_mean = cycle_count > 0 ? cycle_sum / static_cast<double>(cycle_count) : 0.0;
    status.cycle_time_max = cycle_max;
    cycle_sum = 0.0;
    cycle_max = 0.0;
    cycle_count = 0;
    for (std::size_t i = 0; i < input_status.size(); ++i) {
      msg::InputStatus& s = input_status[i];
      s.received = received[i];
      s.dropped = dropped[i];
      bool got = false;
      double t = 0.0;
      if (i == 0) {
        got = joint_received;
        t = joint_t;
        s.health = !got ? kHealthNever : (c.inputs_stale ? kHealthStale : kHealthOk);
      } else if (i == 1) {
        got = imu_received;
        t = imu_t;
        s.health = !got ? kHealthNever
                        : (joint_t - imu_t > stale_after ? kHealthStale : kHealthOk);
      } else {
        got = ft_received[i - 2];
        t = in.ft_time[i - 2];
        s.health = !got ? kHealthNever : HealthString(out.sensor_health[i - 2]);
      }
      s.age = got && joint_received ? joint_t - t : -1.0;
      const int writers = i == 0 ? joint_reader.matched()
                                 : (i == 1 ? imu_reader.matched() : ft_readers[i - 2].matched());
      s.writers = writers >= 0 ? static_cast<std::int32_t>(writers) : -1;
    }
    for (std::size_t l = 0; l < limb_status.size(); ++l) {
      limb_status[l].mode = limb_mode[l].data();
    }
    if (status_writer.Write(status) < 0) {
      Log(kLogPublish, "cannot publish on %s", status_writer.topic_name().c_str());
    }
    ++owner->counters_.status_published;
  }

  // --- commands (between samples; may allocate) ---

  HandledRequest* FindHandled(dds_instance_handle_t writer, std::uint64_t id) {
    for (HandledRequest& h : handled) {
      if (h.writer == writer && h.id == id) {
        return &h;
      }
    }
    return nullptr;
  }

  void SendReply(std::uint64_t id, bool success) {
    msg::CommandReply reply{id, success, reply_command.data(), reply_reason.data(),
                            reply_result.data()};
    if (reply_writer.Write(reply) < 0) {
      Log(kLogCommand, "cannot publish the reply to request %" PRIu64, id);
    }
  }

  /// The reply to request `id` of request_writer (stored for resends).
  void Reply(std::uint64_t id, const std::string& command, bool success, std::string reason,
             std::string result = {}) {
    reply_command = command;
    reply_reason = std::move(reason);
    reply_result = std::move(result);
    if (HandledRequest* h = FindHandled(request_writer, id)) {
      h->answered = true;
      h->success = success;
      h->command = reply_command;
      h->reason = reply_reason;
      h->result = reply_result;
    }
    SendReply(id, success);
    if (!success) {
      Log(kLogCommand, "command %" PRIu64 " '%s' failed: %s", id, command.c_str(),
          reply_reason.c_str());
    }
  }

  /// A request from `writer`: run it once; a resend gets the stored reply (or, while its
  /// calibration runs, nothing: the reply comes when it ends).
  void HandleRequest(const msg::Command& c, dds_instance_handle_t writer) {
    request_writer = writer;
    if (const HandledRequest* h = FindHandled(writer, c.request_id)) {
      if (h->answered) {
        reply_command = h->command;
        reply_reason = h->reason;
        reply_result = h->result;
        SendReply(h->id, h->success);
      }
      return;
    }
    if (handled.size() == kRequestHistory) {
      handled.pop_front();
    }
    HandledRequest& entry = handled.emplace_back();
    entry.writer = writer;
    entry.id = c.request_id;
    HandleCommand(c);
  }

  void FinishCalibration() {
    calibrating = false;
    try {
      const std::vector<core::Vec6> offsets = estimator.FinishOffsetCalibration();
      std::ostringstream result;
      result << "offsets:\n";
      for (std::size_t s = 0; s < offsets.size(); ++s) {
        result << "  " << model.sensors()[s].name << ": [";
        for (int i = 0; i < 6; ++i) {
          result << (i ? ", " : "") << offsets[s][i];
        }
        result << "]\n";
      }
      request_writer = calibration_writer;
      Reply(calibration_request, "calibrate_offsets", true, "", result.str());
    } catch (const std::exception& error) {
      request_writer = calibration_writer;
      Reply(calibration_request, "calibrate_offsets", false, error.what());
    }
  }

  std::string ConfigYaml() const {
    std::ostringstream y;
    y << "source: " << config.source << "\n";
    y << "robot:\n  model: " << model.source() << "\n  base_frame: " << model.base_link()
      << "\n  sensors: [";
    for (std::size_t s = 0; s < model.sensors().size(); ++s) {
      y << (s ? ", " : "") << model.sensors()[s].name;
    }
    y << "]\nestimator:\n  contacts: [";
    for (std::size_t k = 0; k < contact_names.size(); ++k) {
      y << (k ? ", " : "") << contact_names[k];
    }
    y << "]\n  sample_period: " << period << "\n  stale_after: " << stale_after << "\nlimbs:\n";
    for (std::size_t l = 0; l < limb_names.size(); ++l) {
      y << "  " << limb_names[l] << ": {mode: " << limb_mode[l] << ", joints: ["
        << JoinNames(config.limbs[l].joints) << "]}\n";
    }
    y << "dds:\n  domain_id: " << config.dds.domain_id << "\n  topic_prefix: "
      << config.dds.topic_prefix << "\n  input_prefix: " << config.dds.input_prefix
      << "\n  stale_periods: " << config.dds.stale_periods
      << "\n  status_rate_hz: " << config.dds.status_rate_hz << "\n  qos: {reliability: "
      << (config.dds.reliability == DdsReliability::kReliable ? "reliable" : "best_effort")
      << ", input_reliability: "
      << (config.dds.input_reliability == DdsReliability::kReliable ? "reliable" : "best_effort")
      << ", depth: " << config.dds.history_depth << "}\n";
    return y.str();
  }

  /// set_mode (docs/dds.md, "Control modes"): gains = [] (off), tau_d per joint (torque),
  /// [K_d per joint, q_d per joint] (impedance), limb order. A rejected command leaves the
  /// previous mode (and its controller state) in force.
  void SetMode(std::uint64_t id, const std::string& command, const std::string& limb,
               const std::string& mode, std::span<const double> gains) {
    static const std::string kModes =
        "the modes are 'off' (no gains), 'torque' (gains: tau_d [N m] per joint) and "
        "'impedance' (gains: K_d [N m/rad] per joint, then q_d [rad] per joint)";
    const auto it = std::find(limb_names.begin(), limb_names.end(), limb);
    if (it == limb_names.end()) {
      Reply(id, command, false,
            "unknown limb '" + limb + "' (the limbs are: " + JoinNames(limb_names) + ")");
      return;
    }
    const auto l = static_cast<std::size_t>(it - limb_names.begin());
    const std::vector<std::string>& joints = config.limbs[l].joints;
    const std::size_t n = joints.size();
    auto reject = [&](const std::string& why) {
      Reply(id, command, false, why + "; mode stays '" + limb_mode[l] + "'");
    };
    if (mode == "off") {
      if (!gains.empty()) {
        reject("limb '" + limb + "': mode 'off' takes no gains, got " +
               std::to_string(gains.size()));
        return;
      }
      if (controllers[l]) {
        (void)controllers[l]->SetOff();
      }
      limb_mode[l] = mode;
      Reply(id, command, true, "", limb + ": off");
      return;
    }
    if (mode != "torque" && mode != "impedance") {
      reject("limb '" + limb + "': unknown control mode '" + mode + "'; " + kModes);
      return;
    }
    if (!controllers[l]) {
      reject("limb '" + limb + "': control mode '" + mode +
             "' is not available, the limb has no controller (" + no_controller[l] +
             "); only 'off'");
      return;
    }
    const bool torque = mode == "torque";
    const std::size_t expected = torque ? n : 2 * n;
    if (gains.size() != expected) {
      reject("limb '" + limb + "': mode '" + mode + "' takes " + std::to_string(expected) +
             " gains for its " + std::to_string(n) + " joints (" + JoinNames(joints) + "), got " +
             std::to_string(gains.size()) + "; " + kModes);
      return;
    }
    double kd_ref = kTorqueReferenceStiffness;
    if (!torque) {
      kd_ref = kMinReferenceStiffness;
      for (std::size_t i = 0; i < n; ++i) {
        if (std::isfinite(gains[i])) {
          kd_ref = std::max(kd_ref, gains[i]);
        }
      }
    }
    std::unique_ptr<core::LimbController> candidate;
    core::CommandReply result;
    try {
      candidate = std::make_unique<core::LimbController>(
          model, LimbImpedanceParams(limb, joints, *limb_motors[l], kd_ref, kLowpassHz, period));
      result = torque ? candidate->SetTorque(gains)
                      : candidate->SetImpedance(gains.first(n), gains.subspan(n, n));
    } catch (const std::exception& error) {
      result = {false, error.what()};
    }
    if (!result.accepted) {
      // LimbController's messages name the limb and the joint (a setup error may not), and end
      // with the candidate's own mode (always off): say the service's instead.
      std::string message = result.message;
      if (const std::size_t cut = message.find("; mode stays "); cut != std::string::npos) {
        message.resize(cut);
      }
      const bool named = message.find(limb) != std::string::npos;
      reject((named ? "" : "limb '" + limb + "': ") + message);
      return;
    }
    controllers[l] = std::move(candidate);
    limb_mode[l] = mode;
    std::ostringstream text;
    text << limb << ": " << mode << " [";
    for (std::size_t i = 0; i < gains.size(); ++i) {
      text << (i ? ", " : "") << gains[i];
    }
    text << "]";
    Reply(id, command, true, "", text.str());
  }

  void HandleCommand(const msg::Command& c) {
    const std::string command = c.command != nullptr ? c.command : "";
    const std::uint64_t id = c.request_id;
    auto str = [](const char* s) { return std::string(s != nullptr ? s : ""); };
    if (command == "get_config") {
      Reply(id, command, true, "", ConfigYaml());
    } else if (command == "set_mode") {
      SetMode(id, command, str(c.limb), str(c.mode),
              std::span<const double>(c.gains._buffer, c.gains._length));
    } else if (command == "set_contacts") {
      std::vector<std::string> frames;
      for (std::uint32_t i = 0; i < c.frames._length; ++i) {
        frames.push_back(str(c.frames._buffer[i]));
      }
      if (frames.empty()) {
        Reply(id, command, false, "set_contacts needs frames: one contact frame per sub-model");
        return;
      }
      if (calibrating) {
        Reply(id, command, false, "an offset calibration is in progress");
        return;
      }
      try {
        estimator.SetContactFrames(frames);
        out = estimator.MakeOutput();
        MakeContactOutputs();
        Reply(id, command, true, "", "contacts: [" + JoinNames(frames) + "]");
      } catch (const std::exception& error) {
        Reply(id, command, false, error.what());
      }
    } else if (command == "calibrate_offsets") {
      if (calibrating) {
        Reply(id, command, false, "an offset calibration is already in progress");
        return;
      }
      try {
        estimator.BeginOffsetCalibration();
      } catch (const std::exception& error) {
        Reply(id, command, false, error.what());
        return;
      }
      calibrating = true;
      calibration_remaining = c.samples > 0 ? c.samples : 1000u;
      calibration_request = id;
      calibration_writer = request_writer;
      // The reply comes when the samples are in (FinishCalibration).
    } else {
      Reply(id, command, false,
            "unknown command '" + command +
                "' (expected one of calibrate_offsets, set_mode, set_contacts, get_config)");
    }
  }

  void Spin(std::chrono::nanoseconds timeout) {
    (void)waitset.Wait(static_cast<dds_duration_t>(timeout.count()));
    DrainSensors();
    dds_sample_info_t info{};
    while (joint_reader.Take(&joint_sample, &info) == 1) {
      ProcessJointState(clock());
    }
    while (command_reader.Take(&command_sample, &info) == 1) {
      HandleRequest(*command_sample, info.publication_handle);
    }
    const SteadyTime now = clock();
    CheckStale(now);
    if (now >= next_status) {
      PublishStatus();
      if (owner->counters_.inputs_stale && joint_received) {
        ComputeSetpoints(true);  // keep commanding zero while stale
        PublishSetpoints(joint_stamp);
        ++owner->counters_.zero_setpoints_published;
      }
      next_status += status_period;
      if (next_status < now) {
        next_status = now + status_period;
      }
    }
  }
};

Service::Service(const Config& config, const core::Model& model, std::FILE* log, Clock clock,
                 const std::filesystem::path& actuators)
    : topics_(config.dds, model) {
  impl_ = std::make_unique<Impl>(this, config, model, log, std::move(clock), actuators);
}

Service::~Service() = default;

void Service::Spin(std::chrono::nanoseconds timeout) { impl_->Spin(timeout); }

void Service::Run(const std::atomic<bool>& stop) {
  const auto timeout = std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double>(0.5 * impl_->period));
  while (!stop.load(std::memory_order_relaxed)) {
    Spin(timeout);
  }
}

std::span<const double> Service::setpoints(std::size_t index) const {
  return impl_->setpoint_builders.at(index)->data();
}

}  // namespace wbe::service::dds

namespace wbe::service::dds {

const std::string& Service::mode(std::size_t index) const { return impl_->limb_mode.at(index); }

const std::string& Service::controller_unavailable(std::size_t index) const {
  return impl_->no_controller.at(index);
}

}  // namespace wbe::service::dds
