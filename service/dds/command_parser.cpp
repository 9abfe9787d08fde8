#include "service/dds/command_parser.hpp"

#include <sstream>

namespace wbe::service::dds {

namespace {

std::string Str(const char* s) { return s != nullptr ? s : ""; }

}  // namespace

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) {
    out += (out.empty() ? "" : ", ") + n;
  }
  return out;
}

bool IsOffsetCommand(const std::string& command) {
  return command == "freeze_offsets" || command == "reset_offsets" || command == "save_offsets";
}

std::optional<bool> ParseFreeze(const std::string& mode) {
  if (mode.empty() || mode == "on") {
    return true;
  }
  if (mode == "off") {
    return false;
  }
  return std::nullopt;
}

CommandRequest ParseCommand(const msg::Command& c) {
  CommandRequest r;
  r.id = c.request_id;
  r.command = Str(c.command);
  r.limb = Str(c.limb);
  r.mode = Str(c.mode);
  if (c.gains._buffer != nullptr) {
    r.gains.assign(c.gains._buffer, c.gains._buffer + c.gains._length);
  }
  for (std::uint32_t i = 0; c.frames._buffer != nullptr && i < c.frames._length; ++i) {
    r.frames.push_back(Str(c.frames._buffer[i]));
  }
  r.samples = c.samples;
  return r;
}

CommandOutcome RunSetMode(core::ControlCycle& control, const std::string& limb,
                          const std::string& mode, std::span<const double> gains) {
  static const std::string kModes =
      "the modes are 'off' (no gains), 'torque' (gains: tau_d [N m] per joint) and "
      "'impedance' (gains: K_d [N m/rad] per joint, then q_d [rad] per joint)";
  const int index = control.FindLimb(limb);
  if (index < 0) {
    std::vector<std::string> names;
    for (std::size_t l = 0; l < control.size(); ++l) {
      names.push_back(control.limb(l).name);
    }
    return {false, "unknown limb '" + limb + "' (the limbs are: " + JoinNames(names) + ")", {}};
  }
  const auto l = static_cast<std::size_t>(index);
  const std::vector<std::string>& joints = control.limb(l).joints;
  const std::size_t n = joints.size();
  const auto reject = [&](const std::string& why) -> CommandOutcome {
    return {false, why + "; mode stays '" + std::string(core::ToString(control.mode(l))) + "'",
            {}};
  };
  if (mode == "off") {
    if (!gains.empty()) {
      return reject("limb '" + limb + "': mode 'off' takes no gains, got " +
                    std::to_string(gains.size()));
    }
    (void)control.SetOff(l);
    return {true, "", limb + ": off"};
  }
  if (mode != "torque" && mode != "impedance") {
    return reject("limb '" + limb + "': unknown control mode '" + mode + "'; " + kModes);
  }
  if (control.controller(l) == nullptr) {
    return reject("limb '" + limb + "': control mode '" + mode +
                  "' is not available, the limb has no controller (" + control.unavailable(l) +
                  "); only 'off'");
  }
  const bool torque = mode == "torque";
  const std::size_t expected = torque ? n : 2 * n;
  if (gains.size() != expected) {
    return reject("limb '" + limb + "': mode '" + mode + "' takes " + std::to_string(expected) +
                  " gains for its " + std::to_string(n) + " joints (" + JoinNames(joints) +
                  "), got " + std::to_string(gains.size()) + "; " + kModes);
  }
  const core::CommandReply result =
      torque ? control.SetTorque(l, gains)
             : control.SetImpedance(l, gains.first(n), gains.subspan(n, n));
  if (!result.accepted) {
    return reject(result.message);
  }
  std::ostringstream text;
  text << limb << ": " << mode << " [";
  for (std::size_t i = 0; i < gains.size(); ++i) {
    text << (i ? ", " : "") << gains[i];
  }
  text << "]";
  return {true, "", text.str()};
}

}  // namespace wbe::service::dds
