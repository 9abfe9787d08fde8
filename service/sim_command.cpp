/// `wbe sim`: runs a scenario on the Bullet plant and logs one JSON line per sample in the replay
/// input format (shared/spec/replay-format.md) plus the truth (see docs/sim.md).

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "service/commands.hpp"
#include "service/sim_bridge.hpp"
#include "service/model_loading.hpp"
#include "service/signals.hpp"
#include "service/sim_setup.hpp"
#include "wbe/sim/simulation.hpp"

namespace wbe::service {

namespace {

using nlohmann::ordered_json;

struct SimOptions {
  std::string scenario;
  std::string log;
  std::string truth_log;
  std::string model;
  std::string actuators;
  double duration = 0.0;
  bool fast = false;
  bool realtime = false;
};

ordered_json Vector(const Eigen::Ref<const core::VecX>& v) {
  ordered_json a = ordered_json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    a.push_back(v[i]);
  }
  return a;
}

ordered_json JointMap(const core::Model& model, const core::VecX& v) {
  ordered_json o = ordered_json::object();
  for (int j = 0; j < model.nq(); ++j) {
    o[model.joints()[j].name] = v[j];
  }
  return o;
}

ordered_json MotorMap(const std::vector<std::string>& names, const core::VecX& v) {
  ordered_json o = ordered_json::object();
  for (std::size_t k = 0; k < names.size(); ++k) {
    o[names[k]] = v[static_cast<Eigen::Index>(k)];
  }
  return o;
}

/// The replay input record of one sample.
ordered_json InputRecord(const sim::Simulation& simulation) {
  const core::Model& model = simulation.model();
  const sim::SimSample& s = simulation.sample();
  ordered_json line;
  line["t"] = s.t;
  line["q"] = JointMap(model, s.q);
  line["dq"] = JointMap(model, s.dq);
  line["ddq"] = JointMap(model, s.ddq);
  line["base"] = {{"proper_acceleration", Vector(s.base_proper_acceleration)},
                  {"angular_velocity", Vector(s.base_angular_velocity)},
                  {"angular_acceleration", Vector(s.base_angular_acceleration)}};
  ordered_json ft = ordered_json::object();
  for (std::size_t i = 0; i < model.sensors().size(); ++i) {
    ft[model.sensors()[i].name] = Vector(s.ft[i]);
  }
  line["ft"] = ft;
  return line;
}

/// Measurements outside the replay format.
ordered_json SensorRecord(const sim::Simulation& simulation) {
  const core::Model& model = simulation.model();
  const sim::SimSample& s = simulation.sample();
  ordered_json out;
  out["imu"] = {{"frame", model.frames()[simulation.imu_frame()].name},
                {"proper_acceleration", Vector(s.imu_proper_acceleration)},
                {"angular_velocity", Vector(s.imu_angular_velocity)}};
  if (simulation.actuators() != nullptr) {
    out["motor_encoders"] = MotorMap(simulation.actuators()->motor_names(), s.motor_encoder);
  }
  return out;
}

ordered_json TruthRecord(const sim::Simulation& simulation) {
  const core::Model& model = simulation.model();
  const sim::SimSample& s = simulation.sample();
  const sim::PlantTruth& truth = simulation.truth();
  ordered_json out;
  out["q"] = JointMap(model, truth.q);
  out["dq"] = JointMap(model, truth.dq);
  out["ddq"] = JointMap(model, truth.ddq);
  out["joint_torques"] = JointMap(model, truth.tau);
  out["external_joint_torques"] = JointMap(model, truth.tau_external);
  ordered_json ft = ordered_json::object();
  for (std::size_t i = 0; i < model.sensors().size(); ++i) {
    ft[model.sensors()[i].name] = Vector(truth.ft[i]);
  }
  out["ft"] = ft;
  // The sensor model's offsets (constant + drift + random walk, no white noise): the truth an
  // offset tracker is compared with (replay --track-offsets' "ft_offsets").
  ordered_json ft_offsets = ordered_json::object();
  for (std::size_t i = 0; i < model.sensors().size(); ++i) {
    ft_offsets[model.sensors()[i].name] = Vector(s.ft_offset[i]);
  }
  out["ft_offsets"] = ft_offsets;
  const core::Transform& X = truth.X_world_base;
  const Eigen::Quaterniond quat(X.R);
  out["base"] = {{"frame", model.base_link()},
                 {"position", Vector(X.p)},
                 {"orientation_xyzw", {quat.x(), quat.y(), quat.z(), quat.w()}},
                 {"linear_velocity", Vector(truth.base_linear_velocity)},
                 {"angular_velocity", Vector(truth.base_angular_velocity)},
                 {"proper_acceleration", Vector(truth.base_proper_acceleration)},
                 {"angular_acceleration", Vector(truth.base_angular_acceleration)}};
  ordered_json external = ordered_json::object();
  for (std::size_t k = 0; k < simulation.truth_frames().size(); ++k) {
    external[model.frames()[simulation.truth_frames()[k]].name] = Vector(s.external_wrench[k]);
  }
  out["contact_wrenches"] = external;
  out["base_wrench"] = Vector(truth.base_wrench);
  ordered_json contacts = ordered_json::array();
  for (int b = 0; b < model.nbodies(); ++b) {
    if (truth.in_contact[b]) {
      contacts.push_back(
          {{"frame", model.bodies()[b].name}, {"wrench", Vector(truth.contact_wrench[b])}});
    }
  }
  out["contacts"] = contacts;
  ordered_json pushes = ordered_json::array();
  for (std::size_t p = 0; p < simulation.scenario().pushes.size(); ++p) {
    const sim::Push& push = simulation.scenario().pushes[p];
    pushes.push_back({{"frame", push.frame.name},
                      {"wrench", Vector(s.push_wrench[p])},
                      {"point", Vector(push.point)},
                      {"force", Vector(s.push_wrench[p].head<3>())}});
  }
  out["pushes"] = pushes;
  if (!simulation.pokes().empty()) {
    // The poke of this step (docs/localisation.md): its link, point and force, link frame.
    if (s.poke >= 0) {
      const sim::DrawnPoke& poke = simulation.pokes()[static_cast<std::size_t>(s.poke)];
      out["poke"] = {{"index", s.poke},
                     {"link", model.frames()[poke.link].name},
                     {"point", Vector(poke.point)},
                     {"force", Vector(s.poke_force)},
                     {"normal", Vector(poke.normal)}};
    } else {
      out["poke"] = nullptr;
    }
  }
  if (const sim::Actuators* actuators = simulation.actuators()) {
    const auto& names = actuators->motor_names();
    out["actuators"] = {{"voltage", MotorMap(names, s.voltage)},
                        {"current", MotorMap(names, s.current)},
                        {"rotor_angle", MotorMap(names, s.rotor_angle)},
                        {"rotor_velocity", MotorMap(names, s.rotor_velocity)},
                        {"spring_torque", JointMap(model, s.spring_torque)},
                        {"transmission_position", JointMap(model, s.transmission_position)}};
  }
  return out;
}

std::ostream& OpenOutput(const std::string& path, std::unique_ptr<std::ofstream>* holder) {
  if (path == "-") {
    return std::cout;
  }
  *holder = std::make_unique<std::ofstream>(path, std::ios::binary);
  if (!**holder) {
    throw std::runtime_error(path + ": cannot open for writing");
  }
  return **holder;
}

void RunSim(const SimOptions& options) {
  // First, so that a signal during setup is not lost; the loop stops at the next step.
  const StopSignals signals;
  const SimSetup setup =
      LoadSimSetup(options.scenario, options.model, options.actuators, options.duration);
  const sim::Scenario& scenario = setup.scenario;
  const std::optional<sim::ActuatorConfig>& actuators = setup.actuators;
  const core::Model& model = setup.model;
  sim::Simulation simulation(model, scenario, actuators ? &*actuators : nullptr);

  std::unique_ptr<std::ofstream> log_file;
  std::unique_ptr<std::ofstream> truth_file;
  std::ostream& log = OpenOutput(options.log, &log_file);
  std::ostream* truth_log =
      options.truth_log.empty() ? nullptr : &OpenOutput(options.truth_log, &truth_file);

  const auto wall_start = std::chrono::steady_clock::now();
  std::int64_t steps = 0;
  while (!simulation.done() && !StopRequested()) {
    StepOrThrow(simulation, options.scenario);
    ++steps;
    const sim::SimSample& s = simulation.sample();
    if (s.step % scenario.log_every != 0) {
      continue;
    }
    ordered_json line = InputRecord(simulation);
    if (truth_log != nullptr) {
      ordered_json extra;
      extra["t"] = s.t;
      extra["sensors"] = SensorRecord(simulation);
      extra["truth"] = TruthRecord(simulation);
      WriteLogLine(*truth_log, extra.dump(), options.realtime);
    } else {
      line["sensors"] = SensorRecord(simulation);
      line["truth"] = TruthRecord(simulation);
    }
    WriteLogLine(log, line.dump(), options.realtime);
    if (options.realtime) {
      std::this_thread::sleep_until(wall_start + std::chrono::duration<double>(s.t));
    }
  }
  log.flush();
  if (!log) {
    throw std::runtime_error(options.log + ": write failed");
  }
  if (truth_log != nullptr && !truth_log->flush()) {
    throw std::runtime_error(options.truth_log + ": write failed");
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  if (StopRequested()) {
    std::cerr << StoppedSummary("wbe sim", simulation, steps, wall) << '\n';
    throw CLI::RuntimeError(ExitStatus());
  }
  std::cerr << "wbe sim: " << scenario.name << ": " << simulation.total_steps() << " steps ("
            << scenario.duration << " s simulated) in " << wall << " s wall, "
            << (wall > 0.0 ? static_cast<double>(simulation.total_steps()) / wall : 0.0)
            << " steps/s\n";
}

}  // namespace

SimSetup LoadSimSetup(const std::string& scenario_file, const std::string& model,
                      const std::string& actuators, double duration) {
  sim::Scenario scenario = sim::LoadScenario(scenario_file);
  if (duration > 0.0) {
    scenario.duration = duration;
  }
  ModelRequest request;
  if (!model.empty()) {
    request.robot_or_path = model;
  } else if (!scenario.model.empty()) {
    request.robot_or_path = scenario.model;
  }
  SimSetup setup{std::move(scenario), LoadModel(request), std::nullopt};
  if (setup.scenario.actuators_enabled) {
    const std::filesystem::path file = actuators.empty() ? setup.scenario.actuators
                                                         : std::filesystem::path(actuators);
    setup.actuators = sim::LoadActuatorConfig(file, setup.model);
  }
  return setup;
}

void StepOrThrow(sim::Simulation& simulation, const std::string& scenario_file) {
  const core::Status status = simulation.Step();
  if (status != core::Status::kOk) {
    throw std::runtime_error(scenario_file + ": simulation step " +
                             std::to_string(simulation.sample().step) +
                             " failed: " + std::string(core::ToString(status)));
  }
}

void WriteLogLine(std::ostream& out, std::string&& line, bool flush) {
  line += '\n';
  out.write(line.data(), static_cast<std::streamsize>(line.size()));
  if (flush) {
    out.flush();
  }
}

std::string StoppedSummary(const std::string& who, const sim::Simulation& simulation,
                           std::int64_t steps, double wall) {
  std::ostringstream text;
  text << who << ": " << simulation.scenario().name << ": stopped by " << SignalName()
       << " after " << steps << " steps (" << (steps > 0 ? simulation.sample().t : 0.0)
       << " s of " << simulation.scenario().duration << " s simulated) in " << wall
       << " s wall";
  return text.str();
}

std::string SimLogLine(const sim::Simulation& simulation) {
  ordered_json line = InputRecord(simulation);
  line["sensors"] = SensorRecord(simulation);
  line["truth"] = TruthRecord(simulation);
  return line.dump();
}

void AddSimCommand(CLI::App& app) {
  auto options = std::make_shared<SimOptions>();
  CLI::App* cmd = app.add_subcommand(
      "sim", "Run a scenario on the Bullet iCub plant and log samples (replay input + truth)");
  cmd->add_option("--scenario", options->scenario, "Scenario YAML file (config/scenarios/*.yaml)")
      ->required();
  cmd->add_option("--log", options->log,
                  "Output JSON lines ('-' for stdout); with --dds optional, the same lines");
  // --dds: publish on DDS instead of logging (service/sim_dds.cpp, docs/dds.md).
  auto dds = std::make_shared<SimDdsOptions>();
  auto use_dds = std::make_shared<bool>(false);
  CLI::Option* dds_flag = cmd->add_flag("--dds", *use_dds,
                                        "Publish the sensors on DDS and apply the setpoints of "
                                        "wbe serve instead of logging (docs/dds.md)");
  CLI::Option* lockstep_flag = cmd->add_flag("--lockstep", dds->lockstep,
                "With --dds: wait for the setpoints answering step k before step k+1")
      ->needs(dds_flag);
  cmd->add_option("--lockstep-timeout", dds->lockstep_timeout,
                  "With --lockstep: seconds to wait for wbe serve (discovery, each step)")
      ->check(CLI::Range(0.1, 600.0))
      ->needs(dds_flag);
  cmd->add_option("--min-readers", dds->min_readers,
                  "With --dds: start when each input topic has this many matched readers (the "
                  "service plus recorders or viewers that must see step 0)")
      ->check(CLI::Range(1, 64))
      ->needs(dds_flag);
  cmd->add_option("--start-wait", dds->start_wait,
                  "With --dds, real time: seconds to wait for wbe serve (and --min-readers) "
                  "before publishing anyway")
      ->check(CLI::Range(0.0, 600.0))
      ->needs(dds_flag)
      ->excludes(lockstep_flag);
  cmd->add_option("--config", dds->config, "With --dds: the wbe configuration (dds section)")
      ->needs(dds_flag);
  cmd->add_option("--domain", dds->domain, "With --dds: DDS domain id (overrides dds.domain_id)")
      ->check(CLI::Range(0, 232))
      ->needs(dds_flag);
  cmd->add_option("--security", dds->security,
                  "With --dds: DDS Security: the directory of this participant's identity "
                  "(overrides dds.security.dir; docs/security.md)")
      ->needs(dds_flag);
  cmd->add_flag("--rt", dds->realtime.enabled,
                "With --dds: ask for SCHED_FIFO for the plant's threads (steady 1 kHz pacing); a "
                "refusal is said once and the plant runs on")
      ->needs(dds_flag);
  cmd->add_option("--rt-priority", dds->realtime.priority, "With --rt: the SCHED_FIFO priority")
      ->check(CLI::Range(1, 99))
      ->needs(dds_flag);
  cmd->add_option("--cpu", dds->realtime.cpu, "With --rt: the CPU to pin to, -1: none")
      ->check(CLI::Range(-1, 1023))
      ->needs(dds_flag);
  auto ft_dropout = std::make_shared<std::vector<double>>();
  cmd->add_option("--ft-dropout", *ft_dropout,
                  "With --dds: publish no F/T sample for START <= t < START + DURATION [s] "
                  "(a fault for tests)")
      ->expected(2)
      ->delimiter(',')
      ->type_name("START,DURATION")
      ->needs(dds_flag);
  cmd->add_option("--model", options->model,
                  "Robot name or URDF path (overrides the scenario's 'model')");
  cmd->add_option("--actuators", options->actuators,
                  "Actuator YAML (overrides the scenario's 'actuators')");
  cmd->add_option("--truth", options->truth_log,
                  "Write 'truth' and 'sensors' to this file instead of into each log line");
  cmd->add_option("--duration", options->duration, "Override the scenario duration [s]")
      ->check(CLI::PositiveNumber);
  auto* fast = cmd->add_flag("--fast", options->fast, "Run as fast as possible (default)");
  cmd->add_flag("--realtime", options->realtime, "Pace the run to the wall clock")->excludes(fast);
  cmd->callback([options, dds, use_dds, ft_dropout] {
    if (*use_dds) {
      if (!ft_dropout->empty()) {
        if (!std::isfinite((*ft_dropout)[0]) || !std::isfinite((*ft_dropout)[1]) ||
            (*ft_dropout)[0] < 0.0 || (*ft_dropout)[1] <= 0.0) {
          throw CLI::ValidationError("--ft-dropout",
                                     "START must be >= 0 and DURATION > 0 (seconds)");
        }
        dds->ft_dropout_start = (*ft_dropout)[0];
        dds->ft_dropout_duration = (*ft_dropout)[1];
      }
      if (!options->truth_log.empty()) {
        throw CLI::ValidationError("--truth", "not with --dds: --log writes truth in each line");
      }
      dds->log = options->log;
      dds->scenario = options->scenario;
      dds->model = options->model;
      dds->actuators = options->actuators;
      dds->duration = options->duration;
      RunSimDds(*dds);
      return;
    }
    if (options->log.empty()) {
      throw CLI::RequiredError("--log");
    }
    RunSim(*options);
  });
}

}  // namespace wbe::service
