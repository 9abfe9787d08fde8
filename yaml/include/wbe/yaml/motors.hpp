#pragma once
/// The loader of the shared motor description (config/motors.yaml, docs/config.md "Motors"):
/// motor classes (R, K_t, K_e, N, voltage limit), the coupled groups (eq. 1 shoulder, eq. 3
/// waist, a matrix, or direct), the joints with their own motor class and the default class,
/// into core::ActuationSpec. Read by the plant's actuator file (sim) and by the controller
/// section of the service's configuration, so both use the same numbers.
///
/// Setup: throws ConfigError "file:line:col: key.path: message". Joint names are not checked
/// here (no model): the users check them against theirs.

#include <filesystem>
#include <string>
#include <string_view>

#include "wbe/core/actuation.hpp"
#include "wbe/yaml/config_error.hpp"

namespace wbe::yaml {

core::ActuationSpec LoadMotors(const std::filesystem::path& file);
core::ActuationSpec ParseMotors(std::string_view text, const std::string& source_name);

}  // namespace wbe::yaml
