// estimator.offset_tracking (service/offset_tracking_config.hpp): the strict section, the
// offsets file (load, save, every bad input named by file and sensor, nothing overwritten), and
// `wbe replay --track-offsets` (the replay format's "ft_offsets" and "ft_offset_status").

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include <unistd.h>

#include "service/config.hpp"
#include "service/offset_tracking_config.hpp"
#include "service/replay.hpp"
#include "synthetic.hpp"
#include "wbe/resolver/resolver.hpp"

namespace wbe::service {
namespace {

namespace fs = std::filesystem;

const core::Model& Icub4() {
  static const core::Model model = [] {
    core::ModelOptions options;
    options.sensors = std::vector<std::string>{"l_arm_ft", "r_arm_ft", "l_leg_ft", "r_leg_ft"};
    return core::Model::FromUrdfFile(resolver::ResolveRobotModel("iCubGenova04"), options);
  }();
  return model;
}

fs::path TempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("wbe_offsets_" + name + "_" +
                                                    std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void Write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

std::string LoadError(const fs::path& p) {
  try {
    (void)LoadOffsetsFile(p, Icub4());
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(OffsetTrackingConfig, OffByDefaultAndReadStrictly) {
  EXPECT_FALSE(LoadConfigFromString("", "a.yaml", ".").estimator.offset_tracking.options.enabled);
  const Config c = LoadConfigFromString(
      "estimator:\n  offset_tracking:\n    enabled: true\n    time_constant: 20\n"
      "    contact_threshold: 30\n    noise_force: 0.4\n    noise_torque: 0.04\n"
      "    supports: [l_sole, r_sole]\n    track_drift: false\n    offsets_file: off.yaml\n",
      "a.yaml", "/cfg");
  const OffsetTrackingConfig& t = c.estimator.offset_tracking;
  EXPECT_TRUE(t.options.enabled);
  EXPECT_EQ(t.options.time_constant, 20.0);
  EXPECT_EQ(t.options.contact_threshold, 30.0);
  EXPECT_EQ(t.options.noise_force, 0.4);
  EXPECT_FALSE(t.options.track_drift);
  EXPECT_EQ(t.options.supports, (std::vector<std::string>{"l_sole", "r_sole"}));
  EXPECT_EQ(OffsetsFilePath(t, c.base_directory), fs::path("/cfg/off.yaml"));
  try {
    (void)LoadConfigFromString("estimator:\n  offset_tracking:\n    time_constnt: 3\n", "a.yaml",
                               ".");
    FAIL() << "an unknown key loaded";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("a.yaml:3:5: estimator.offset_tracking.time_constnt"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW((void)LoadConfigFromString(
                   "estimator:\n  offset_tracking:\n    time_constant: -1\n", "a.yaml", "."),
               ConfigError);
}

TEST(OffsetsFile, SavesAndLoadsBackBitForBit) {
  const fs::path dir = TempDir("roundtrip");
  const fs::path file = dir / "offsets.yaml";
  std::vector<core::Vec6> offsets(4);
  for (int s = 0; s < 4; ++s) {
    offsets[s] << 0.1 * s + 1.0 / 3.0, -20.5, 99.25, 1e-3, -4.0 / 7.0, 5.0;
  }
  SaveOffsetsFile(file, Icub4(), offsets);
  EXPECT_FALSE(fs::exists(dir / "offsets.yaml.tmp"));
  EXPECT_EQ(LoadOffsetsFile(file, Icub4()), offsets);
  offsets[2][0] = std::nan("");
  EXPECT_THROW(SaveOffsetsFile(file, Icub4(), offsets), ConfigError);
  offsets[2][0] = 1.0;
  EXPECT_NE(LoadOffsetsFile(file, Icub4())[2][0], 1.0);  // the failed save left the old file
  fs::remove_all(dir);
}

TEST(OffsetsFile, BadFilesAreErrorsNamingTheFileAndTheSensor) {
  const fs::path dir = TempDir("bad");
  const std::string good_rest =
      "r_arm_ft: [0, 0, 0, 0, 0, 0]\nl_leg_ft: [0, 0, 0, 0, 0, 0]\nr_leg_ft: [0, 0, 0, 0, 0, 0]\n";
  const fs::path f = dir / "off.yaml";

  Write(f, "l_arm_ft: [1, 2, 3, 4, 5, .nan]\n" + good_rest);
  std::string e = LoadError(f);
  EXPECT_NE(e.find(f.string() + ":1:"), std::string::npos) << e;
  EXPECT_NE(e.find("l_arm_ft"), std::string::npos) << e;

  Write(f, "l_arm_ft: [1, 2, 3, 4, 5]\n" + good_rest);
  e = LoadError(f);
  EXPECT_NE(e.find("l_arm_ft"), std::string::npos) << e;

  Write(f, good_rest);
  e = LoadError(f);
  EXPECT_NE(e.find(f.string()), std::string::npos) << e;
  EXPECT_NE(e.find("no offsets for sensor(s) l_arm_ft"), std::string::npos) << e;

  Write(f, "l_arm_ft: [0, 0, 0, 0, 0, 0]\nl_foot_ft: [0, 0, 0, 0, 0, 0]\n" + good_rest);
  e = LoadError(f);
  EXPECT_NE(e.find("sensor 'l_foot_ft' is not a used F/T sensor"), std::string::npos) << e;

  // A start with a bad file fails before anything is written: the file is unchanged.
  Write(f, "l_arm_ft: [1, 2, 3, 4, 5, .inf]\n" + good_rest);
  const std::string before = Read(f);
  OffsetTrackingConfig config;
  config.options.enabled = true;
  config.offsets_file = f.string();
  core::EstimatorOptions options;
  options.default_contact_frames = {"root_link", "l_hand", "r_hand", "l_sole", "r_sole"};
  core::EstimationCycle cycle(Icub4(), options);
  EXPECT_THROW(SetUpOffsetTracking(config, dir, false, &cycle), ConfigError);
  EXPECT_EQ(cycle.offset_tracker(), nullptr);
  EXPECT_EQ(Read(f), before);
  fs::remove_all(dir);
}

TEST(ReplayTrackOffsets, AddsTheOffsetsAndTheirStatusToEveryLine) {
  const fs::path dir = TempDir("replay");
  Write(dir / "config.yaml",
        "robot:\n  model: iCubGenova04\n  sensors: [l_arm_ft, r_arm_ft, l_leg_ft, r_leg_ft]\n"
        "estimator:\n  contacts: [root_link, l_hand, r_hand, l_sole, r_sole]\n"
        "  offset_tracking:\n    time_constant: 0.05\n    supports: [r_sole]\n");
  // Contact-free limbs (wrench scale 0), random poses, a known offset on the left arm sensor.
  replay_test::SyntheticGenerator generator(
      Icub4(), {"root_link", "l_hand", "r_hand", "l_sole", "r_sole"}, 5);
  core::Vec6 offset;
  offset << 30.0, -45.0, 60.0, 2.0, -3.0, 1.5;
  std::string input;
  for (int i = 0; i < 200; ++i) {
    replay_test::SyntheticSample s = generator.Next(0.001 * i, 0.0);
    s.ft[0] += offset;
    input += generator.InputLine(s) + "\n";
  }
  ReplayOptions options;
  options.config = (dir / "config.yaml").string();
  options.track_offsets = true;
  std::istringstream in(input);
  std::ostringstream out, err;
  const ReplaySummary summary = RunReplay(options, in, "samples.jsonl", out, err);
  EXPECT_EQ(summary.rejected, 0U) << err.str();
  EXPECT_TRUE(summary.sequential) << err.str();
  std::istringstream lines(out.str());
  int n = 0;
  nlohmann::json last;
  for (std::string line; std::getline(lines, line); ++n) {
    last = nlohmann::json::parse(line);
    ASSERT_TRUE(last.contains("ft_offsets")) << line;
    ASSERT_TRUE(last.contains("ft_offset_status")) << line;
    ASSERT_EQ(last["ft_offsets"].size(), 4U);
  }
  EXPECT_EQ(n, 200);
  const auto tracked = last["ft_offsets"]["l_arm_ft"].get<std::vector<double>>();
  ASSERT_EQ(tracked.size(), 6U);
  for (int a = 0; a < 6; ++a) {
    EXPECT_NEAR(tracked[a], offset[a], 1e-6) << a;
  }
  EXPECT_EQ(last["ft_offset_status"]["l_arm_ft"], "tracking");
  EXPECT_EQ(last["ft_offset_status"]["r_leg_ft"], "unobservable");  // a support: r_sole
  EXPECT_EQ(last["ft_offsets"]["r_leg_ft"], nlohmann::json::array({0, 0, 0, 0, 0, 0}));
  // Without the flag, no such key.
  options.track_offsets = false;
  std::istringstream in2(input);
  std::ostringstream out2;
  (void)RunReplay(options, in2, "samples.jsonl", out2, err);
  EXPECT_EQ(out2.str().find("ft_offsets"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace wbe::service
