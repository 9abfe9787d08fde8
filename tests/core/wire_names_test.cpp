// The one table of wire names (wbe/core/wire_names.hpp): every value has a name, names parse
// back, ToString is the same table, and the DDS status / replay output names are pinned.

#include "wbe/core/wire_names.hpp"

#include <gtest/gtest.h>

#include <string>

namespace wbe::core {
namespace {

template <typename Enum, typename Parse>
void ExpectRoundTrip(std::initializer_list<Enum> values, Parse parse) {
  for (const Enum value : values) {
    const std::string name = WireName(value);
    EXPECT_EQ(ToString(value), name);
    const auto back = parse(name);
    ASSERT_TRUE(back.has_value()) << name;
    EXPECT_EQ(*back, value) << name;
  }
  EXPECT_FALSE(parse("no such name").has_value());
}

TEST(WireNames, EveryValueRoundTrips) {
  ExpectRoundTrip({SensorHealth::kOk, SensorHealth::kNonFinite, SensorHealth::kSaturated,
                   SensorHealth::kStale, SensorHealth::kBadSize},
                  ParseSensorHealth);
  ExpectRoundTrip({SubModelHealth::kOk, SubModelHealth::kInvalidSensor, SubModelHealth::kSingular,
                   SubModelHealth::kRejected},
                  ParseSubModelHealth);
  ExpectRoundTrip({ContactKind::kWrench, ContactKind::kForce, ContactKind::kForceDirection},
                  ParseContactKind);
  ExpectRoundTrip({ControlMode::kOff, ControlMode::kTorque, ControlMode::kImpedance},
                  ParseControlMode);
}

TEST(WireNames, TheNamesUsersSee) {
  // docs/dds.md (status inputs[].health) and docs/replay.md (sensor_health, submodel_health).
  EXPECT_STREQ(WireName(SensorHealth::kNonFinite), "non_finite");
  EXPECT_STREQ(WireName(SensorHealth::kBadSize), "bad_size");
  EXPECT_STREQ(WireName(SubModelHealth::kInvalidSensor), "invalid_sensor");
  EXPECT_STREQ(WireName(SubModelHealth::kSingular), "singular");
  EXPECT_EQ(ContactKindNames(), "wrench, force, force_direction");
  EXPECT_EQ(ControlModeNames(), "off, torque, impedance");
}

}  // namespace
}  // namespace wbe::core
