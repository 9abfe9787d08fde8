#pragma once
/// `wbe sim --dds`: the Bullet plant on DDS (service/sim_dds.cpp, docs/dds.md "wbe sim --dds").
/// Publishes the robot's inputs on the topics a robot bridge would (dds.input_prefix) and
/// applies the setpoints `wbe serve` publishes. Real time, or lock-step: step k+1 starts only
/// once the setpoints answering step k's sample have arrived (setpoints_done carries its
/// stamp).

#include <string>

#include "service/config.hpp"

namespace wbe::sim {
class Simulation;
}

namespace wbe::service {

/// One `wbe sim` log line for the simulation's current sample: the replay input record plus
/// "sensors" and "truth" (docs/sim.md), without the newline. Setup-grade (allocates).
std::string SimLogLine(const sim::Simulation& simulation);

struct SimDdsOptions {
  std::string scenario;       ///< scenario YAML
  std::string config;         ///< wbe config (dds section, limbs, imu frame); empty: default
  std::string model;          ///< overrides the scenario's model
  std::string actuators;      ///< overrides the scenario's actuators
  double duration = 0.0;      ///< > 0 overrides the scenario's
  int domain = -1;            ///< >= 0 overrides dds.domain_id
  std::string security;       ///< non-empty: overrides dds.security.dir
  bool lockstep = false;
  std::string log;            ///< non-empty: also write the `wbe sim` log (with truth) here
  /// F/T dropout [s]: no F/T sample is published for start <= t < start + duration (a fault
  /// for the scenario suite); start < 0: none.
  double ft_dropout_start = -1.0;
  double ft_dropout_duration = 0.0;
  double lockstep_timeout = 10.0;  ///< [s] to wait for wbe serve at each step
  /// --min-readers: readers each input writer must match before step 0 (the service and any
  /// recorder that must hold every step).
  int min_readers = 1;
  /// --start-wait (real time): seconds to wait for them before publishing anyway.
  double start_wait = 5.0;
  /// --rt, --rt-priority, --cpu: SCHED_FIFO (and a CPU) for the plant's threads, so that its
  /// 1 kHz pacing does not wait for a CPU (docs/sim.md, "Pacing"); no memory locking.
  RealtimeConfig realtime{false, 20, -1, false};
};

/// Setup errors (files, names) throw with the file and key; a lock-step timeout throws naming
/// the step and the topic waited on.
void RunSimDds(const SimDdsOptions& options);

}  // namespace wbe::service
