#include "fuzz_util.hpp"

#include <memory>

#include "wbe/resolver/resolver.hpp"

namespace wbe::fuzz {

const core::Model& Icub() {
  static const std::unique_ptr<core::Model> model = std::make_unique<core::Model>(
      core::Model::FromUrdfFile(resolver::ResolveRobotModel("iCubGenova04")));
  return *model;
}

}  // namespace wbe::fuzz
