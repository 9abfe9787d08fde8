/// The DDS commands' command lines, run as the built `wbe` (errors: exit 2, a message naming
/// the file, line and key or the topic). Domains 50..54.

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <string>

#include "tests/service/test_util.hpp"

namespace wbe::service {
namespace {

using testing::RunCommand;
using testing::ShellQuote;
using testing::TempDir;

std::string Wbe(const std::string& args) { return ShellQuote(WBE_EXE) + " " + args; }

TEST(DdsCli, ServeRejectsABadConfigNamingTheFileAndKey) {
  TempDir dir;
  const auto bad = dir.Write("serve.yaml", "robot:\n  model: iCubGenova04\ndds:\n  stale_period: 2\n");
  const auto run = RunCommand(Wbe("serve --config " + ShellQuote(bad.string())));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("serve.yaml:4:"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("dds.stale_period"), std::string::npos) << run.err;
}

TEST(DdsCli, EchoRejectsATopicOfUnknownType) {
  const auto run = RunCommand(Wbe("echo rt/wbe/mystery --domain 50 --count 1"));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("cannot tell the type of topic 'rt/wbe/mystery'"), std::string::npos)
      << run.err;
}

TEST(DdsCli, EchoTimesOutWithStatusOneWhenNothingArrives) {
  const auto run = RunCommand(Wbe("echo status --domain 50 --count 1 --timeout 0.2"));
  EXPECT_EQ(run.exit_code, 1) << run.err;
  EXPECT_NE(run.err.find("0 samples"), std::string::npos) << run.err;
}

/// Lock-step without a service: a clear error naming the domain and the topics, exit 2.
TEST(DdsCli, LockStepAndExperimentOverDdsWithoutAServiceSayWhatIsMissing) {
  const std::string scenario = ShellQuote(std::string(WBE_SOURCE_DIR) +
                                          "/config/scenarios/static_pose.yaml");
  auto run = RunCommand(Wbe("sim --dds --lockstep --lockstep-timeout 0.5 --domain 51 "
                            "--scenario " + scenario));
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("no wbe serve on domain 51"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("rt/icub/joint_states"), std::string::npos) << run.err;
  const std::string out = ::testing::TempDir() + "/wbe_experiment_no_service";
  run = RunCommand(Wbe("experiment stiffness --quick --no-plot --dds --dds-timeout 0.5 "
                       "--domain 52 --out " + ShellQuote(out)));
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("no wbe serve on domain 52"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("rt/wbe/command"), std::string::npos) << run.err;
}

TEST(DdsCli, SimDdsFlagsNeedDdsAndLogStillRequiredWithout) {
  const std::string scenario = ShellQuote(std::string(WBE_SOURCE_DIR) +
                                          "/config/scenarios/static_pose.yaml");
  auto run = RunCommand(Wbe("sim --scenario " + scenario));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--log is required"), std::string::npos) << run.err;
  run = RunCommand(Wbe("sim --lockstep --scenario " + scenario + " --log /dev/null"));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--lockstep requires --dds"), std::string::npos) << run.err;
  run = RunCommand(Wbe("sim --ft-dropout 0.1,0.2 --scenario " + scenario + " --log /dev/null"));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--ft-dropout requires --dds"), std::string::npos) << run.err;
  run = RunCommand(Wbe("sim --min-readers 2 --scenario " + scenario + " --log /dev/null"));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--min-readers requires --dds"), std::string::npos) << run.err;
  run = RunCommand(Wbe("sim --dds --lockstep --start-wait 1 --scenario " + scenario));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--lockstep excludes --start-wait"), std::string::npos) << run.err;
  // With --dds, --log writes the truth into each line, so a separate --truth file is refused;
  // a dropout needs a start >= 0 and a positive duration.
  run = RunCommand(Wbe("sim --dds --scenario " + scenario + " --log /dev/null --truth /dev/null"));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--truth"), std::string::npos) << run.err;
  run = RunCommand(Wbe("sim --dds --scenario " + scenario + " --ft-dropout 0.1,-1"));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("DURATION > 0"), std::string::npos) << run.err;
  run = RunCommand(Wbe("sim --dds --scenario " + scenario + " --ft-dropout 0.1"));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--ft-dropout"), std::string::npos) << run.err;
}

/// The plant's --rt: a refusal (a CPU that does not exist) is said once in one line and the run
/// goes on to its end; the pacing line counts every sample. Priority 1, the lowest: the test
/// cannot starve the machine. --rt needs --dds.
TEST(DdsCli, SimDdsRtRefusalIsSaidOnceAndThePacingIsReported) {
  const std::string scenario = ShellQuote(std::string(WBE_SOURCE_DIR) +
                                          "/config/scenarios/static_pose.yaml");
  auto run = RunCommand(Wbe("sim --dds --realtime --rt --rt-priority 1 --cpu 1023 --domain 53 "
                            "--start-wait 0.2 --duration 0.3 --scenario " + scenario));
  EXPECT_EQ(run.exit_code, 0) << run.err;
  const std::string said = "wbe sim --dds: real time: ";
  const std::size_t first = run.err.find(said);
  ASSERT_NE(first, std::string::npos) << run.err;
  EXPECT_EQ(run.err.find(said, first + said.size()), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("affinity to CPU 1023 refused"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("running on without what was refused"), std::string::npos) << run.err;
  // No service: the bounded start wait says so once, and the run goes on.
  EXPECT_NE(run.err.find("no wbe serve on domain 53 within"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("; publishing anyway\n"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("wbe sim --dds: pacing: "), std::string::npos) << run.err;
  EXPECT_NE(run.err.find(" of 300 samples published more than one period (1.0 ms) late"),
            std::string::npos)
      << run.err;
  run = RunCommand(Wbe("sim --rt --scenario " + scenario + " --log /dev/null"));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--rt requires --dds"), std::string::npos) << run.err;
}

/// A real-time plant stopped for 300 ms (as by a stall of its own) does not publish its
/// backlog back to back: its clock pauses, and every step is still published one period apart
/// (the run takes the 300 ms longer). The stall is said, and counted in the pacing line.
TEST(DdsCli, APlantFarBehindItsSlotsPausesItsClockInsteadOfPublishingABacklog) {
  const std::string scenario = ShellQuote(std::string(WBE_SOURCE_DIR) +
                                          "/config/scenarios/static_pose.yaml");
  TempDir dir;
  const std::string log = ShellQuote((dir.path() / "sim.jsonl").string());
  // Once the run has begun (its first line logged), SIGSTOP for 0.3 s, then SIGCONT.
  const std::string sim = Wbe("sim --dds --realtime --domain 54 --start-wait 0.2 --duration 1.5 "
                              "--scenario " + scenario + " --log " + log);
  const auto run = RunCommand("sh -c " + ShellQuote(sim + " & p=$!; while [ ! -s " + log +
                                                    " ]; do sleep 0.01; done; sleep 0.1; "
                                                    "kill -STOP $p; sleep 0.3; kill -CONT $p; "
                                                    "wait $p"));
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.err.find(" ms behind at t = "), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("the plant's clock paused, no backlog published"), std::string::npos)
      << run.err;
  // "...; S stalls of more than 16 periods, the clock paused P ms in all"
  const std::string key = " stalls of more than 16 periods, the clock paused ";
  const std::size_t at = run.err.find(key);
  ASSERT_NE(at, std::string::npos) << run.err;
  const std::size_t begin = run.err.rfind(' ', at - 1) + 1;
  EXPECT_GE(std::stol(run.err.substr(begin, at - begin)), 1) << run.err;
  EXPECT_GE(std::stod(run.err.substr(at + key.size())), 250.0) << "the 300 ms stop" << run.err;
  // Every step simulated, logged and (no skipping) published; the wall time holds the pause.
  const std::string summary = "1500 steps (1.500 s simulated) in ";
  const std::size_t wall = run.err.find(summary);
  ASSERT_NE(wall, std::string::npos) << run.err;
  EXPECT_GE(std::stod(run.err.substr(wall + summary.size())), 1.75) << run.err;
  std::ifstream in(dir.path() / "sim.jsonl");
  const std::string lines((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(std::count(lines.begin(), lines.end(), '\n'), 1500) << "every step logged";
}

}  // namespace
}  // namespace wbe::service
