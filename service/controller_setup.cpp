#include "service/controller_setup.hpp"

#include <memory>
#include <utility>

#include "wbe/core/control_setup.hpp"

namespace wbe::service {

std::vector<core::LimbSpec> LimbSpecs(const Config& config) {
  std::vector<core::LimbSpec> limbs;
  for (const LimbConfig& limb : config.limbs) {
    limbs.push_back({limb.name, limb.joints});
  }
  return limbs;
}

ControllerSetup MakeControllerSetup(const Config& config, const core::Model& /*model*/,
                                    std::vector<core::LimbSpec> limbs) {
  ControllerSetup setup;
  setup.gains = config.controller.gains;
  if (!config.controller.motors) {
    setup.unavailable = "no controller.motors in " + config.source;
    return setup;
  }
  const double period = config.estimator.sample_period;
  auto motors = std::make_shared<const core::ActuationSpec>(*config.controller.motors);
  auto limb_motors = std::make_shared<std::vector<std::shared_ptr<core::LimbMotors>>>(limbs.size());
  setup.factory = [motors, limb_motors, limbs = std::move(limbs), gains = setup.gains, period](
                      std::size_t l, double kd_ref) {
    std::shared_ptr<core::LimbMotors>& m = (*limb_motors)[l];
    if (!m) {
      m = std::make_shared<core::LimbMotors>(core::LimbMotorParams(*motors, limbs[l].joints));
    }
    return core::LimbControlParamsFor(limbs[l].name, limbs[l].joints, *m, gains, kd_ref, period);
  };
  return setup;
}

}  // namespace wbe::service
