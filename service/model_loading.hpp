#pragma once
/// Loading a robot model for a subcommand (setup): resolve the name, parse, check the choices.

#include <optional>
#include <string>
#include <vector>

#include "wbe/core/model.hpp"

namespace wbe::service {

/// What the user asked for on the command line.
struct ModelRequest {
  std::string robot_or_path = "iCubGenova04";  ///< a robot name or a URDF path
  /// F/T sensors to keep as cuts; std::nullopt keeps all of them.
  std::optional<std::vector<std::string>> sensors;
  std::string base_frame;  ///< the floating-base link; empty means the URDF root
};

/// Setup: resolves the robot (resolver::ResolveRobotModel), builds the model, and checks that every
/// requested sensor exists. Throws std::runtime_error / core::ModelError naming the URDF file and
/// the offending sensor or link.
core::Model LoadModel(const ModelRequest& request);

}  // namespace wbe::service
