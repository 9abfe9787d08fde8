#pragma once
/// The setup every `wbe replay` front end shares (the JSONL loop in replay.cpp, the MCAP one in
/// replay_mcap.cpp): the configuration with the flags applied, the model, the estimator's
/// options. Setup: throws ReplayError, ConfigError, core::ModelError with context.

#include <memory>
#include <string>
#include <vector>

#include "service/config.hpp"
#include "service/replay.hpp"
#include "wbe/core/estimator.hpp"
#include "wbe/core/model.hpp"

namespace wbe::service {

/// Everything one run needs, built at setup.
struct ReplaySetup {
  Config config;
  std::unique_ptr<core::Model> model;
  core::EstimatorOptions estimator_options;  ///< imu_frame: the base frame (JSONL's `base`)
  bool sequential = false;
  std::string sequential_reason;
  std::vector<std::string> notes;  ///< printed once on stderr
};

/// Setup: flags over the configuration, names checked against the URDF, the model built.
ReplaySetup SetupReplay(const ReplayOptions& options);

}  // namespace wbe::service
