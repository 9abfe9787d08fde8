/// `wbe replay`: the estimator over a JSONL log (service/replay.hpp, docs/replay.md).

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>

#include "service/commands.hpp"
#include "service/replay.hpp"
#include "service/signals.hpp"

namespace wbe::service {

namespace {

/// Splits comma-separated flag values ("a,b" or repeated flags); an empty value gives an empty
/// list (e.g. --sensors "" uses no sensor).
std::vector<std::string> SplitCommas(const std::vector<std::string>& values) {
  std::vector<std::string> out;
  for (const std::string& value : values) {
    std::size_t start = 0;
    while (start <= value.size()) {
      const std::size_t comma = value.find(',', start);
      const std::size_t end = comma == std::string::npos ? value.size() : comma;
      std::string item = value.substr(start, end - start);
      if (!item.empty()) {
        out.push_back(std::move(item));
      } else if (!value.empty()) {
        throw CLI::ValidationError("an empty name in '" + value + "'");
      }
      if (comma == std::string::npos) {
        break;
      }
      start = comma + 1;
    }
  }
  return out;
}

}  // namespace

void AddReplayCommand(CLI::App& app) {
  struct Flags {
    ReplayOptions options;
    std::string base_frame;
    std::vector<std::string> sensors;
    std::vector<std::string> contacts;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* command = app.add_subcommand(
      "replay",
      "Run the estimator over a JSONL log of samples and write one JSONL estimate per line "
      "(format: docs/replay.md)");
  command->add_option("--model", flags->options.model,
                      "Robot name (e.g. iCubGenova04) or URDF path; default: robot.model of "
                      "the configuration");
  command
      ->add_option("--input", flags->options.input, "Samples, one JSON object per line; - is stdin")
      ->capture_default_str();
  command
      ->add_option("--output", flags->options.output,
                   "Estimates, one JSON object per line; - is stdout")
      ->capture_default_str();
  command->add_option("--config", flags->options.config,
                      "YAML configuration (docs/config.md); flags override it. Without "
                      "--config and --model: config/icub.yaml, else the built-in copy");
  CLI::Option* base_frame = command->add_option(
      "--base-frame", flags->base_frame,
      "Frame the base record describes, root of the Jacobians; default: the URDF root link");
  CLI::Option* sensors = command->add_option(
      "--sensors", flags->sensors,
      "Comma-separated F/T sensors to use; the others are rigid. Default: all in the URDF");
  CLI::Option* contacts = command->add_option(
      "--contacts", flags->contacts, "Comma-separated contact frames, one per sub-model");

  command->add_flag("--track-offsets", flags->options.track_offsets,
                    "Track the F/T offsets online (estimator.offset_tracking; in order) and add "
                    "ft_offsets and ft_offset_status to each line");
  command->add_flag("--locate", flags->options.locate,
                    "Contact localisation: \"located_contacts\" per line (docs/localisation.md)");

  command->callback([flags, base_frame, sensors, contacts]() {
    ReplayOptions options = flags->options;
    if (base_frame->count() > 0) {
      options.base_frame = flags->base_frame;
    }
    if (sensors->count() > 0) {
      options.sensors = SplitCommas(flags->sensors);
    }
    if (contacts->count() > 0) {
      options.contacts = SplitCommas(flags->contacts);
    }
    options.progress = isatty(STDERR_FILENO) != 0;
    // SIGINT/SIGTERM: stop between chunks; the lines written are complete, the summary says
    // "stopped by SIGINT", the exit status is 128 + signal.
    const StopSignals signals;
    const int code = RunReplayCommand(options, std::cerr);
    if (code != 0) {
      throw CLI::RuntimeError(code);  // diagnostics already printed
    }
  });
}

}  // namespace wbe::service
