/// `wbe serve`: the estimation service on DDS (service/dds/serve.hpp, docs/dds.md). Runs until
/// SIGINT or SIGTERM (service/signals.hpp), then saves the tracked F/T offsets when tracking is
/// on and an offsets file is configured (docs/offset_tracking.md), deletes every DDS entity,
/// prints a summary naming the signal and exits 0: stopping is how a service ends, not a
/// failure. A failed save is the one exception: said, and exit status 1 after the summary.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <iostream>
#include <memory>
#include <string>

#include "service/commands.hpp"
#include "service/config.hpp"
#include "service/dds/serve.hpp"
#include "service/realtime.hpp"
#include "service/mcap/recorder.hpp"
#include "service/signals.hpp"

namespace wbe::service {

namespace {

struct ServeOptions {
  std::string config;
  int domain = -1;
  std::string security;  ///< non-empty: overrides dds.security.dir
  bool rt = false;        ///< --rt: dds.realtime.enabled
  int rt_priority = -1;   ///< --rt-priority: dds.realtime.priority
  int cpu = -2;           ///< --cpu: dds.realtime.cpu (-2: not given)
  std::string late_clock;  ///< --late-samples-clock: controller.late_samples.clock
  std::string record;  ///< --record: an MCAP of every wbe topic, from inside the service
};

void RunServe(const ServeOptions& options) {
  const StopSignals signals;  // first, so that a signal during setup is not lost
  Config config = LoadDdsCommandConfig(options.config, options.domain, options.security);
  if (!options.late_clock.empty()) {
    config.controller.late_samples_stamp_clock = options.late_clock == "stamp";
  }
  const core::Model model =
      core::Model::FromUrdfFile(ResolveModelPath(config), MakeModelOptions(config));
  ValidateAgainstModel(config, model);
  if (options.rt) {
    config.dds.realtime.enabled = true;
  }
  if (options.rt_priority > 0) {
    config.dds.realtime.priority = options.rt_priority;
  }
  if (options.cpu >= -1) {
    config.dds.realtime.cpu = options.cpu;
  }
  // Before the participant: Cyclone's threads inherit the policy and the affinity.
  (void)ApplyRealtime(config.dds.realtime, stderr);
  dds::Service service(config, model, stderr);
  std::fprintf(stderr, "wbe serve: %s on DDS domain %d%s: inputs %s, %s, %s..., outputs under %s\n",
               model.robot_name().c_str(), config.dds.domain_id,
               config.dds.security_dir.empty() ? "" : " (secured)",
               service.topics().joint_states.c_str(), service.topics().imu.c_str(),
               (config.dds.input_prefix + "ft/").c_str(), config.dds.topic_prefix.c_str());
  // --record: a recorder on its own participant and thread (docs/recording.md).
  std::unique_ptr<dds::Participant> record_participant;
  std::unique_ptr<mcap::Recorder> recorder;
  if (!options.record.empty()) {
    record_participant =
        std::make_unique<dds::Participant>(config.dds.domain_id, config.dds.security_dir);
    recorder = std::make_unique<mcap::Recorder>(*record_participant,
                                                mcap::WbeTopics(config, model), options.record);
    std::fprintf(stderr, "wbe serve: recording every wbe topic into %s\n", options.record.c_str());
  }
  std::fflush(stderr);
  service.Run(StopFlag());
  if (recorder) {
    const mcap::RecordCounts r = recorder->Stop();
    std::fprintf(stderr, "wbe serve: recorded %llu messages into %s (%llu bytes, %llu lost)\n",
                 static_cast<unsigned long long>(r.messages), options.record.c_str(),
                 static_cast<unsigned long long>(r.file_bytes),
                 static_cast<unsigned long long>(r.lost));
  }
  // Clean shutdown: persist the tracked offsets (save_offsets does the same on request).
  std::string save_error;
  if (service.offset_tracking()) {
    try {
      const std::filesystem::path file = service.SaveOffsets();
      std::fprintf(stderr, "wbe serve: F/T offsets saved to %s\n", file.c_str());
    } catch (const ConfigError& error) {
      save_error = error.what();
      std::fprintf(stderr, "wbe serve: F/T offsets not saved: %s\n", error.what());
    }
  }
  const dds::ServiceCounters& c = service.counters();
  std::uint64_t dropped = 0;
  for (const std::uint64_t d : c.dropped) {
    dropped += d;
  }
  std::fprintf(stderr,
               "wbe serve: stopped: %s; %llu estimates, %llu samples dropped, %llu estimator "
               "errors, %llu stale events\n",
               SignalName().c_str(), static_cast<unsigned long long>(c.estimates),
               static_cast<unsigned long long>(dropped),
               static_cast<unsigned long long>(c.estimator_errors),
               static_cast<unsigned long long>(c.stale_events));
  // No file configured is a choice (said above), not a failure; a file that cannot be written is.
  if (!save_error.empty() && !config.estimator.offset_tracking.offsets_file.empty()) {
    throw std::runtime_error("F/T offsets not saved: " + save_error);
  }
}

}  // namespace

void AddServeCommand(CLI::App& app) {
  auto options = std::make_shared<ServeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "serve", "Run the estimation service on DDS until SIGINT/SIGTERM (docs/dds.md)");
  cmd->add_option("--config", options->config,
                  "YAML configuration (default: config/icub.yaml, else the embedded copy)");
  cmd->add_option("--domain", options->domain, "DDS domain id (overrides dds.domain_id)")
      ->check(CLI::Range(0, 232));
  cmd->add_option("--security", options->security,
                  "DDS Security: the directory of this participant's identity "
                  "(overrides dds.security.dir; docs/security.md)");
  cmd->add_flag("--rt", options->rt,
                "Ask for SCHED_FIFO, mlockall and the CPU affinity of dds.realtime; a refusal is "
                "said once and the service runs on");
  cmd->add_option("--rt-priority", options->rt_priority,
                  "SCHED_FIFO priority (overrides dds.realtime.priority)")
      ->check(CLI::Range(1, 99));
  cmd->add_option("--cpu", options->cpu, "CPU to pin to, -1: none (overrides dds.realtime.cpu)")
      ->check(CLI::Range(-1, 1023));
  cmd->add_option("--late-samples-clock", options->late_clock,
                  "wall or stamp: the clock of the hold-ramp-zero rule (overrides "
                  "controller.late_samples.clock; stamp for a lock-step plant)")
      ->check(CLI::IsMember({"wall", "stamp"}));
  cmd->add_option("--record", options->record,
                  "Also record every wbe topic into this MCAP file (docs/recording.md)");
  cmd->callback([options] { RunServe(*options); });
}

}  // namespace wbe::service
