#include "service/dds/serve_commands.hpp"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <filesystem>
#include <optional>
#include <sstream>

#include "service/dds/command_parser.hpp"
#include "service/dds/serve.hpp"
#include "service/dds/serve_offsets.hpp"

namespace wbe::service::dds {

ServeCommands::ServeCommands(const Participant& participant, const Topics& topics,
                             Target target, WaitSet* waitset)
    : target_(std::move(target)),
      reader_(participant, topics.command, CommandQos()),
      reply_writer_(participant, topics.command_reply, CommandQos()) {
  waitset->Attach(reader_);
}

void ServeCommands::Poll(ServeLog* log) {
  dds_sample_info_t info{};
  while (reader_.Take(&sample_, &info) == 1) {
    HandleRequest(*sample_, info.publication_handle, log);
  }
}

void ServeCommands::AfterSample(ServeLog* log) {
  if (target_.cycle.calibration_complete()) {
    FinishCalibration(log);
  }
}

ServeCommands::Handled* ServeCommands::Find(dds_instance_handle_t writer, std::uint64_t id) {
  for (Handled& h : handled_) {
    if (h.writer == writer && h.id == id) {
      return &h;
    }
  }
  return nullptr;
}

void ServeCommands::Send(std::uint64_t id, bool success, ServeLog* log) {
  msg::CommandReply reply{id, success, reply_command_.data(), reply_reason_.data(),
                          reply_result_.data()};
  if (reply_writer_.Write(reply) < 0) {
    log->Line(LogKey::kCommand, "cannot publish the reply to request %" PRIu64, id);
  }
}

void ServeCommands::Reply(std::uint64_t id, const std::string& command, bool success,
                          std::string reason, std::string result, ServeLog* log) {
  reply_command_ = command;
  reply_reason_ = std::move(reason);
  reply_result_ = std::move(result);
  if (Handled* h = Find(request_writer_, id)) {
    h->answered = true;
    h->success = success;
    h->command = reply_command_;
    h->reason = reply_reason_;
    h->result = reply_result_;
  }
  Send(id, success, log);
  if (!success) {
    log->Line(LogKey::kCommand, "command %" PRIu64 " '%s' failed: %s", id, command.c_str(),
              reply_reason_.c_str());
  }
}

void ServeCommands::HandleRequest(const msg::Command& c, dds_instance_handle_t writer,
                                  ServeLog* log) {
  request_writer_ = writer;
  if (const Handled* h = Find(writer, c.request_id)) {
    if (h->answered) {
      reply_command_ = h->command;
      reply_reason_ = h->reason;
      reply_result_ = h->result;
      Send(h->id, h->success, log);
    }
    return;
  }
  if (handled_.size() == kHistory) {
    handled_.pop_front();
  }
  Handled& entry = handled_.emplace_back();
  entry.writer = writer;
  entry.id = c.request_id;
  HandleCommand(c, log);
}

void ServeCommands::FinishCalibration(ServeLog* log) {
  request_writer_ = calibration_writer_;
  try {
    const std::vector<core::Vec6> offsets = target_.cycle.FinishOffsetCalibration();
    std::ostringstream result;
    result << "offsets:\n";
    const core::Model& model = target_.cycle.model();
    for (std::size_t s = 0; s < offsets.size(); ++s) {
      result << "  " << model.sensors()[s].name << ": [";
      for (int i = 0; i < 6; ++i) {
        result << (i ? ", " : "") << offsets[s][i];
      }
      result << "]\n";
    }
    // With tracking on, the tracker restarted from the calibration (EstimationCycle): persist
    // it, so that a restart starts from it too. A failed save is said, the calibration stands.
    ServeOffsets* tracked = target_.offsets;
    if (tracked != nullptr && tracked->enabled() && !tracked->file().empty()) {
      try {
        result << "saved: " << tracked->Save().string() << "\n";
      } catch (const std::exception& error) {
        result << "not saved: " << error.what() << "\n";
        log->Line(LogKey::kCommand, "calibrate_offsets: offsets not saved: %s", error.what());
      }
    }
    Reply(calibration_request_, "calibrate_offsets", true, "", result.str(), log);
  } catch (const std::exception& error) {
    Reply(calibration_request_, "calibrate_offsets", false, error.what(), {}, log);
  }
}

std::string ServeCommands::ConfigYaml() const {
  const Config& config = target_.config;
  const core::Model& model = target_.cycle.model();
  const core::ControlCycle& control = target_.control;
  std::ostringstream y;
  y << "source: " << config.source << "\n";
  y << "robot:\n  model: " << model.source() << "\n  base_frame: " << model.base_link()
    << "\n  sensors: [";
  for (std::size_t s = 0; s < model.sensors().size(); ++s) {
    y << (s ? ", " : "") << model.sensors()[s].name;
  }
  y << "]\nestimator:\n  contacts: [" << JoinNames(target_.contact_names())
    << "]\n  sample_period: " << config.estimator.sample_period
    << "\n  stale_after: " << config.estimator.stale_after << "\nlimbs:\n";
  for (std::size_t l = 0; l < control.size(); ++l) {
    y << "  " << control.limb(l).name << ": {mode: " << core::ToString(control.mode(l))
      << ", joints: [" << JoinNames(control.limb(l).joints) << "]}\n";
  }
  y << "dds:\n  domain_id: " << config.dds.domain_id << "\n  topic_prefix: "
    << config.dds.topic_prefix << "\n  input_prefix: " << config.dds.input_prefix
    << "\n  stale_periods: " << config.dds.stale_periods
    << "\n  status_rate_hz: " << config.dds.status_rate_hz << "\n  qos: {reliability: "
    << (config.dds.reliability == DdsReliability::kReliable ? "reliable" : "best_effort")
    << ", input_reliability: "
    << (config.dds.input_reliability == DdsReliability::kReliable ? "reliable" : "best_effort")
    << ", depth: " << config.dds.history_depth << "}\n";
  return y.str();
}

void ServeCommands::SetMode(std::uint64_t id, const std::string& command, const std::string& limb,
                            const std::string& mode, std::span<const double> gains,
                            ServeLog* log) {
  CommandOutcome outcome = RunSetMode(target_.control, limb, mode, gains);
  Reply(id, command, outcome.success, std::move(outcome.reason), std::move(outcome.result), log);
}

void ServeCommands::SetContacts(std::uint64_t id, const std::string& command,
                                const std::vector<std::string>& frames, ServeLog* log) {
  if (frames.empty()) {
    Reply(id, command, false, "set_contacts needs frames: one contact frame per sub-model", {},
          log);
    return;
  }
  if (target_.cycle.calibrating()) {
    Reply(id, command, false, "an offset calibration is in progress", {}, log);
    return;
  }
  try {
    target_.cycle.SetContactFrames(frames);
    target_.contacts_changed();
    Reply(id, command, true, "", "contacts: [" + JoinNames(frames) + "]", log);
  } catch (const std::exception& error) {
    Reply(id, command, false, error.what(), {}, log);
  }
}

void ServeCommands::HandleCommand(const msg::Command& c, ServeLog* log) {
  const CommandRequest request = ParseCommand(c);
  const std::string& command = request.command;
  const std::uint64_t id = request.id;
  if (command == "get_config") {
    Reply(id, command, true, "", ConfigYaml(), log);
  } else if (command == "set_mode") {
    SetMode(id, command, request.limb, request.mode, request.gains, log);
  } else if (command == "set_contacts") {
    SetContacts(id, command, request.frames, log);
  } else if (command == "calibrate_offsets") {
    if (target_.cycle.calibrating()) {
      Reply(id, command, false, "an offset calibration is already in progress", {}, log);
      return;
    }
    try {
      target_.cycle.BeginOffsetCalibration(request.samples > 0 ? request.samples : 1000u);
    } catch (const std::exception& error) {
      Reply(id, command, false, error.what(), {}, log);
      return;
    }
    calibration_request_ = id;
    calibration_writer_ = request_writer_;
    // The reply comes when the samples are in (AfterSample).
  } else if (IsOffsetCommand(command)) {
    OffsetCommand(id, request, log);
  } else {
    Reply(id, command, false,
          "unknown command '" + command +
              "' (expected one of calibrate_offsets, set_mode, set_contacts, get_config, "
              "freeze_offsets, reset_offsets, save_offsets)",
          {}, log);
  }
}

void ServeCommands::OffsetCommand(std::uint64_t id, const CommandRequest& request,
                                  ServeLog* log) {
  const std::string& command = request.command;
  ServeOffsets* tracked = target_.offsets;
  if (tracked == nullptr || !tracked->enabled()) {
    Reply(id, command, false,
          "offset tracking is off (estimator.offset_tracking.enabled: false)", {}, log);
    return;
  }
  if (target_.cycle.calibrating()) {
    Reply(id, command, false, "an offset calibration is in progress", {}, log);
    return;
  }
  try {
    if (command == "freeze_offsets") {
      const std::optional<bool> freeze = ParseFreeze(request.mode);
      if (!freeze) {
        Reply(id, command, false,
              "freeze_offsets: mode '" + request.mode +
                  "' is neither 'on' (or empty: freeze) nor 'off' (resume)",
              {}, log);
        return;
      }
      tracked->Freeze(*freeze);
      Reply(id, command, true, "", *freeze ? "offsets: frozen" : "offsets: tracking", log);
    } else if (command == "reset_offsets") {
      const std::string start = tracked->Reset();
      Reply(id, command, true, "",
            std::string("offsets: reset to the start's (") +
                (tracked->loaded() ? tracked->file().string() : "the configuration") + ")\n" +
                start,
            log);
    } else {
      const std::filesystem::path file = tracked->Save();
      Reply(id, command, true, "",
            "saved: " + file.string() + "\noffsets:\n" +
                OffsetsYaml(target_.cycle.model(), tracked->offsets()),
            log);
    }
  } catch (const std::exception& error) {
    Reply(id, command, false, error.what(), {}, log);
  }
}

}  // namespace wbe::service::dds
