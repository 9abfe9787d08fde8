#include "service/model_info.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

#include "service/model_loading.hpp"
#include "service/table.hpp"
#include "test_util.hpp"

namespace wbe::service {
namespace {

using nlohmann::json;

constexpr double kIcubMassKg = 33.06;  // iCubGenova04, from the issue (to 0.1 %)
const std::vector<std::string> kProximal = {"l_arm_ft", "r_arm_ft", "l_leg_ft", "r_leg_ft"};

json InfoFor(ModelRequest request) { return ModelInfoJson(LoadModel(request)); }

/// Identities any model description must satisfy, whatever the sensor selection.
void ExpectConsistent(const json& info) {
  SCOPED_TRACE(info["source"].get<std::string>());
  const json& submodels = info["submodels"];
  EXPECT_EQ(info["counts"]["joints"], info["joints"].size());
  EXPECT_EQ(info["counts"]["sensors"], info["sensors"].size());
  EXPECT_EQ(info["counts"]["submodels"], submodels.size());
  // One sub-model more than there are cuts: the tree is split at every selected sensor.
  EXPECT_EQ(submodels.size(), info["sensors"].size() + 1);

  // Joints are indexed in alphabetical order of their names.
  for (std::size_t j = 0; j < info["joints"].size(); ++j) {
    EXPECT_EQ(info["joints"][j]["index"], j);
    if (j > 0) {
      EXPECT_LT(info["joints"][j - 1]["name"].get<std::string>(),
                info["joints"][j]["name"].get<std::string>());
    }
  }

  // Links, frames and mass are partitioned among the sub-models.
  std::set<std::string> links;
  std::set<std::string> frames;
  std::size_t frame_count = 0;
  double mass = 0.0;
  for (const json& submodel : submodels) {
    for (const json& link : submodel["links"]) {
      EXPECT_TRUE(links.insert(link.get<std::string>()).second) << "link twice: " << link;
    }
    for (const json& frame : submodel["contact_frames"]) {
      EXPECT_TRUE(frames.insert(frame.get<std::string>()).second) << "frame twice: " << frame;
      ++frame_count;
    }
    mass += submodel["mass_kg"].get<double>();
  }
  EXPECT_EQ(frame_count, info["counts"]["frames"].get<std::size_t>());
  for (const std::string& link : links) {
    EXPECT_TRUE(frames.count(link)) << "link " << link << " is not a frame";
  }
  EXPECT_NEAR(mass, info["total_mass_kg"].get<double>(), 1e-9);

  // Each sensor bounds its two sides, and the sub-models say so.
  for (const json& sensor : info["sensors"]) {
    const std::string name = sensor["name"];
    const auto has_boundary = [&](const json& submodel, const std::string& side) {
      return std::any_of(submodel["sensors"].begin(), submodel["sensors"].end(),
                         [&](const json& b) { return b["sensor"] == name && b["side"] == side; });
    };
    const int parent_side = sensor["parent_side_submodel"];
    const int child_side = sensor["child_side_submodel"];
    ASSERT_GE(parent_side, 0);
    ASSERT_GE(child_side, 0);
    EXPECT_NE(parent_side, child_side) << name;
    EXPECT_TRUE(has_boundary(submodels[static_cast<std::size_t>(parent_side)], "parent")) << name;
    EXPECT_TRUE(has_boundary(submodels[static_cast<std::size_t>(child_side)], "child")) << name;
    const auto& child_links = submodels[static_cast<std::size_t>(child_side)]["links"];
    EXPECT_NE(std::find(child_links.begin(), child_links.end(), sensor["child_link"]),
              child_links.end())
        << name << ": child link not on the child side";
  }
}

TEST(ModelInfoTest, AllSensorsOfICubGenova04) {
  const json info = InfoFor({});
  ExpectConsistent(info);
  EXPECT_NE(info["source"].get<std::string>().find("iCubGenova04/model.urdf"), std::string::npos);
  EXPECT_EQ(info["joints"].size(), 32U);
  EXPECT_EQ(info["sensors"].size(), 6U);
  EXPECT_EQ(info["submodels"].size(), 7U);
  EXPECT_TRUE(info["unselected_sensors"].empty());
  EXPECT_NEAR(info["total_mass_kg"].get<double>(), kIcubMassKg, kIcubMassKg * 1e-3);
  EXPECT_EQ(info["base_link"], "root_link");
  for (const json& joint : info["joints"]) {
    EXPECT_EQ(joint["type"], "revolute") << joint["name"];
    ASSERT_TRUE(joint["lower"].is_number()) << joint["name"];
    EXPECT_LT(joint["lower"].get<double>(), joint["upper"].get<double>()) << joint["name"];
  }
  for (const json& sensor : info["sensors"]) {
    // The arm sensors say <frame>child</frame>; the leg and foot sensors say <frame>sensor</frame>.
    const std::string name = sensor["name"];
    const bool arm = name == "l_arm_ft" || name == "r_arm_ft";
    EXPECT_EQ(sensor["frame_kind"], arm ? "child" : "sensor") << name;
    if (arm) {
      EXPECT_EQ(sensor["frame"], sensor["child_link"]) << name;
    }
    EXPECT_EQ(sensor["direction"], "child_to_parent") << name;
  }
}

TEST(ModelInfoTest, FourProximalSensorsGiveFiveSubModels) {
  ModelRequest request;
  request.sensors = kProximal;
  const json info = InfoFor(request);
  ExpectConsistent(info);
  EXPECT_EQ(info["submodels"].size(), 5U);
  EXPECT_EQ(info["unselected_sensors"], json({"l_foot_ft", "r_foot_ft"}));
  EXPECT_NEAR(info["total_mass_kg"].get<double>(), kIcubMassKg, kIcubMassKg * 1e-3);
}

TEST(ModelInfoTest, NoSensorsGiveOneSubModel) {
  ModelRequest request;
  request.sensors = std::vector<std::string>{};
  const json info = InfoFor(request);
  ExpectConsistent(info);
  EXPECT_EQ(info["submodels"].size(), 1U);
  EXPECT_EQ(info["unselected_sensors"].size(), 6U);
}

TEST(ModelInfoTest, OtherBaseKeepsTheStructure) {
  ModelRequest request;
  request.base_frame = "l_sole";
  const json on_sole = InfoFor(request);
  const json on_root = InfoFor({});
  ExpectConsistent(on_sole);
  EXPECT_EQ(on_sole["base_link"], "l_sole");
  EXPECT_EQ(on_sole["joints"], on_root["joints"]);
  EXPECT_EQ(on_sole["submodels"].size(), on_root["submodels"].size());
  EXPECT_NEAR(on_sole["total_mass_kg"].get<double>(), on_root["total_mass_kg"].get<double>(),
              1e-9);
}

TEST(ModelInfoTest, UnknownOrRepeatedSensorIsAnErrorNamingIt) {
  ModelRequest request;
  request.sensors = std::vector<std::string>{"l_arm_ft", "l_elbow_ft"};
  try {
    (void)LoadModel(request);
    FAIL() << "expected an error";
  } catch (const std::exception& error) {
    EXPECT_NE(std::string(error.what()).find("l_elbow_ft"), std::string::npos) << error.what();
  }
  request.sensors = std::vector<std::string>{"l_arm_ft", "l_arm_ft"};
  EXPECT_THROW((void)LoadModel(request), std::runtime_error);
}

TEST(ModelInfoTest, TextListsEveryJointAndSensor) {
  const core::Model model = LoadModel({});
  std::ostringstream out;
  PrintModelInfo(model, out);
  const std::string text = out.str();
  for (const core::Joint& joint : model.joints()) {
    EXPECT_NE(text.find(" " + joint.name + " "), std::string::npos) << joint.name;
  }
  for (const core::FtSensor& sensor : model.sensors()) {
    EXPECT_NE(text.find(" " + sensor.name + " "), std::string::npos) << sensor.name;
    EXPECT_NE(text.find(" " + sensor.joint_name + " "), std::string::npos) << sensor.joint_name;
  }
  EXPECT_NE(text.find("Joints (32)"), std::string::npos);
  EXPECT_NE(text.find("Sub-models (7"), std::string::npos);
  EXPECT_NE(text.find("Total mass " + FormatFixed(model.total_mass(), 3) + " kg"),
            std::string::npos);
  // Short: one line per joint, sensor and sub-model, and a few more.
  const auto lines = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
  EXPECT_LT(lines, 32U + 6U + 2U * 7U + 20U) << text;
}

}  // namespace
}  // namespace wbe::service
