#include "service/controller_setup.hpp"

#include <exception>
#include <memory>
#include <utility>

#include "service/experiment.hpp"
#include "wbe/sim/actuators.hpp"

namespace wbe::service {

namespace {

/// The regulator's pole, the paper's choice (Sec. IV-B) [Hz].
constexpr double kLowpassHz = 2.0;

}  // namespace

std::vector<core::LimbSpec> LimbSpecs(const Config& config) {
  std::vector<core::LimbSpec> limbs;
  for (const LimbConfig& limb : config.limbs) {
    limbs.push_back({limb.name, limb.joints});
  }
  return limbs;
}

ControllerSetup MakeControllerSetup(const Config& config, const core::Model& model,
                                    std::vector<core::LimbSpec> limbs) {
  ControllerSetup setup;
  std::shared_ptr<const sim::ActuatorConfig> actuators;
  try {
    actuators = std::make_shared<const sim::ActuatorConfig>(
        sim::LoadActuatorConfig(DefaultActuatorFile(), model));
  } catch (const std::exception& error) {
    setup.unavailable = "no actuator description (" + std::string(error.what()) + ")";
    return setup;
  }
  const double period = config.estimator.sample_period;
  auto motors = std::make_shared<std::vector<std::shared_ptr<LimbMotors>>>(limbs.size());
  setup.factory = [&model, actuators, motors, limbs = std::move(limbs), period](
                      std::size_t l, double kd_ref) {
    std::shared_ptr<LimbMotors>& m = (*motors)[l];
    if (!m) {
      m = std::make_shared<LimbMotors>(LimbMotorParams(model, *actuators, limbs[l].joints));
    }
    return LimbImpedanceParams(limbs[l].name, limbs[l].joints, *m, kd_ref, kLowpassHz, period);
  };
  return setup;
}

}  // namespace wbe::service
