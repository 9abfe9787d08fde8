/// The paper's experiments on the simulated iCub (see experiment.hpp, docs/experiments.md).

#include "service/experiment.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "service/config.hpp"
#include "service/experiment_common.hpp"
#include "service/experiment_rig.hpp"
#include "wbe/core/control.hpp"
#include "wbe/sim/actuators.hpp"

#ifndef WBE_SOURCE_DIR
#define WBE_SOURCE_DIR "."
#endif

namespace wbe::service {

namespace experiment {

fs::path FindFile(const std::string& relative) {
  if (fs::exists(relative)) {
    return relative;
  }
  return fs::path(WBE_SOURCE_DIR) / relative;
}

Context LoadContext(const ExperimentOptions& options) {
  Context c;
  c.config = LoadDdsCommandConfig(options.config, options.domain, options.security);
  c.dds = options.dds;
  c.dds_timeout = options.dds_timeout;
  c.model = std::make_unique<core::Model>(
      core::Model::FromUrdfFile(ResolveModelPath(c.config), MakeModelOptions(c.config)));
  ValidateAgainstModel(c.config, *c.model);
  c.estimator = MakeEstimatorOptions(c.config, *c.model);
  const fs::path file =
      options.actuators.empty() ? FindFile("config/actuators.yaml") : fs::path(options.actuators);
  c.actuators = sim::LoadActuatorConfig(file, *c.model);
  return c;
}

/// The right arm's regulator for a commanded stiffness k_d (impedance) or a reference
/// stiffness (torque mode): LimbImpedanceParams over ArmJoints(), from the configuration's
/// controller section (its motor description and impedance rate).
core::LimbControlParams ArmControlParams(const Context& c, double kd_ref, double lowpass_hz) {
  if (!c.config.controller.motors) {
    throw std::runtime_error(c.config.source + ": the experiments' controller needs "
                             "controller.motors (the motor description, docs/config.md)");
  }
  return LimbImpedanceParams("right_arm", ArmJoints(),
                             LimbMotorParams(*c.config.controller.motors, ArmJoints()),
                             kd_ref, lowpass_hz, kDt, c.config.controller.gains.impedance_rate);
}

// --- output helpers --------------------------------------------------------------------------

std::ofstream OpenCsv(const fs::path& file) {
  std::ofstream f(file);
  if (!f) {
    throw std::runtime_error(file.string() + ": cannot open for writing");
  }
  f << std::setprecision(10);
  return f;
}

void WriteSummary(const fs::path& out, const ordered_json& summary) {
  std::ofstream f(out / "summary.json");
  f << summary.dump(2) << '\n';
  if (!f) {
    throw std::runtime_error((out / "summary.json").string() + ": write failed");
  }
}


// --- plotting --------------------------------------------------------------------------------

void Plot(const ExperimentOptions& o) {
  const fs::path script = FindFile("scripts/plot_experiment.py");
  if (!fs::exists(script)) {
    std::cerr << "wbe experiment: no plots: " << script.string() << " not found\n";
    return;
  }
  std::vector<std::string> candidates;
  if (!o.python.empty()) {
    candidates.push_back(o.python);
  } else {
    if (const char* env = std::getenv("WBE_PYTHON")) {
      candidates.emplace_back(env);
    }
    candidates.emplace_back("/usr/bin/python3");  // Debian's, where python3-matplotlib lives
    candidates.emplace_back("python3");
  }
  for (const std::string& python : candidates) {
    const std::string probe = "'" + python + "' -c 'import matplotlib' >/dev/null 2>&1";
    if (std::system(probe.c_str()) != 0) {
      continue;
    }
    const std::string command = "'" + python + "' '" + script.string() + "' " + o.name + " '" +
                                o.out.string() + "'";
    if (std::system(command.c_str()) != 0) {
      std::cerr << "wbe experiment: the plot script failed: " << command << '\n';
    }
    return;
  }
  std::cerr << "wbe experiment: no plots: no Python with matplotlib (tried";
  for (const std::string& p : candidates) {
    std::cerr << ' ' << p;
  }
  std::cerr << "); install python3-matplotlib (Debian) and run: python3 " << script.string()
            << ' ' << o.name << ' ' << o.out.string() << '\n';
}


}  // namespace experiment

using experiment::FindFile;
using experiment::ordered_json;
namespace fs = std::filesystem;
using experiment::Context;
using experiment::LoadContext;
using experiment::IdentifyElbow;
using experiment::LowpassRegulator;
using experiment::TorqueTracking;
using experiment::Stiffness;
using experiment::Plot;
using experiment::WriteSummary;

std::filesystem::path DefaultActuatorFile() { return FindFile("config/actuators.yaml"); }

const std::vector<std::string>& ExperimentNames() {
  static const std::vector<std::string> names = {"identify_elbow", "lowpass_regulator",
                                                 "torque_tracking", "stiffness"};
  return names;
}

ordered_json RunExperiment(const ExperimentOptions& options) {
  const auto& names = ExperimentNames();
  if (std::find(names.begin(), names.end(), options.name) == names.end()) {
    std::string known;
    for (const auto& n : names) {
      known += (known.empty() ? "" : ", ") + n;
    }
    throw std::runtime_error("unknown experiment '" + options.name + "' (experiments: " + known +
                             ")");
  }
  std::error_code ec;
  fs::create_directories(options.out, ec);
  if (ec || !fs::is_directory(options.out)) {
    throw std::runtime_error(options.out.string() + ": cannot create the output directory" +
                             (ec ? ": " + ec.message() : ""));
  }
  const Context context = LoadContext(options);
  ordered_json summary;
  if (options.name == "identify_elbow") {
    summary = IdentifyElbow(context, options);
  } else if (options.name == "lowpass_regulator") {
    summary = LowpassRegulator(context, options);
  } else if (options.name == "torque_tracking") {
    summary = TorqueTracking(context, options);
  } else {
    summary = Stiffness(context, options);
  }
  summary["quick"] = options.quick;
  summary["transport"] = options.dds ? "dds" : "in-process";
  if (options.dds) {
    summary["dds_domain"] = context.config.dds.domain_id;
  }
  WriteSummary(options.out, summary);
  if (options.plot) {
    Plot(options);
  }
  return summary;
}

}  // namespace wbe::service