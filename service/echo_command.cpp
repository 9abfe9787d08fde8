/// `wbe echo TOPIC`: subscribes to one wbe topic and prints each sample as one JSON line
/// (docs/dds.md). The type follows from the topic's name.

#include <CLI/CLI.hpp>
#include <chrono>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "service/commands.hpp"
#include "service/config.hpp"
#include "service/dds/serve.hpp"
#include "service/dds/types.hpp"
#include "service/signals.hpp"

namespace wbe::service {

namespace {

using nlohmann::ordered_json;
namespace msg = dds::msg;

struct EchoOptions {
  std::string topic;
  std::string config;
  int domain = -1;
  long count = 0;
  double timeout = 0.0;
  bool best_effort = false;
  std::string security;  ///< non-empty: overrides dds.security.dir
};

std::string Str(const char* s) { return s != nullptr ? s : ""; }

template <class Seq>
ordered_json Doubles(const Seq& seq) {
  ordered_json a = ordered_json::array();
  for (std::uint32_t i = 0; i < seq._length; ++i) {
    a.push_back(seq._buffer[i]);
  }
  return a;
}

ordered_json Strings(const dds_sequence_string& seq) {
  ordered_json a = ordered_json::array();
  for (std::uint32_t i = 0; i < seq._length; ++i) {
    a.push_back(Str(seq._buffer[i]));
  }
  return a;
}

ordered_json Vec(const msg::Vector3& v) { return {v.x, v.y, v.z}; }

ordered_json Header(const msg::Header& h) {
  return {{"stamp", {{"sec", h.stamp.sec}, {"nanosec", h.stamp.nanosec}}},
          {"frame_id", Str(h.frame_id)}};
}

ordered_json ToJson(const msg::Header& m) { return Header(m); }

ordered_json ToJson(const msg::JointState& m) {
  ordered_json j;
  j["header"] = Header(m.header);
  j["name"] = Strings(m.name);
  j["position"] = Doubles(m.position);
  j["velocity"] = Doubles(m.velocity);
  j["effort"] = Doubles(m.effort);
  return j;
}

ordered_json ToJson(const msg::WrenchStamped& m) {
  return {{"header", Header(m.header)},
          {"wrench", {{"force", Vec(m.wrench.force)}, {"torque", Vec(m.wrench.torque)}}}};
}

ordered_json ToJson(const msg::Imu& m) {
  return {{"header", Header(m.header)},
          {"orientation", {m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w}},
          {"angular_velocity", Vec(m.angular_velocity)},
          {"linear_acceleration", Vec(m.linear_acceleration)}};
}

ordered_json ToJson(const msg::Float64MultiArray& m) {
  ordered_json dims = ordered_json::array();
  for (std::uint32_t i = 0; i < m.layout.dim._length; ++i) {
    const msg::MultiArrayDimension& d = m.layout.dim._buffer[i];
    dims.push_back({{"label", Str(d.label)}, {"size", d.size}, {"stride", d.stride}});
  }
  return {{"layout", {{"dim", dims}, {"data_offset", m.layout.data_offset}}},
          {"data", Doubles(m.data)}};
}

ordered_json ToJson(const msg::EstimatorStatus& m) {
  ordered_json j;
  j["header"] = Header(m.header);
  j["status_number"] = m.status_number;
  j["estimates_valid"] = m.estimates_valid;
  j["inputs_stale"] = m.inputs_stale;
  j["estimates"] = m.estimates;
  j["stale_events"] = m.stale_events;
  j["deadline_missed"] = m.deadline_missed;
  j["dropped"] = {{"wrong_names", m.dropped_wrong_names},
                  {"wrong_count", m.dropped_wrong_count},
                  {"non_finite", m.dropped_non_finite},
                  {"wrong_length", m.dropped_wrong_length},
                  {"time_backwards", m.dropped_time_backwards},
                  {"unknown_frame", m.dropped_unknown_frame}};
  j["estimator_errors"] = m.estimator_errors;
  j["cycle_time"] = {
      {"last", m.cycle_time_last}, {"mean", m.cycle_time_mean}, {"max", m.cycle_time_max}};
  ordered_json inputs = ordered_json::array();
  for (std::uint32_t i = 0; i < m.inputs._length; ++i) {
    const msg::InputStatus& s = m.inputs._buffer[i];
    inputs.push_back({{"name", Str(s.name)},
                      {"health", Str(s.health)},
                      {"received", s.received},
                      {"dropped", s.dropped},
                      {"age", s.age},
                      {"writers", s.writers}});
  }
  j["inputs"] = inputs;
  ordered_json limbs = ordered_json::array();
  for (std::uint32_t i = 0; i < m.limbs._length; ++i) {
    limbs.push_back({{"name", Str(m.limbs._buffer[i].name)}, {"mode", Str(m.limbs._buffer[i].mode)}});
  }
  j["limbs"] = limbs;
  j["contact_frames"] = Strings(m.contact_frames);
  j["setpoints"] = m.setpoints != nullptr ? m.setpoints : "";
  j["late_samples"] = m.late_samples;
  j["holds"] = m.holds;
  j["ramps"] = m.ramps;
  ordered_json offsets = ordered_json::array();
  for (std::uint32_t i = 0; i < m.ft_offsets._length; ++i) {
    const msg::FtOffsetStatus& o = m.ft_offsets._buffer[i];
    offsets.push_back({{"name", Str(o.name)},
                       {"status", Str(o.status)},
                       {"offset", {o.offset.force.x, o.offset.force.y, o.offset.force.z,
                                   o.offset.torque.x, o.offset.torque.y, o.offset.torque.z}}});
  }
  j["ft_offsets"] = offsets;
  return j;
}

ordered_json ToJson(const msg::Command& m) {
  return {{"request_id", m.request_id}, {"command", Str(m.command)}, {"limb", Str(m.limb)},
          {"mode", Str(m.mode)},        {"gains", Doubles(m.gains)}, {"frames", Strings(m.frames)},
          {"samples", m.samples}};
}

ordered_json ToJson(const msg::CommandReply& m) {
  return {{"request_id", m.request_id}, {"success", m.success}, {"command", Str(m.command)},
          {"reason", Str(m.reason)},    {"result", Str(m.result)}};
}

ordered_json ToJson(const msg::DiagnosticArray& m) {
  ordered_json status = ordered_json::array();
  for (std::uint32_t i = 0; i < m.status._length; ++i) {
    const msg::DiagnosticStatus& s = m.status._buffer[i];
    ordered_json values = ordered_json::array();
    for (std::uint32_t k = 0; k < s.values._length; ++k) {
      values.push_back(
          {{"key", Str(s.values._buffer[k].key)}, {"value", Str(s.values._buffer[k].value)}});
    }
    status.push_back({{"level", s.level},
                      {"name", Str(s.name)},
                      {"message", Str(s.message)},
                      {"hardware_id", Str(s.hardware_id)},
                      {"values", values}});
  }
  return {{"header", Header(m.header)}, {"status", status}};
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

template <class T>
void Echo(const dds::Participant& participant, const std::string& topic, const EchoOptions& o) {
  dds::QosSpec qos;
  qos.reliable = !o.best_effort;
  qos.depth = 64;
  dds::Reader<T> reader(participant, topic, qos);
  dds::WaitSet waitset(participant);
  waitset.Attach(reader);
  dds::Sample<T> sample;
  dds_sample_info_t info{};
  long printed = 0;
  const auto start = std::chrono::steady_clock::now();
  while (!StopRequested()) {
    (void)waitset.Wait(DDS_MSECS(50));
    while (reader.Take(&sample, &info) == 1) {
      ordered_json line;
      line["topic"] = topic;
      line["data"] = ToJson(*sample);
      std::cout << line.dump() << '\n' << std::flush;
      if (o.count > 0 && ++printed >= o.count) {
        return;
      }
    }
    if (o.timeout > 0.0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >
            o.timeout) {
      std::cerr << "wbe echo: " << topic << ": " << printed << " samples in " << o.timeout
                << " s (timeout)\n";
      throw CLI::RuntimeError(printed > 0 || o.count == 0 ? 0 : 1);
    }
  }
}

void RunEcho(const EchoOptions& o) {
  const StopSignals signals;  // first, so that a signal during setup is not lost
  Config config = LoadDdsCommandConfig(o.config, o.domain, o.security);
  // A bare name is taken relative to the topic prefix: `wbe echo status`; `diagnostics` is
  // dds.diagnostics.topic (ROS 2's /diagnostics, outside the prefix).
  std::string topic = o.topic;
  if (topic == "diagnostics") {
    topic = config.dds.diagnostics_topic;
  } else if (topic.rfind("rt/", 0) != 0) {
    topic = config.dds.topic_prefix + topic;
  }
  dds::Participant participant(config.dds.domain_id, config.dds.security_dir);
  const std::string name = topic;
  if (name == config.dds.diagnostics_topic || EndsWith(name, "/diagnostics")) {
    Echo<msg::DiagnosticArray>(participant, topic, o);
  } else if (EndsWith(name, "/status")) {
    Echo<msg::EstimatorStatus>(participant, topic, o);
  } else if (EndsWith(name, "/command")) {
    Echo<msg::Command>(participant, topic, o);
  } else if (EndsWith(name, "/command_reply")) {
    Echo<msg::CommandReply>(participant, topic, o);
  } else if (EndsWith(name, "/setpoints_done")) {
    Echo<msg::Header>(participant, topic, o);
  } else if (EndsWith(name, "/setpoints")) {
    Echo<msg::Float64MultiArray>(participant, topic, o);
  } else if (EndsWith(name, "/joint_states") || EndsWith(name, "/joint_torques") ||
             EndsWith(name, "/external_torques")) {
    Echo<msg::JointState>(participant, topic, o);
  } else if (name.find("/contacts/") != std::string::npos ||
             name.find("/ft/") != std::string::npos || EndsWith(name, "/ft_offsets")) {
    Echo<msg::WrenchStamped>(participant, topic, o);
  } else if (EndsWith(name, "/imu")) {
    Echo<msg::Imu>(participant, topic, o);
  } else {
    throw std::runtime_error(
        "wbe echo: cannot tell the type of topic '" + topic +
        "': expected a wbe topic (status, diagnostics, command, command_reply, setpoints_done, "
        "<limb>/setpoints, <limb>/external_torques, joint_torques, contacts/<frame>, "
        "ft_offsets) or an "
        "input (joint_states, imu, ft/<sensor>)");
  }
}

}  // namespace

void AddEchoCommand(CLI::App& app) {
  auto options = std::make_shared<EchoOptions>();
  CLI::App* cmd = app.add_subcommand(
      "echo", "Print the samples of a wbe DDS topic, one JSON line each (docs/dds.md)");
  cmd->add_option("topic", options->topic,
                  "Topic: a full name (rt/wbe/left_arm/external_torques) or one relative to "
                  "dds.topic_prefix (status)")
      ->required();
  cmd->add_option("--config", options->config, "YAML configuration (for the domain and prefix)");
  cmd->add_option("--domain", options->domain, "DDS domain id (overrides dds.domain_id)")
      ->check(CLI::Range(0, 232));
  cmd->add_option("--count", options->count, "Exit after this many samples (0: run until Ctrl-C)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--timeout", options->timeout,
                  "Exit after this many seconds [s], status 1 if --count was not reached")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--best-effort", options->best_effort,
                "Subscribe best-effort (matches best-effort publishers too)");
  cmd->add_option("--security", options->security,
                  "DDS Security: the directory of this participant's identity "
                  "(overrides dds.security.dir; docs/security.md)");
  cmd->callback([options] { RunEcho(*options); });
}

}  // namespace wbe::service
