#include "service/model_loading.hpp"

#include <algorithm>
#include <set>
#include <stdexcept>

#include "wbe/resolver/resolver.hpp"

namespace wbe::service {
namespace {

std::string JoinAll(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& name : names) {
    text += (text.empty() ? "" : ", ") + name;
  }
  return text.empty() ? "(none)" : text;
}

}  // namespace

core::Model LoadModel(const ModelRequest& request) {
  const std::filesystem::path urdf = resolver::ResolveRobotModel(request.robot_or_path);

  core::ModelOptions options;
  options.base_link = request.base_frame;
  if (request.sensors) {
    std::set<std::string> seen;
    for (const std::string& name : *request.sensors) {
      if (!seen.insert(name).second) {
        throw std::runtime_error("F/T sensor '" + name + "' is selected twice");
      }
    }
    options.sensors = request.sensors;
  }
  core::Model model = core::Model::FromUrdfFile(urdf, options);

  // The model is expected to reject unknown names itself; check again so that a typo can never
  // silently turn a sensor into a rigid joint.
  if (request.sensors) {
    for (const std::string& name : *request.sensors) {
      if (!model.FindSensor(name)) {
        throw std::runtime_error(urdf.string() + ": no F/T sensor '" + name +
                                 "'; the URDF declares: " + JoinAll(model.all_sensor_names()));
      }
    }
  }
  return model;
}

}  // namespace wbe::service
