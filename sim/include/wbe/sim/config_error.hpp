#pragma once

#include "wbe/yaml/config_error.hpp"

namespace wbe::sim {

/// The one configuration error of wbe (wbe/yaml/config_error.hpp): what() reads
/// "file:line:col: key.path: why".
using ConfigError = yaml::ConfigError;

}  // namespace wbe::sim
