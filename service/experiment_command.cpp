/// `wbe experiment NAME --out DIR`: registers the subcommand (the work is in experiment.cpp).

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <memory>
#include <system_error>

#include "service/commands.hpp"
#include "service/experiment.hpp"
#include "service/signals.hpp"

namespace wbe::service {

void AddExperimentCommand(CLI::App& app) {
  auto options = std::make_shared<ExperimentOptions>();
  std::string names;
  for (const std::string& n : ExperimentNames()) {
    names += (names.empty() ? "" : ", ") + n;
  }
  CLI::App* cmd = app.add_subcommand(
      "experiment", "Run one of the paper's experiments on the simulated iCub (" + names +
                        "); writes CSV, PNG and summary.json");
  cmd->add_option("name", options->name, "Experiment: " + names)
      ->required()
      ->check(CLI::IsMember(ExperimentNames()));
  cmd->add_option("--out", options->out, "Output directory (created)")->required();
  cmd->add_flag("--quick", options->quick, "Short runs (one seed, fewer pushes, k_d = 0.3 only)");
  cmd->add_flag("!--no-plot", options->plot, "Write CSV and summary.json only");
  cmd->add_option("--actuators", options->actuators,
                  "Actuator YAML (default config/actuators.yaml)");
  cmd->add_option("--seeds", options->seeds, "identify_elbow: noise seeds 1..N")
      ->check(CLI::Range(1, 20));
  cmd->add_option("--kd", options->stiffness, "stiffness: the k_d values [N m/rad]")
      ->check(CLI::Range(0.01, 5.0));
  cmd->add_option("--pushes", options->pushes,
                  "stiffness, torque_tracking: pushes per run (default 10 and 8; --quick 8 and 3)")
      ->check(CLI::Range(3, 100));
  cmd->add_option("--python", options->python, "Python interpreter with matplotlib for plots");
  cmd->add_flag("--dds", options->dds,
                "Run over DDS against a running `wbe serve` (the plant here, lock-step; the "
                "service estimates and runs the controller)");
  cmd->add_option("--config", options->config,
                  "wbe configuration, as given to wbe serve (default: the embedded one)");
  cmd->add_option("--domain", options->domain, "--dds: DDS domain id (overrides the config)")
      ->check(CLI::Range(0, 232));
  cmd->add_option("--security", options->security,
                  "--dds: DDS Security: the directory of this participant's identity "
                  "(overrides dds.security.dir; docs/security.md)");
  cmd->add_option("--dds-timeout", options->dds_timeout,
                  "--dds: seconds to wait for wbe serve (discovery, each step)")
      ->check(CLI::Range(0.1, 600.0));
  cmd->callback([options] {
    // SIGINT/SIGTERM stops the run at the next rig step (StopRequestedError): no summary.json
    // (a stale one is removed, so the directory never looks finished), CSV files possibly
    // partial, exit status 128 + signal.
    const StopSignals signals;
    try {
      (void)RunExperiment(*options);
    } catch (const StopRequestedError& stop) {
      std::error_code ignored;
      std::filesystem::remove(options->out / "summary.json", ignored);
      std::cerr << "wbe experiment " << options->name << ": " << stop.what()
                << " before the end; no summary.json in " << options->out.string() << '\n';
      throw CLI::RuntimeError(ExitStatus(stop.signal()));
    }
    std::cout << "wbe experiment " << options->name << ": wrote " << options->out.string()
              << "/summary.json\n";
  });
}

}  // namespace wbe::service
