#pragma once
/// Setup helpers of contact localisation shared by the front ends (wbe replay --locate, wbe
/// serve, the experiment rig): turning it on with the default sub-models, and the startup
/// lines that list what is localised and which links can never be candidates.

#include <string>

#include "service/config.hpp"
#include "wbe/core/locator.hpp"
#include "wbe/core/model.hpp"

namespace wbe::service {

/// Setup: estimator.localisation.enabled = true; when it names no sub-model, every sub-model
/// that does not hold the base link (the base piece is held or carries the other contacts).
void EnableLocalisation(const core::Model& model, Config* config);

/// Setup: one startup line: the localised sub-models, the thresholds, and the links of those
/// sub-models without collision geometry (never candidates).
std::string DescribeLocalisation(const core::Model& model,
                                 const core::LocalisationOptions& options);

}  // namespace wbe::service
