#pragma once
/// What `wbe sim` and `wbe sim --dds` load before they step the plant (service/sim_command.cpp).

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

}  // namespace wbe::service
