#pragma once
/// The iCub's limbs as the shipped configuration lists them (config/icub.yaml, `limbs`): what
/// tests and benchmarks of the per-limb view use now that core has no built-in limb table.

#include <filesystem>
#include <vector>

#include "wbe/core/estimator.hpp"

namespace wbe::test {

/// Setup: the `limbs` section of a wbe configuration file (default: the source tree's
/// config/icub.yaml), in file order; throws yaml::ConfigError on a malformed file.
std::vector<core::LimbSpec> LoadLimbs(const std::filesystem::path& config_file);
std::vector<core::LimbSpec> IcubLimbs();

}  // namespace wbe::test
