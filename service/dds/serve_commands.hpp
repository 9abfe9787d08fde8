#pragma once
/// `wbe serve`'s commands (docs/dds.md, "Commands"): set_mode, set_contacts,
/// calibrate_offsets (whose reply comes when its samples are in), get_config, and the offset
/// tracker's freeze_offsets, reset_offsets, save_offsets (ServeOffsets), each run once per
/// (writer, request_id) — a resend gets the stored reply.
///
/// Commands run between samples and may allocate. Setup: the constructor (throws DdsError).

#include <cstdint>
#include <deque>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "service/config.hpp"
#include "service/dds/command_parser.hpp"
#include "service/dds/dds.hpp"
#include "service/dds/serve_log.hpp"
#include "service/dds/types.hpp"
#include "wbe/core/control_cycle.hpp"
#include "wbe/core/cycle.hpp"

namespace wbe::service::dds {

struct Topics;
class ServeOffsets;

class ServeCommands {
 public:
  /// What the commands act on.
  struct Target {
    const Config& config;
    core::EstimationCycle& cycle;
    core::ControlCycle& control;
    /// Called after set_contacts changed the contacts (the outputs and status follow them).
    std::function<void()> contacts_changed;
    /// The active contact frames, for get_config.
    std::function<const std::vector<std::string>&()> contact_names;
    /// The online offset tracking (saved after a calibration; its three commands).
    ServeOffsets* offsets = nullptr;
  };

  ServeCommands(const Participant& participant, const Topics& topics, Target target,
                WaitSet* waitset);

  /// Setup: wake `waitset` too when a command comes.
  void AttachTo(WaitSet* waitset) { waitset->Attach(reader_); }
  /// Takes and runs every waiting command.
  void Poll(ServeLog* log);
  /// After a cycle: answers the calibration whose last sample the cycle just took.
  void AfterSample(ServeLog* log);

 private:
  struct Handled {
    dds_instance_handle_t writer = 0;
    std::uint64_t id = 0;
    bool answered = false;  ///< false while a calibration runs
    bool success = false;
    std::string command, reason, result;
  };
  static constexpr std::size_t kHistory = 64;

  void HandleRequest(const msg::Command& c, dds_instance_handle_t writer, ServeLog* log);
  void HandleCommand(const msg::Command& c, ServeLog* log);
  void SetMode(std::uint64_t id, const std::string& command, const std::string& limb,
               const std::string& mode, std::span<const double> gains, ServeLog* log);
  void SetContacts(std::uint64_t id, const std::string& command,
                   const std::vector<std::string>& frames, ServeLog* log);
  void FinishCalibration(ServeLog* log);
  void OffsetCommand(std::uint64_t id, const CommandRequest& request, ServeLog* log);
  [[nodiscard]] std::string ConfigYaml() const;
  Handled* Find(dds_instance_handle_t writer, std::uint64_t id);
  void Send(std::uint64_t id, bool success, ServeLog* log);
  void Reply(std::uint64_t id, const std::string& command, bool success, std::string reason,
             std::string result, ServeLog* log);

  Target target_;
  Reader<msg::Command> reader_;
  Writer<msg::CommandReply> reply_writer_;
  Sample<msg::Command> sample_;
  std::deque<Handled> handled_;
  dds_instance_handle_t request_writer_ = 0;      ///< of the request being handled
  dds_instance_handle_t calibration_writer_ = 0;  ///< of the calibration's request
  std::uint64_t calibration_request_ = 0;
  std::string reply_command_, reply_reason_, reply_result_;
};

}  // namespace wbe::service::dds
