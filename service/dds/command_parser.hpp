#pragma once
/// The command parser of `wbe serve` (docs/dds.md, "Commands"), apart from DDS so that it can
/// be fuzzed (tests/fuzz/command_fuzz.cpp): a decoded Command_ as C++ values, and set_mode's
/// checks (limb, mode, gain count) in front of core::ControlCycle's.
///
/// Setup-time code (commands run between samples): may allocate, never throws.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "service/dds/types.hpp"
#include "wbe/core/control_cycle.hpp"

namespace wbe::service::dds {

/// A Command_ as values; a null string reads as empty.
struct CommandRequest {
  std::uint64_t id = 0;
  std::string command, limb, mode;
  std::vector<double> gains;
  std::vector<std::string> frames;
  std::uint32_t samples = 0;
};

CommandRequest ParseCommand(const msg::Command& c);

/// What a command answers: success with a result, or failure with a reason.
struct CommandOutcome {
  bool success = false;
  std::string reason, result;
};

/// set_mode on `control`: mode off (no gains), torque (tau_d per limb joint) or impedance (K_d
/// then q_d per limb joint). A refusal names the limb and leaves its mode in force.
CommandOutcome RunSetMode(core::ControlCycle& control, const std::string& limb,
                          const std::string& mode, std::span<const double> gains);

/// freeze_offsets, reset_offsets, save_offsets: the online offset tracker's commands.
bool IsOffsetCommand(const std::string& command);
/// freeze_offsets' `mode`: "" or "on" freezes (true), "off" resumes (false); else nullopt.
std::optional<bool> ParseFreeze(const std::string& mode);

/// "a, b, c".
std::string JoinNames(const std::vector<std::string>& names);

}  // namespace wbe::service::dds
