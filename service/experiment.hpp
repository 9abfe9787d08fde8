#pragma once
/// `wbe experiment NAME --out DIR`: the paper's experiments (Sec. IV, Fig. 6-10, Table I) on the
/// in-process plant (sim::Simulation) with core::Estimator and core::LimbController in the loop
/// at 1 kHz. Each writes CSV files, summary.json and (through scripts/plot_experiment.py) PNG
/// figures into DIR. See docs/experiments.md.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "wbe/core/control.hpp"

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
  double dds_timeout = 10.0;   ///< [s] to wait for the service (discovery, each step)
};

/// The experiment names, in documentation order.
const std::vector<std::string>& ExperimentNames();

/// Setup-level: runs one experiment, writes its files and returns summary.json's content.
/// Throws std::runtime_error naming the experiment/file on failure (unknown name, a plant or
/// estimator error during the run, an unwritable output directory).
nlohmann::ordered_json RunExperiment(const ExperimentOptions& options);

// --- controller setup shared by the experiments and `wbe serve` (docs/experiments.md) ---

/// config/actuators.yaml under the working directory if it exists, else in the source tree.
std::filesystem::path DefaultActuatorFile();

/// The physical parameters behind one limb's regulator, from an actuator description.
struct LimbMotors {
  core::MatX T;                     ///< n x n block-diagonal coupling over the joints
  std::vector<std::string> motors;  ///< in T's row order
  core::VecX volts_per_nm;          ///< S = R / (N K_t) [V / (N m)]
  core::VecX damping;               ///< B = N^2 K_t K_e / R at the gear output [N m s/rad]
  core::VecX voltage_limit;         ///< [V]
};

/// Setup: T, S, B and the voltage limits for `joints` (model names, in this order). Throws
/// std::runtime_error naming the actuator file and the joint or group when a joint has no
/// actuator or a group couples a joint of the set with one outside it.
LimbMotors LimbMotorParams(const core::Model& model, const sim::ActuatorConfig& actuators,
                           const std::vector<std::string>& joints);

/// Setup: the regulator for a commanded stiffness kd_ref [N m/rad] (impedance) or a reference
/// stiffness (torque mode). The motors act as velocity sources (back-EMF damping B dominates),
/// so the loop is  T q_dot ~ B^-1 k_p T^-T e ; the decoupling gain k_p = (a / kd_ref) B T T^T
/// (a = 8 /s) makes it  q_dot = (a / kd_ref) e : every joint's impedance settles at the rate a
/// whatever the coupling. Throws std::invalid_argument unless kd_ref is finite and > 0.
core::LimbControlParams LimbImpedanceParams(const std::string& name,
                                            const std::vector<std::string>& joints,
                                            const LimbMotors& motors, double kd_ref,
                                            double lowpass_hz, double sample_period);

}  // namespace wbe::service
