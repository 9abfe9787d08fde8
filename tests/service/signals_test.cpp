// service/signals.hpp in-process, and the built `wbe` stopped by SIGINT/SIGTERM as a child
// process (issue 17): `wbe sim --realtime --log F` ends with 130/143 and a summary naming the
// signal, and every line of F is complete JSON; `wbe replay` stops between chunks.

#include "service/signals.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace wbe::service {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

void (*Disposition(int signal))(int) {
  struct sigaction now {};
  sigaction(signal, nullptr, &now);
  return now.sa_handler;
}

TEST(StopSignals, HandlesASignalInheritedAsIgnoredAndRestoresIt) {
  std::signal(SIGINT, SIG_IGN);  // as a background job of a non-interactive shell
  {
    const StopSignals signals;
    EXPECT_FALSE(StopRequested());
    EXPECT_EQ(StopSignal(), 0);
    ASSERT_EQ(std::raise(SIGINT), 0);
    EXPECT_TRUE(StopRequested());
    EXPECT_TRUE(StopFlag().load());
    EXPECT_EQ(StopSignal(), SIGINT);
    EXPECT_EQ(SignalName(), "SIGINT");
    EXPECT_EQ(ExitStatus(), 130);
    ASSERT_EQ(std::raise(SIGTERM), 0);  // a second signal changes nothing
    EXPECT_EQ(StopSignal(), SIGINT);
    EXPECT_THROW(ThrowIfStopRequested(), StopRequestedError);
  }
  EXPECT_EQ(Disposition(SIGINT), SIG_IGN);
  EXPECT_EQ(Disposition(SIGTERM), SIG_DFL);
  std::signal(SIGINT, SIG_DFL);
}

TEST(StopSignals, NamesSigtermAndClearsTheLastStop) {
  {
    const StopSignals signals;
    ASSERT_EQ(std::raise(SIGTERM), 0);
    EXPECT_EQ(SignalName(), "SIGTERM");
    EXPECT_EQ(ExitStatus(), 143);
    try {
      ThrowIfStopRequested();
      ADD_FAILURE() << "no StopRequestedError";
    } catch (const StopRequestedError& e) {
      EXPECT_STREQ(e.what(), "stopped by SIGTERM");
      EXPECT_EQ(e.signal(), SIGTERM);
    }
  }
  const StopSignals again;
  EXPECT_FALSE(StopRequested());
  EXPECT_NO_THROW(ThrowIfStopRequested());
}

// --- the built program ---

fs::path Temp(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("wbe_signals_test_" + std::to_string(getpid()));
  fs::create_directories(dir);
  return dir / name;
}

std::string Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A child `wbe args...` with SIGINT ignored at entry (as run.sh's `&` children inherit it),
/// stdout and stderr to files, stdin from `stdin_fd` (-1: /dev/null).
struct Child {
  pid_t pid = -1;
  fs::path out, err;
};

Child Spawn(const std::vector<std::string>& args, const std::string& tag, int stdin_fd = -1) {
  Child c;
  c.out = Temp(tag + ".stdout");
  c.err = Temp(tag + ".stderr");
  std::vector<std::string> argv_strings = {WBE_EXE};
  argv_strings.insert(argv_strings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_strings) {
    argv.push_back(a.data());
  }
  argv.push_back(nullptr);
  c.pid = fork();
  if (c.pid == 0) {
    std::signal(SIGINT, SIG_IGN);
    const int in = stdin_fd >= 0 ? stdin_fd : open("/dev/null", O_RDONLY);
    const int out = open(c.out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = open(c.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(in, 0);
    dup2(out, 1);
    dup2(err, 2);
    for (int fd = 3; fd < 1024; ++fd) {
      close(fd);  // the parent's end of a stdin pipe among them: EOF when the parent closes it
    }
    execv(argv[0], argv.data());
    _exit(127);
  }
  return c;
}

/// waitpid for at most `seconds`; the exit status, or -1 (then the child is killed).
int WaitExit(pid_t pid, double seconds, bool* signalled = nullptr) {
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  int status = 0;
  while (Clock::now() < end) {
    if (waitpid(pid, &status, WNOHANG) == pid) {
      if (signalled != nullptr) {
        *signalled = WIFSIGNALED(status);
      }
      return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return -1;
}

/// Waits (up to `seconds`) until `path` holds at least `lines` complete lines.
bool WaitForLines(const fs::path& path, int lines, double seconds) {
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < end) {
    const std::string text = Slurp(path);
    if (std::count(text.begin(), text.end(), '\n') >= lines) {
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

/// Every line of `path` parses as JSON and the file ends with a newline; the number of lines.
int CheckJsonLines(const fs::path& path) {
  const std::string text = Slurp(path);
  if (text.empty()) {
    ADD_FAILURE() << path << " is empty";
    return 0;
  }
  EXPECT_EQ(text.back(), '\n') << path << ": the last line is cut";
  std::istringstream lines(text);
  std::string line;
  int n = 0;
  while (std::getline(lines, line)) {
    ++n;
    EXPECT_TRUE(nlohmann::json::accept(line)) << path << ":" << n << " does not parse";
  }
  return n;
}

std::string Scenario() { return std::string(WBE_SOURCE_DIR) + "/config/scenarios/demo.yaml"; }

void StopSimMidRun(int signal, const std::string& name, int status) {
  const fs::path log = Temp(name + ".jsonl");
  const fs::path truth = Temp(name + ".truth.jsonl");
  const Child sim = Spawn({"sim", "--scenario", Scenario(), "--realtime", "--duration", "60",
                           "--log", log.string(), "--truth", truth.string()},
                          name);
  // The model loads first (slow under ASan); then about a second of the run.
  ASSERT_TRUE(WaitForLines(log, 1, 120.0)) << Slurp(sim.err);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  ASSERT_EQ(kill(sim.pid, signal), 0);
  bool signalled = false;
  EXPECT_EQ(WaitExit(sim.pid, 5.0, &signalled), status) << Slurp(sim.err);
  EXPECT_FALSE(signalled) << "killed by the signal instead of handling it";
  const std::string err = Slurp(sim.err);
  EXPECT_NE(err.find("wbe sim: demo: stopped by " +
                     SignalName(signal) + " after "),
            std::string::npos)
      << err;
  EXPECT_NE(err.find(" s of 60 s simulated)"), std::string::npos) << err;
  const int lines = CheckJsonLines(log);
  EXPECT_GT(lines, 10) << "about a second at 1 kHz (fewer under ASan)";
  EXPECT_EQ(CheckJsonLines(truth), lines) << "one truth line per log line";
}

TEST(SignalsCli, SimRealtimeStopsOnSigintWithCompleteLines) { StopSimMidRun(SIGINT, "int", 130); }

TEST(SignalsCli, SimRealtimeStopsOnSigtermWithCompleteLines) {
  StopSimMidRun(SIGTERM, "term", 143);
}

TEST(SignalsCli, ReplayStopsBetweenChunksAndSaysSo) {
  // Input: a short `wbe sim` log, fed through a pipe kept open: the replay waits for more, gets
  // SIGINT, and stops once the lines it has are estimated and written.
  const fs::path input = Temp("replay_input.jsonl");
  const Child sim = Spawn({"sim", "--scenario", Scenario(), "--duration", "0.02", "--log",
                           input.string()},
                          "replay_sim");
  ASSERT_EQ(WaitExit(sim.pid, 120.0), 0) << Slurp(sim.err);
  int pipe_fds[2];
  ASSERT_EQ(pipe(pipe_fds), 0);
  const fs::path output = Temp("replay_output.jsonl");
  const Child replay = Spawn({"replay", "--input", "-", "--output", output.string()}, "replay",
                             pipe_fds[0]);
  close(pipe_fds[0]);
  const std::string text = Slurp(input);
  ASSERT_EQ(write(pipe_fds[1], text.data(), text.size()), static_cast<ssize_t>(text.size()));
  std::this_thread::sleep_for(std::chrono::seconds(2));  // setup, then blocked on the pipe
  ASSERT_EQ(kill(replay.pid, SIGINT), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  close(pipe_fds[1]);  // the chunk in the reader completes; the loop then sees the stop
  EXPECT_EQ(WaitExit(replay.pid, 60.0), 130) << Slurp(replay.err);
  const std::string err = Slurp(replay.err);
  EXPECT_NE(err.find("wbe replay: stopped by SIGINT after 20 lines"), std::string::npos) << err;
  EXPECT_EQ(CheckJsonLines(output), 20);
}

}  // namespace
}  // namespace wbe::service
