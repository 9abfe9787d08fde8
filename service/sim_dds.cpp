/// `wbe sim --dds`: runs a scenario on the Bullet plant and publishes its sensors over DDS as a
/// robot bridge would: <input_prefix>joint_states (position, velocity), one WrenchStamped per
/// F/T sensor on <input_prefix>ft/<sensor>, and the IMU on <input_prefix>imu. It applies the
/// per-limb setpoints from `wbe serve` (<topic_prefix><limb>/setpoints: one voltage per limb
/// joint, mapped to the motors like the scenario's joint PD). See docs/dds.md.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "service/config.hpp"
#include "service/dds/messages.hpp"
#include "service/dds/serve.hpp"
#include "service/dds/sim_bridge.hpp"
#include "service/dds/types.hpp"
#include "service/model_loading.hpp"
#include "service/sim_setup.hpp"
#include "wbe/sim/simulation.hpp"

namespace wbe::service {

namespace {

using SteadyClock = std::chrono::steady_clock;

template <class F>
bool WaitUntil(F ready, double timeout) {
  const auto end = SteadyClock::now() + std::chrono::duration<double>(timeout);
  while (!ready()) {
    if (SteadyClock::now() > end) {
      return false;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  return true;
}

}  // namespace

void RunSimDds(const SimDdsOptions& options) {
  Config config = options.config.empty() ? LoadDefaultConfig() : LoadConfig(options.config);
  if (options.domain >= 0) {
    config.dds.domain_id = options.domain;
  }
  SimSetup setup =
      LoadSimSetup(options.scenario, options.model, options.actuators, options.duration);
  sim::Scenario& scenario = setup.scenario;
  const core::Model& model = setup.model;
  const std::optional<sim::ActuatorConfig>& actuators = setup.actuators;
  ValidateAgainstModel(config, model);
  sim::Simulation simulation(model, scenario, actuators ? &*actuators : nullptr);
  const std::size_t nmotors =
      simulation.actuators() != nullptr ? simulation.actuators()->motor_names().size() : 0;
  if (nmotors == 0) {
    std::fprintf(stderr,
                 "wbe sim --dds: scenario %s is passive (no actuators): setpoints are ignored\n",
                 options.scenario.c_str());
  }

  // Which IMU the service expects: estimator.imu_frame (empty: the base link).
  const std::string imu_frame =
      config.estimator.imu_frame.empty() ? model.base_link() : config.estimator.imu_frame;
  const bool imu_is_base = imu_frame == model.base_link();
  if (!imu_is_base && imu_frame != model.frames()[simulation.imu_frame()].name) {
    throw std::runtime_error(
        config.estimator.imu_frame_where.Describe() + ": the service expects the IMU of frame '" +
        imu_frame + "', but scenario " + options.scenario + " simulates the IMU at '" +
        model.frames()[simulation.imu_frame()].name +
        "' (set sensors.imu_frame in the scenario, or estimator.imu_frame to the base link)");
  }

  // --- DDS ---
  const dds::Topics topics(config.dds, model);
  dds::Participant participant(config.dds.domain_id);
  dds::QosSpec out_qos;  // reliable, keep-last: matches reliable and best-effort readers
  out_qos.depth = std::max(config.dds.history_depth, 16);
  dds::Writer<dds::msg::JointState> joint_writer(participant, topics.joint_states, out_qos);
  dds::Writer<dds::msg::Imu> imu_writer(participant, topics.imu, out_qos);
  std::vector<dds::Writer<dds::msg::WrenchStamped>> ft_writers;
  std::vector<std::unique_ptr<dds::WrenchStampedBuilder>> ft_messages;
  for (std::size_t s = 0; s < model.sensors().size(); ++s) {
    ft_writers.emplace_back(participant, topics.ft[s], out_qos);
    ft_messages.push_back(std::make_unique<dds::WrenchStampedBuilder>(model.sensors()[s].name));
  }
  std::vector<std::string> joint_names;
  for (const core::Joint& j : model.joints()) {
    joint_names.push_back(j.name);
  }
  dds::JointStateBuilder joints(joint_names, true, true, false);
  std::string imu_frame_id = imu_frame;
  dds::msg::Imu imu{};
  imu.header.frame_id = imu_frame_id.data();
  imu.orientation.w = 1.0;
  imu.orientation_covariance[0] = -1.0;  // ROS: orientation not provided

  const dds::QosSpec in_qos = dds::OutputQos(config.dds);
  std::vector<dds::Reader<dds::msg::Float64MultiArray>> setpoint_readers;
  std::vector<std::vector<int>> limb_joints;
  for (const LimbConfig& limb : config.limbs) {
    setpoint_readers.emplace_back(participant, topics.Setpoints(limb.name), in_qos);
    std::vector<int> indices;
    for (const std::string& j : limb.joints) {
      indices.push_back(static_cast<int>(model.JointIndexOf(j)));
    }
    limb_joints.push_back(indices);
  }
  dds::Reader<dds::msg::Header> done_reader(participant, topics.setpoints_done, in_qos);
  dds::Sample<dds::msg::Float64MultiArray> setpoint_sample;
  dds::Sample<dds::msg::Header> done_sample;
  core::VecX u_joint = core::VecX::Zero(model.nq());
  core::VecX u_motor = core::VecX::Zero(static_cast<Eigen::Index>(nmotors));
  std::vector<double> limb_buffer;
  std::uint64_t bad_setpoints = 0;

  std::fprintf(stderr, "wbe sim --dds: %s on domain %d, publishing under %s (%s)\n",
               scenario.name.c_str(), config.dds.domain_id, config.dds.input_prefix.c_str(),
               options.lockstep ? "lock-step" : "real time");
  if (options.lockstep) {
    // Lock-step needs the service: wait until it reads our joint states and we read its
    // setpoints.
    auto all_matched = [&] {
      bool ok = joint_writer.matched() > 0 && imu_writer.matched() > 0 && done_reader.matched() > 0;
      // The F/T sensors the service uses (robot.sensors; all when not given). The plant
      // publishes every sensor of its model, as a robot bridge would.
      for (std::size_t i = 0; i < ft_writers.size(); ++i) {
        const auto& used = config.robot.sensors;
        if (!used || std::find(used->begin(), used->end(), model.sensors()[i].name) != used->end()) {
          ok = ok && ft_writers[i].matched() > 0;
        }
      }
      for (const auto& r : setpoint_readers) {
        ok = ok && r.matched() > 0;
      }
      return ok;
    };
    if (!WaitUntil(all_matched, options.lockstep_timeout)) {
      throw std::runtime_error("wbe sim --dds --lockstep: no wbe serve on domain " +
                               std::to_string(config.dds.domain_id) + " within " +
                               std::to_string(options.lockstep_timeout) + " s (topics " +
                               topics.joint_states + ", " + topics.setpoints_done + ")");
    }
  }

  auto drain_setpoints = [&] {
    dds_sample_info_t info{};
    for (std::size_t l = 0; l < setpoint_readers.size(); ++l) {
      while (setpoint_readers[l].Take(&setpoint_sample, &info) == 1) {
        limb_buffer.assign(limb_joints[l].size(), 0.0);
        if (!dds::ParseFloat64Array(*setpoint_sample, limb_buffer)) {
          ++bad_setpoints;
          continue;
        }
        for (std::size_t i = 0; i < limb_buffer.size(); ++i) {
          u_joint[limb_joints[l][i]] = limb_buffer[i];
        }
      }
    }
  };

  // --log: the same lines as `wbe sim --log` (replay input + sensors + truth), for checking
  // what arrives on DDS against the plant (tests/scenarios).
  std::unique_ptr<std::ofstream> log;
  if (!options.log.empty()) {
    log = std::make_unique<std::ofstream>(options.log, std::ios::binary);
    if (!*log) {
      throw std::runtime_error(options.log + ": cannot open for writing");
    }
  }
  const auto wall_start = SteadyClock::now();
  while (!simulation.done()) {
    if (nmotors > 0) {
      // Joint-space voltages to the motors, as the scenario's PD; added to its own voltages.
      simulation.actuators()->JointToMotor(u_joint, u_motor);
      if (simulation.SetMotorVoltages(u_motor) != core::Status::kOk) {
        throw std::runtime_error("wbe sim --dds: cannot apply the setpoints (" +
                                 std::to_string(nmotors) + " motors)");
      }
    }
    const core::Status status = simulation.Step();
    if (status != core::Status::kOk) {
      throw std::runtime_error(options.scenario + ": simulation step " +
                               std::to_string(simulation.sample().step) +
                               " failed: " + std::string(core::ToString(status)));
    }
    const sim::SimSample& s = simulation.sample();
    const dds::StampParts stamp = dds::ToStamp(s.t);
    const dds::msg::Time time{stamp.sec, stamp.nanosec};
    imu.header.stamp = time;
    const core::Vec3& acc = imu_is_base ? s.base_proper_acceleration : s.imu_proper_acceleration;
    const core::Vec3& gyro = imu_is_base ? s.base_angular_velocity : s.imu_angular_velocity;
    imu.linear_acceleration = {acc.x(), acc.y(), acc.z()};
    imu.angular_velocity = {gyro.x(), gyro.y(), gyro.z()};
    (void)imu_writer.Write(imu);
    const bool ft_dropped = options.ft_dropout_start >= 0.0 && s.t >= options.ft_dropout_start &&
                            s.t < options.ft_dropout_start + options.ft_dropout_duration;
    for (std::size_t i = 0; i < ft_writers.size() && !ft_dropped; ++i) {
      ft_messages[i]->Set(stamp, s.ft[i]);
      (void)ft_writers[i].Write(ft_messages[i]->message());
    }
    if (log) {
      *log << SimLogLine(simulation) << '\n';
    }
    for (int j = 0; j < model.nq(); ++j) {
      joints.position()[j] = s.q[j];
      joints.velocity()[j] = s.dq[j];
    }
    joints.SetStamp(stamp);
    if (joint_writer.Write(joints.message()) < 0) {
      throw std::runtime_error("wbe sim --dds: cannot publish on " + topics.joint_states);
    }
    if (options.lockstep) {
      dds_sample_info_t info{};
      bool answered = false;
      const bool ok = WaitUntil(
          [&] {
            while (done_reader.Take(&done_sample, &info) == 1) {
              answered = answered || (done_sample->stamp.sec == stamp.sec &&
                                      done_sample->stamp.nanosec == stamp.nanosec);
            }
            return answered;
          },
          options.lockstep_timeout);
      if (!ok) {
        throw std::runtime_error("wbe sim --dds --lockstep: no setpoints on " +
                                 topics.setpoints_done + " for step " + std::to_string(s.step) +
                                 " (t = " + std::to_string(s.t) + " s) within " +
                                 std::to_string(options.lockstep_timeout) + " s");
      }
    } else {
      std::this_thread::sleep_until(wall_start + std::chrono::duration<double>(s.t));
    }
    drain_setpoints();
  }
  if (log) {
    log->flush();
    if (!*log) {
      throw std::runtime_error(options.log + ": write failed");
    }
  }
  const double wall = std::chrono::duration<double>(SteadyClock::now() - wall_start).count();
  std::fprintf(stderr,
               "wbe sim --dds: %s: %lld steps (%.3f s simulated) in %.3f s wall; %llu bad "
               "setpoint messages dropped\n",
               scenario.name.c_str(), static_cast<long long>(simulation.total_steps()),
               scenario.duration, wall, static_cast<unsigned long long>(bad_setpoints));
}

}  // namespace wbe::service
