/// `wbe record`: wbe's topics from a DDS domain into an MCAP file, as rosbag2 records them
/// (service/mcap/recorder.hpp, docs/recording.md). Runs for --duration or until SIGINT/SIGTERM.

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include "service/commands.hpp"
#include "service/config.hpp"
#include "service/mcap/recorder.hpp"
#include "service/mcap/ros2_messages.hpp"
#include "service/signals.hpp"

namespace wbe::service {

namespace {

struct RecordOptions {
  std::string out;
  std::string config;
  std::vector<std::string> topics;
  double duration = 0.0;
  int domain = -1;
  std::string security;  ///< non-empty: overrides dds.security.dir
};

void RunRecord(const RecordOptions& options) {
  const StopSignals signals;
  Config config = LoadDdsCommandConfig(options.config, options.domain, options.security);
  const core::Model model =
      core::Model::FromUrdfFile(ResolveModelPath(config), MakeModelOptions(config));
  ValidateAgainstModel(config, model);
  std::vector<mcap::RecordTopic> topics =
      mcap::FilterTopics(mcap::WbeTopics(config, model), options.topics);
  if (topics.empty()) {
    throw std::runtime_error("--topics: no wbe topic matches");
  }
  const dds::Participant participant(config.dds.domain_id, config.dds.security_dir);
  mcap::Recorder recorder(participant, topics, options.out);
  std::fprintf(stderr, "wbe record: %zu topics on DDS domain %d into %s\n", topics.size(),
               config.dds.domain_id, options.out.c_str());
  std::fflush(stderr);
  const auto start = std::chrono::steady_clock::now();
  while (!StopRequested()) {
    if (options.duration > 0.0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >=
            options.duration) {
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const mcap::RecordCounts counts = recorder.Stop();
  std::fprintf(stderr,
               "wbe record: %s: %llu messages, %llu CDR bytes, %llu bytes written, %llu lost\n",
               StopRequested() ? ("stopped by " + SignalName()).c_str() : "done",
               static_cast<unsigned long long>(counts.messages),
               static_cast<unsigned long long>(counts.bytes),
               static_cast<unsigned long long>(counts.file_bytes),
               static_cast<unsigned long long>(counts.lost));
}

}  // namespace

void AddRecordCommand(CLI::App& app) {
  auto options = std::make_shared<RecordOptions>();
  CLI::App* cmd = app.add_subcommand(
      "record", "Record wbe's DDS topics into an MCAP file as rosbag2 does (docs/recording.md)");
  cmd->add_option("--out", options->out, "MCAP file to write")->required();
  cmd->add_option("--config", options->config,
                  "YAML configuration: topics and sensors (default: config/icub.yaml, else the "
                  "embedded copy)");
  cmd->add_option("--topics", options->topics,
                  "ROS topic patterns to record (fnmatch, e.g. '/wbe/*'); default: all");
  cmd->add_option("--duration", options->duration, "Seconds to record; 0: until SIGINT/SIGTERM")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--domain", options->domain, "DDS domain id (overrides dds.domain_id)")
      ->check(CLI::Range(0, 232));
  cmd->add_option("--security", options->security,
                  "DDS Security: the directory of this participant's identity "
                  "(overrides dds.security.dir; docs/security.md)");
  cmd->callback([options] { RunRecord(*options); });
}

}  // namespace wbe::service
