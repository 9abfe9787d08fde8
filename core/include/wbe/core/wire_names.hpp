#pragma once
/// The one table of the names of wbe's enums that reach users: the DDS status (sensor health,
/// limb control modes), the replay output (sensor and sub-model health), configuration files
/// (contact kinds) and commands (control modes). ToString of these enums returns the same
/// names (core/src/wire_names.cpp holds the tables). Names are snake_case and stable.
///
/// WireName returns a pointer to static storage (NUL-terminated, never freed): C structs that
/// hold char* (the DDS types) can point at it. Parse* accept exactly these names.

#include <optional>
#include <string>
#include <string_view>

#include "wbe/core/control.hpp"
#include "wbe/core/estimator.hpp"

namespace wbe::core {

/// ok, non_finite, saturated, stale, bad_size.
const char* WireName(SensorHealth health);
/// ok, invalid_sensor, singular, rejected.
const char* WireName(SubModelHealth health);
/// wrench, force, force_direction.
const char* WireName(ContactKind kind);
/// none, located, ambiguous, not_point.
const char* WireName(LocationStatus status);
/// off, torque, impedance.
const char* WireName(ControlMode mode);

std::optional<SensorHealth> ParseSensorHealth(std::string_view name);
std::optional<SubModelHealth> ParseSubModelHealth(std::string_view name);
std::optional<ContactKind> ParseContactKind(std::string_view name);
std::optional<ControlMode> ParseControlMode(std::string_view name);

/// "wrench, force, force_direction": the accepted names, for messages.
std::string ContactKindNames();
/// "off, torque, impedance".
std::string ControlModeNames();

}  // namespace wbe::core
