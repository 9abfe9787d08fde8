#pragma once
/// What `wbe sim` and `wbe sim --dds` load before they step the plant (service/sim_command.cpp).

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>

#include "wbe/core/model.hpp"
#include "wbe/sim/actuators.hpp"
#include "wbe/sim/scenario.hpp"

namespace wbe::sim {
class Simulation;
}

namespace wbe::service {

/// A scenario with the command line's overrides applied, its robot model and its actuators.
/// Simulation keeps references into it: keep it alive, and unmoved, while the plant runs.
struct SimSetup {
  sim::Scenario scenario;
  core::Model model;
  std::optional<sim::ActuatorConfig> actuators;  ///< none for a passive scenario
};

/// Setup: loads `scenario_file`; a non-empty `model` or `actuators` replaces the scenario's, a
/// `duration` > 0 its duration. Throws with the file, line and key on a bad scenario or actuator
/// file, and the resolver's message for a robot that is not found.
SimSetup LoadSimSetup(const std::string& scenario_file, const std::string& model,
                      const std::string& actuators, double duration);

/// One plant step; a failed step throws naming `scenario_file`, the step and the reason.
void StepOrThrow(sim::Simulation& simulation, const std::string& scenario_file);

/// Writes `line` and a newline to `out` in one write, so a stop between two calls never leaves
/// half a line; flushes when `flush` (a paced run, read while it runs). `line` is consumed.
void WriteLogLine(std::ostream& out, std::string&& line, bool flush);

/// The summary of a run stopped by a signal (service/signals.hpp):
/// "<who>: <scenario>: stopped by SIGINT after N steps (T s of D s simulated) in W s wall",
/// `steps` the steps taken, T the time of the last sample.
std::string StoppedSummary(const std::string& who, const sim::Simulation& simulation,
                           std::int64_t steps, double wall);

}  // namespace wbe::service
