#pragma once
/// `wbe experiment NAME --out DIR`: the paper's experiments (Sec. IV, Fig. 6-10, Table I) on the
/// in-process plant (sim::Simulation) with core::EstimationCycle and core::ControlCycle in the
/// loop at 1 kHz, as `wbe serve` runs them. Each writes CSV files, summary.json and (through scripts/plot_experiment.py) PNG
/// figures into DIR. See docs/experiments.md.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "wbe/core/control.hpp"
#include "wbe/core/control_setup.hpp"

namespace wbe::sim {
struct ActuatorConfig;  // wbe/sim/actuators.hpp (wbe::sim is private to wbe_service)
}

namespace wbe::service {

struct ExperimentOptions {
  std::string name;            ///< identify_elbow, lowpass_regulator, torque_tracking, stiffness
  std::filesystem::path out;   ///< output directory (created)
  bool quick = false;          ///< shorter runs (ctest): fewer seeds, pushes and stiffnesses
  bool plot = true;            ///< run the plot script after writing the CSV files
  std::string actuators;       ///< actuator YAML; empty = config/actuators.yaml (cwd, then source)
  int seeds = 3;               ///< identification trials (noise seeds 1..seeds)
  std::vector<double> stiffness;  ///< k_d values [N m/rad]; empty = {0.1, 0.3, 0.6} (quick {0.3})
  int pushes = 0;  ///< stiffness, torque_tracking: pushes per run; 0 = default (10/8, quick 8/3)
  std::string python;          ///< interpreter for the plots; empty = auto
  /// Over DDS: the plant here, lock-step, against a running `wbe serve` that estimates and
  /// runs the controller (docs/experiments.md, "Over DDS").
  bool dds = false;
  std::string config;          ///< wbe configuration (its dds section and limbs); empty: default
  int domain = -1;             ///< >= 0 overrides dds.domain_id
  std::string security;        ///< non-empty: overrides dds.security.dir
  double dds_timeout = 10.0;   ///< [s] to wait for the service (discovery, each step)
};

/// The experiment names, in documentation order.
const std::vector<std::string>& ExperimentNames();

/// Setup-level: runs one experiment, writes its files and returns summary.json's content.
/// Throws std::runtime_error naming the experiment/file on failure (unknown name, a plant or
/// estimator error during the run, an unwritable output directory).
nlohmann::ordered_json RunExperiment(const ExperimentOptions& options);

/// The plant's config/actuators.yaml under the working directory if it exists, else in the
/// source tree (the experiments' plant; the controllers come from config.controller).
std::filesystem::path DefaultActuatorFile();

// LimbMotors, LimbMotorParams and LimbImpedanceParams live in core (wbe/core/control_setup.hpp),
// built from the shared motor description (core::ActuationSpec), not the plant's file.
using core::LimbImpedanceParams;
using core::LimbMotorParams;
using core::LimbMotors;

}  // namespace wbe::service
