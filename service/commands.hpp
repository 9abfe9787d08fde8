#pragma once
/// The `wbe` subcommands. Each lives in its own service/<name>_command.cpp (part of wbe_service),
/// exposes one Add<Name>Command function declared here, and is registered in service/main.cpp.
///
/// Contract for a subcommand:
///  * Add<Name>Command adds a CLI11 subcommand to `app` with its options and a callback.
///  * The callback does the work (it runs inside CLI::App::parse). It reports failure by
///    throwing: std::exception with a message that names the file/element (main prints
///    "wbe: error: <message>" to stderr and exits 2), or CLI::RuntimeError(code) to exit with
///    `code` silently after printing its own diagnostics.
///  * Normal output goes to stdout; diagnostics to stderr.

namespace CLI {
class App;
}

namespace wbe::service {

/// `wbe model-info`: joints, F/T sensors, sub-models and mass of a robot model (model_info.cpp).
void AddModelInfoCommand(CLI::App& app);

/// `wbe replay`: the estimator over a JSONL log (replay_command.cpp, docs/replay.md).
void AddReplayCommand(CLI::App& app);

/// `wbe sim`: a scenario on the Bullet plant, logged as replay input plus truth (sim_command.cpp,
/// docs/sim.md).
void AddSimCommand(CLI::App& app);

/// `wbe experiment`: the paper's experiments on the simulated iCub (experiment_command.cpp,
/// docs/experiments.md).
void AddExperimentCommand(CLI::App& app);

/// `wbe serve`: the estimation service on DDS (serve_command.cpp, docs/dds.md).
void AddServeCommand(CLI::App& app);

/// `wbe echo TOPIC`: prints a wbe topic in readable form (echo_command.cpp, docs/dds.md).
void AddEchoCommand(CLI::App& app);

/// `wbe record`: wbe's DDS topics into an MCAP file (record_command.cpp, docs/recording.md).
void AddRecordCommand(CLI::App& app);
// Registration point: declare further subcommands here, one per file, and call them from
// service/main.cpp.

}  // namespace wbe::service
