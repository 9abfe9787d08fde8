/// wbe_bench_dds_latency: the estimation service's end-to-end latency on DDS at 1 kHz
/// (docs/benchmarks.md, "Service latency over DDS").
///
/// It starts `wbe serve` as a separate process on a private domain and plays the robot bridge
/// itself: at the given rate it publishes the IMU, one WrenchStamped per F/T sensor and then the
/// joint state stamped with the sample's time, as `wbe sim --dds` does. Readers on every limb's
/// setpoints and tau_e, the consolidated estimate and setpoints_done take the answers. The
/// latency of sample k on a topic is the time from just before the joint state's write to the
/// arrival of the answer with the same stamp (one steady clock, one machine); for a group of
/// topics (every limb's setpoints, every limb's tau_e) it is the last one's arrival. Setpoints
/// carry no stamp: the service writes them just before the estimate of the same sample, from
/// the same thread, so a setpoint answers the first estimate whose source timestamp is not
/// earlier than its own (and a setpoint that arrived before that sample was sent, a zero set
/// of a stale spell, answers nothing). It prints
/// per path p50, p99, max, the lost samples (no answer) and the late ones (answered after the
/// next sample was due), the service's CPU share and resident memory from /proc, and the
/// bridge's own stalls (more than the service's input history late: it pauses its clock then,
/// it sends no backlog).
///
/// This is a plain program and not a Google Benchmark: what it measures is a distribution over
/// a fixed-rate stream, which the benchmark library's repeat-until-stable loop does not model.
///
///   export CYCLONEDDS_URI=file://$PWD/config/cyclonedds-loopback.xml
///   build/release/bench/wbe_bench_dds_latency --wbe build/release/service/wbe --seconds 10
///
/// --serve-arg ARG (repeatable) is passed on to `wbe serve` (e.g. --rt; --config FILE is also
/// the benchmark's own); --wrap CMD runs the service under CMD (e.g. "valgrind
/// --tool=callgrind"; split at spaces).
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
#include <functional>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "service/config.hpp"
#include "service/dds/dds.hpp"
#include "service/dds/messages.hpp"
#include "service/dds/serve.hpp"
#include "service/dds/serve_estimate.hpp"
#include "service/dds/slot_clock.hpp"
#include "service/dds/types.hpp"
#include "service/model_loading.hpp"
#include "service/serve_config.hpp"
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
  std::vector<std::string> serve_args;  ///< appended to `wbe serve --domain N`
  std::vector<std::string> wrap;        ///< the service's command prefix
  /// How the answers are taken: in a DDS listener, on Cyclone's receive thread, as ddsperf
  /// takes its pongs (the default), or by a thread of this program blocked on a wait set.
  bool listener = true;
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
    } else if (a == "--serve-arg") {
      o.serve_args.push_back(value());
    } else if (a == "--receive") {
      const std::string v = value();
      if (v != "listener" && v != "waitset") {
        throw std::invalid_argument("--receive: expected 'listener' or 'waitset', not '" + v + "'");
      }
      o.listener = v == "listener";
    } else if (a == "--wrap") {
      std::istringstream words(value());
      for (std::string w; words >> w;) {
        o.wrap.push_back(w);
      }
    } else {
      throw std::invalid_argument("unknown argument '" + a +
                                  "' (expected --wbe PATH [--domain N] [--seconds S] "
                                  "[--rate HZ] [--warmup S] [--security PKI_DIR] "
                                  "[--serve-arg ARG]... [--wrap CMD] [--receive listener|waitset])");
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

/// The answers of one path (a topic or a group of topics), per sample.
struct Path {
  std::string name;
  std::vector<std::int64_t> arrival;  ///< per sample: the last topic's first answer; 0: none
  std::vector<std::uint32_t> count;   ///< per sample: topics of the group that answered
  std::size_t topics = 0;
};

/// p50, p99 and max [us], lost and late of one path, as a JSON object.
std::string Summary(const Path& p, const std::vector<std::int64_t>& sent, std::size_t from,
                    double dt) {
  if (p.topics == 0) {
    return "null";  // turned off by the configuration
  }
  std::vector<double> us;
  std::size_t lost = 0, late = 0;
  for (std::size_t k = from; k < sent.size(); ++k) {
    if (p.count[k] < p.topics) {
      ++lost;
      continue;
    }
    const double v = static_cast<double>(p.arrival[k] - sent[k]) * 1e6 *
                     static_cast<double>(Clock::period::num) /
                     static_cast<double>(Clock::period::den);
    us.push_back(v);
    late += v > dt * 1e6 ? 1 : 0;
  }
  char text[256];
  std::snprintf(text, sizeof(text),
                "{\"p50\": %.1f, \"p99\": %.1f, \"max\": %.1f, \"lost\": %zu, \"late\": %zu}",
                Percentile(us, 50), Percentile(us, 99),
                us.empty() ? std::nan("") : *std::max_element(us.begin(), us.end()), lost, late);
  return text;
}

int Run(const Options& o) {
  // The service's configuration, for the topics and the rates: --serve-arg --config FILE.
  std::string config_file;
  for (std::size_t i = 0; i + 1 < o.serve_args.size(); ++i) {
    if (o.serve_args[i] == "--config") {
      config_file = o.serve_args[i + 1];
    }
  }
  const wbe::service::Config config = config_file.empty()
                                          ? wbe::service::LoadDefaultConfig()
                                          : wbe::service::LoadConfig(config_file);
  const wbe::core::Model model = wbe::core::Model::FromUrdfFile(
      wbe::service::ResolveModelPath(config), wbe::service::MakeModelOptions(config));

  // wbe serve, a separate process on the same machine.
  const std::string domain = std::to_string(o.domain);
  std::vector<std::string> args = o.wrap;
  for (const std::string& a : {o.wbe, std::string("serve"), std::string("--domain"), domain}) {
    args.push_back(a);
  }
  if (!o.security.empty()) {
    args.insert(args.end(), {"--security", o.security + "/serve"});
  }
  args.insert(args.end(), o.serve_args.begin(), o.serve_args.end());
  std::vector<char*> argvp;
  for (std::string& a : args) {
    argvp.push_back(a.data());
  }
  argvp.push_back(nullptr);
  pid_t serve = 0;
  if (posix_spawnp(&serve, args[0].c_str(), nullptr, nullptr, argvp.data(), environ) != 0) {
    throw std::runtime_error("cannot start " + args[0]);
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
  using TauReader = dds::Reader<dds::msg::JointState>;
  using SetpointReader = dds::Reader<dds::msg::Float64MultiArray>;
  std::vector<std::unique_ptr<TauReader>> tau_readers;
  std::vector<std::unique_ptr<SetpointReader>> setpoint_readers;
  // Topics the configuration turns off (dds.outputs rate 0) have no writer: not waited for.
  const double period = config.estimator.sample_period;
  const bool tau_on = wbe::service::OutputEvery(config.dds, "external_torques", period) != 0;
  const bool estimate_on = wbe::service::OutputEvery(config.dds, "estimate", period) != 0;
  for (const wbe::service::LimbConfig& limb : config.limbs) {
    if (tau_on) {
      tau_readers.push_back(std::make_unique<TauReader>(
          participant, topics.ExternalTorques(limb.name), reader_qos));
    }
    setpoint_readers.push_back(std::make_unique<SetpointReader>(
        participant, topics.Setpoints(limb.name), reader_qos));
  }
  dds::Reader<dds::msg::Estimate> estimate_reader(participant, topics.estimate, reader_qos);
  dds::Reader<dds::msg::Header> done_reader(participant, topics.setpoints_done, reader_qos);

  const auto all_matched = [&] {
    const auto w = [](const auto& x) { return x->matched() >= 1; };
    return joint_writer.matched() >= 1 && imu_writer.matched() >= 1 &&
           (!estimate_on || estimate_reader.matched() >= 1) && done_reader.matched() >= 1 &&
           std::all_of(ft_writers.begin(), ft_writers.end(), w) &&
           std::all_of(tau_readers.begin(), tau_readers.end(), w) &&
           std::all_of(setpoint_readers.begin(), setpoint_readers.end(), w);
  };
  const auto match_deadline = Clock::now() + std::chrono::seconds(o.wrap.empty() ? 60 : 600);
  while (!all_matched()) {
    if (Clock::now() > match_deadline) {
      kill(serve, SIGKILL);
      throw std::runtime_error("wbe serve did not match within the deadline on domain " + domain);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }

  const double dt = 1.0 / o.rate_hz;
  const auto warm = static_cast<std::size_t>(std::llround(o.warmup * o.rate_hz));
  const auto total = warm + static_cast<std::size_t>(std::llround(o.seconds * o.rate_hz));
  std::vector<std::int64_t> sent(total, 0);
  // Paths: 0 every limb's setpoints, 1 the estimate, 2 left_arm tau_e, 3 every limb's tau_e,
  // 4 setpoints_done, 5 left_arm setpoints (the first written).
  std::vector<Path> paths(6);
  const char* kNames[] = {"setpoints_all_limbs", "estimate",       "tau_e_left_arm",
                          "tau_e_all_limbs",     "setpoints_done", "setpoints_left_arm"};
  const std::size_t nlimbs = config.limbs.size();
  // The setpoints are matched through the estimate: without it they are not measured.
  const std::size_t kTopics[] = {estimate_on ? nlimbs : 0u, estimate_on ? 1u : 0u,
                                 tau_on ? 1u : 0u,          tau_on ? nlimbs : 0u,
                                 1,                         estimate_on ? 1u : 0u};
  for (std::size_t i = 0; i < paths.size(); ++i) {
    paths[i] = {kNames[i], std::vector<std::int64_t>(total, 0),
                std::vector<std::uint32_t>(total, 0), kTopics[i]};
  }
  // Per topic of a group: answered sample k already (so a topic counts once per sample).
  std::vector<std::vector<bool>> tau_seen(nlimbs, std::vector<bool>(total, false));
  std::vector<std::vector<bool>> setpoint_seen(nlimbs, std::vector<bool>(total, false));
  /// (source timestamp, arrival) of every setpoint per limb; (source timestamp, sample) of
  /// every estimate: matched after the run.
  std::vector<std::vector<std::pair<dds_time_t, std::int64_t>>> setpoint_arrivals(nlimbs);
  std::vector<std::pair<dds_time_t, long long>> estimate_sources;
  for (auto& a : setpoint_arrivals) {
    a.reserve(2 * total);
  }
  estimate_sources.reserve(total);
  std::atomic<bool> done{false};
  std::size_t out_of_range = 0;

  const auto answer = [&](Path& p, long long k, std::vector<bool>* seen, std::int64_t now) {
    if (k < 0 || (seen != nullptr && (*seen)[static_cast<std::size_t>(k)])) {
      return;
    }
    const auto i = static_cast<std::size_t>(k);
    if (seen != nullptr) {
      (*seen)[i] = true;
    } else if (p.count[i] > 0) {
      return;
    }
    ++p.count[i];
    p.arrival[i] = std::max(p.arrival[i], now);
  };

  // Takes every answer waiting, from the listener (on Cyclone's receive thread) or from the wait
  // set's thread; one call at a time.
  std::mutex take_mutex;
  dds::Sample<dds::msg::JointState> tau;
  dds::Sample<dds::msg::Float64MultiArray> setpoint;
  dds::Sample<dds::msg::Estimate> estimate;
  dds::Sample<dds::msg::Header> header;
  const std::function<void()> take_all = [&] {
    const std::lock_guard<std::mutex> lock(take_mutex);
    dds_sample_info_t info{};
    const auto index = [&](double t) -> long long {
      const long long k = std::llround((t - 1.0) / dt);
      if (k < 0 || static_cast<std::size_t>(k) >= total) {
        ++out_of_range;
        return -1;
      }
      return k;
    };
    const auto now = [] { return Clock::now().time_since_epoch().count(); };
    for (std::size_t l = 0; l < nlimbs; ++l) {
      while (setpoint_readers[l]->Take(&setpoint, &info) > 0) {
        setpoint_arrivals[l].emplace_back(info.source_timestamp, now());
      }
    }
    while (estimate_reader.Take(&estimate, &info) > 0) {
      const long long k = index(dds::SecondsOf(estimate->header));
      answer(paths[1], k, nullptr, now());
      estimate_sources.emplace_back(info.source_timestamp, k);
    }
    for (std::size_t l = 0; l < tau_readers.size(); ++l) {
      while (tau_readers[l]->Take(&tau, &info) > 0) {
        const std::int64_t t = now();
        const long long k = index(dds::SecondsOf(tau->header));
        if (config.limbs[l].name == "left_arm") {
          answer(paths[2], k, nullptr, t);
        }
        answer(paths[3], k, &tau_seen[l], t);
      }
    }
    while (done_reader.Take(&header, &info) > 0) {
      answer(paths[4], index(dds::FromStamp(header->stamp.sec, header->stamp.nanosec)),
             nullptr, now());
    }
  };
  std::vector<dds_entity_t> answer_readers;
  for (const auto& r : tau_readers) {
    answer_readers.push_back(r->handle());
  }
  for (const auto& r : setpoint_readers) {
    answer_readers.push_back(r->handle());
  }
  answer_readers.push_back(estimate_reader.handle());
  answer_readers.push_back(done_reader.handle());
  dds_listener_t* listener = nullptr;
  std::thread receiver;
  if (o.listener) {
    listener = dds_create_listener(const_cast<std::function<void()>*>(&take_all));
    dds_lset_data_available(listener, [](dds_entity_t, void* arg) {
      (*static_cast<const std::function<void()>*>(arg))();
    });
    for (const dds_entity_t r : answer_readers) {
      if (dds_set_listener(r, listener) < 0) {
        throw std::runtime_error("cannot set a listener on an answer reader");
      }
    }
  } else {
    receiver = std::thread([&] {
      dds::WaitSet waitset(participant);
      for (const auto& r : tau_readers) {
        waitset.Attach(*r);
      }
      for (const auto& r : setpoint_readers) {
        waitset.Attach(*r);
      }
      waitset.Attach(estimate_reader);
      waitset.Attach(done_reader);
      while (!done.load()) {
        (void)waitset.Wait(DDS_MSECS(20));
        take_all();
      }
    });
  }

  ProcStats before{};
  auto measure_start = Clock::now();
  // After a stall of this process or of the machine the bridge pauses its clock rather than
  // publish its backlog back to back, as `wbe sim --dds` does (dds::SlotClock); counted in the
  // output.
  dds::SlotClock slots(Clock::now(), dt, in_qos.depth);
  for (std::size_t k = 0; k < total; ++k) {
    const double offset = static_cast<double>(k) * dt;
    std::this_thread::sleep_until(slots.At(offset));
    (void)slots.Late(Clock::now(), offset);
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
  if (listener != nullptr) {
    for (const dds_entity_t r : answer_readers) {
      (void)dds_set_listener(r, nullptr);  // waits for a callback under way
    }
    dds_delete_listener(listener);
  } else {
    receiver.join();
  }
  kill(serve, SIGINT);
  int status = 0;
  waitpid(serve, &status, 0);

  // Each setpoint answers the first estimate written at or after it (one writer thread).
  std::sort(estimate_sources.begin(), estimate_sources.end());
  for (std::size_t l = 0; l < nlimbs; ++l) {
    for (const auto& [source, arrival] : setpoint_arrivals[l]) {
      const auto it = std::lower_bound(estimate_sources.begin(), estimate_sources.end(),
                                       std::make_pair(source, -1LL));
      if (it == estimate_sources.end() || it->second < 0) {
        continue;
      }
      const auto k = static_cast<std::size_t>(it->second);
      if (arrival >= sent[k]) {
        answer(paths[0], it->second, &setpoint_seen[l], arrival);
        if (config.limbs[l].name == "left_arm") {
          answer(paths[5], it->second, nullptr, arrival);
        }
      }
    }
  }

  std::string out = "{\"samples\": " + std::to_string(total - warm) + ", \"rate_hz\": " +
                    std::to_string(o.rate_hz);
  for (const Path& p : paths) {
    out += ", \"" + p.name + "\": " + Summary(p, sent, warm, dt);
  }
  char tail[300];
  std::snprintf(tail, sizeof(tail),
                ", \"unmatched_stamps\": %zu, \"serve_cpu_share\": %.4f, \"serve_rss_mb\": %.1f, "
                "\"bridge_stalls\": %zu, \"bridge_paused_ms\": %.1f, \"serve_exit\": %d}",
                out_of_range, (after.cpu - before.cpu) / wall,
                static_cast<double>(after.rss_kb) / 1024.0,
                static_cast<std::size_t>(slots.stalls()), 1e3 * slots.paused(),
                WIFEXITED(status) ? WEXITSTATUS(status) : -1);
  std::printf("%s%s\n", out.c_str(), tail);
  std::size_t lost = 0;
  for (std::size_t k = warm; k < total; ++k) {
    for (const Path& p : paths) {
      if (p.count[k] < p.topics) {
        ++lost;
        break;
      }
    }
  }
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
