// `wbe replay` in-process (service/replay.hpp): ground truth from the core model on the official
// iCubGenova04 (4 and 6 sensors), every bad-input case of the spec line-numbered and aligned,
// per-line contact overrides, flagged samples (saturation, staleness), thread-count
// independence and the precedence of flags over the configuration.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "service/replay.hpp"
#include "service/replay_output.hpp"
#include "synthetic.hpp"
#include "wbe/core/model.hpp"
#include "wbe/resolver/resolver.hpp"

namespace wbe::service {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

const std::string kSensors4 = "l_arm_ft,r_arm_ft,l_leg_ft,r_leg_ft";
const std::vector<std::string> kContacts5 = {"root_link", "l_hand", "r_hand", "l_sole", "r_sole"};
const fs::path kArmUrdf = fs::path(WBE_TEST_DATA) / "two_sensor_arm.urdf";

std::vector<std::string> Split(const std::string& text, char separator = ',') {
  std::vector<std::string> out;
  std::stringstream stream(text);
  for (std::string item; std::getline(stream, item, separator);) {
    out.push_back(item);
  }
  return out;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream stream(text);
  for (std::string line; std::getline(stream, line);) {
    lines.push_back(line);
  }
  return lines;
}

const core::Model& CachedModel(const std::string& robot, const std::string& sensors) {
  static std::map<std::string, std::unique_ptr<core::Model>> cache;
  auto& slot = cache[robot + "|" + sensors];
  if (!slot) {
    core::ModelOptions options;
    options.sensors = Split(sensors);
    slot = std::make_unique<core::Model>(
        core::Model::FromUrdfFile(resolver::ResolveRobotModel(robot), options));
  }
  return *slot;
}

struct Generated {
  std::string input;
  std::vector<std::string> truth;
};

Generated Generate(const core::Model& model, const std::vector<std::string>& contacts, int n,
                   std::uint64_t seed, bool pure_forces = false) {
  replay_test::SyntheticGenerator generator(model, contacts, seed);
  Generated g;
  for (int i = 0; i < n; ++i) {
    const replay_test::SyntheticSample s =
        generator.Next(0.001 * static_cast<double>(i), 1.0, pure_forces);
    g.input += generator.InputLine(s) + "\n";
    g.truth.push_back(generator.TruthLine(s));
  }
  return g;
}

struct ReplayRun {
  ReplaySummary summary;
  std::string out;
  std::string err;
  std::vector<std::string> lines;
};

ReplayRun RunText(const ReplayOptions& options, const std::string& input,
            const std::string& name = "samples.jsonl") {
  std::istringstream in(input);
  std::ostringstream out;
  std::ostringstream err;
  ReplayRun run;
  run.summary = RunReplay(options, in, name, out, err);
  run.out = out.str();
  run.err = err.str();
  run.lines = Lines(run.out);
  return run;
}

ReplayOptions IcubOptions(const std::string& sensors = kSensors4,
                          const std::vector<std::string>& contacts = kContacts5) {
  ReplayOptions options;
  options.model = "iCubGenova04";
  options.sensors = Split(sensors);
  options.contacts = contacts;
  options.threads = 1;
  return options;
}

/// Checks one output record against the truth: exactly the spec's keys, the same names, and
/// every value within `tolerance` (scaled by max(1, |truth|)). Null values are skipped (they
/// must be allowed by the caller) and counted.
::testing::AssertionResult MatchesTruth(const std::string& out_line,
                                        const std::string& truth_line, double tolerance,
                                        int* nulls = nullptr) {
  const Json out = Json::parse(out_line);
  const Json truth = Json::parse(truth_line);
  std::set<std::string> keys;
  for (const auto& [key, value] : out.items()) {
    keys.insert(key);
  }
  const std::set<std::string> spec = {"t", "joint_torques", "external_joint_torques",
                                      "contact_wrenches"};
  if (nulls == nullptr && keys != spec) {
    return ::testing::AssertionFailure() << "keys differ from the spec: " << out_line;
  }
  if (out["t"] != truth["t"]) {
    return ::testing::AssertionFailure() << "t " << out["t"] << " != " << truth["t"];
  }
  double worst = 0.0;
  for (const char* key : {"joint_torques", "external_joint_torques", "contact_wrenches"}) {
    if (out[key].size() != truth[key].size()) {
      return ::testing::AssertionFailure() << key << ": " << out[key].size() << " entries, want "
                                           << truth[key].size();
    }
    for (const auto& [name, want] : truth[key].items()) {
      if (!out[key].contains(name)) {
        return ::testing::AssertionFailure() << key << ": no '" << name << "'";
      }
      const Json& got = out[key][name];
      if (got.is_null()) {
        if (nulls == nullptr) {
          return ::testing::AssertionFailure() << key << "." << name << " is null";
        }
        ++*nulls;
        continue;
      }
      std::vector<double> g;
      std::vector<double> w;
      if (want.is_array()) {
        g = got.get<std::vector<double>>();
        w = want.get<std::vector<double>>();
      } else {
        g = {got.get<double>()};
        w = {want.get<double>()};
      }
      if (g.size() != w.size()) {
        return ::testing::AssertionFailure() << key << "." << name << ": " << g.size()
                                             << " values";
      }
      for (std::size_t i = 0; i < g.size(); ++i) {
        const double error = std::abs(g[i] - w[i]) / std::max(1.0, std::abs(w[i]));
        worst = std::max(worst, error);
        if (error > tolerance) {
          return ::testing::AssertionFailure()
                 << key << "." << name << "[" << i << "]: " << g[i] << " != " << w[i]
                 << " (truth)";
        }
      }
    }
  }
  return ::testing::AssertionSuccess() << "largest scaled error " << worst;
}

// --- ground truth ----------------------------------------------------------------------------

TEST(Replay, FourSensorsMatchTheTruth) {
  const core::Model& model = CachedModel("iCubGenova04", kSensors4);
  const Generated g = Generate(model, kContacts5, 40, 11);
  const ReplayRun run = RunText(IcubOptions(), g.input);
  EXPECT_EQ(run.summary.lines, 40U);
  EXPECT_EQ(run.summary.ExitCode(), 0) << run.err;
  ASSERT_EQ(run.lines.size(), g.truth.size());
  for (std::size_t i = 0; i < run.lines.size(); ++i) {
    EXPECT_TRUE(MatchesTruth(run.lines[i], g.truth[i], 1e-9)) << "line " << i + 1;
  }
  // Every non-fixed joint is reported (32 on iCubGenova04), and the five contacts.
  const Json first = Json::parse(run.lines.front());
  EXPECT_EQ(first["joint_torques"].size(), static_cast<std::size_t>(model.nq()));
  EXPECT_EQ(first["external_joint_torques"].size(), static_cast<std::size_t>(model.nq()));
  EXPECT_EQ(first["contact_wrenches"].size(), 5U);
}

TEST(Replay, SixSensorsFromAConfigFileMatchTheTruth) {
  const std::string sensors6 = kSensors4 + ",l_foot_ft,r_foot_ft";
  const std::vector<std::string> contacts7 = {"root_link",   "l_hand",      "r_hand", "l_sole",
                                              "r_sole",      "l_lower_leg", "r_lower_leg"};
  const core::Model& model = CachedModel("iCubGenova04", sensors6);
  ASSERT_EQ(model.submodels().size(), 7U);
  const Generated g = Generate(model, contacts7, 20, 12);
  const fs::path dir = fs::temp_directory_path() / ("wbe_replay_cfg_" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "six.yaml")
      << "robot:\n  model: iCubGenova04\n  base_frame: root_link\n"
         "  sensors: [l_arm_ft, r_arm_ft, l_leg_ft, r_leg_ft, l_foot_ft, r_foot_ft]\n"
         "estimator:\n  contacts: [root_link, l_hand, r_hand, l_sole, r_sole, l_lower_leg,\n"
         "             r_lower_leg]\n";
  ReplayOptions options;
  options.config = (dir / "six.yaml").string();
  options.threads = 1;
  const ReplayRun run = RunText(options, g.input);
  fs::remove_all(dir);
  EXPECT_EQ(run.summary.ExitCode(), 0) << run.err;
  ASSERT_EQ(run.lines.size(), g.truth.size());
  for (std::size_t i = 0; i < run.lines.size(); ++i) {
    EXPECT_TRUE(MatchesTruth(run.lines[i], g.truth[i], 1e-9)) << "line " << i + 1;
  }
}

TEST(Replay, TwoThreadsGiveTheSameOutputInOrder) {
  const core::Model& model = CachedModel("iCubGenova04", kSensors4);
  const Generated g = Generate(model, kContacts5, 150, 13);
  ReplayOptions one = IcubOptions();
  one.chunk_lines = 7;  // many chunk boundaries
  ReplayOptions two = one;
  two.threads = 2;
  const ReplayRun a = RunText(one, g.input);
  const ReplayRun b = RunText(two, g.input);
  EXPECT_EQ(b.summary.threads, 2);
  EXPECT_FALSE(b.summary.sequential);
  EXPECT_EQ(a.out, b.out);
  ASSERT_EQ(b.lines.size(), g.truth.size());
  for (std::size_t i = 0; i < b.lines.size(); ++i) {
    ASSERT_TRUE(MatchesTruth(b.lines[i], g.truth[i], 1e-9)) << "line " << i + 1;
  }
}

TEST(Replay, PerLineContactsOverrideHoldsForItsLineOnly) {
  const core::Model& model = CachedModel("iCubGenova04", kSensors4);
  // Odd lines: generated with the torso contact at chest and pure forces at the hands, and
  // replayed with a per-line override saying so; even lines: the default contacts, no override.
  const std::vector<std::string> chest = {"chest", "l_hand", "r_hand", "l_sole", "r_sole"};
  replay_test::SyntheticGenerator with_chest(model, chest, 21);
  replay_test::SyntheticGenerator with_root(model, kContacts5, 22);
  std::string input;
  std::vector<std::string> truth;
  for (int i = 0; i < 12; ++i) {
    const double t = 0.001 * i;
    if (i % 2 == 0) {
      const auto s = with_chest.Next(t, 1.0, /*pure_forces=*/true);
      std::string line = with_chest.InputLine(s);
      line.pop_back();  // the closing brace
      line += ",\"contacts\":[\"chest\",{\"frame\":\"l_hand\",\"kind\":\"force\"},"
              "{\"frame\":\"r_hand\",\"kind\":\"force\"},\"l_sole\",\"r_sole\"]}";
      input += line + "\n";
      truth.push_back(with_chest.TruthLine(s));
    } else {
      const auto s = with_root.Next(t);
      input += with_root.InputLine(s) + "\n";
      truth.push_back(with_root.TruthLine(s));
    }
  }
  ReplayOptions options = IcubOptions();
  options.chunk_lines = 5;
  for (const int threads : {1, 2}) {
    options.threads = threads;
    const ReplayRun run = RunText(options, input);
    EXPECT_EQ(run.summary.ExitCode(), 0) << run.err;
    ASSERT_EQ(run.lines.size(), truth.size());
    for (std::size_t i = 0; i < truth.size(); ++i) {
      EXPECT_TRUE(MatchesTruth(run.lines[i], truth[i], 1e-9))
          << "line " << i + 1 << ", " << threads << " threads";
    }
    EXPECT_TRUE(Json::parse(run.lines[0])["contact_wrenches"].contains("chest"));
    EXPECT_TRUE(Json::parse(run.lines[1])["contact_wrenches"].contains("root_link"));
  }
}

// --- bad input -------------------------------------------------------------------------------

/// A good line for the small arm (j1, j2; sensors arm_ft and wrist_ft).
std::string ArmLine(double t, const std::string& extra = "",
                    const std::string& q = R"("j1": 0.3, "j2": -0.2)",
                    const std::string& ft = R"("arm_ft": [1, 2, -3, 0.1, 0.2, 0.3])") {
  std::ostringstream line;
  line << R"({"t": )" << t << R"(, "q": {)" << q << R"(}, "dq": {"j1": 0.1}, "ddq": {"j2": 1},)"
       << R"( "base": {"proper_acceleration": [0, 0, 9.81]}, "ft": {)" << ft << "}" << extra
       << "}";
  return line.str();
}

ReplayOptions ArmOptions() {
  ReplayOptions options;
  options.model = kArmUrdf.string();
  options.sensors = std::vector<std::string>{"arm_ft"};
  options.contacts = std::vector<std::string>{"base", "tip"};
  options.threads = 1;
  return options;
}

TEST(Replay, EveryBadInputIsLineNumberedAlignedAndNonZero) {
  struct Case {
    std::string line;
    std::string t;       ///< the "t" the error record must carry ("null" when unknown)
    std::string reason;  ///< part of the reason
  };
  const std::vector<Case> cases = {
      {R"({"t": 0.002, "q": {"j1": )", "0.002", "malformed JSON at column"},
      {"[1, 2, 3]", "null", "expected a JSON object, got a list"},
      {"", "null", "malformed JSON"},
      {"   ", "null", "malformed JSON"},
      {ArmLine(0.004, "", R"("j1": 0.3, "j2": -0.2, "elbow": 1)"), "0.004",
       "q: unknown joint 'elbow'"},
      {R"({"t": 0.005, "q": {"j1": 0, "j2": 0}, "dq": {"j3": 1},)"
       R"( "base": {"proper_acceleration": [0, 0, 9.81]}})",
       "0.005", "dq: unknown joint 'j3'"},
      {ArmLine(0.006, "", R"("j1": 0.3, "j2": -0.2)", R"("hand_ft": [0, 0, 0, 0, 0, 0])"),
       "0.006", "ft: unknown F/T sensor 'hand_ft' (sensors in use: arm_ft)"},
      {ArmLine(0.007, "", R"("j1": 0.3)"), "0.007", "q: missing joint j2"},
      {ArmLine(0.008, "", R"("j1": 0.3, "j2": -0.2)", R"("arm_ft": [1, 2, NaN, 0, 0, 0])"),
       "0.008", "non-finite number: NaN and Infinity are not JSON numbers"},
      {ArmLine(0.009, "", R"("j1": 1e400, "j2": -0.2)"), "0.009",
       "non-finite number '1e400': it overflows a double (at column 26)"},
      {ArmLine(0.010, "", R"("j1": -Infinity, "j2": -0.2)"), "0.01", "non-finite number"},
      {ArmLine(0.011, "", R"("j1": 0.3, "j2": -0.2)", R"("arm_ft": [1, 2, 3, 4, 5])"), "0.011",
       "ft.arm_ft: expected 6 numbers, got 5"},
      {R"({"t": 0.012, "q": {"j1": 0, "j2": 0}, "base": {"proper_acceleration": [0, 0, 9.81, 1]}})",
       "0.012", "base.proper_acceleration: expected 3 numbers, got 4"},
      {ArmLine(0.013, "", R"("j1": "0.3", "j2": -0.2)"), "0.013",
       "q.j1: expected a number, got a string"},
      {R"({"q": {"j1": 0, "j2": 0}, "base": {"proper_acceleration": [0, 0, 9.81]}})", "null",
       "missing 't'"},
      {ArmLine(0.015, R"(, "temperature": 30)"), "0.015", "unknown key 'temperature'"},
      {ArmLine(0.016, "", R"("j1": 0.3, "j2": -0.2, "j1": 0.4)"), "0.016",
       "q: joint 'j1' given twice"},
      {R"({"q": {"nope": 1}, "t": 0.017})", "0.017", "q: unknown joint 'nope'"},
      {ArmLine(0.018, R"(, "contacts": ["base", "fingertip"])"), "0.018",
       "contacts[1]: unknown frame 'fingertip'"},
      {ArmLine(0.019, R"(, "contacts": ["base"])"), "0.019",
       "contacts: sub-model 'forearm' (links forearm"},
      {R"({"t": 0.020, "q": {"j1": 0, "j2": 0}})", "0.02", "missing 'base'"},
      {ArmLine(0.021, "", R"("j1": 0.3, "j2": -0.2)", R"("arm_ft": [1, 2, null, 0, 0, 0])"),
       "0.021", "ft.arm_ft[2]: expected a number, got null"},
      {ArmLine(0.022, R"(, "base": {"proper_acceleration": [0, 0, 9.81]})"), "0.022",
       "base: given twice"},
      {ArmLine(0.023) + " trailing", "0.023", "malformed JSON at column"},
      {R"({"t": 0.024, "q": [0.3, -0.2], "base": {"proper_acceleration": [0, 0, 9.81]}})",
       "0.024", "q: expected an object of joint names to numbers, got a list"},
      {ArmLine(0.025, R"(, "contacts": [])"), "0.025", "contacts: an empty list"},
  };
  // Good lines between the bad ones: outputs must stay aligned.
  std::string input;
  std::vector<int> bad_line_numbers;
  int number = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    input += ArmLine(0.1 + 0.001 * static_cast<double>(i)) + "\n";
    ++number;
    input += cases[i].line + "\n";
    bad_line_numbers.push_back(++number);
  }
  input += ArmLine(1.0) + "\r\n";  // CRLF is accepted
  ++number;

  for (const int threads : {1, 2}) {
    ReplayOptions options = ArmOptions();
    options.threads = threads;
    options.chunk_lines = 4;
    const ReplayRun run = RunText(options, input, "bad.jsonl");
    ASSERT_EQ(run.lines.size(), static_cast<std::size_t>(number)) << run.err;
    EXPECT_EQ(run.summary.rejected, cases.size());
    EXPECT_EQ(run.summary.flagged, 0U);
    EXPECT_EQ(run.summary.ExitCode(), 1);
    for (std::size_t i = 0; i < cases.size(); ++i) {
      const int line_number = bad_line_numbers[i];
      const Json record = Json::parse(run.lines[static_cast<std::size_t>(line_number - 1)]);
      ASSERT_EQ(record.size(), 2U) << "exactly t and error: " << record.dump();
      EXPECT_EQ(record["t"].dump(), cases[i].t) << record.dump();
      const std::string error = record["error"].get<std::string>();
      EXPECT_NE(error.find(cases[i].reason), std::string::npos)
          << "line " << line_number << ": " << error;
      const std::string expected_err =
          "bad.jsonl:" + std::to_string(line_number) + ": error: " + error + "\n";
      EXPECT_NE(run.err.find(expected_err), std::string::npos)
          << "stderr lacks: " << expected_err << "in:\n"
          << run.err;
      // The good line before it is an estimate.
      const Json good = Json::parse(run.lines[static_cast<std::size_t>(line_number - 2)]);
      EXPECT_TRUE(good.contains("joint_torques")) << good.dump();
      EXPECT_FALSE(good.contains("error")) << good.dump();
    }
    EXPECT_TRUE(Json::parse(run.lines.back()).contains("joint_torques"));
  }
}

TEST(Replay, ReadingsOfUnusedSensorsAreIgnoredWithANote) {
  const std::string line =
      ArmLine(0.0, "", R"("j1": 0.3, "j2": -0.2)",
              R"("arm_ft": [1, 2, -3, 0.1, 0.2, 0.3], "wrist_ft": [0, 0, 1, 0, 0, 0])");
  const ReplayRun with = RunText(ArmOptions(), line + "\n" + line + "\n");
  const ReplayRun without = RunText(ArmOptions(), ArmLine(0.0) + "\n" + ArmLine(0.0) + "\n");
  EXPECT_EQ(with.summary.ExitCode(), 0) << with.err;
  EXPECT_EQ(with.out, without.out);
  EXPECT_NE(with.err.find("samples.jsonl:1: readings of F/T sensor 'wrist_ft' are ignored"),
            std::string::npos)
      << with.err;
  EXPECT_EQ(with.err.find("samples.jsonl:2:"), std::string::npos) << "noted once: " << with.err;
  // A wrong-length reading of an unused sensor is still bad input.
  const std::string short_unused = ArmLine(0.0, "", R"("j1": 0.3, "j2": -0.2)",
                                           R"("arm_ft": [0, 0, 0, 0, 0, 0], "wrist_ft": [0])");
  const ReplayRun bad = RunText(ArmOptions(), short_unused + "\n");
  EXPECT_EQ(bad.summary.rejected, 1U);
  EXPECT_NE(bad.err.find("ft.wrist_ft: expected 6 numbers, got 1"), std::string::npos) << bad.err;
}

TEST(Replay, KeyOrderDoesNotMatter) {
  // The parser predicts each line's joint order from the line before; any order must work.
  const core::Model& model = CachedModel("iCubGenova04", kSensors4);
  const Generated g = Generate(model, kContacts5, 6, 71);
  std::string shuffled;
  std::mt19937 rng(3);
  for (const std::string& line : Lines(g.input)) {
    const Json sample = Json::parse(line);
    // Rebuild the line with every object's keys in a random order.
    const auto dump_object = [&](const Json& object) {
      std::vector<std::string> keys;
      for (const auto& [key, value] : object.items()) {
        keys.push_back(key);
      }
      std::shuffle(keys.begin(), keys.end(), rng);
      std::string text = "{";
      for (const std::string& key : keys) {
        text += (text.size() > 1 ? "," : "") + Json(key).dump() + ":" + object[key].dump();
      }
      return text + "}";
    };
    std::string text = "{";
    std::vector<std::string> keys = {"t", "q", "dq", "ddq", "base", "ft"};
    std::shuffle(keys.begin(), keys.end(), rng);
    for (const std::string& key : keys) {
      text += (text.size() > 1 ? "," : "") + Json(key).dump() + ":" +
              (sample[key].is_object() ? dump_object(sample[key]) : sample[key].dump());
    }
    shuffled += text + "}\n";
  }
  const ReplayRun run = RunText(IcubOptions(), shuffled);
  EXPECT_EQ(run.summary.ExitCode(), 0) << run.err;
  ASSERT_EQ(run.lines.size(), g.truth.size());
  for (std::size_t i = 0; i < run.lines.size(); ++i) {
    EXPECT_TRUE(MatchesTruth(run.lines[i], g.truth[i], 1e-9)) << "line " << i + 1;
  }
}

TEST(Replay, LongLinesAndAMissingFinalNewline) {
  // A 3 MB line (white space is JSON too) outgrows the reader's first 1 MB block, and the last
  // line has no newline.
  std::string padded = ArmLine(0.001);
  padded.insert(1, std::string(3 << 20, ' '));
  const std::string input = ArmLine(0.0) + "\n" + padded + "\n" + ArmLine(0.002);
  ReplayOptions options = ArmOptions();
  options.chunk_lines = 2;
  const ReplayRun run = RunText(options, input);
  EXPECT_EQ(run.summary.ExitCode(), 0) << run.err;
  ASSERT_EQ(run.lines.size(), 3U);
  for (std::size_t i = 0; i < 3; ++i) {
    const Json record = Json::parse(run.lines[i]);
    EXPECT_EQ(record["t"].get<double>(), 0.001 * static_cast<double>(i));
    EXPECT_TRUE(record.contains("joint_torques"));
  }
  EXPECT_EQ(run.lines[0].substr(run.lines[0].find(',')),
            run.lines[1].substr(run.lines[1].find(',')))
      << "same sample, same estimate";
}

// --- flagged samples -------------------------------------------------------------------------

/// Values that are not withheld must still be right: compares the non-null entries.
void ExpectNonNullMatchTruth(const std::string& out_line, const std::string& truth_line,
                             int* nulls) {
  EXPECT_TRUE(MatchesTruth(out_line, truth_line, 1e-9, nulls));
}

TEST(Replay, SaturatedSensorIsFlaggedAndItsEstimatesWithheld) {
  const core::Model& model = CachedModel("iCubGenova04", kSensors4);
  const Generated g = Generate(model, kContacts5, 6, 31);
  const fs::path dir = fs::temp_directory_path() / ("wbe_replay_sat_" + std::to_string(getpid()));
  fs::create_directories(dir);
  // r_arm_ft saturates on every line (limits far below the readings); l_arm_ft never does.
  std::ofstream(dir / "sat.yaml")
      << "ft:\n  r_arm_ft:\n    saturation: [1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6]\n"
         "  l_arm_ft:\n    saturation: [1e6, 1e6, 1e6, 1e6, 1e6, 1e6]\n";
  ReplayOptions options = IcubOptions();
  options.config = (dir / "sat.yaml").string();
  const ReplayRun run = RunText(options, g.input);
  fs::remove_all(dir);
  EXPECT_EQ(run.summary.flagged, 6U) << run.err;
  EXPECT_EQ(run.summary.rejected, 0U);
  EXPECT_EQ(run.summary.ExitCode(), 1);
  ASSERT_EQ(run.lines.size(), 6U);
  for (std::size_t i = 0; i < run.lines.size(); ++i) {
    const Json record = Json::parse(run.lines[i]);
    ASSERT_TRUE(record.contains("health")) << record.dump();
    EXPECT_EQ(record["health"]["sensors"], Json::parse(R"({"r_arm_ft": "saturated"})"));
    EXPECT_TRUE(record["contact_wrenches"]["r_hand"].is_null()) << record.dump();
    EXPECT_FALSE(record["contact_wrenches"]["l_hand"].is_null()) << record.dump();
    EXPECT_FALSE(record["contact_wrenches"]["l_sole"].is_null()) << record.dump();
    int nulls = 0;
    ExpectNonNullMatchTruth(run.lines[i], g.truth[i], &nulls);
    EXPECT_GT(nulls, 1) << "the right arm's estimates are withheld";
    EXPECT_NE(run.err.find("samples.jsonl:" + std::to_string(i + 1) +
                           ": flagged: sensor 'r_arm_ft' saturated"),
              std::string::npos)
        << run.err;
  }
}

TEST(Replay, SensorThatStopsUpdatingGoesStale) {
  const core::Model& model = CachedModel("iCubGenova04", kSensors4);
  const Generated g = Generate(model, kContacts5, 8, 41);
  // l_arm_ft is given on line 1 only; lines 2.. hold its reading (t = 0) and it goes stale
  // once t - 0 > stale_after = 0.0035 s, i.e. from line 5 (t = 0.004).
  std::string input;
  std::vector<std::string> lines = Lines(g.input);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    Json sample = Json::parse(lines[i]);
    if (i > 0) {
      sample["ft"].erase("l_arm_ft");
    }
    input += sample.dump() + "\n";
  }
  const fs::path dir = fs::temp_directory_path() / ("wbe_replay_stale_" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "stale.yaml") << "estimator:\n  stale_after: 0.0035\n";
  ReplayOptions options = IcubOptions();
  options.config = (dir / "stale.yaml").string();
  options.chunk_lines = 3;
  const ReplayRun run = RunText(options, input);
  fs::remove_all(dir);
  ASSERT_EQ(run.lines.size(), 8U);
  EXPECT_EQ(run.summary.flagged, 4U) << run.err;
  EXPECT_TRUE(MatchesTruth(run.lines[0], g.truth[0], 1e-9));
  for (std::size_t i = 1; i < 4; ++i) {
    EXPECT_FALSE(Json::parse(run.lines[i]).contains("health")) << "line " << i + 1;
  }
  for (std::size_t i = 4; i < 8; ++i) {
    const Json record = Json::parse(run.lines[i]);
    EXPECT_EQ(record["health"]["sensors"], Json::parse(R"({"l_arm_ft": "stale"})"))
        << record.dump();
    EXPECT_TRUE(record["contact_wrenches"]["l_hand"].is_null());
    int nulls = 0;
    ExpectNonNullMatchTruth(run.lines[i], g.truth[i], &nulls);
  }
  EXPECT_NE(run.err.find("samples.jsonl:5: flagged: sensor 'l_arm_ft' stale (last reading at "
                         "t=0, 0.004 s old > stale_after 0.0035 s)"),
            std::string::npos)
      << run.err;
  EXPECT_EQ(run.err.find("samples.jsonl:4:"), std::string::npos) << run.err;

  // A sensor never given is stale from the first line.
  const ReplayRun never =
      RunText(ArmOptions(), ArmLine(0.0, "", R"("j1": 0.3, "j2": -0.2)", "") + "\n");
  EXPECT_EQ(never.summary.flagged, 1U) << never.err;
  EXPECT_NE(never.err.find("sensor 'arm_ft' stale (no reading yet)"), std::string::npos)
      << never.err;
}

// --- setup -----------------------------------------------------------------------------------

TEST(Replay, FlagsOverrideTheConfig) {
  const core::Model& model = CachedModel("iCubGenova04", kSensors4);
  const Generated g = Generate(model, kContacts5, 3, 51);
  // The shipped config uses 4 sensors; a config with 6 overridden by --sensors/--contacts.
  const fs::path dir = fs::temp_directory_path() / ("wbe_replay_flags_" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "six.yaml")
      << "robot:\n  model: iCubGenova04\n"
         "  sensors: [l_arm_ft, r_arm_ft, l_leg_ft, r_leg_ft, l_foot_ft, r_foot_ft]\n"
         "estimator:\n  contacts: [root_link, l_hand, r_hand, l_sole, r_sole, l_lower_leg,\n"
         "             r_lower_leg]\n";
  ReplayOptions options = IcubOptions();
  options.model.clear();  // from the config
  options.config = (dir / "six.yaml").string();
  const ReplayRun run = RunText(options, g.input);
  EXPECT_EQ(run.summary.ExitCode(), 0) << run.err;
  ASSERT_EQ(run.lines.size(), 3U);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_TRUE(MatchesTruth(run.lines[i], g.truth[i], 1e-9));
  }

  // A bad name on the command line is named as such.
  ReplayOptions bad = options;
  bad.sensors = std::vector<std::string>{"l_arm_ft", "l_arm_fx"};
  try {
    (void)RunText(bad, g.input);
    ADD_FAILURE() << "ran with an unknown sensor";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "command line: --sensors[1]: unknown F/T sensor 'l_arm_fx'"),
              std::string::npos)
        << e.what();
  }
  // A bad name in the config names the file and line.
  std::ofstream(dir / "typo.yaml") << "robot:\n  model: iCubGenova04\nestimator:\n"
                                      "  contacts: [root_link, l_hnd, r_hand, l_sole, r_sole]\n";
  ReplayOptions typo;
  typo.config = (dir / "typo.yaml").string();
  try {
    (void)RunText(typo, g.input);
    ADD_FAILURE() << "ran with an unknown contact frame";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "typo.yaml").string() +
                                         ":4:25: estimator.contacts[1]: unknown frame 'l_hnd'"),
              std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

TEST(Replay, SetupErrorsNameTheProblem) {
  // No contacts anywhere: the message lists the sub-models to choose from.
  ReplayOptions none = IcubOptions();
  none.contacts.reset();
  try {
    (void)RunText(none, "");
    ADD_FAILURE() << "ran without contacts";
  } catch (const ReplayError& e) {
    EXPECT_NE(std::string(e.what()).find("no contact frames"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'root_link'"), std::string::npos) << e.what();
  }
  // Two contacts in one sub-model: the estimator's error, naming it, from --contacts.
  ReplayOptions two = IcubOptions();
  two.contacts = std::vector<std::string>{"root_link", "chest", "l_hand", "r_hand", "l_sole",
                                          "r_sole"};
  try {
    (void)RunText(two, "");
    ADD_FAILURE() << "ran with two contacts in the torso";
  } catch (const ReplayError& e) {
    EXPECT_NE(std::string(e.what()).find("command line: --contacts"), std::string::npos)
        << e.what();
  }
  // The command turns setup errors into exit status 2.
  ReplayOptions missing = IcubOptions();
  missing.input = "/nonexistent/samples.jsonl";
  std::ostringstream err;
  EXPECT_EQ(RunReplayCommand(missing, err), 2);
  EXPECT_NE(err.str().find("--input: cannot open '/nonexistent/samples.jsonl'"),
            std::string::npos)
      << err.str();
  ReplayOptions no_robot = IcubOptions();
  no_robot.model = "NoSuchRobot";
  std::ostringstream err2;
  EXPECT_EQ(RunReplayCommand(no_robot, err2), 2);
  EXPECT_NE(err2.str().find("--model: "), std::string::npos) << err2.str();
}

TEST(Replay, DefaultConfigIsUsedWithoutConfigAndModel) {
  const core::Model& model = CachedModel("iCubGenova04", kSensors4);
  const Generated g = Generate(model, kContacts5, 2, 61);
  ReplayOptions options;
  options.threads = 1;
  const ReplayRun run = RunText(options, g.input);
  EXPECT_NE(run.err.find("using the default configuration"), std::string::npos) << run.err;
  ASSERT_EQ(run.lines.size(), 2U);
  EXPECT_TRUE(MatchesTruth(run.lines[0], g.truth[0], 1e-9));
}

TEST(Replay, EstimatedDerivativesRunSequentially) {
  const fs::path dir = fs::temp_directory_path() / ("wbe_replay_seq_" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "seq.yaml") << "estimator:\n  derivatives: estimate\n";
  ReplayOptions options = ArmOptions();
  options.config = (dir / "seq.yaml").string();
  options.threads = 2;
  std::string input;
  for (int i = 0; i < 20; ++i) {
    input += ArmLine(0.001 * i, "", "\"j1\": " + std::to_string(0.01 * i) + ", \"j2\": 0") + "\n";
  }
  options.chunk_lines = 3;
  const ReplayRun run = RunText(options, input);
  EXPECT_TRUE(run.summary.sequential);
  EXPECT_EQ(run.summary.threads, 1);
  EXPECT_EQ(run.summary.ExitCode(), 0) << run.err;
  EXPECT_EQ(run.lines.size(), 20U);
  EXPECT_NE(run.err.find("estimating in order on one thread"), std::string::npos) << run.err;
  // The filter state makes each line depend on the ones before: a replay of the last 10 lines
  // alone differs from the same lines in the full run.
  std::string tail;
  const std::vector<std::string> input_lines = Lines(input);
  for (std::size_t i = 10; i < input_lines.size(); ++i) {
    tail += input_lines[i] + "\n";
  }
  const ReplayRun tail_run = RunText(options, tail);
  fs::remove_all(dir);
  ASSERT_EQ(tail_run.lines.size(), 10U);
  EXPECT_NE(tail_run.lines[0], run.lines[10]);
}

TEST(Replay, ProgressGoesToErrWhenAsked) {
  ReplayOptions options = ArmOptions();
  options.progress = true;
  const ReplayRun run = RunText(options, ArmLine(0.0) + "\n");
  EXPECT_NE(run.err.find("wbe replay: 1 lines"), std::string::npos) << run.err;
  options.progress = false;
  EXPECT_EQ(RunText(options, ArmLine(0.0) + "\n").err.find("lines/s"), std::string::npos);
}

// --- output formatting -----------------------------------------------------------------------

TEST(ReplayOutput, NumbersRoundTripExactly) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-300, 300);
  for (int i = 0; i < 2000; ++i) {
    const double value = std::ldexp(mantissa(rng), exponent(rng));
    std::string text;
    EstimateWriter::AppendNumber(value, &text);
    EXPECT_EQ(std::stod(text), value) << text;
    EXPECT_EQ(Json::parse(text).get<double>(), value) << text;
  }
  std::string text;
  EstimateWriter::AppendNumber(std::nan(""), &text);
  EXPECT_EQ(text, "null");
}

TEST(ReplayOutput, ErrorRecordsAreValidJsonWhateverTheMessage) {
  std::string text;
  EstimateWriter::AppendError(false, 0.0, "bad \"q\"\\ \x01 \xff\xfe tab\t", &text);
  const Json record = Json::parse(text);
  EXPECT_TRUE(record["t"].is_null());
  EXPECT_EQ(record["error"].get<std::string>(), "bad \"q\"\\ \x01 \xEF\xBF\xBD\xEF\xBF\xBD tab\t");
}

}  // namespace
}  // namespace wbe::service
