#pragma once
/// Finding robot models by name (setup). Part of the applications (the `wbe` program, the tests
/// and benchmarks), not of the installed libraries: wbe::core loads a URDF from a path or a
/// string and never searches. This library compiles the source tree's path in and knows the
/// project-local `.deps/` install, so it is not installed.

#include <filesystem>
#include <string>
#include <vector>

namespace wbe::resolver {

/// The places ResolveRobotModel searches for `<robots dir>/<robot>/model.urdf`, in order:
///   1. $WBE_ROBOTS_PATH (colon-separated directories holding <robot>/model.urdf),
///   2. the project-local install made by scripts/setup.sh (.deps/icub-models/share/iCub/robots,
///      beside the source tree, or beside the executable's ../ directory),
///   3. $CONDA_PREFIX/share/iCub/robots, /usr/local/share/iCub/robots, /usr/share/iCub/robots.
std::vector<std::filesystem::path> RobotSearchDirectories();

/// Resolves a robot name (e.g. "iCubGenova04") or a path to a URDF file. A value that names an
/// existing file, or contains '/' or ends in ".urdf", is a path. Throws std::runtime_error that
/// lists every place searched and how to install the models when nothing is found.
std::filesystem::path ResolveRobotModel(const std::string& robot_or_path);

}  // namespace wbe::resolver
