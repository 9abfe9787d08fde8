// `wbe sim` as a child process: the log is the replay input format plus truth, byte-identical
// across runs, and a bad scenario exits 2 naming the file, line and key.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "sim_test_util.hpp"
#include "wbe/core/dynamics.hpp"

#ifdef WBE_EXE

namespace wbe::sim {
namespace {

struct ProcessResult {
  int exit_code = -1;
  std::string err;
};

std::string Slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::filesystem::path Temp(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("wbe_sim_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

ProcessResult Wbe(const std::string& args) {
  const auto err = Temp("stderr.txt");
  const std::string command = std::string(WBE_EXE) + " " + args + " 2> " + err.string();
  const int status = std::system(command.c_str());
  ProcessResult run;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.err = Slurp(err);
  return run;
}

std::string Fixture(const std::string& name) {
  return (std::filesystem::path(WBE_SIM_FIXTURES) / name).string();
}

TEST(SimCommand, LogsReplayInputPlusTruthIdenticallyTwice) {
  const auto a = Temp("a.jsonl");
  const auto b = Temp("b.jsonl");
  const std::string args =
      "sim --scenario " + Fixture("noisy_push.yaml") + " --duration 0.03 --log ";
  ASSERT_EQ(Wbe(args + a.string()).exit_code, 0);
  ASSERT_EQ(Wbe(args + b.string()).exit_code, 0);
  const std::string text = Slurp(a);
  EXPECT_EQ(text, Slurp(b)) << "two runs must give byte-identical logs";
  std::istringstream lines(text);
  std::string line;
  int count = 0;
  while (std::getline(lines, line)) {
    const auto record = nlohmann::json::parse(line);
    std::set<std::string> keys;
    for (const auto& [key, value] : record.items()) {
      keys.insert(key);
    }
    EXPECT_EQ(keys,
              (std::set<std::string>{"t", "q", "dq", "ddq", "base", "ft", "sensors", "truth"}));
    EXPECT_EQ(record["q"].size(), 32U);
    EXPECT_EQ(record["ft"].size(), 6U);
    EXPECT_EQ(record["ft"]["l_arm_ft"].size(), 6U);
    EXPECT_EQ(record["base"]["proper_acceleration"].size(), 3U);
    for (const char* key : {"q", "dq", "ddq", "joint_torques", "external_joint_torques", "ft",
                            "base", "contact_wrenches", "contacts", "pushes", "actuators",
                            "ft_offsets"}) {
      EXPECT_TRUE(record["truth"].contains(key)) << key;
    }
    // The sensor model's offset: 0.1 + 0.01 t + a random walk (0.01 / sqrt(s)) on every
    // channel of every sensor; the random walk over 30 ms stays far below 0.01.
    EXPECT_EQ(record["truth"]["ft_offsets"].size(), 6U);
    for (const auto& [sensor, offset] : record["truth"]["ft_offsets"].items()) {
      ASSERT_EQ(offset.size(), 6U) << sensor;
      for (const auto& value : offset) {
        EXPECT_NEAR(value.get<double>(), 0.1 + 0.01 * record["t"].get<double>(), 0.01) << sensor;
      }
    }
    EXPECT_NEAR(record["t"].get<double>(), 0.001 * count, 1e-9);
    ++count;
  }
  EXPECT_EQ(count, 30);
}

TEST(SimCommand, TruthCanGoToItsOwnFile) {
  const auto log = Temp("log.jsonl");
  const auto truth = Temp("truth.jsonl");
  ASSERT_EQ(Wbe("sim --scenario " + Fixture("noisy_push.yaml") + " --duration 0.005 --log " +
                log.string() + " --truth " + truth.string())
                .exit_code,
            0);
  std::istringstream lines(Slurp(log));
  std::string line;
  std::getline(lines, line);
  const auto record = nlohmann::json::parse(line);
  EXPECT_FALSE(record.contains("truth"));
  EXPECT_FALSE(record.contains("sensors"));
  std::istringstream truth_lines(Slurp(truth));
  std::getline(truth_lines, line);
  EXPECT_TRUE(nlohmann::json::parse(line).contains("truth"));
}

TEST(SimCommand, BadScenarioExitsTwoNamingFileLineAndKey) {
  const ProcessResult run = Wbe("sim --scenario " + Fixture("bad_scenario.yaml") + " --log " +
                                Temp("bad.jsonl").string());
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("bad_scenario.yaml:6:11: initial_pose.l_elbw: model 'iCub' has "
                         "no moving joint 'l_elbw'"),
            std::string::npos)
      << run.err;
  const ProcessResult key =
      Wbe("sim --scenario " + Fixture("bad_key.yaml") + " --log " + Temp("bad.jsonl").string());
  EXPECT_EQ(key.exit_code, 2);
  EXPECT_NE(key.err.find("bad_key.yaml:5:1: initail_pose: unknown key"), std::string::npos)
      << key.err;
}

std::vector<nlohmann::json> Lines(const std::filesystem::path& path) {
  std::vector<nlohmann::json> out;
  std::istringstream lines(Slurp(path));
  std::string line;
  while (std::getline(lines, line)) {
    out.push_back(nlohmann::json::parse(line));
  }
  return out;
}

/// `wbe sim` (truth split off) then `wbe replay` with the default configuration (four proximal
/// sensors; contacts root_link, l_hand, r_hand, l_sole, r_sole).
void SimThenReplay(const std::string& scenario, const std::string& extra,
                   std::vector<nlohmann::json>* estimates, std::vector<nlohmann::json>* truth) {
  const auto log = Temp("replay_in.jsonl");
  const auto truth_file = Temp("replay_truth.jsonl");
  const auto out = Temp("replay_out.jsonl");
  ASSERT_EQ(Wbe("sim --scenario " + scenario + " " + extra + " --log " + log.string() +
                " --truth " + truth_file.string())
                .exit_code,
            0);
  const ProcessResult replay = Wbe("replay --input " + log.string() + " --output " + out.string());
  ASSERT_EQ(replay.exit_code, 0) << replay.err;
  *estimates = Lines(out);
  *truth = Lines(truth_file);
  ASSERT_EQ(estimates->size(), truth->size());
}

TEST(SimCommand, ReplayRecoversThePushExactlyWithoutNoise) {
  std::vector<nlohmann::json> estimates, truth;
  SimThenReplay(test::SourcePath("config/scenarios/push_left_hand.yaml").string(), "--duration 0.7",
                &estimates, &truth);
  double max_push = 0.0;
  for (std::size_t n = 0; n < estimates.size(); ++n) {
    const auto& e = estimates[n];
    const auto& t = truth[n]["truth"];
    ASSERT_FALSE(e.contains("error")) << e.dump();
    for (const char* frame : {"l_hand", "root_link", "r_hand"}) {
      for (int i = 0; i < 6; ++i) {
        ASSERT_NEAR(e["contact_wrenches"][frame][i].get<double>(),
                    t["contact_wrenches"][frame][i].get<double>(), 1e-6)
            << frame << " line " << n;
      }
    }
    max_push = std::max(max_push, std::abs(t["contact_wrenches"]["l_hand"][2].get<double>()));
    for (const auto& [joint, value] : t["external_joint_torques"].items()) {
      ASSERT_NEAR(e["external_joint_torques"][joint].get<double>(), value.get<double>(), 1e-6)
          << joint << " line " << n;
      ASSERT_NEAR(e["joint_torques"][joint].get<double>(), t["joint_torques"][joint].get<double>(),
                  1e-6)
          << joint << " line " << n;
    }
  }
  EXPECT_GT(max_push, 1.0) << "the push must be on in the window";
}

TEST(SimCommand, ReplayReadsAWbeSimLogDirectlyAndMatchesItsTruth) {
  // `wbe sim` piped straight into `wbe replay`: the log's extension keys `truth` and `sensors`
  // are skipped by the replay reader, and each output line matches the truth of its input
  // line. Noise off, so the tolerance is the estimator's rounding (see the split test above).
  const auto log = Temp("direct_in.jsonl");
  const auto out = Temp("direct_out.jsonl");
  const std::string pipeline = "sim --scenario " +
                               test::SourcePath("config/scenarios/push_left_hand.yaml").string() +
                               " --duration 0.7 --log - | tee " + log.string() + " | " + WBE_EXE +
                               " replay --input - " + "--output " + out.string();
  const ProcessResult run = Wbe(pipeline);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::vector<nlohmann::json> input = Lines(log);
  const std::vector<nlohmann::json> estimates = Lines(out);
  ASSERT_EQ(input.size(), 700U);
  ASSERT_EQ(estimates.size(), input.size());
  double max_push = 0.0;
  for (std::size_t n = 0; n < estimates.size(); ++n) {
    const auto& e = estimates[n];
    ASSERT_TRUE(input[n].contains("truth") && input[n].contains("sensors"));
    const auto& t = input[n]["truth"];
    ASSERT_FALSE(e.contains("error")) << e.dump();
    ASSERT_NEAR(e["t"].get<double>(), input[n]["t"].get<double>(), 1e-12);
    for (const char* frame : {"l_hand", "root_link", "r_hand"}) {
      for (int i = 0; i < 6; ++i) {
        ASSERT_NEAR(e["contact_wrenches"][frame][i].get<double>(),
                    t["contact_wrenches"][frame][i].get<double>(), 1e-6)
            << frame << " line " << n;
      }
    }
    const auto& f = t["contact_wrenches"]["l_hand"];
    max_push =
        std::max(max_push, std::hypot(f[0].get<double>(), f[1].get<double>(), f[2].get<double>()));
    for (const auto& [joint, value] : t["external_joint_torques"].items()) {
      ASSERT_NEAR(e["external_joint_torques"][joint].get<double>(), value.get<double>(), 1e-6)
          << joint << " line " << n;
    }
  }
  EXPECT_NEAR(max_push, 5.0, 1e-9) << "the 5 N push is on in the window";

  // Only those two keys are accepted, and only with an object value; any other unknown key
  // is still an error, on its line.
  std::string line;
  {
    std::ifstream first(log);
    std::getline(first, line);
  }
  auto with = [&](const std::string& from, const std::string& to) {
    std::string edited = line;
    const auto at = edited.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return edited.replace(at, from.size(), to);
  };
  const auto bad = Temp("direct_bad.jsonl");
  std::ofstream(bad) << with("\"truth\":", "\"truthy\":") << "\n"
                     << with("\"sensors\":", "\"sensors\":5,\"x\":") << "\n"
                     << with("\"truth\":", "\"truth\":[1,{\"a\":2}],\"y\":") << "\n"
                     << line << "\n";
  const auto bad_out = Temp("direct_bad_out.jsonl");
  const ProcessResult rejected =
      Wbe("replay --input " + bad.string() + " --output " + bad_out.string());
  EXPECT_NE(rejected.exit_code, 0);
  const std::vector<nlohmann::json> records = Lines(bad_out);
  ASSERT_EQ(records.size(), 4U);
  EXPECT_NE(records[0].value("error", "").find("unknown key 'truthy'"), std::string::npos)
      << records[0].dump();
  EXPECT_NE(records[1].value("error", "").find("sensors: expected an object"), std::string::npos)
      << records[1].dump();
  EXPECT_NE(records[2].value("error", "").find("truth: expected an object"), std::string::npos)
      << records[2].dump();
  EXPECT_FALSE(records[3].contains("error")) << records[3].dump();
}

TEST(SimCommand, ReplayRecoversTheSoleWrenchesOfAStandingRobot) {
  // Floating base on the ground: the ground's wrench on each foot (from Bullet's contact
  // impulses) is what the estimator finds at the soles, from the leg F/T sensors.
  std::vector<nlohmann::json> estimates, truth;
  SimThenReplay(test::SourcePath("config/scenarios/standing.yaml").string(), "--duration 0.3",
                &estimates, &truth);
  double weight_carried = 0.0;
  for (std::size_t n = 0; n < estimates.size(); ++n) {
    const auto& e = estimates[n];
    const auto& t = truth[n]["truth"];
    ASSERT_FALSE(e.contains("error")) << e.dump();
    for (const char* frame : {"l_sole", "r_sole", "root_link"}) {
      for (int i = 0; i < 6; ++i) {
        ASSERT_NEAR(e["contact_wrenches"][frame][i].get<double>(),
                    t["contact_wrenches"][frame][i].get<double>(), 1e-6)
            << frame << " line " << n;
      }
    }
    weight_carried = t["contact_wrenches"]["l_sole"][2].get<double>() +
                     t["contact_wrenches"]["r_sole"][2].get<double>();
  }
  EXPECT_NEAR(weight_carried, test::Icub().total_mass() * 9.81, 5.0) << "the soles carry it";
}

TEST(SimCommand, ReplayWithFtNoiseErrsByTheNoise) {
  // White noise sigma on each F/T force axis: the estimated hand force (the l_arm_ft reading
  // moved to the hand, a rotation) errs by an isotropic N(0, sigma^2) per axis.
  std::vector<nlohmann::json> estimates, truth;
  SimThenReplay(Fixture("noisy_ft_push.yaml"), "", &estimates, &truth);
  const double sigma = 0.2;
  const double n = static_cast<double>(estimates.size());
  for (int axis = 0; axis < 3; ++axis) {
    double sum = 0.0;
    double sq = 0.0;
    for (std::size_t k = 0; k < estimates.size(); ++k) {
      const double e = estimates[k]["contact_wrenches"]["l_hand"][axis].get<double>() -
                       truth[k]["truth"]["contact_wrenches"]["l_hand"][axis].get<double>();
      sum += e;
      sq += e * e;
    }
    EXPECT_LT(std::abs(sum / n), 4.0 * sigma / std::sqrt(n)) << "axis " << axis << ": bias";
    EXPECT_NEAR(std::sqrt(sq / n), sigma, 0.1 * sigma) << "axis " << axis << ": RMS";
  }
  // tau_e of the left-arm joints comes from the hand wrench alone, which is the l_arm_ft
  // reading carried to the hand: its error at joint j (world axis a_j through p_j) is the
  // sensor noise (delta_m, delta_f at the sensor origin p_s) seen from the joint,
  // a_j . (delta_m + (p_s - p_j) x delta_f), of variance
  // sigma_m^2 + sigma_f^2 |a_j x (p_s - p_j)|^2 (isotropic, independent axes). The pose barely
  // moves under the 5 N push (springs), so the first sample's kinematics serve.
  const double sigma_m = 0.005;
  const core::Model& model = test::Icub();
  core::VecX q = core::VecX::Zero(model.nq());
  for (const auto& [joint, value] : truth[0]["truth"]["q"].items()) {
    q[model.JointIndexOf(joint)] = value.get<double>();
  }
  core::Data data(model);
  ASSERT_EQ(core::ForwardKinematics(model, &data, q), core::Status::kOk);
  const core::Vec3 p_s =
      core::FramePose(model, data, model.sensors()[model.SensorIndexOf("l_arm_ft")].frame).p;
  int checked = 0;
  for (const char* name : {"l_shoulder_pitch", "l_shoulder_roll", "l_shoulder_yaw", "l_elbow",
                           "l_wrist_prosup", "l_wrist_pitch", "l_wrist_yaw"}) {
    const core::Joint& joint = model.joints()[model.JointIndexOf(name)];
    const core::Transform& X = data.X_base_body[joint.body];
    const core::Vec3 a = X.R.col(2);
    const double predicted =
        std::sqrt(sigma_m * sigma_m + sigma * sigma * a.cross(p_s - X.p).squaredNorm());
    double sq = 0.0;
    for (std::size_t k = 0; k < estimates.size(); ++k) {
      const double e = estimates[k]["external_joint_torques"][name].get<double>() -
                       truth[k]["truth"]["external_joint_torques"][name].get<double>();
      sq += e * e;
    }
    EXPECT_NEAR(std::sqrt(sq / n), predicted, 0.1 * predicted) << name << ": tau_e RMS";
    ++checked;
  }
  EXPECT_EQ(checked, 7);
}

}  // namespace
}  // namespace wbe::sim

#endif  // WBE_EXE
