#pragma once
/// The limbs' controllers of `wbe serve` and the experiment rig, from the configuration: the
/// regulator factory core::ControlCycle calls when a limb's mode changes (docs/dds.md,
/// "Control modes"; docs/experiments.md, "Controllers").

#include <string>

#include "service/config.hpp"
#include "wbe/core/control_cycle.hpp"
#include "wbe/core/model.hpp"

namespace wbe::service {

/// What core::ControlCycle needs to build the limbs' regulators.
struct ControllerSetup {
  core::ControlCycle::ParamsFactory factory;  ///< empty: no controller for any limb
  core::ControllerGains gains;                ///< config.controller.gains
  std::string unavailable;                    ///< why `factory` is empty
};

/// Setup: the regulator factory for `limbs` (LimbSpec per limb) from `config`'s controller
/// section: its motor description (controller.motors) and gains. A configuration without a
/// motor description gives an empty factory and the reason (every limb then has mode off
/// only). `model` is not used beyond the signature's promise that the limbs are its joints.
ControllerSetup MakeControllerSetup(const Config& config, const core::Model& model,
                                    std::vector<core::LimbSpec> limbs);

/// Setup: the configuration's limbs as core::LimbSpec.
std::vector<core::LimbSpec> LimbSpecs(const Config& config);

}  // namespace wbe::service
