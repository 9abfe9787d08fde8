/// wbe_bench_dds_latency: the estimation service's end-to-end latency on DDS at 1 kHz
/// (docs/benchmarks.md, "Service latency over DDS").
///
/// It starts `wbe serve` as a separate process on a private domain and plays the robot bridge
/// itself: at the given rate it publishes the IMU, one WrenchStamped per F/T sensor and then the
/// joint state stamped with the sample's time, as `wbe sim --dds` does. A reader on
/// <prefix>left_arm/external_torques takes the answer. The latency of sample k is the time from
/// just before the joint state's write to the arrival of the tau_e with the same stamp (one
/// steady clock, one machine). It prints p50, p99, max, the lost samples (no answer) and the
/// late ones (answered after the next sample was due), and the service's CPU share and resident
/// memory from /proc.
///
/// This is a plain program and not a Google Benchmark: what it measures is a distribution over
/// a fixed-rate stream, which the benchmark library's repeat-until-stable loop does not model.
///
///   export CYCLONEDDS_URI=file://$PWD/config/cyclonedds-loopback.xml
///   build/release/bench/wbe_bench_dds_latency --wbe build/release/service/wbe --seconds 10
///
/// bench/run_dds_latency.sh also runs `ddsperf` ping-pong on the same machine for comparison.

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "service/config.hpp"
#include "service/dds/dds.hpp"
#include "service/dds/messages.hpp"
#include "service/dds/serve.hpp"
#include "service/dds/types.hpp"
#include "service/model_loading.hpp"
#include "wbe/core/model.hpp"

extern char** environ;

namespace {

using Clock = std::chrono::steady_clock;
namespace dds = wbe::service::dds;

struct Options {
  std::string wbe;
  int domain = 97;
  double seconds = 10.0;
  double rate_hz = 1000.0;
  double warmup = 1.0;  ///< [s] published before the measurement starts
  /// Non-empty: a scripts/make_pki.sh directory; serve runs as its `serve` identity, this
  /// program as `sim` (docs/security.md).
  std::string security;
};

Options Parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        throw std::invalid_argument(a + " needs a value");
      }
      return argv[++i];
    };
    if (a == "--wbe") {
      o.wbe = value();
    } else if (a == "--domain") {
      o.domain = std::stoi(value());
    } else if (a == "--seconds") {
      o.seconds = std::stod(value());
    } else if (a == "--rate") {
      o.rate_hz = std::stod(value());
    } else if (a == "--warmup") {
      o.warmup = std::stod(value());
    } else if (a == "--security") {
      o.security = value();
    } else {
      throw std::invalid_argument("unknown argument '" + a +
                                  "' (expected --wbe PATH [--domain N] [--seconds S] "
                                  "[--rate HZ] [--warmup S] [--security PKI_DIR])");
    }
  }
  if (o.wbe.empty()) {
    throw std::invalid_argument("--wbe PATH (the wbe program) is required");
  }
  if (!(o.seconds > 0.0) || !(o.rate_hz > 0.0) || o.domain < 0 || o.domain > 232) {
    throw std::invalid_argument("--seconds and --rate must be > 0, --domain in [0, 232]");
  }
  return o;
}

/// utime + stime [s] and VmRSS [kB] of a process, from /proc.
struct ProcStats {
  double cpu = 0.0;
  long rss_kb = 0;
};

ProcStats ReadProc(pid_t pid) {
  ProcStats s;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  const std::size_t close = text.rfind(')');
  if (close != std::string::npos) {
    std::istringstream rest(text.substr(close + 2));
    std::string field;
    for (int i = 3; i <= 15 && rest >> field; ++i) {
      if (i == 14 || i == 15) {
        s.cpu += std::stod(field) / static_cast<double>(sysconf(_SC_CLK_TCK));
      }
    }
  }
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) {
      s.rss_kb = std::stol(line.substr(6));
    }
  }
  return s;
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) {
    return std::nan("");
  }
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, k == 0 ? 0 : k - 1)];
}

int Run(const Options& o) {
  const wbe::service::Config config = wbe::service::LoadDefaultConfig();
  const wbe::core::Model model = wbe::core::Model::FromUrdfFile(
      wbe::service::ResolveModelPath(config), wbe::service::MakeModelOptions(config));

  // wbe serve, a separate process on the same machine.
  const std::string domain = std::to_string(o.domain);
  std::vector<std::string> args = {o.wbe, "serve", "--domain", domain};
  if (!o.security.empty()) {
    args.insert(args.end(), {"--security", o.security + "/serve"});
  }
  std::vector<char*> argvp;
  for (std::string& a : args) {
    argvp.push_back(a.data());
  }
  argvp.push_back(nullptr);
  pid_t serve = 0;
  if (posix_spawn(&serve, o.wbe.c_str(), nullptr, nullptr, argvp.data(), environ) != 0) {
    throw std::runtime_error("cannot start " + o.wbe);
  }

  dds::Participant participant(o.domain,
                               o.security.empty() ? std::string() : o.security + "/sim");
  const dds::Topics topics(config.dds, model);
  const dds::QosSpec in_qos = dds::InputQos(config.dds);
  dds::Writer<dds::msg::JointState> joint_writer(participant, topics.joint_states, in_qos);
  dds::Writer<dds::msg::Imu> imu_writer(participant, topics.imu, in_qos);
  std::vector<std::unique_ptr<dds::Writer<dds::msg::WrenchStamped>>> ft_writers;
  std::vector<std::unique_ptr<dds::WrenchStampedBuilder>> ft_messages;
  for (std::size_t s = 0; s < model.sensors().size(); ++s) {
    ft_writers.push_back(
        std::make_unique<dds::Writer<dds::msg::WrenchStamped>>(participant, topics.ft[s], in_qos));
    ft_messages.push_back(std::make_unique<dds::WrenchStampedBuilder>(model.sensors()[s].name));
  }
  std::vector<std::string> names;
  for (const auto& joint : model.joints()) {
    names.push_back(joint.name);
  }
  dds::JointStateBuilder joints(names, true, true, false);
  dds::msg::Imu imu{};
  imu.linear_acceleration.z = 9.81;  // an upright base at rest
  // A deep history, so that two answers arriving together are both counted (the service's own
  // QoS is keep-last 1, which a slow reader would see as lost samples).
  dds::QosSpec reader_qos = dds::OutputQos(config.dds);
  reader_qos.depth = 1000;
  dds::Reader<dds::msg::JointState> reader(participant, topics.ExternalTorques("left_arm"),
                                           reader_qos);

  const auto match_deadline = Clock::now() + std::chrono::seconds(60);
  while (joint_writer.matched() < 1 || imu_writer.matched() < 1 || reader.matched() < 1 ||
         std::any_of(ft_writers.begin(), ft_writers.end(),
                     [](const auto& w) { return w->matched() < 1; })) {
    if (Clock::now() > match_deadline) {
      kill(serve, SIGKILL);
      throw std::runtime_error("wbe serve did not match within 60 s on domain " + domain);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }

  const double dt = 1.0 / o.rate_hz;
  const auto warm = static_cast<std::size_t>(std::llround(o.warmup * o.rate_hz));
  const auto total = warm + static_cast<std::size_t>(std::llround(o.seconds * o.rate_hz));
  std::vector<std::int64_t> sent(total, 0), received(total, 0);
  std::atomic<bool> done{false};
  std::atomic<std::size_t> out_of_range{0};

  std::thread receiver([&] {
    dds::WaitSet waitset(participant);
    waitset.Attach(reader);
    dds::Sample<dds::msg::JointState> sample;
    dds_sample_info_t info{};
    while (!done.load()) {
      (void)waitset.Wait(DDS_MSECS(20));
      while (reader.Take(&sample, &info) > 0) {
        const std::int64_t now = Clock::now().time_since_epoch().count();
        const double t = dds::SecondsOf(sample->header);
        const long long k = std::llround((t - 1.0) / dt);
        if (k >= 0 && static_cast<std::size_t>(k) < total && received[k] == 0) {
          received[static_cast<std::size_t>(k)] = now;
        } else {
          out_of_range.fetch_add(1);
        }
      }
    }
  });

  ProcStats before{};
  auto measure_start = Clock::now();
  const auto start = Clock::now();
  for (std::size_t k = 0; k < total; ++k) {
    const auto due = start + std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double>(static_cast<double>(k) * dt));
    std::this_thread::sleep_until(due);
    if (k == warm) {
      before = ReadProc(serve);
      measure_start = Clock::now();
    }
    const dds::StampParts stamp = dds::ToStamp(1.0 + static_cast<double>(k) * dt);
    imu.header.stamp = {stamp.sec, stamp.nanosec};
    (void)imu_writer.Write(imu);
    for (std::size_t s = 0; s < ft_writers.size(); ++s) {
      ft_messages[s]->Set(stamp, wbe::core::Vec6::Zero());
      (void)ft_writers[s]->Write(ft_messages[s]->message());
    }
    joints.SetStamp(stamp);
    sent[k] = Clock::now().time_since_epoch().count();
    (void)joint_writer.Write(joints.message());
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const double wall = std::chrono::duration<double>(Clock::now() - measure_start).count();
  const ProcStats after = ReadProc(serve);
  done.store(true);
  receiver.join();
  kill(serve, SIGINT);
  int status = 0;
  waitpid(serve, &status, 0);

  std::vector<double> latency_us;
  std::size_t lost = 0, late = 0;
  for (std::size_t k = warm; k < total; ++k) {
    if (received[k] == 0) {
      ++lost;
      continue;
    }
    const double us = static_cast<double>(received[k] - sent[k]) * 1e6 *
                      static_cast<double>(Clock::period::num) /
                      static_cast<double>(Clock::period::den);
    latency_us.push_back(us);
    if (us > dt * 1e6) {
      ++late;
    }
  }
  const std::size_t measured = total - warm;
  std::printf(
      "{\"samples\": %zu, \"rate_hz\": %g, \"latency_us\": {\"p50\": %.1f, \"p99\": %.1f, "
      "\"max\": %.1f}, \"lost\": %zu, \"late\": %zu, \"unmatched_stamps\": %zu, "
      "\"serve_cpu_share\": %.3f, \"serve_rss_mb\": %.1f, \"serve_exit\": %d}\n",
      measured, o.rate_hz, Percentile(latency_us, 50), Percentile(latency_us, 99),
      latency_us.empty() ? std::nan("") : *std::max_element(latency_us.begin(), latency_us.end()),
      lost, late, out_of_range.load(), (after.cpu - before.cpu) / wall,
      static_cast<double>(after.rss_kb) / 1024.0, WIFEXITED(status) ? WEXITSTATUS(status) : -1);
  return lost == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(Parse(argc, argv));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "wbe_bench_dds_latency: %s\n", e.what());
    return 2;
  }
}
