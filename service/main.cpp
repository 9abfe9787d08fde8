/// `wbe`: the whole-body estimation command-line program. Each subcommand registers itself from
/// its own file (see commands.hpp); this file only wires them up and turns errors into exit codes.

#include <exception>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "service/commands.hpp"

namespace {

/// Exit code for every error: bad usage, a model that cannot be found or loaded, bad input.
constexpr int kErrorExit = 2;

int Run(int argc, char** argv) {
  CLI::App app{"wbe: whole-body estimation for the iCub humanoid", "wbe"};
  app.require_subcommand(1);
  app.failure_message([](const CLI::App* /*app*/, const CLI::Error& error) {
    return "wbe: error: " + std::string(error.what()) + "\nRun with --help for more information.\n";
  });

  wbe::service::AddModelInfoCommand(app);
  wbe::service::AddReplayCommand(app);
  wbe::service::AddSimCommand(app);
  wbe::service::AddServeCommand(app);
  wbe::service::AddEchoCommand(app);
  wbe::service::AddExperimentCommand(app);
  wbe::service::AddRecordCommand(app);
  // Registration point: one Add<Name>Command per subcommand, each in its own file and declared
  // in commands.hpp. Still to come: serve, echo, experiment.

  // Name the commands when the first word is not one of them (CLI11 only says one is required).
  std::string commands;
  bool known = false;
  for (const CLI::App* command : app.get_subcommands([](CLI::App*) { return true; })) {
    commands += (commands.empty() ? "" : ", ") + command->get_name();
    known = known || (argc > 1 && command->check_name(argv[1]));
  }
  if (argc < 2 || (argv[1][0] != '-' && !known)) {
    std::cerr << "wbe: error: "
              << (argc < 2 ? std::string("no command given")
                           : "unknown command '" + std::string(argv[1]) + "'")
              << "; the commands are: " << commands << "\nRun with --help for more information.\n";
    return kErrorExit;
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& error) {
    return error.get_exit_code();  // the command printed its own diagnostics
  } catch (const CLI::ParseError& error) {
    const int code = app.exit(error);  // prints help, or the usage error
    return code == 0 ? 0 : kErrorExit;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const std::exception& error) {
    std::cerr << "wbe: error: " << error.what() << '\n';
  } catch (...) {
    std::cerr << "wbe: error: unknown exception\n";
  }
  return kErrorExit;
}
