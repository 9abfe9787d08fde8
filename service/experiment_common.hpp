#pragma once
/// Inside `wbe experiment`: what the experiment families (experiment_identify.cpp: Fig. 6-7;
/// experiment_impedance.cpp: Fig. 8-10, Table I), the rig (experiment_rig.cpp, and
/// experiment_dds.cpp over DDS) and the command (experiment.cpp) share. Not a public header.

#include <complex>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <string>

#include <nlohmann/json.hpp>

#include "service/experiment.hpp"
#include "service/experiment_rig.hpp"
#include "wbe/core/control.hpp"

namespace wbe::service::experiment {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kDeg = kPi / 180.0;

/// A file of the source tree: under the working directory if it is there, else in the source
/// tree the program was built from.
fs::path FindFile(const std::string& relative);
/// Setup: configuration, model, actuators and estimator options for `options`.
Context LoadContext(const ExperimentOptions& options);
/// The right arm's regulator for a reference stiffness kd_ref [N m/rad] (impedance) or the
/// torque mode's: LimbImpedanceParams over ArmJoints().
core::LimbControlParams ArmControlParams(const Context& c, double kd_ref, double lowpass_hz);
/// The rig the options ask for: in-process, or over DDS against `wbe serve`.
std::unique_ptr<Rig> MakeRig(const Context& c, const RigSetup& setup);

// --- output helpers ---
std::ofstream OpenCsv(const fs::path& file);
void WriteSummary(const fs::path& out, const ordered_json& summary);
inline double Db(double x) { return 20.0 * std::log10(std::max(x, 1e-300)); }
inline double PhaseDeg(std::complex<double> z) { return std::arg(z) / kDeg; }

// --- the experiments (summary.json's content) ---
ordered_json IdentifyElbow(const Context& c, const ExperimentOptions& o);
ordered_json LowpassRegulator(const Context& c, const ExperimentOptions& o);
ordered_json TorqueTracking(const Context& c, const ExperimentOptions& o);
ordered_json Stiffness(const Context& c, const ExperimentOptions& o);
/// Runs scripts/plot_experiment.py over o.out (a message on stderr when it cannot).
void Plot(const ExperimentOptions& o);

}  // namespace wbe::service::experiment
