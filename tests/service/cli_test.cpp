/// Runs the built `wbe` program as a user would.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <string>

#include "test_util.hpp"

namespace wbe::service {
namespace {

using nlohmann::json;
using testing::ProcessResult;
using testing::RunCommand;
using testing::ShellQuote;
using testing::TempDir;

ProcessResult Wbe(const std::string& args) { return RunCommand(ShellQuote(WBE_EXE) + " " + args); }

/// An error: exit code 2, one "wbe: error:" message on stderr, nothing on stdout, no crash.
void ExpectError(const ProcessResult& result, const std::string& must_mention) {
  EXPECT_EQ(result.exit_code, 2) << result.err;
  EXPECT_EQ(result.err.rfind("wbe: error: ", 0), 0U) << result.err;
  EXPECT_NE(result.err.find(must_mention), std::string::npos) << result.err;
  EXPECT_EQ(result.err.find("terminate called"), std::string::npos) << result.err;
  EXPECT_EQ(result.err.find("Sanitizer"), std::string::npos) << result.err;
  EXPECT_TRUE(result.out.empty()) << result.out;
}

TEST(CliTest, ModelInfoJsonForICubGenova04) {
  const ProcessResult result = Wbe("model-info --model iCubGenova04 --json");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_TRUE(result.err.empty()) << result.err;
  const json info = json::parse(result.out);
  EXPECT_EQ(info["joints"].size(), 32U);
  EXPECT_EQ(info["sensors"].size(), 6U);
  EXPECT_EQ(info["submodels"].size(), 7U);
  EXPECT_NEAR(info["total_mass_kg"].get<double>(), 33.06, 33.06 * 1e-3);
  EXPECT_NE(info["source"].get<std::string>().find("iCubGenova04/model.urdf"), std::string::npos);
}

TEST(CliTest, ModelInfoSensorSelectionAndBaseFrame) {
  const ProcessResult result =
      Wbe("model-info -m iCubGenova04 --sensors l_arm_ft,r_arm_ft,l_leg_ft,r_leg_ft "
          "--base-frame l_sole --json");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const json info = json::parse(result.out);
  EXPECT_EQ(info["sensors"].size(), 4U);
  EXPECT_EQ(info["submodels"].size(), 5U);
  EXPECT_EQ(info["base_link"], "l_sole");
}

TEST(CliTest, ModelInfoTextMatchesTheJson) {
  const ProcessResult text = Wbe("model-info --model iCubGenova04");
  ASSERT_EQ(text.exit_code, 0) << text.err;
  const json info = json::parse(Wbe("model-info --model iCubGenova04 --json").out);
  for (const json& joint : info["joints"]) {
    EXPECT_NE(text.out.find(joint["name"].get<std::string>()), std::string::npos) << joint;
  }
  for (const json& submodel : info["submodels"]) {
    EXPECT_NE(text.out.find(submodel["name"].get<std::string>()), std::string::npos);
  }
  EXPECT_NE(text.out.find("l_arm_ft_sensor"), std::string::npos);
}

TEST(CliTest, BrokenUrdfIsAnErrorNamingTheFile) {
  const TempDir dir;
  const auto urdf = dir.Write("broken.urdf", "<robot name=\"broken\"><link name=\"a\">\n");
  ExpectError(Wbe("model-info --model " + ShellQuote(urdf.string())), urdf.string());
}

TEST(CliTest, MissingUrdfIsAnErrorNamingTheFile) {
  const TempDir dir;
  const std::string missing = (dir.path() / "missing.urdf").string();
  ExpectError(Wbe("model-info --model " + ShellQuote(missing)), missing);
}

TEST(CliTest, UnknownRobotListsThePlacesSearched) {
  const ProcessResult result = Wbe("model-info --model iCubNowhere01");
  ExpectError(result, "iCubNowhere01/model.urdf");
  EXPECT_NE(result.err.find("scripts/setup.sh"), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("iCubGenova04"), std::string::npos) << "available robots listed";
}

TEST(CliTest, UnknownSensorIsAnErrorNamingIt) {
  ExpectError(Wbe("model-info --model iCubGenova04 --sensors l_arm_ft,l_knee_ft"), "l_knee_ft");
}

TEST(CliTest, UnknownBaseFrameIsAnError) {
  ExpectError(Wbe("model-info --model iCubGenova04 --base-frame no_such_link"), "no_such_link");
}

TEST(CliTest, UsageErrorsExitTwo) {
  ExpectError(Wbe(""), "model-info");
  ExpectError(Wbe("model-info"), "--model");
  ExpectError(Wbe("model-info --model iCubGenova04 --bogus"), "--bogus");
  ExpectError(Wbe("no-such-command"), "no-such-command");
  ExpectError(Wbe("--model iCubGenova04"), "subcommand");
}

TEST(CliTest, HelpExitsZero) {
  const ProcessResult result = Wbe("model-info --help");
  EXPECT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.out.find("--sensors"), std::string::npos) << result.out;
  EXPECT_NE(result.out.find("--base-frame"), std::string::npos) << result.out;
}

}  // namespace
}  // namespace wbe::service
