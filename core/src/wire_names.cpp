#include "wbe/core/wire_names.hpp"

#include <span>

namespace wbe::core {

namespace {

template <typename Enum>
struct Entry {
  Enum value;
  const char* name;
};

constexpr Entry<SensorHealth> kSensorHealth[] = {{SensorHealth::kOk, "ok"},
                                                 {SensorHealth::kNonFinite, "non_finite"},
                                                 {SensorHealth::kSaturated, "saturated"},
                                                 {SensorHealth::kStale, "stale"},
                                                 {SensorHealth::kBadSize, "bad_size"}};
constexpr Entry<SubModelHealth> kSubModelHealth[] = {
    {SubModelHealth::kOk, "ok"},
    {SubModelHealth::kInvalidSensor, "invalid_sensor"},
    {SubModelHealth::kSingular, "singular"},
    {SubModelHealth::kRejected, "rejected"}};
constexpr Entry<ContactKind> kContactKind[] = {{ContactKind::kWrench, "wrench"},
                                               {ContactKind::kForce, "force"},
                                               {ContactKind::kForceDirection, "force_direction"}};
constexpr Entry<LocationStatus> kLocationStatus[] = {
    {LocationStatus::kNoForce, "none"},
    {LocationStatus::kLocated, "located"},
    {LocationStatus::kAmbiguous, "ambiguous"},
    {LocationStatus::kNotPoint, "not_point"}};
constexpr Entry<ControlMode> kControlMode[] = {{ControlMode::kOff, "off"},
                                               {ControlMode::kTorque, "torque"},
                                               {ControlMode::kImpedance, "impedance"}};

template <typename Enum>
const char* NameIn(std::span<const Entry<Enum>> table, Enum value) {
  for (const Entry<Enum>& e : table) {
    if (e.value == value) {
      return e.name;
    }
  }
  return "unknown";
}

template <typename Enum>
std::optional<Enum> ParseIn(std::span<const Entry<Enum>> table, std::string_view name) {
  for (const Entry<Enum>& e : table) {
    if (name == e.name) {
      return e.value;
    }
  }
  return std::nullopt;
}

template <typename Enum>
std::string ListOf(std::span<const Entry<Enum>> table) {
  std::string out;
  for (const Entry<Enum>& e : table) {
    out += (out.empty() ? "" : ", ") + std::string(e.name);
  }
  return out;
}

}  // namespace

const char* WireName(SensorHealth health) { return NameIn<SensorHealth>(kSensorHealth, health); }
const char* WireName(SubModelHealth health) {
  return NameIn<SubModelHealth>(kSubModelHealth, health);
}
const char* WireName(ContactKind kind) { return NameIn<ContactKind>(kContactKind, kind); }
const char* WireName(ControlMode mode) { return NameIn<ControlMode>(kControlMode, mode); }

std::string_view ToString(SensorHealth health) { return WireName(health); }
std::string_view ToString(SubModelHealth health) { return WireName(health); }
const char* WireName(LocationStatus status) {
  return NameIn<LocationStatus>(kLocationStatus, status);
}
std::string_view ToString(LocationStatus status) { return WireName(status); }
std::string_view ToString(ContactKind kind) { return WireName(kind); }
std::string_view ToString(ControlMode mode) { return WireName(mode); }

std::optional<SensorHealth> ParseSensorHealth(std::string_view name) {
  return ParseIn<SensorHealth>(kSensorHealth, name);
}
std::optional<SubModelHealth> ParseSubModelHealth(std::string_view name) {
  return ParseIn<SubModelHealth>(kSubModelHealth, name);
}
std::optional<ContactKind> ParseContactKind(std::string_view name) {
  return ParseIn<ContactKind>(kContactKind, name);
}
std::optional<ControlMode> ParseControlMode(std::string_view name) {
  return ParseIn<ControlMode>(kControlMode, name);
}

std::string ContactKindNames() { return ListOf<ContactKind>(kContactKind); }
std::string ControlModeNames() { return ListOf<ControlMode>(kControlMode); }

}  // namespace wbe::core
