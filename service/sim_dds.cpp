/// `wbe sim --dds`: runs a scenario on the Bullet plant and publishes its sensors over DDS as a
/// robot bridge would: <input_prefix>joint_states (position, velocity), one WrenchStamped per
/// F/T sensor on <input_prefix>ft/<sensor>, and the IMU on <input_prefix>imu. It applies the
/// per-limb setpoints from `wbe serve` (<topic_prefix><limb>/setpoints: one voltage per limb
/// joint, mapped to the motors like the scenario's joint PD). See docs/dds.md.

#include <CLI/CLI.hpp>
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
#include "service/dds/slot_clock.hpp"
#include "service/plant_link.hpp"
#include "service/realtime.hpp"
#include "service/dds/serve.hpp"
#include "service/sim_bridge.hpp"
#include "service/dds/types.hpp"
#include "service/model_loading.hpp"
#include "service/signals.hpp"
#include "service/sim_setup.hpp"
#include "wbe/sim/simulation.hpp"

namespace wbe::service {

namespace {

using SteadyClock = std::chrono::steady_clock;

}  // namespace

void RunSimDds(const SimDdsOptions& options) {
  // First, so that a signal during setup is not lost. A stop (SIGINT/SIGTERM) ends the run at
  // the next step or wait (PollUntil throws StopRequestedError); the summary names the signal,
  // the link's destructor deletes the DDS entities, and the exit status is 128 + signal.
  const StopSignals signals;
  Config config = LoadDdsCommandConfig(options.config, options.domain, options.security);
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
  // --rt before the participant exists: Cyclone's threads inherit the policy.
  (void)ApplyRealtime(options.realtime, stderr, "wbe sim --dds");
  dds::PlantLink link(config, model, imu_frame, imu_is_base);
  core::VecX u_motor = core::VecX::Zero(static_cast<Eigen::Index>(nmotors));

  std::fprintf(stderr, "wbe sim --dds: %s on domain %d, publishing under %s (%s)\n",
               scenario.name.c_str(), config.dds.domain_id, config.dds.input_prefix.c_str(),
               options.lockstep ? "lock-step" : "real time");
  auto wall_start = SteadyClock::now();  // from the first step (set again below)
  std::int64_t steps = 0;
  // Real time: how late each step's sample went out against its slot (wall_start + t - dt),
  // so that a user can tell the plant's pacing from the service's when samples come late.
  std::int64_t late_steps = 0;  ///< published more than one period after their slot
  double worst_late = 0.0;      ///< [s]
  // Real time: a stall of the plant pauses its clock rather than publish a backlog
  // (dds::SlotClock). A plant slower than real time (a sanitized build) so pauses every
  // backlog's worth of periods, i.e. runs as fast as it can. The first stalls are said as they
  // happen, all counted at the end.
  constexpr int kStallsSaid = 10;
  const int backlog = dds::InputQos(config.dds).depth;
  dds::SlotClock slots(SteadyClock::now(), scenario.time_step, backlog);
  const auto pacing = [&] {
    if (!options.lockstep) {
      std::fprintf(stderr,
                   "wbe sim --dds: pacing: %lld of %lld samples published more than one period "
                   "(%.1f ms) late, the worst %.2f ms late; %lld stalls of more than %d "
                   "periods, the clock paused %.1f ms in all\n",
                   static_cast<long long>(late_steps), static_cast<long long>(steps),
                   1e3 * scenario.time_step, 1e3 * worst_late,
                   static_cast<long long>(slots.stalls()), slots.backlog(), 1e3 * slots.paused());
    }
  };
  auto stopped = [&] {
    pacing();
    std::fprintf(stderr, "%s\n",
                 StoppedSummary("wbe sim --dds", simulation, steps,
                                std::chrono::duration<double>(SteadyClock::now() - wall_start)
                                    .count())
                     .c_str());
    return CLI::RuntimeError(ExitStatus());
  };
  if (options.lockstep) {
    // Lock-step needs the service, with discovery complete both ways.
    try {
      link.WaitForService(options.lockstep_timeout, options.min_readers);
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(std::string("wbe sim --dds --lockstep: ") + e.what());
    } catch (const StopRequestedError&) {
      throw stopped();
    }
  } else {
    // Real time: the same wait, bounded, so that the first samples are not published before
    // the service (and --min-readers) matched them (the soaks lost their first 13); without
    // one the plant runs on, as a robot's bridge does, and says so once.
    try {
      link.WaitForService(options.start_wait, options.min_readers);
    } catch (const std::runtime_error& e) {
      std::fprintf(stderr, "wbe sim --dds: %s; publishing anyway\n", e.what());
    } catch (const StopRequestedError&) {
      throw stopped();
    }
  }

  // --log: the same lines as `wbe sim --log` (replay input + sensors + truth), for checking
  // what arrives on DDS against the plant (tests/scenarios).
  std::unique_ptr<std::ofstream> log;
  if (!options.log.empty()) {
    log = std::make_unique<std::ofstream>(options.log, std::ios::binary);
    if (!*log) {
      throw std::runtime_error(options.log + ": cannot open for writing");
    }
  }
  wall_start = SteadyClock::now();
  slots = dds::SlotClock(wall_start, scenario.time_step, backlog);  // step k due at t_k - dt
  while (!simulation.done() && !StopRequested()) {
    if (nmotors > 0) {
      // Joint-space voltages to the motors, as the scenario's PD; added to its own voltages.
      simulation.actuators()->JointToMotor(link.joint_voltages(), u_motor);
      if (simulation.SetMotorVoltages(u_motor) != core::Status::kOk) {
        throw std::runtime_error("wbe sim --dds: cannot apply the setpoints (" +
                                 std::to_string(nmotors) + " motors)");
      }
    }
    StepOrThrow(simulation, options.scenario);
    ++steps;
    const sim::SimSample& s = simulation.sample();
    const bool ft_dropped = options.ft_dropout_start >= 0.0 && s.t >= options.ft_dropout_start &&
                            s.t < options.ft_dropout_start + options.ft_dropout_duration;
    if (log) {
      WriteLogLine(*log, SimLogLine(simulation), !options.lockstep);
    }
    if (!options.lockstep) {
      const std::int64_t stalls = slots.stalls();
      const double late = slots.Late(SteadyClock::now(), s.t - scenario.time_step);
      worst_late = std::max(worst_late, late);
      if (slots.stalls() > stalls && stalls < kStallsSaid) {
        // Rare on a real-time plant (a few in half an hour): said, so that it can be matched
        // with the service's stale events by time.
        std::fprintf(stderr,
                     "wbe sim --dds: %.1f ms behind at t = %.3f s: the plant's clock paused, "
                     "no backlog published%s\n",
                     1e3 * late, s.t,
                     stalls + 1 == kStallsSaid ? " (further stalls are counted, not said)" : "");
      }
      late_steps += late > scenario.time_step ? 1 : 0;
    }
    link.Publish(s, !ft_dropped);
    if (options.lockstep) {
      bool answered = false;
      try {
        answered = link.WaitAnswer(dds::ToStamp(s.t), options.lockstep_timeout);
      } catch (const StopRequestedError&) {
        break;
      }
      if (!answered) {
        throw std::runtime_error("wbe sim --dds --lockstep: no setpoints on " +
                                 link.topics().setpoints_done + " for step " +
                                 std::to_string(s.step) + " (t = " + std::to_string(s.t) +
                                 " s) within " + std::to_string(options.lockstep_timeout) + " s");
      }
    } else {
      std::this_thread::sleep_until(slots.At(s.t));
    }
    link.DrainSetpoints();
  }
  if (log) {
    log->flush();
    if (!*log) {
      throw std::runtime_error(options.log + ": write failed");
    }
  }
  if (StopRequested()) {
    throw stopped();
  }
  const double wall = std::chrono::duration<double>(SteadyClock::now() - wall_start).count();
  pacing();
  std::fprintf(stderr,
               "wbe sim --dds: %s: %lld steps (%.3f s simulated) in %.3f s wall; %llu bad "
               "setpoint messages dropped\n",
               scenario.name.c_str(), static_cast<long long>(simulation.total_steps()),
               scenario.duration, wall, static_cast<unsigned long long>(link.bad_setpoints()));
}

}  // namespace wbe::service
